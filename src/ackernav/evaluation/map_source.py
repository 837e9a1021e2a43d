"""Where a trial's static map comes from (``--map-source``).

- ``exact``: the exact raster of the world as it was mapped (every obstacle that is not an
  object placed after mapping).
- ``slam``: the map the project's own SLAM builds from a mapping drive of that world (route
  follower on the SLAM pose, default noise), as a user would build it; built once per (scene,
  route, map seed, noise, resolution, profile) and cached as a Nav2 map file.
- ``stale``: the exact raster (or, with ``stale_base: slam``, the SLAM map) of the world
  *before* changes: some movable objects (parked cars, boxes, bins) that stand there now were
  not there yet, some stood elsewhere, and some that were there are gone now (see
  :func:`stale_world`). The changes are drawn from the map seed and listed in the summary.

The map is given to the mission in the world frame: a SLAM map is built in the frame of the
mapping drive's start pose, which the user knows (they started mapping there), and moved into
the world frame by that pose. Its agreement with the truth (``map_agreement`` against the
exact raster of the world as it is now) is reported beside it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from shapely import affinity
from shapely.geometry import LineString, box

from ackernav.errors import ConfigError
from ackernav.geometry.se2 import Pose2D, compose, relative
from ackernav.maps.grid import GridGeometry, OccupancyGrid
from ackernav.robot.profile import RobotProfile
from ackernav.world.model import Obstacle, Route, World

__all__ = ["MAP_SOURCES", "BuiltMap", "MapRequest", "build_map", "default_cache_dir",
           "prepare_maps", "stale_world"]

MAP_SOURCES = ("exact", "slam", "stale")
#: Bumped when the way maps are built changes, so cached maps are rebuilt.
_CACHE_VERSION = "1"
#: Obstacle kinds that can move between mapping and now.
_MOVABLE = ("parked", "box", "polygon", "circle")


@dataclass(frozen=True)
class MapRequest:
    """Which map, from which mapping drive, cached where."""

    source: str = "exact"
    seed: int = 0
    noise: str = "default"
    resolution_m: float = 0.05
    cache_dir: Path | None = None
    stale_base: str = "exact"
    stale_fraction: float = 0.25

    def __post_init__(self) -> None:
        if self.source not in MAP_SOURCES:
            raise ConfigError(f"--map-source: unknown {self.source!r}; one of "
                              f"{', '.join(MAP_SOURCES)}")
        if self.stale_base not in ("exact", "slam"):
            raise ConfigError(f"stale_base: unknown {self.stale_base!r}; one of exact, slam")
        if not (math.isfinite(self.resolution_m) and 0.01 <= self.resolution_m <= 1.0):
            raise ConfigError(f"map resolution_m must be in [0.01, 1.0], got "
                              f"{self.resolution_m}")
        if not 0.0 <= self.stale_fraction <= 1.0:
            raise ConfigError(f"stale_fraction must be in [0, 1], got {self.stale_fraction}")


@dataclass
class BuiltMap:
    """A static map for a mission and what it is made of. ``anchors`` (SLAM maps): pairs of
    the true pose and the SLAM estimate (world frame) at each mapped scan of the drive."""

    grid: OccupancyGrid
    source: str
    mapped_world: World
    info: dict[str, Any] = field(default_factory=dict)
    anchors: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None

    def to_map(self, pose: Pose2D) -> Pose2D:
        """Where a place of the world (``pose``) lies on this map, as a user picks it there:
        the same on an exact map; on a SLAM map, moved with the map's local error (the pose
        seen from the nearest mapped scan's true pose, put at that scan's estimate)."""
        if self.anchors is None:
            return pose
        truth, est = self.anchors
        k = int(np.argmin(np.hypot(truth[:, 0] - pose.x, truth[:, 1] - pose.y)))
        return Pose2D.from_array(compose(est[k], relative(truth[k], pose.as_array())))


def default_cache_dir() -> Path:
    """``$XDG_CACHE_HOME/ackernav/maps`` (``~/.cache/ackernav/maps``)."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "ackernav" / "maps"


def build_map(world_now: World, mapped: World, req: MapRequest, profile: RobotProfile,
              route: Route | None) -> BuiltMap:
    """The static map of ``mapped`` (the world when it was mapped) by ``req.source``;
    ``world_now`` is what the simulator has (for the agreement); ``route`` is driven for a
    SLAM map (default: the scene's first route)."""
    from ackernav.maps.raster import rasterize_world

    info: dict[str, Any] = {"map_source": req.source, "map_seed": req.seed}
    base = mapped
    if req.source == "stale":
        base, changes = stale_world(mapped, req.seed, req.stale_fraction, route)
        info["stale_changes"] = changes
    anchors = None
    if req.source == "slam" or (req.source == "stale" and req.stale_base == "slam"):
        grid, slam_info, anchors = _slam_map(base, req, profile, route)
        info.update(slam_info)
    else:
        grid = rasterize_world(base, req.resolution_m)
    # The exact map of the world as it is: the map itself when nothing changed since mapping.
    truth = (grid if req.source == "exact" and world_now is mapped
             else rasterize_world(world_now, req.resolution_m))
    from ackernav.evaluation.mapping import map_agreement

    agree = map_agreement(grid, truth, Pose2D(0.0, 0.0, 0.0))
    info["map_agreement"] = agree["map_agreement"]
    info["map_occupied_precision_1cell"] = agree["occupied_precision_1cell"]
    return BuiltMap(grid, req.source, base, info, anchors)


