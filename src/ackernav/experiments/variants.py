"""What the map does not know: seeded variants of a route's world.

- ``objects``: 1-2 static objects (boxes 0.3-1.2 m, bins, a parked car 1.8 x 0.85 m) placed
  on the route after mapping, each where a detour fits (the robot's own planner finds a way
  round on the exact world with them).
- ``blocked``: one object closing the route at its narrowest cross-section (the passage from
  obstacle to obstacle across the route, at most ``max_block_m`` wide), so that no way is
  left, or the only way is another route round (``way_exists`` says which).
- ``walkers``: 2-4 pedestrians who do not wait for the robot, at 0.5-1.5 m/s: crossing the
  route, walking along it towards the robot (head-on) and away from it, standing for a while
  before walking, and groups of 2-3 side by side. Each walks its way once and then stands
  (people go somewhere; an endless back-and-forth across a door is a wall, not a person).
- ``mixed``: objects and walkers together; ``plain``: the route as mapped.

A variant is a pure function of (world, route, seed): placements are drawn from
``numpy.random.default_rng([seed, route-hash, kind])``. Which objects were placed and
whether a way exists is the evaluator's truth; the robot only has the map of the world
without them.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from shapely import affinity
from shapely.geometry import LineString, Point, box
from shapely.geometry.base import BaseGeometry

from ackernav.errors import ConfigError
from ackernav.geometry.se2 import Pose2D
from ackernav.world.model import Agent, Obstacle, Route, World
from ackernav.world.route_check import route_reference_poses

__all__ = ["VARIANTS", "RouteVariant", "route_variant"]

VARIANTS = ("plain", "objects", "blocked", "walkers", "mixed")
FloatArray = NDArray[np.float64]
#: ``way_check(world_with_objects, start, goal) -> bool``: does the robot's planner find a way
#: on the exact world (the evaluator supplies it).
WayCheck = Callable[[World, Pose2D, Pose2D], bool]


@dataclass(frozen=True)
class RouteVariant:
    """Objects placed after mapping, pedestrians, and whether a way to the goal is left."""

    kind: str
    objects: tuple[Obstacle, ...] = ()
    agents: tuple[Agent, ...] = ()
    way_exists: bool = True
    notes: tuple[str, ...] = ()


def route_variant(world: World, route: Route, kind: str, seed: int, way_check: WayCheck,
                  turn_radius_m: float = 1.0, max_block_m: float = 6.0) -> RouteVariant:
    """The ``kind`` variant of ``route`` in ``world`` for ``seed``."""
    if kind not in VARIANTS:
        raise ConfigError(f"--variants: unknown {kind!r}; one of {', '.join(VARIANTS)}")
    poses = route_reference_poses(route, turn_radius_m, 0.1)
    tag = zlib.crc32(f"{world.name}/{route.name}/{kind}".encode())
    rng = np.random.default_rng([seed, tag])
    if kind == "plain":
        return RouteVariant(kind)
    if kind == "blocked":
        return _blocked(world, route, poses, rng, way_check, max_block_m)
    objects: tuple[Obstacle, ...] = ()
    agents: tuple[Agent, ...] = ()
    notes: list[str] = []
    if kind in ("objects", "mixed"):
        objects = _objects(world, route, poses, rng, way_check, notes)
    if kind in ("walkers", "mixed"):
        placed = world if not objects else _with(world, objects)
        agents = _walkers(placed, poses, rng)
    return RouteVariant(kind, objects, agents, True, tuple(notes))


def _with(world: World, objects: tuple[Obstacle, ...]) -> World:
    import dataclasses

    return dataclasses.replace(world, obstacles=(*world.obstacles, *objects))


def _arc(poses: FloatArray) -> FloatArray:
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(poses[:, :2], axis=0).T))])


def _at(poses: FloatArray, s: FloatArray, where: float) -> FloatArray:
    out: FloatArray = poses[int(np.clip(np.searchsorted(s, where), 0, len(poses) - 1))]
    return out


def _away_from_ends(route: Route, geom: BaseGeometry, margin_m: float = 2.5) -> bool:
    return all(Point(p.x, p.y).distance(geom) >= margin_m for p in (route.start, route.goal))


# Objects ------------------------------------------------------------------------------------
def _object_shape(rng: np.random.Generator, pose: FloatArray, k: int) -> Obstacle:
    x, y, yaw = (float(v) for v in pose)
    n = np.array([-math.sin(yaw), math.cos(yaw)])
    kind = rng.choice(["box", "box", "bin", "car"])
    off = float(rng.uniform(-0.3, 0.3))
    if kind == "car":
        off = float(rng.choice([-1.0, 1.0]) * rng.uniform(0.2, 0.5))
    cx, cy = x + off * n[0], y + off * n[1]
    if kind == "bin":
        r = float(rng.uniform(0.2, 0.3))
        return Obstacle(f"unmapped_bin_{k}", "circle", Point(cx, cy), r)
    w, d = ((1.8, 0.85) if kind == "car" else
            (float(rng.uniform(0.3, 1.2)), float(rng.uniform(0.3, 1.2))))
    angle = yaw if kind == "car" else float(rng.uniform(-math.pi, math.pi))
    geom = affinity.rotate(box(cx - w / 2, cy - d / 2, cx + w / 2, cy + d / 2), angle,
                           origin=(cx, cy), use_radians=True)
    return Obstacle(f"unmapped_{kind}_{k}", "parked" if kind == "car" else "box", geom)


def _objects(world: World, route: Route, poses: FloatArray, rng: np.random.Generator,
             way_check: WayCheck, notes: list[str]) -> tuple[Obstacle, ...]:
    s = _arc(poses)
    total = float(s[-1])
    if total < 7.0:
        notes.append("route too short for objects")
        return ()
    placed: list[Obstacle] = []
    want = int(rng.integers(1, 3))
    for k in range(want):
        for _ in range(12):
            ob = _object_shape(rng, _at(poses, s, float(rng.uniform(3.0, total - 3.0))), k)
            shape = ob.shape(32)
            if not _away_from_ends(route, shape) or not world.is_free(shape, clearance_m=0.3):
                continue
            if any(p.shape(32).distance(shape) < 1.5 for p in placed):
                continue
            trial = (*placed, ob)
            if way_check(_with(world, trial), route.start, route.goal):
                placed.append(ob)
                break
        else:
            notes.append(f"object {k}: no place with a detour after 12 draws")
    return tuple(placed)


def _blocked(world: World, route: Route, poses: FloatArray, rng: np.random.Generator,
             way_check: WayCheck, max_block_m: float) -> RouteVariant:
    """A slab across the narrowest cross-section of the route (from obstacle to obstacle)."""
    s = _arc(poses)
    total = float(s[-1])
    shapes = world.static_shapes
    best: tuple[float, FloatArray, float, float] | None = None
    for i in range(0, len(poses), 3):
        if s[i] < 3.0 or s[i] > total - 3.0:
            continue
        x, y, yaw = (float(v) for v in poses[i])
        n = np.array([-math.sin(yaw), math.cos(yaw)])
        reach = []
        for sign in (1.0, -1.0):
            ray = LineString([(x, y), (x + sign * max_block_m * n[0],
                                       y + sign * max_block_m * n[1])])
            hit = ray.intersection(shapes)
            reach.append(math.inf if hit.is_empty else Point(x, y).distance(hit))
        width = reach[0] + reach[1]
        if math.isfinite(width) and width <= max_block_m and (best is None or width < best[0]):
            best = (width, poses[i], reach[0], reach[1])
    if best is None:
        return RouteVariant("blocked", (), (), True,
                            (f"no cross-section of the route narrower than {max_block_m} m",))
    width, (x, y, yaw), left, right = best
    x, y, yaw = float(x), float(y), float(yaw)
    thick = float(rng.uniform(0.3, 0.6))
    # local frame: u along the route, v to the left; the slab spans -right..left (+5 cm)
    rect = box(-thick / 2, -right - 0.05, thick / 2, left + 0.05)
    geom = affinity.translate(affinity.rotate(rect, yaw, origin=(0, 0), use_radians=True), x, y)
    ob = Obstacle("unmapped_barrier", "box", geom)
    way = way_check(_with(world, (ob,)), route.start, route.goal)
    note = (f"barrier {width:.2f} m wide across the route at ({x:.1f}, {y:.1f})"
            + ("; another way round exists" if way else "; no way left"))
    return RouteVariant("blocked", (ob,), (), way, (note,))


# Walkers ------------------------------------------------------------------------------------
def _free_point(world: World, x: float, y: float, r: float = 0.3) -> bool:
    return world.is_free(Point(x, y).buffer(r, 8), clearance_m=0.05)


def _walkers(world: World, poses: FloatArray, rng: np.random.Generator) -> tuple[Agent, ...]:
    s = _arc(poses)
    total = float(s[-1])
    if total < 8.0:
        return ()
    nominal = 0.5  # m/s: when the robot comes by (roughly), so walkers meet it
    agents: list[Agent] = []
    kinds = ["crossing", "head_on", "away", "standing"]
    rng.shuffle(kinds)
    for kind in kinds[:int(rng.integers(2, 5))]:
        speed = float(rng.uniform(0.5, 1.5))
        group = int(rng.choice([1, 1, 2, 3]))
        path = _walker_path(world, poses, s, total, kind, rng)
        if path is None:
            continue
        meet_s = float(rng.uniform(4.0, total - 4.0))
        delay = 0.0
        if kind == "crossing":
            delay = max(0.0, meet_s / nominal - 3.0 / speed + float(rng.uniform(-2, 2)))
        elif kind == "standing":
            delay = float(rng.uniform(5.0, 15.0))
        for g in range(group):
            shifted = _shift(path, 0.65 * (g - (group - 1) / 2.0))
            if all(_free_point(world, *p) for p in shifted):
                agents.append(Agent(f"{kind}_{len(agents)}", shifted, speed, 0.3, False,
                                    delay + 0.3 * g, repeat=False))
    return tuple(agents)


def _shift(path: tuple[tuple[float, float], ...], d: float) -> tuple[tuple[float, float], ...]:
    if d == 0.0:
        return path
    p = np.asarray(path)
    t = p[-1] - p[0]
    n = np.array([-t[1], t[0]]) / max(float(np.hypot(*t)), 1e-9)
    return tuple((float(x), float(y)) for x, y in p + d * n)


def _walker_path(world: World, poses: FloatArray, s: FloatArray, total: float, kind: str,
                 rng: np.random.Generator) -> tuple[tuple[float, float], ...] | None:
    if kind in ("crossing", "standing"):
        x, y, yaw = (float(v) for v in _at(poses, s, float(rng.uniform(4.0, total - 4.0))))
        n = np.array([-math.sin(yaw), math.cos(yaw)])
        ends = []
        for sign in (1.0, -1.0):
            d = 0.0
            while d < 4.0 and _free_point(world, x + sign * (d + 0.25) * n[0],
                                          y + sign * (d + 0.25) * n[1]):
                d += 0.25
            ends.append((x + sign * d * n[0], y + sign * d * n[1]))
        if math.dist(ends[0], ends[1]) < 1.5:
            return None
        return ends[0], ends[1]
    # along the route: head-on walks from far ahead back towards the start, away walks on
    a = (float(rng.uniform(8.0, max(8.5, total - 1.0))) if kind == "head_on"
         else float(rng.uniform(3.0, 5.0)))
    length = float(rng.uniform(6.0, 10.0))
    # A head-on walker turns 3 m short of the start (not onto the robot's start pose).
    lo, hi = (max(3.0, a - length), a) if kind == "head_on" else (a, min(total, a + length))
    idx = np.flatnonzero((s >= lo) & (s <= hi))
    if len(idx) < 5:
        return None
    pts = poses[idx[:: max(1, len(idx) // 8)], :2]
    if kind == "head_on":
        pts = pts[::-1]
    lateral = float(rng.uniform(-0.2, 0.2))
    out = _shift(tuple((float(x), float(y)) for x, y in pts), lateral)
    if not all(_free_point(world, *p) for p in out):
        return None
    return (*out, _aside(world, out[-2], out[-1]))


def _aside(world: World, before: tuple[float, float], end: tuple[float, float]
           ) -> tuple[float, float]:
    """Where a walker at ``end`` (coming from ``before``) steps off the way to stand: up to
    2 m to whichever side has more room."""
    d = np.subtract(end, before)
    n = np.array([-d[1], d[0]]) / max(float(np.hypot(*d)), 1e-9)
    best = (0.0, end)
    for sign in (1.0, -1.0):
        k = 0.0
        while k < 2.0 and _free_point(world, end[0] + sign * (k + 0.25) * n[0],
                                      end[1] + sign * (k + 0.25) * n[1], 0.35):
            k += 0.25
        if k > best[0]:
            best = (k, (end[0] + sign * k * n[0], end[1] + sign * k * n[1]))
    return (float(best[1][0]), float(best[1][1]))
