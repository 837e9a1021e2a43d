"""OpenStreetMap import (pyosmium, imported lazily): buildings (ways and multipolygon
relations, repaired with ``make_valid``) as polygons, ``natural=tree`` as circles, and
``barrier=*`` ways (walls, fences, hedges...) as thick lines, projected to local metres
about the bbox centre (equirectangular, fine for boxes of a few km), scaled, clipped to the
bbox, with a start pose placed in free space.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon, box
from shapely.geometry.base import BaseGeometry

from ackernav.errors import AckernavError, DependencyMissingError
from ackernav.geometry.se2 import Pose2D
from ackernav.world.model import Obstacle, World

__all__ = ["OsmImport", "OsmImportError", "import_osm", "parse_bbox"]

_EARTH_RADIUS_M = 6371008.8


class OsmImportError(AckernavError):
    """An OSM file is unreadable, or holds nothing usable inside the bounding box."""


@dataclass(frozen=True)
class OsmImport:
    """The imported scene and what went into it."""

    world: World
    bbox: tuple[float, float, float, float]  # minlat, minlon, maxlat, maxlon (normalised)
    bbox_normalised: bool
    counts: dict[str, int] = field(default_factory=dict)


def parse_bbox(text: str) -> tuple[tuple[float, float, float, float], bool]:
    """``minlat,minlon,maxlat,maxlon`` -> (normalised box, whether a min exceeded its max)."""
    try:
        v = [float(s) for s in text.split(",")]
    except ValueError:
        raise OsmImportError(f"--bbox {text!r}: expected minlat,minlon,maxlat,maxlon") from None
    if len(v) != 4:
        raise OsmImportError(f"--bbox {text!r}: expected 4 numbers, got {len(v)}")
    lat0, lon0, lat1, lon1 = v
    swapped = lat0 > lat1 or lon0 > lon1
    out = (min(lat0, lat1), min(lon0, lon1), max(lat0, lat1), max(lon0, lon1))
    if not (out[0] >= -90 and out[2] <= 90 and out[1] >= -180 and out[3] <= 180):
        raise OsmImportError(f"--bbox {text!r}: latitude or longitude out of range")
    if out[0] == out[2] or out[1] == out[3]:
        raise OsmImportError(f"--bbox {text!r}: the box is empty")
    return out, swapped


def _read(path: Path, bbox: tuple[float, float, float, float] | None
          ) -> tuple[list[BaseGeometry], list[tuple[float, float]], list[BaseGeometry],
                     tuple[float, float, float, float], dict[str, int]]:
    """Buildings, trees and barrier lines in lon/lat, the data's extent, and the counts of
    ways with nodes missing from the file (cut or dropped)."""
    try:
        import osmium
    except ImportError:
        raise DependencyMissingError("osmium", "osm", "OpenStreetMap import") from None
    from shapely import wkb

    factory = osmium.geom.WKBFactory()
    # pyosmium 4 derives it from Exception, older releases from RuntimeError
    bad_location: type[Exception] = getattr(osmium, "InvalidLocationError", RuntimeError)
    buildings: list[BaseGeometry] = []
    trees: list[tuple[float, float]] = []
    lines: list[BaseGeometry] = []
    ext = [math.inf, math.inf, -math.inf, -math.inf]  # minlat, minlon, maxlat, maxlon
    dropped = {"buildings_dropped_incomplete": 0, "barriers_cut_incomplete": 0,
               "barriers_dropped_incomplete": 0}

    def inside(lon: float, lat: float) -> bool:
        return bbox is None or (bbox[0] <= lat <= bbox[2] and bbox[1] <= lon <= bbox[3])

    class Handler(osmium.SimpleHandler):
        def node(self, n: Any) -> None:
            if not n.location.valid():
                return
            lon, lat = n.location.lon, n.location.lat
            ext[0], ext[1] = min(ext[0], lat), min(ext[1], lon)
            ext[2], ext[3] = max(ext[2], lat), max(ext[3], lon)
            if n.tags.get("natural") == "tree" and inside(lon, lat):
                trees.append((lon, lat))

        def way(self, w: Any) -> None:
            if "barrier" not in w.tags:
                if w.tags.get("building", "no") != "no" and not all(
                        r.location.valid() for r in w.nodes):
                    # the area assembler skips it: count it here
                    dropped["buildings_dropped_incomplete"] += 1
                return
            runs = _located_runs(w.nodes)
            if not runs:
                dropped["barriers_dropped_incomplete"] += 1
                return
            if len(runs) > 1 or len(runs[0]) < len(w.nodes):
                dropped["barriers_cut_incomplete"] += 1
            lines.extend(LineString(run) for run in runs)

        def area(self, a: Any) -> None:
            if a.tags.get("building", "no") == "no":
                return
            try:
                buildings.append(wkb.loads(factory.create_multipolygon(a), hex=True))
            except (RuntimeError, bad_location):
                # a clipped extract: a ring whose nodes lie outside the file
                if not a.from_way():
                    dropped["buildings_dropped_incomplete"] += 1

    try:
        Handler().apply_file(str(path), locations=True)
    except (RuntimeError, ValueError, OSError, bad_location) as exc:
        raise OsmImportError(f"{path}: cannot read as OpenStreetMap data ({exc})") from None
    if not math.isfinite(ext[0]):
        raise OsmImportError(f"{path}: no OpenStreetMap nodes in the file")
    return buildings, trees, lines, (ext[0], ext[1], ext[2], ext[3]), dropped


def _located_runs(nodes: Any) -> list[list[tuple[float, float]]]:
    """The way's node locations as runs of consecutive located nodes (lon, lat), each of two
    or more nodes: a way of a clipped extract is cut where its nodes are missing."""
    runs: list[list[tuple[float, float]]] = [[]]
    for ref in nodes:
        loc = ref.location
        if loc.valid():
            runs[-1].append((loc.lon, loc.lat))
        elif runs[-1]:
            runs.append([])
    return [r for r in runs if len(r) >= 2]


def _free_start(obstacles: list[BaseGeometry], bounds: tuple[float, float, float, float],
                clearance_m: float) -> Pose2D:
    """The free point nearest the centre (0.5 m lattice) keeping ``clearance_m`` to all."""
    xmin, ymin, xmax, ymax = bounds
    xs = np.arange(xmin + clearance_m, xmax - clearance_m, 0.5)
    ys = np.arange(ymin + clearance_m, ymax - clearance_m, 0.5)
    if xs.size == 0 or ys.size == 0:
        raise OsmImportError("the box is too small for the robot")
    X, Y = np.meshgrid(xs, ys)
    order = np.argsort(np.hypot(X - (xmin + xmax) / 2, Y - (ymin + ymax) / 2), axis=None)
    pts = shapely.points(X.ravel()[order], Y.ravel()[order])
    if not obstacles:
        return Pose2D(float(X.ravel()[order[0]]), float(Y.ravel()[order[0]]), 0.0)
    tree = shapely.STRtree(obstacles)
    for lo in range(0, pts.size, 512):
        chunk = pts[lo:lo + 512]
        hit_pts, _ = tree.query(chunk, predicate="dwithin", distance=clearance_m)
        free = np.ones(chunk.size, np.bool_)
        free[hit_pts] = False
        if free.any():
            p = chunk[int(np.argmax(free))]
            return Pose2D(float(p.x), float(p.y), 0.0)
    raise OsmImportError("no free start pose in the box")


#: Spacing of the lattice searched for a free start pose (metres).
_START_LATTICE_M = 0.5


def _check_size(where: str, box_ll: tuple[float, float, float, float], kx: float, ky: float,
                elements: int | None = None) -> None:
    """Refuse, before building anything, a box whose start-pose lattice (about
    area / 0.25 m^2 points) or element count exceeds the size limits."""
    from ackernav.limits import check_grid_cells, check_obstacle_count

    w_m, h_m = (box_ll[3] - box_ll[1]) * kx, (box_ll[2] - box_ll[0]) * ky
    check_grid_cells(w_m / _START_LATTICE_M, h_m / _START_LATTICE_M,
                     f"{where}: scene of {w_m:.0f} x {h_m:.0f} m (start-pose search at "
                     f"{_START_LATTICE_M} m)", "give --bbox minlat,minlon,maxlat,maxlon for a "
                     "smaller box, or a smaller --scale")
    if elements is not None:
        check_obstacle_count(elements, f"{where}: buildings, trees and barriers")


def _header_box(path: Path) -> tuple[float, float, float, float] | None:
    """The (minlat, minlon, maxlat, maxlon) an extract's header declares, if any (cheap: no
    data is read)."""
    try:
        import osmium

        reader = osmium.io.Reader(str(path), osmium.osm.osm_entity_bits.NOTHING)
        try:
            b = reader.header().box()
        finally:
            reader.close()
        if not b.valid():
            return None
        lo, hi = b.bottom_left, b.top_right
        return float(lo.lat), float(lo.lon), float(hi.lat), float(hi.lon)
    except (ImportError, RuntimeError, ValueError, OSError, AttributeError):
        return None


def _metres_per_degree(lat: float, scale: float) -> tuple[float, float]:
    kx = math.radians(1.0) * _EARTH_RADIUS_M * math.cos(math.radians(lat)) * scale
    return kx, math.radians(1.0) * _EARTH_RADIUS_M * scale


def import_osm(path: str | Path, bbox: tuple[float, float, float, float] | None = None,
               *, scale: float = 1.0, tree_radius_m: float = 0.5,
               wall_thickness_m: float = 0.2, start_clearance_m: float = 1.0,
               name: str | None = None) -> OsmImport:
    """Import an ``.osm`` / ``.osm.pbf`` / ``.osm.bz2`` file as a ``World``. ``bbox`` is
    (minlat, minlon, maxlat, maxlon), normalised if a min exceeds its max (default: the
    data's extent). Radii and thicknesses are in scene metres (after ``scale``)."""
    p = Path(path)
    if not p.is_file():
        raise OsmImportError(f"{p}: file not found")
    if not scale > 0 or not tree_radius_m > 0 or not wall_thickness_m > 0:
        raise OsmImportError("scale, tree_radius_m and wall_thickness_m must be > 0")
    normalised = False
    if bbox is not None:
        lat0, lon0, lat1, lon1 = bbox
        normalised = lat0 > lat1 or lon0 > lon1
        bbox = (min(lat0, lat1), min(lon0, lon1), max(lat0, lat1), max(lon0, lon1))
    declared = bbox if bbox is not None else _header_box(p)
    if declared is not None:  # refused before the file is read
        _check_size(str(p), declared, *_metres_per_degree((declared[0] + declared[2]) / 2,
                                                           scale))
    buildings, trees, lines, ext, dropped = _read(p, bbox)
    box_ll = bbox if bbox is not None else ext
    clat, clon = (box_ll[0] + box_ll[2]) / 2, (box_ll[1] + box_ll[3]) / 2
    kx, ky = _metres_per_degree(clat, scale)
    _check_size(str(p), box_ll, kx, ky,
                None if bbox is not None else len(buildings) + len(trees) + len(lines))

    def project(g: BaseGeometry) -> BaseGeometry:
        return shapely.transform(g, lambda c: np.column_stack(
            [(c[:, 0] - clon) * kx, (c[:, 1] - clat) * ky]))

    hx, hy = (box_ll[3] - box_ll[1]) / 2 * kx, (box_ll[2] - box_ll[0]) / 2 * ky
    clip = box(-hx, -hy, hx, hy)
    obstacles: list[Obstacle] = []
    counts = {"buildings": 0, "trees": 0, "barriers": 0, **dropped}

    def add_polygons(geom: BaseGeometry, kind: str, stem: str) -> int:
        geom = shapely.make_valid(geom).intersection(clip)
        parts = [g for g in getattr(geom, "geoms", [geom])
                 if isinstance(g, Polygon) and g.area > 1e-6]
        # nested collections from make_valid
        for g in getattr(geom, "geoms", []):
            if g.geom_type == "MultiPolygon":
                parts.extend(q for q in g.geoms if q.area > 1e-6)
        for part in parts:
            obstacles.append(Obstacle(f"{stem}_{len(obstacles)}", kind,  # type: ignore[arg-type]
                                      shapely.orient_polygons(part) if hasattr(
                                          shapely, "orient_polygons") else part))
        return 1 if parts else 0

    for b in buildings:
        counts["buildings"] += add_polygons(project(b), "polygon", "building")
    for line in lines:
        thick = project(line).buffer(wall_thickness_m / 2, cap_style="flat")
        counts["barriers"] += add_polygons(thick, "wall", "barrier")
    for lon, lat in trees:
        x, y = (lon - clon) * kx, (lat - clat) * ky
        if clip.contains(Point(x, y)):
            obstacles.append(Obstacle(f"tree_{len(obstacles)}", "circle", Point(x, y),
                                      tree_radius_m))
            counts["trees"] += 1
    if not obstacles:
        raise OsmImportError(f"{p}: no buildings, trees or barriers inside the box "
                             f"lat {box_ll[0]}..{box_ll[2]}, lon {box_ll[1]}..{box_ll[3]}")
    bounds = (-hx, -hy, hx, hy)
    start = _free_start([o.shape(32) for o in obstacles], bounds, start_clearance_m)
    stem = name or p.name.split(".")[0]
    world = World(name=stem, description=f"imported from {p.name} (scale {scale})",
                  bounds=bounds, obstacles=tuple(obstacles), start=start, source=str(p))
    return OsmImport(world, box_ll, normalised, counts)