def prepare_maps(drives: Mapping[str, tuple[World, Route]], req: MapRequest,
                 profile: RobotProfile) -> dict[str, Any]:
    """Build each named (world, mapping drive)'s map once before an experiment's trials (a
    SLAM drive is cached in ``req.cache_dir``, where the trials then find it); per name the
    map's source and agreement with the truth."""
    out: dict[str, Any] = {}
    for name, (world, drive) in drives.items():
        built = build_map(world, world, req, profile, drive)
        out[name] = {k: v for k, v in built.info.items() if k != "stale_changes"}
    return out


# Stale maps ---------------------------------------------------------------------------------
def stale_world(world: World, seed: int, fraction: float = 0.25,
                route: Route | None = None) -> tuple[World, list[dict[str, Any]]]:
    """The world as it was at mapping time, before seeded changes: of the movable objects
    (parked objects, boxes, bins: not walls, kerbs, separators, buildings or trees over
    0.6 m), a ``fraction`` had not arrived yet (absent from the map), another ``fraction``
    stood 0.3-0.8 m elsewhere, and ``fraction`` as many phantoms stood where nothing stands
    now (kept 1.0 m off ``route``'s polyline so the map does not close the way)."""
    rng = np.random.default_rng([seed, 7205])
    kept: list[Obstacle] = []
    changes: list[dict[str, Any]] = []
    movable = [ob for ob in world.obstacles if _movable(ob)]
    for ob in world.obstacles:
        if ob not in movable:
            kept.append(ob)
            continue
        u = rng.random()
        if u < fraction:
            changes.append({"object": ob.name, "change": "added_after_mapping"})
            continue
        if u < 2 * fraction:
            d = rng.uniform(0.3, 0.8)
            a = rng.uniform(-math.pi, math.pi)
            moved = dataclasses.replace(ob, geometry=affinity.translate(
                ob.geometry, d * math.cos(a), d * math.sin(a)))
            kept.append(moved)
            changes.append({"object": ob.name, "change": "moved_after_mapping",
                            "offset_m": [d * math.cos(a), d * math.sin(a)]})
            continue
        kept.append(ob)
    keep_off = _route_line(route)
    n_phantom = max(1, round(fraction * len(movable))) if movable else 0
    tries = 0
    while n_phantom > 0 and tries < 200:
        tries += 1
        x0, y0, x1, y1 = world.bounds
        cx, cy = rng.uniform(x0 + 1, x1 - 1), rng.uniform(y0 + 1, y1 - 1)
        w, h = rng.uniform(0.4, 1.0), rng.uniform(0.4, 1.0)
        geom = box(cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2)
        if keep_off is not None and keep_off.distance(geom) < 1.0:
            continue
        if not world.is_free(geom, clearance_m=0.2):
            continue
        name = f"phantom_{len(changes)}"
        kept.append(Obstacle(name, "box", geom))
        changes.append({"object": name, "change": "removed_after_mapping",
                        "centre": [cx, cy], "size_m": [w, h]})
        n_phantom -= 1
    return dataclasses.replace(world, obstacles=tuple(kept)), changes


def _movable(ob: Obstacle) -> bool:
    if ob.kind not in _MOVABLE:
        return False
    if ob.is_circle:
        return ob.radius_m <= 0.6
    x0, y0, x1, y1 = ob.geometry.bounds
    return max(x1 - x0, y1 - y0) <= 5.5 and float(ob.geometry.area) <= 12.0


def _route_line(route: Route | None) -> LineString | None:
    if route is None:
        return None
    pts = [route.start, *route.waypoints, route.goal]
    return LineString([(p.x, p.y) for p in pts])


# SLAM maps ----------------------------------------------------------------------------------
def _mapping_route(world: World, route: Route | None) -> Route:
    if route is not None:
        return route
    if world.routes:
        return next(iter(world.routes.values()))
    raise ConfigError(f"{world.source}: scene {world.name!r} has no route to drive for a SLAM "
                      "map; give a route, or use --map-source exact")


