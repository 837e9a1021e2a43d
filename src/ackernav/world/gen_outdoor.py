"""The ``outdoor`` generator: an open area with buildings (rotated rectangles) and trees
(exact circles), for the avoidance experiments.

Buildings are drawn first, trees where they keep ``tree_spacing_m`` from buildings and other
trees. Start and goal are drawn in free space at least ``min_route_m`` apart, the footprint
``pose_clearance_m`` clear of everything; the draw is kept only if a disc of
``robot_clearance_m`` slides from one to the other (on a 0.1 m grid).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import Point, Polygon, box
from shapely.ops import unary_union
from shapely.strtree import STRtree

from ackernav.geometry.footprint import Footprint
from ackernav.world._gen_common import (
    Reject,
    SceneDraw,
    circle_element,
    connected,
    polygon_element,
    rnd,
)
from ackernav.world.family import Family, KeySpec, length_key
from ackernav.world.model import World

__all__ = ["SCHEMA", "build", "check"]

SCHEMA: dict[str, KeySpec] = {
    "area_length_m": KeySpec("float", [30.0, 60.0], lo=10.0, hi=500.0),
    "area_width_m": KeySpec("float", [25.0, 45.0], lo=10.0, hi=500.0),
    "buildings": KeySpec("int", [1, 5], lo=0, hi=100),
    "building_size_m": length_key([5.0, 18.0], hi=200.0),
    "building_yaw_deg": KeySpec("float", [-30.0, 30.0], lo=-180.0, hi=180.0),
    "trees": KeySpec("int", [10, 50], lo=0, hi=2000),
    "tree_radius_m": length_key([0.15, 0.5], hi=5.0),
    "tree_spacing_m": KeySpec("float", [1.0, 3.0], lo=0.0, hi=50.0,
                              doc="surface gap from a tree to the nearest building or tree"),
    "min_route_m": KeySpec("float", 15.0, lo=0.0, hi=1000.0),
    "start_yaw_deg": KeySpec("float", [-180.0, 180.0], lo=-180.0, hi=180.0),
    "pose_clearance_m": KeySpec("float", 0.5, lo=0.0, hi=10.0),
    "robot_clearance_m": length_key(0.7, hi=10.0),
}
_EDGE_M = 1.0        # buildings and trees keep this far inside the area
_POSE_TRIES = 60     # draws of a start (or a goal) in free space before the draw is rejected
_GRID_M = 0.1


def _building(rng: np.random.Generator, fam: Family, length: float, width: float
              ) -> Polygon:
    a = float(fam.draw("building_size_m", rng))
    b = float(fam.draw("building_size_m", rng))
    yaw = math.radians(float(fam.draw("building_yaw_deg", rng)))
    c, s = math.cos(yaw), math.sin(yaw)
    r = math.hypot(a, b) / 2.0 + _EDGE_M
    cx = float(rng.uniform(r, max(r, length - r)))
    cy = float(rng.uniform(r, max(r, width - r)))
    pts = [(cx + c * x - s * y, cy + s * x + c * y)
           for x, y in ((-a / 2, -b / 2), (a / 2, -b / 2), (a / 2, b / 2), (-a / 2, b / 2))]
    return Polygon(pts)


def _free_pose(rng: np.random.Generator, fam: Family, footprint: Footprint,
               buildings: Any, trees: NDArray[np.float64], length: float, width: float,
               away_from: tuple[float, float] | None, min_dist: float) -> list[float] | None:
    clearance = float(fam.draw("pose_clearance_m", rng))
    edge = footprint.circumscribed_radius_base_m + clearance
    for _ in range(_POSE_TRIES):
        x = float(rng.uniform(edge, length - edge))
        y = float(rng.uniform(edge, width - edge))
        yaw = math.radians(float(fam.draw("start_yaw_deg", rng)))
        if away_from is not None and math.hypot(x - away_from[0], y - away_from[1]) < min_dist:
            continue
        poly = footprint.polygon_at(np.array([x, y, yaw]))
        if buildings is not None and buildings.distance(poly) <= clearance:
            continue
        if len(trees) and np.any(shapely.distance(poly, shapely.points(trees[:, :2]))
                                 - trees[:, 2] <= clearance):
            continue
        return [rnd(x), rnd(y), rnd(yaw)]
    return None


def build(fam: Family, rng: np.random.Generator, footprint: Footprint) -> SceneDraw:
    """Draw one outdoor area."""
    length = float(fam.draw("area_length_m", rng))
    width = float(fam.draw("area_width_m", rng))
    buildings: list[Polygon] = []
    for _ in range(int(fam.draw("buildings", rng))):
        poly = _building(rng, fam, length, width)
        if all(poly.distance(b) > 3.0 for b in buildings):
            buildings.append(poly)
    trees: list[tuple[float, float, float]] = []
    tree_tree = STRtree(buildings) if buildings else None
    for _ in range(int(fam.draw("trees", rng))):
        r = float(fam.draw("tree_radius_m", rng))
        gap = float(fam.draw("tree_spacing_m", rng))
        x = float(rng.uniform(_EDGE_M + r, length - _EDGE_M - r))
        y = float(rng.uniform(_EDGE_M + r, width - _EDGE_M - r))
        p = Point(x, y)
        near = box(x - r - gap, y - r - gap, x + r + gap, y + r + gap)
        if tree_tree is not None and any(buildings[int(i)].distance(p) < r + gap
                                         for i in tree_tree.query(near)):
            continue
        if any(math.hypot(x - tx, y - ty) < r + tr + gap for tx, ty, tr in trees):
            continue
        trees.append((x, y, r))
    blocked = unary_union(buildings) if buildings else None
    tree_arr = np.asarray(trees, dtype=float).reshape(-1, 3)
    start = _free_pose(rng, fam, footprint, blocked, tree_arr, length, width, None, 0.0)
    if start is None:
        raise Reject("pose_clearance_m", "no free start pose")
    min_route = float(fam.draw("min_route_m", rng))
    goal = _free_pose(rng, fam, footprint, blocked, tree_arr, length, width,
                      (start[0], start[1]), min_route)
    if goal is None:
        raise Reject("min_route_m", f"no free goal {min_route:.1f} m from the start")
    obstacles: list[dict[str, Any]] = [
        polygon_element(f"building{k}", "polygon", list(b.exterior.coords)[:-1])
        for k, b in enumerate(buildings)]
    obstacles += [circle_element(f"tree{k}", "circle", x, y, r)
                  for k, (x, y, r) in enumerate(trees)]
    mapping = {"bounds": [0.0, 0.0, rnd(length), rnd(width)], "obstacles": obstacles,
               "start": start, "goals": {"end": goal},
               "routes": {"main": {"start": start, "goal": goal,
                                   "description": "across the area among buildings and trees"}}}
    factors = {"area_m2": rnd(length * width), "buildings": len(buildings),
               "trees": len(trees),
               "tree_density_per_100m2": rnd(100.0 * len(trees) / (length * width)),
               "route_m": rnd(math.hypot(goal[0] - start[0], goal[1] - start[1]))}
    return SceneDraw(mapping, factors)


def check(world: World, fam: Family, footprint: Footprint) -> None:
    """Reject the draw unless a disc of ``robot_clearance_m`` joins start and goal."""
    route = world.route("main")
    clearance = fam.bounds("robot_clearance_m")[0]
    a = footprint.center_at(route.start.as_array())
    b = footprint.center_at(route.goal.as_array())
    if not connected(world, a, b, clearance, _GRID_M):
        raise Reject("robot_clearance_m", f"no way {clearance:.2f} m wide from start to goal")
