"""YAML scene files: ``load_scene(path) -> World``, ``save_scene(world, path)``, and the same
parser for in-memory mappings (the built-in scenarios use it too). Schema: docs/scenes.md."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from shapely.geometry import Point, Polygon
from shapely.validation import explain_validity

from ackernav.config import from_mapping, load_yaml, opt
from ackernav.errors import ConfigError
from ackernav.geometry.footprint import Footprint
from ackernav.geometry.se2 import Pose2D
from ackernav.io import atomic_write_text
from ackernav.limits import OBSTACLES_ENV, SizeLimitError, check_obstacle_count, max_obstacles
from ackernav.world.elements import RowLayout, box_polygon, build_row, wall_polygon
from ackernav.world.model import Agent, Obstacle, ParkingRow, Route, Slot, World
from ackernav.world.raster_walls import RasterWalls, load_raster_walls, wall_tiles
from ackernav.world.validate import check_world, obstacle_bounds

__all__ = ["load_scene", "save_scene", "scene_from_mapping", "scene_to_mapping"]

Pt = tuple[float, float]
P3 = tuple[float, float, float]
_TOP_KEYS = ("name", "description", "bounds", "obstacles", "parking_rows", "agents", "start",
             "goals", "routes", "raster_walls", "metadata")
_OCCUPANTS = ("free", "hunter", "car", "pillar")
_BOUNDS_MARGIN_M = 2.0


@dataclass(frozen=True)
class _PolygonSpec:
    points: tuple[Pt, ...] = opt()
    type: str = opt("polygon", choices=("polygon",))
    name: str = ""
    holes: tuple[tuple[Pt, ...], ...] = ()
    kind: str = opt("polygon", choices=("polygon", "box", "wall", "kerb", "separator", "parked"))


@dataclass(frozen=True)
class _BoxSpec:
    center: Pt = opt()
    size_m: Pt = opt()
    type: str = opt("box", choices=("box",))
    name: str = ""
    yaw_rad: float = 0.0


@dataclass(frozen=True)
class _CircleSpec:
    center: Pt = opt()
    radius_m: float = opt(gt=0.0)
    type: str = opt("circle", choices=("circle",))
    name: str = ""
    kind: str = opt("circle", choices=("circle", "parked"))


@dataclass(frozen=True)
class _WallSpec:
    points: tuple[Pt, ...] = opt()
    width_m: float = opt(gt=0.0)
    type: str = opt("wall", choices=("wall",))
    name: str = ""


@dataclass(frozen=True)
class _RowSpec:
    origin: P3 = opt()
    side: str = opt(choices=("left", "right"))
    n_slots: int = opt(ge=1, le=1000)
    slot_length_m: float = opt(gt=0.0)
    slot_depth_m: float = opt(gt=0.0)
    name: str = ""
    slot_gap_m: float | None = opt(None, ge=0.0)
    kerb_thickness_m: float = opt(0.1, ge=0.0)
    separator_thickness_m: float = opt(0.05, ge=0.0)
    separator_length_m: float | None = opt(None, gt=0.0)
    occupancy: Any = "free"
    seed: int | None = None
    jitter_m: float = opt(0.05, ge=0.0)


@dataclass(frozen=True)
class _SlotSpec:
    name: str = opt()
    index: int = opt(ge=0)
    pose: P3 = opt()
    length_m: float = opt(gt=0.0)
    depth_m: float = opt(gt=0.0)
    occupant: str = opt("free", choices=_OCCUPANTS)


@dataclass(frozen=True)
class _ExplicitRowSpec:
    side: str = opt(choices=("left", "right"))
    slots: tuple[_SlotSpec, ...] = opt()
    name: str = ""


@dataclass(frozen=True)
class _AgentSpec:
    path: tuple[Pt, ...] = opt()
    speed_mps: float = opt(ge=0.0)
    name: str = ""
    radius_m: float = opt(0.3, gt=0.0)
    loop: bool = False
    start_delay_s: float = opt(0.0, ge=0.0)


@dataclass(frozen=True)
class _RasterWallsSpec:
    map: str = opt(doc="Nav2 map YAML (image beside it), relative to the scene file's folder")
    name: str = "walls"
    unknown: str = opt("free", choices=("free", "occupied"))
    occupied_min_percent: int = opt(65, ge=1, le=100)
    tile_m: float = opt(2.0, gt=0.0)


@dataclass(frozen=True)
class _RouteSpec:
    start: P3 = opt()
    goal: P3 = opt()
    waypoints: tuple[tuple[float, ...], ...] = ()
    description: str = ""


_OBSTACLE_SPECS: dict[str, type[Any]] = {"polygon": _PolygonSpec, "box": _BoxSpec,
                                         "circle": _CircleSpec, "wall": _WallSpec}


def _element(kind: str, i: int, item: Any) -> str:
    name = item.get("name") if isinstance(item, Mapping) else None
    return f"{kind}[{i}]" + (f" (name {name!r})" if name else "")


def _pose(v: Any, where: str) -> Pose2D:
    if not isinstance(v, list | tuple) or len(v) != 3:
        raise ConfigError(f"{where}: expected a pose [x, y, yaw], got {v!r}")
    try:
        x, y, yaw = (float(c) for c in v if not isinstance(c, bool | str))
    except (TypeError, ValueError, OverflowError):
        raise ConfigError(f"{where}: expected a pose [x, y, yaw] of numbers, got {v!r}") from None
    if not all(math.isfinite(c) for c in (x, y, yaw)):
        raise ConfigError(f"{where}: expected a pose [x, y, yaw] of finite numbers, got {v!r}")
    return Pose2D(x, y, yaw)


def _list(data: Mapping[str, Any], key: str, src: str) -> list[Any]:
    value = data.get(key, [])
    if value is None:
        return []
    if not isinstance(value, list | tuple):
        raise ConfigError(f"{src}: {key}: expected a list, got {type(value).__name__}")
    return list(value)


def _polygon(points: tuple[Pt, ...], holes: tuple[tuple[Pt, ...], ...], where: str) -> Polygon:
    if len(points) < 3:
        raise ConfigError(f"{where}: a polygon needs at least 3 points, got {len(points)}")
    poly = Polygon(points, holes)
    if not poly.is_valid:
        raise ConfigError(f"{where}: invalid polygon, probably self-intersecting "
                          f"({explain_validity(poly)})")
    if poly.area <= 0.0:
        raise ConfigError(f"{where}: polygon has zero area")
    return poly


def _obstacle(spec: Any, name: str, where: str) -> Obstacle:
    ob = _obstacle_shape(spec, name, where)
    if not all(math.isfinite(b) for b in obstacle_bounds(ob)):
        raise ConfigError(f"{where}: coordinates too large (the shape's extent is not finite)")
    return ob


def _obstacle_shape(spec: Any, name: str, where: str) -> Obstacle:
    if isinstance(spec, _PolygonSpec):
        return Obstacle(name, spec.kind, _polygon(spec.points, spec.holes, where))  # type: ignore[arg-type]
    if isinstance(spec, _BoxSpec):
        if min(spec.size_m) <= 0.0:
            raise ConfigError(f"{where}: size_m must be positive, got {list(spec.size_m)}")
        return Obstacle(name, "box", box_polygon(spec.center, spec.size_m, spec.yaw_rad))
    if isinstance(spec, _CircleSpec):
        return Obstacle(name, spec.kind, Point(spec.center), spec.radius_m)  # type: ignore[arg-type]
    assert isinstance(spec, _WallSpec)
    if len(spec.points) < 2:
        raise ConfigError(f"{where}: a wall needs at least 2 points, got {len(spec.points)}")
    poly = wall_polygon(spec.points, spec.width_m)
    if not poly.is_valid or poly.is_empty:
        raise ConfigError(f"{where}: wall polyline folds onto itself ({explain_validity(poly)})")
    return Obstacle(name, "wall", poly)


def _occupancy(spec: _RowSpec, where: str) -> tuple[str, ...]:
    occ, n = spec.occupancy, spec.n_slots
    if isinstance(occ, str):
        if occ not in _OCCUPANTS:
            raise ConfigError(f"{where}.occupancy: {occ!r} is not one of {', '.join(_OCCUPANTS)}")
        return (occ,) * n
    if isinstance(occ, list | tuple):
        if len(occ) != n:
            raise ConfigError(f"{where}.occupancy: {len(occ)} entries for {n} slots")
        for j, v in enumerate(occ):
            if v not in _OCCUPANTS:
                raise ConfigError(f"{where}.occupancy[{j}]: {v!r} is not one of "
                                  f"{', '.join(_OCCUPANTS)}")
        return tuple(occ)
    if isinstance(occ, Mapping):
        extra = sorted(set(occ) - {"random", "occupant"})
        if extra:
            raise ConfigError(f"{where}.occupancy.{extra[0]}: unknown key; allowed: occupant, "
                              "random")
        p = occ.get("random")
        if isinstance(p, bool) or not isinstance(p, int | float) or not 0.0 <= p <= 1.0:
            raise ConfigError(f"{where}.occupancy.random: expected a probability in [0, 1], "
                              f"got {p!r}")
        who = occ.get("occupant", "car")
        if who not in _OCCUPANTS[1:]:
            raise ConfigError(f"{where}.occupancy.occupant: {who!r} is not one of hunter, car, "
                              "pillar")
        if spec.seed is None:
            raise ConfigError(f"{where}.occupancy: random occupancy needs the row's 'seed'")
        import numpy as np

        draws = np.random.default_rng(spec.seed).random(n)
        return tuple(who if d < p else "free" for d in draws)
    raise ConfigError(f"{where}.occupancy: expected a name, a list or {{random: p}}, got {occ!r}")


def _row_obstacle_estimate(data: Mapping[str, Any]) -> int:
    """Obstacles the generated rows will add (a kerb, a separator and an occupant a slot at
    most), counted before any is built."""
    total = 0
    for item in _list(data, "parking_rows", "<scene>") if isinstance(data, Mapping) else []:
        if isinstance(item, Mapping):
            n = item.get("n_slots", len(item.get("slots") or ()))
            if isinstance(n, int) and not isinstance(n, bool) and n > 0:
                total += 3 * n + 1
    return total


def _row(item: Any, i: int, src: str) -> tuple[ParkingRow, list[Obstacle]]:
    where = f"{src}: {_element('parking_rows', i, item)}"
    name = (item.get("name") if isinstance(item, Mapping) else None) or f"row{i}"
    if isinstance(item, Mapping) and "slots" in item:
        section = _element("parking_rows", i, item)
        ex = from_mapping(_ExplicitRowSpec, item, source=src, section=section)
        slots = tuple(Slot(s.name, name, s.index, _pose(s.pose, where), s.length_m, s.depth_m,
                           None if s.occupant == "free" else s.occupant)  # type: ignore[arg-type]
                      for s in ex.slots)
        return ParkingRow(name, ex.side, slots), []  # type: ignore[arg-type]
    spec = from_mapping(_RowSpec, item, source=src, section=_element("parking_rows", i, item))
    gap = spec.slot_gap_m if spec.slot_gap_m is not None else spec.separator_thickness_m
    if spec.separator_thickness_m > gap:
        raise ConfigError(f"{where}: separator_thickness_m {spec.separator_thickness_m} is "
                          f"wider than slot_gap_m {gap}: separators would overlap the slots")
    s_len = spec.separator_length_m if spec.separator_length_m is not None else spec.slot_depth_m
    layout = RowLayout(name, _pose(spec.origin, where), spec.side, spec.n_slots,
                       spec.slot_length_m, spec.slot_depth_m, gap, spec.kerb_thickness_m,
                       spec.separator_thickness_m, s_len, _occupancy(spec, where), spec.seed,
                       spec.jitter_m)
    return build_row(layout)


def _route(name: str, item: Any, src: str) -> Route:
    spec = from_mapping(_RouteSpec, item, source=src, section=f"routes.{name}")
    where = f"{src}: routes.{name}"
    start, goal = _pose(spec.start, f"{where}.start"), _pose(spec.goal, f"{where}.goal")
    pts = [(start.x, start.y), *[(w[0], w[1]) for w in spec.waypoints], (goal.x, goal.y)]
    wps = []
    for j, w in enumerate(spec.waypoints):
        if len(w) == 3:
            wps.append(Pose2D(*w))
        elif len(w) == 2:
            nx, ny = pts[j + 2]
            wps.append(Pose2D(w[0], w[1], math.atan2(ny - w[1], nx - w[0])))
        else:
            raise ConfigError(f"{where}.waypoints[{j}]: expected [x, y] or [x, y, yaw], got {w!r}")
    return Route(name, start, goal, tuple(wps), spec.description)


def _unique(names: list[str], what: str, src: str) -> None:
    seen: set[str] = set()
    for n in names:
        if n in seen:
            raise ConfigError(f"{src}: {what}: duplicate name {n!r}")
        seen.add(n)


def _raster_walls(item: Any, src: str) -> RasterWalls | None:
    """The scene's walls from a map file, its path read against the scene file's folder."""
    if item is None:
        return None
    spec = from_mapping(_RasterWallsSpec, item, source=src, section="raster_walls")
    if not spec.map:
        raise ConfigError(f"{src}: raster_walls.map: name the map YAML file")
    base = Path(src).parent if Path(src).is_file() else Path.cwd()
    path = (base / spec.map).resolve()
    if not path.is_file():
        raise ConfigError(f"{src}: raster_walls.map: map file {spec.map!r} not found "
                          f"(looked for {path})")
    return load_raster_walls(path, name=spec.name, unknown=spec.unknown,  # type: ignore[arg-type]
                             occupied_min_percent=spec.occupied_min_percent,
                             tile_m=spec.tile_m)


def scene_from_mapping(data: Any, source: str = "<scene>",
                       footprint: Footprint | None = None) -> World:
    """Parse and validate a scene mapping (the YAML document) into a World."""
    src = source
    if not isinstance(data, Mapping):
        raise ConfigError(f"{src}: a scene must be a mapping, got {type(data).__name__}")
    unknown = sorted(set(data) - set(_TOP_KEYS))
    if unknown:
        raise ConfigError(f"{src}: {unknown[0]}: unknown key; allowed keys: {', '.join(_TOP_KEYS)}")
    name = data.get("name") or Path(src).stem
    obstacles: list[Obstacle] = []
    labels: dict[str, str] = {}
    items = _list(data, "obstacles", src)
    check_obstacle_count(len(items) + _row_obstacle_estimate(data), f"{src}: obstacles")
    walls = _raster_walls(data.get("raster_walls"), src)
    for i, item in enumerate(items):
        el = _element("obstacles", i, item)
        kind = item.get("type") if isinstance(item, Mapping) else None
        if not isinstance(kind, str) or kind not in _OBSTACLE_SPECS:
            raise ConfigError(f"{src}: {el}: 'type' must be one of {', '.join(_OBSTACLE_SPECS)}, "
                              f"got {kind!r}")
        spec = from_mapping(_OBSTACLE_SPECS[kind], item, source=src, section=el)
        ob = _obstacle(spec, spec.name or f"{kind}{i}", f"{src}: {el}")
        obstacles.append(ob)
        labels[ob.name] = el
    rows: list[ParkingRow] = []
    for i, item in enumerate(_list(data, "parking_rows", src)):
        row, extra = _row(item, i, src)
        rows.append(row)
        for ob in extra:
            labels[ob.name] = f"{_element('parking_rows', i, item)} {ob.kind} {ob.name!r}"
        obstacles.extend(extra)
    if walls is not None:
        for ob in wall_tiles(walls):
            labels[ob.name] = f"raster_walls (map {walls.map_path!r}) cells of tile {ob.name!r}"
            obstacles.append(ob)
    _unique([o.name for o in obstacles], "obstacles", src)
    _unique([r.name for r in rows], "parking_rows", src)
    agents = []
    for i, item in enumerate(_list(data, "agents", src)):
        a = from_mapping(_AgentSpec, item, source=src, section=_element("agents", i, item))
        if len(a.path) < 2:
            raise ConfigError(f"{src}: {_element('agents', i, item)}: path needs at least 2 "
                              f"points, got {len(a.path)}")
        agents.append(Agent(a.name or f"agent{i}", a.path, a.speed_mps, a.radius_m, a.loop,
                            a.start_delay_s))
    _unique([a.name for a in agents], "agents", src)
    goals_in = data.get("goals") or {}
    routes_in = data.get("routes") or {}
    for key, value in (("goals", goals_in), ("routes", routes_in)):
        if not isinstance(value, Mapping):
            raise ConfigError(f"{src}: {key}: expected a mapping of name to entry")
    goals = {str(k): _pose(v, f"{src}: goals.{k}") for k, v in goals_in.items()}
    routes = {str(k): _route(str(k), v, src) for k, v in routes_in.items()}
    start = _pose(data["start"], f"{src}: start") if data.get("start") is not None else None
    bounds = _bounds(data.get("bounds"), obstacles, rows, routes, start, src, walls)
    metadata = data.get("metadata") or {}
    if not isinstance(metadata, Mapping):
        raise ConfigError(f"{src}: metadata: expected a mapping, got {type(metadata).__name__}")
    world = World(str(name), str(data.get("description", "")), bounds, tuple(obstacles),
                  tuple(rows), tuple(agents), routes, goals, start, src, dict(metadata),
                  raster_walls=walls)
    if footprint is None:
        from ackernav.robot.profile import load_profile

        footprint = load_profile("hunter2").footprint
    check_world(world, labels, footprint)
    return world


def _bounds(value: Any, obstacles: list[Obstacle], rows: list[ParkingRow],
            routes: Mapping[str, Route], start: Pose2D | None,
            src: str, walls: RasterWalls | None = None) -> tuple[float, float, float, float]:
    if value is not None:
        try:
            if isinstance(value, str | bytes) or any(isinstance(v, bool | str) for v in value):
                raise TypeError
            b = tuple(float(v) for v in value)
        except (TypeError, ValueError, OverflowError):
            raise ConfigError(f"{src}: bounds: expected [xmin, ymin, xmax, ymax], got "
                              f"{value!r}") from None
        if not all(math.isfinite(v) for v in b):
            raise ConfigError(f"{src}: bounds: expected four finite numbers [xmin, ymin, xmax, "
                              f"ymax], got {list(value)}")
        if len(b) != 4 or not (b[0] < b[2] and b[1] < b[3]):
            raise ConfigError(f"{src}: bounds: expected [xmin, ymin, xmax, ymax] with "
                              f"xmin < xmax and ymin < ymax, got {list(value)}")
        return b[0], b[1], b[2], b[3]
    xs: list[float] = []
    ys: list[float] = []
    for ob in obstacles:
        if ob.kind == "map":
            continue
        x0, y0, x1, y1 = obstacle_bounds(ob)
        xs += [x0, x1]
        ys += [y0, y1]
    for row in rows:
        for s in row.slots:
            x0, y0, x1, y1 = s.polygon().bounds
            xs += [x0, x1]
            ys += [y0, y1]
    poses = [p for r in routes.values() for p in (r.start, r.goal, *r.waypoints)]
    poses += [start] if start is not None else []
    xs += [p.x for p in poses]
    ys += [p.y for p in poses]
    m = _BOUNDS_MARGIN_M
    if walls is not None:  # the whole map, grown (without a margin) to what lies outside it
        wx0, wy0, wx1, wy1 = walls.extent
        return min([wx0, *xs]), min([wy0, *ys]), max([wx1, *xs]), max([wy1, *ys])
    if not xs:
        raise ConfigError(f"{src}: bounds: the scene is empty; give bounds or some elements")
    return min(xs) - m, min(ys) - m, max(xs) + m, max(ys) + m


#: Bytes a scene file may hold per obstacle of the obstacle limit before it is refused unread
#: (a generated scene takes about 65 bytes an obstacle; hand-written ones more).
_BYTES_PER_OBSTACLE = 1000


def load_scene(path: str | Path, footprint: Footprint | None = None) -> World:
    """Load and validate a YAML scene file; one far larger than a scene of the obstacle limit
    is refused before it is read."""
    try:
        size = Path(path).stat().st_size
    except OSError:
        size = 0  # missing or unreadable: load_yaml says which
    limit = max_obstacles()
    if size > limit * _BYTES_PER_OBSTACLE:
        raise SizeLimitError(
            f"{path}: {size:,} bytes is more than a scene of the {limit}-obstacle limit "
            f"needs ({_BYTES_PER_OBSTACLE} bytes an obstacle); raise the limit with 'ackernav "
            f"--max-obstacles N COMMAND ...' or {OBSTACLES_ENV}=N")
    return scene_from_mapping(load_yaml(path), source=str(path), footprint=footprint)


# Saving ------------------------------------------------------------------------------------
def _coords(ring: Any) -> list[list[float]]:
    return [[float(x), float(y)] for x, y in list(ring.coords)[:-1]]


def _obstacle_out(ob: Obstacle) -> dict[str, Any]:
    if ob.is_circle:
        return {"type": "circle", "name": ob.name, "kind": ob.kind,
                "center": [float(ob.geometry.x), float(ob.geometry.y)],
                "radius_m": float(ob.radius_m)}
    geom = ob.geometry
    if not isinstance(geom, Polygon):
        raise ConfigError(f"obstacle {ob.name!r}: only polygons and circles can be saved")
    out: dict[str, Any] = {"type": "polygon", "name": ob.name, "kind": ob.kind,
                           "points": _coords(geom.exterior)}
    if geom.interiors:
        out["holes"] = [_coords(r) for r in geom.interiors]
    return out


def _p(p: Pose2D) -> list[float]:
    return [p.x, p.y, p.yaw]


def scene_to_mapping(world: World) -> dict[str, Any]:
    """The explicit form of ``world`` (every obstacle written out, rows as slot lists)."""
    rows = [{"name": r.name, "side": r.side,
             "slots": [{"name": s.name, "index": s.index, "pose": _p(s.pose),
                        "length_m": s.length_m, "depth_m": s.depth_m,
                        "occupant": s.occupant or "free"} for s in r.slots]}
            for r in world.parking_rows]
    agents = [{"name": a.name, "path": [list(map(float, q)) for q in a.path],
               "speed_mps": a.speed_mps, "radius_m": a.radius_m, "loop": a.loop,
               "start_delay_s": a.start_delay_s} for a in world.agents]
    routes = {n: {"start": _p(r.start), "goal": _p(r.goal),
                  "waypoints": [_p(w) for w in r.waypoints], "description": r.description}
              for n, r in world.routes.items()}
    out: dict[str, Any] = {"name": world.name, "description": world.description,
                           "bounds": [float(b) for b in world.bounds],
                           "obstacles": [_obstacle_out(o) for o in world.obstacles
                                         if o.kind != "map"],
                           "parking_rows": rows, "agents": agents,
                           "start": _p(world.start) if world.start is not None else None,
                           "goals": {n: _p(g) for n, g in world.goals.items()},
                           "routes": routes}
    w = world.raster_walls
    if w is not None:
        out["raster_walls"] = {"map": w.map_path, "name": w.name, "unknown": w.unknown,
                               "occupied_min_percent": w.occupied_min_percent,
                               "tile_m": w.tile_m}
    if world.metadata:
        out["metadata"] = dict(world.metadata)
    return out


def save_scene(world: World, path: str | Path) -> None:
    """Write ``world`` as a YAML scene file (atomically); it loads back equal."""
    data = scene_to_mapping(world)
    if "raster_walls" in data:  # the map named from where the scene file goes
        target = Path(path).resolve().parent
        data["raster_walls"]["map"] = os.path.relpath(data["raster_walls"]["map"], target)
    text = yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)
    atomic_write_text(path, f"# ackernav scene {world.name!r} (explicit form)\n" + text)