def _cache_key(world: World, route: Route, req: MapRequest, profile: RobotProfile) -> str:
    h = hashlib.sha256()
    h.update(_CACHE_VERSION.encode())
    h.update(np.ascontiguousarray(world.segments).tobytes())
    h.update(np.ascontiguousarray(world.circles).tobytes())
    for p in (route.start, *route.waypoints, route.goal):
        h.update(np.array([p.x, p.y, p.yaw]).tobytes())
    h.update(f"{req.seed}|{req.noise}|{req.resolution_m!r}|{profile.name}".encode())
    return h.hexdigest()[:20]


Anchors = tuple[NDArray[np.float64], NDArray[np.float64]]


def _slam_map(world: World, req: MapRequest, profile: RobotProfile,
              route: Route | None) -> tuple[OccupancyGrid, dict[str, Any], Anchors]:
    """Drive ``route`` of ``world`` with SLAM (cached), the map moved into the world frame."""
    import json

    from ackernav.io import write_json
    from ackernav.maps.mapfile import load_map, save_map

    drive = _mapping_route(world, route)
    key = _cache_key(world, drive, req, profile)
    cache = req.cache_dir or default_cache_dir()
    path = cache / f"{world.name}-{key}.yaml"
    meta_path = path.with_suffix(".json")
    anchor_path = path.with_suffix(".npz")
    if path.exists() and meta_path.exists() and anchor_path.exists():
        meta = json.loads(meta_path.read_text(encoding="utf-8"))
        with np.load(anchor_path) as z:
            anchors = (z["truth"], z["estimate"])
        return load_map(path), {**meta, "map_cache": str(path), "map_cached": True}, anchors
    from ackernav.evaluation.mapping import run_mapping
    from ackernav.missions.mapping import MappingOptions

    named = dataclasses.replace(world, routes={**world.routes, "_mapping": drive})
    result = run_mapping(named, "_mapping", req.seed, req.noise, profile, MappingOptions())
    if not result.reached_goal or result.contacts:
        raise ConfigError(f"{world.name}: the SLAM mapping drive did not finish cleanly "
                          f"(reached {result.reached_goal}, contacts {result.contacts}); use "
                          "--map-source exact")
    grid = _to_world(result.grid, drive.start)
    meta = {"slam_ate_m": result.ate_m(), "slam_distance_m": result.distance_m,
            "slam_loop_closures": result.mapper.stats.get("loop_closures"),
            "slam_drive_s": result.sim_time_s}
    anchors = (np.asarray(result.truth, dtype=float),
               compose(drive.start.as_array(), np.asarray(result.estimate, dtype=float)))
    cache.mkdir(parents=True, exist_ok=True)
    from ackernav.io import atomic_path

    with atomic_path(anchor_path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, truth=anchors[0], estimate=anchors[1])
    save_map(grid, path)
    write_json(meta_path, meta)    # last: its presence says the files beside it are whole
    # The map as the file has it (trinary), so a trial is the same on a cached map.
    return load_map(path), {**meta, "map_cache": str(path), "map_cached": False}, anchors


def _to_world(grid: OccupancyGrid, start: Pose2D) -> OccupancyGrid:
    """A map built in the frame of ``start`` expressed in the world frame: a shifted origin
    when ``start`` has no yaw, else resampled (nearest cell) onto a world-aligned grid."""
    g = grid.geometry
    if abs(math.remainder(start.yaw, 2 * math.pi)) < 1e-9:
        geometry = dataclasses.replace(g, origin_x_m=g.origin_x_m + start.x,
                                       origin_y_m=g.origin_y_m + start.y)
        return OccupancyGrid(geometry, grid.data)
    c, s = math.cos(start.yaw), math.sin(start.yaw)
    x0, x1, y0, y1 = g.extent
    corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    wc = np.column_stack([start.x + c * corners[:, 0] - s * corners[:, 1],
                          start.y + s * corners[:, 0] + c * corners[:, 1]])
    res = g.resolution_m
    ox, oy = wc.min(axis=0)
    width = math.ceil((wc[:, 0].max() - ox) / res)
    height = math.ceil((wc[:, 1].max() - oy) / res)
    # world cell (r, col) centre -> map-frame point -> source cell (row, col)
    rr, cc = np.mgrid[0:height, 0:width]
    wx, wy = ox + (cc + 0.5) * res - start.x, oy + (rr + 0.5) * res - start.y
    mx, my = c * wx + s * wy, -s * wx + c * wy
    src_c = np.floor((mx - g.origin_x_m) / res).astype(np.int64)
    src_r = np.floor((my - g.origin_y_m) / res).astype(np.int64)
    inside = (src_r >= 0) & (src_r < g.height) & (src_c >= 0) & (src_c < g.width)
    data = np.full((height, width), -1, np.int8)
    data[inside] = grid.data[src_r[inside], src_c[inside]]
    return OccupancyGrid(GridGeometry(width, height, res, float(ox), float(oy), g.frame_id),
                         data)
