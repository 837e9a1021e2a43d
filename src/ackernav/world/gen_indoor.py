"""The ``corridor`` and ``office`` generators: indoor scenes for the avoidance experiments.

``corridor``: a straight corridor, closed at both ends, with doors (gaps of ``door_width_m``)
in its side walls into rooms behind them, and clutter (boxes and bins) standing against its
walls. The robot starts near one end and its goal is near the other.

``office``: rooms in a row along +x, each joined to the next by a door in the wall between
them; furniture stands in the rooms, off the band the robot drives from door to door. Two
doors in a row are at most as far apart across the row as a car can shift in the room's
length (two arcs of ``turn_radius_m`` with a straight run of ``door_run_m`` before and after
each door). The robot starts in the first room and its goal is in the last.

Both: a draw is kept only if a disc of ``robot_clearance_m`` slides from the start to the goal
(:func:`ackernav.world._gen_common.connected`), so a way exists.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from shapely.geometry import LineString, box

from ackernav.geometry.footprint import Footprint
from ackernav.world._gen_common import Reject, SceneDraw, box_element, connected, rnd
from ackernav.world.family import Family, KeySpec, length_key
from ackernav.world.model import World

__all__ = ["CORRIDOR_SCHEMA", "OFFICE_SCHEMA", "build_corridor", "build_office", "check"]

_COMMON: dict[str, KeySpec] = {
    "door_width_m": length_key([0.9, 1.2], hi=10.0),
    "wall_thickness_m": length_key([0.1, 0.2], hi=2.0),
    "start_yaw_deg": KeySpec("float", [-10.0, 10.0], lo=-45.0, hi=45.0),
    "robot_clearance_m": length_key(0.42, hi=5.0,
                                 doc="radius of the disc that must slide from start to goal"),
}
CORRIDOR_SCHEMA: dict[str, KeySpec] = {
    "corridor_length_m": KeySpec("float", [12.0, 30.0], lo=6.0, hi=200.0),
    "corridor_width_m": length_key([1.8, 3.0], hi=20.0),
    "doors_per_side": KeySpec("int", [0, 4], lo=0, hi=50),
    "room_depth_m": length_key([2.5, 5.0], hi=50.0),
    "clutter": KeySpec("int", [0, 4], lo=0, hi=100),
    "clutter_size_m": length_key([0.3, 0.8], hi=5.0),
    **_COMMON,
}
OFFICE_SCHEMA: dict[str, KeySpec] = {
    "rooms": KeySpec("int", [2, 4], lo=2, hi=20),
    "room_length_m": KeySpec("float", [5.0, 9.0], lo=3.0, hi=50.0),
    "room_width_m": KeySpec("float", [4.0, 8.0], lo=2.0, hi=50.0),
    "door_shift_m": KeySpec("float", [-1.5, 1.5], lo=-20.0, hi=20.0,
                            doc="across the row, from the previous door"),
    "furniture_per_room": KeySpec("int", [0, 3], lo=0, hi=20),
    "furniture_size_m": length_key([0.5, 2.0], hi=10.0),
    "turn_radius_m": length_key(1.6, hi=20.0),
    "door_run_m": KeySpec("float", 1.2, lo=0.0, hi=20.0),
    **_COMMON,
}
_END_ZONE_M = 2.5        # the corridor start and goal lie this far from its ends at most
_DRIVE_BAND_M = 0.9      # furniture keeps this far from the door-to-door polyline
_CLUTTER_DOOR_M = 0.3    # clutter keeps this far from a door's edges
_GRID_M = 0.05           # the free-space check's cells


def _pose(x: float, y: float, yaw: float) -> list[float]:
    return [rnd(x), rnd(y), rnd(yaw)]


def _wall_with_gaps(name: str, x0: float, x1: float, y0: float, y1: float,
                    gaps: list[tuple[float, float]]) -> list[dict[str, Any]]:
    """A horizontal wall from ``x0`` to ``x1`` (thickness ``y0..y1``) with door gaps."""
    out = []
    x = x0
    for k, (g0, g1) in enumerate([*sorted(gaps), (x1, x1)]):
        if g0 > x + 1e-6:
            out.append(box_element(f"{name}{k}", "wall", x, y0, g0, y1))
        x = g1
    return out


def _vwall_with_gaps(name: str, x0: float, x1: float, y0: float, y1: float,
                     gaps: list[tuple[float, float]]) -> list[dict[str, Any]]:
    """A vertical wall from ``y0`` to ``y1`` (thickness ``x0..x1``) with door gaps."""
    out = []
    y = y0
    for k, (g0, g1) in enumerate([*sorted(gaps), (y1, y1)]):
        if g0 > y + 1e-6:
            out.append(box_element(f"{name}{k}", "wall", x0, y, x1, g0))
        y = g1
    return out


def build_corridor(fam: Family, rng: np.random.Generator, footprint: Footprint) -> SceneDraw:
    """Draw one corridor with side doors, rooms and clutter."""
    length = float(fam.draw("corridor_length_m", rng))
    width = float(fam.draw("corridor_width_m", rng))
    room = 2.0 * fam.bounds("robot_clearance_m")[0]
    if width <= room:
        raise Reject("corridor_width_m", f"a {width:.2f} m corridor is no wider than the "
                                         f"{room:.2f} m the robot needs (robot_clearance_m)")
    t = float(fam.draw("wall_thickness_m", rng))
    depth = float(fam.draw("room_depth_m", rng))
    obstacles: list[dict[str, Any]] = []
    doors: list[float] = []
    door_gaps: dict[str, list[tuple[float, float]]] = {"south": [], "north": []}
    for side, sign in (("south", -1.0), ("north", 1.0)):
        n = int(fam.draw("doors_per_side", rng))
        x = _END_ZONE_M + 0.5
        for k in range(n):
            dw = float(fam.draw("door_width_m", rng))
            room_w = dw + float(rng.uniform(1.5, 3.5))
            x += float(rng.uniform(0.2, 2.0))
            if x + room_w > length - _END_ZONE_M - 0.5:
                break
            d0 = x + float(rng.uniform(0.2, room_w - dw - 0.2))
            door_gaps[side].append((d0, d0 + dw))
            doors.append(dw)
            # The room: three walls behind the corridor wall.
            yw = sign * (width / 2.0 + t)                 # the corridor wall's outer face
            yb = yw + sign * depth
            lo, hi = sorted((yw, yb + sign * t))
            yb0, yb1 = sorted((yb, yb + sign * t))
            obstacles.append(box_element(f"{side}_room{k}_back", "wall", x, yb0, x + room_w,
                                         yb1))
            obstacles.append(box_element(f"{side}_room{k}_w", "wall", x, lo, x + t, hi))
            obstacles.append(box_element(f"{side}_room{k}_e", "wall", x + room_w - t, lo,
                                         x + room_w, hi))
            x += room_w
    for side, sign in (("south", -1.0), ("north", 1.0)):
        y0, y1 = sorted((sign * width / 2.0, sign * (width / 2.0 + t)))
        obstacles += _wall_with_gaps(f"corridor_{side}", -t, length + t, y0, y1,
                                     door_gaps[side])
    half = width / 2.0 + t
    obstacles.append(box_element("corridor_west", "wall", -t, -half, 0.0, half))
    obstacles.append(box_element("corridor_east", "wall", length, -half, length + t, half))
    n_clutter = int(fam.draw("clutter", rng))
    for k in range(n_clutter):
        s = float(fam.draw("clutter_size_m", rng))
        x = float(rng.uniform(_END_ZONE_M + 1.0, length - _END_ZONE_M - 1.0 - s))
        side = "south" if rng.random() < 0.5 else "north"
        if any(g0 - _CLUTTER_DOOR_M < x + s and x < g1 + _CLUTTER_DOOR_M
               for g0, g1 in door_gaps[side]):
            continue
        y = -width / 2.0 + 0.01 if side == "south" else width / 2.0 - 0.01 - s
        obstacles.append(box_element(f"clutter{k}", "box", x, y, x + s, y + s))
    fx0, fx1, fy0, fy1 = footprint_box(footprint)
    margin = 0.2
    span = max(0.0, width / 2.0 - margin - max(fy1, -fy0))
    yaw_s = math.radians(float(fam.draw("start_yaw_deg", rng)))
    yaw_g = math.radians(float(fam.draw("start_yaw_deg", rng)))
    sx = float(rng.uniform(-fx0 + 0.3, _END_ZONE_M))
    gx = float(rng.uniform(length - _END_ZONE_M, length - fx1 - 0.3))
    start = _pose(sx, float(rng.uniform(-span, span)), yaw_s)
    goal = _pose(gx, float(rng.uniform(-span, span)), yaw_g)
    outer = width / 2.0 + 2 * t + depth + 0.5
    mapping = {"bounds": [rnd(-t - 1.0), rnd(-outer), rnd(length + t + 1.0), rnd(outer)],
               "obstacles": obstacles, "start": start, "goals": {"end": goal},
               "routes": {"main": {"start": start, "goal": goal,
                                   "description": "along the corridor past its doors"}}}
    factors = {"corridor_length_m": rnd(length), "corridor_width_m": rnd(width),
               "doors": len(doors), "door_width_m": rnd(min(doors)) if doors else None,
               "clutter": sum(1 for o in obstacles if o["name"].startswith("clutter")),
               "route_m": rnd(math.hypot(goal[0] - start[0], goal[1] - start[1]))}
    return SceneDraw(mapping, factors)


def footprint_box(footprint: Footprint) -> tuple[float, float, float, float]:
    """``(xmin, xmax, ymin, ymax)`` of the footprint at the origin heading +x, widened to
    cover the start yaw range (a 10 deg turn adds up to 0.1 m across)."""
    r = footprint.circumscribed_radius_base_m
    return -footprint.rear_m, footprint.front_m, -min(r, footprint.width_m / 2 + 0.12), \
        min(r, footprint.width_m / 2 + 0.12)


def _max_shift(run: float, radius: float) -> float:
    """The lateral shift two opposite arcs of ``radius`` make over a run of ``run``."""
    if run <= 0:
        return 0.0
    s = min(1.0, run / (2.0 * radius))
    return 2.0 * radius * (1.0 - math.sqrt(1.0 - s * s))


def build_office(fam: Family, rng: np.random.Generator, footprint: Footprint) -> SceneDraw:
    """Draw one row of rooms joined by doors."""
    n = int(fam.draw("rooms", rng))
    width = float(fam.draw("room_width_m", rng))
    t = float(fam.draw("wall_thickness_m", rng))
    radius = float(fam.draw("turn_radius_m", rng))
    run = float(fam.draw("door_run_m", rng))
    lengths = [float(fam.draw("room_length_m", rng)) for _ in range(n)]
    xs = [0.0]
    for ln in lengths:
        xs.append(xs[-1] + ln + t)          # x of each partition's west face
    total = xs[-1] - t
    doors: list[tuple[float, float]] = []   # (centre y, width) of each partition's door
    y_prev = 0.0
    for i in range(n - 1):
        dw = float(fam.draw("door_width_m", rng))
        if dw <= 2.0 * fam.bounds("robot_clearance_m")[0]:
            raise Reject("door_width_m", f"a {dw:.2f} m door is no wider than the robot needs "
                                         "(twice robot_clearance_m)")
        lim = width / 2.0 - dw / 2.0 - 0.3
        if lim < 0:
            raise Reject("room_width_m", f"a {width:.2f} m room has no room for a "
                                         f"{dw:.2f} m door")
        room_len = lengths[i] if i > 0 else lengths[0] / 2.0
        shift = float(fam.draw("door_shift_m", rng))
        cap = _max_shift(room_len - 2.0 * run, radius)
        y = float(np.clip(y_prev + float(np.clip(shift, -cap, cap)), -lim, lim))
        doors.append((y, dw))
        y_prev = y
    obstacles: list[dict[str, Any]] = []
    half = width / 2.0
    obstacles.append(box_element("south_wall", "wall", -t, -half - t, total + t, -half))
    obstacles.append(box_element("north_wall", "wall", -t, half, total + t, half + t))
    obstacles.append(box_element("west_wall", "wall", -t, -half, 0.0, half))
    obstacles.append(box_element("east_wall", "wall", total, -half, total + t, half))
    for i, (y, dw) in enumerate(doors):
        x0 = xs[i + 1] - t
        obstacles += _vwall_with_gaps(f"partition{i}_", x0, x0 + t, -half, half,
                                      [(y - dw / 2.0, y + dw / 2.0)])
    fx0, fx1, _fy0, fy1 = footprint_box(footprint)
    y0 = doors[0][0] if doors else 0.0
    yn = doors[-1][0] if doors else 0.0
    lim_s = max(0.0, half - 0.3 - fy1)
    start = _pose(float(rng.uniform(-fx0 + 0.3, max(-fx0 + 0.3, lengths[0] / 2.0 - fx1 - 1.0))),
                  float(np.clip(y0 + rng.uniform(-0.5, 0.5), -lim_s, lim_s)),
                  math.radians(float(fam.draw("start_yaw_deg", rng))))
    goal = _pose(float(rng.uniform(xs[-2] + lengths[-1] / 2.0, total - fx1 - 0.5)),
                 float(np.clip(yn + rng.uniform(-1.0, 1.0), -lim_s, lim_s)),
                 math.radians(float(fam.draw("start_yaw_deg", rng))))
    # Furniture: boxes against the walls, off the drive band through the doors.
    band_pts = [(start[0], start[1])] + [(xs[i + 1] - t / 2.0, y) for i, (y, _) in
                                         enumerate(doors)] + [(goal[0], goal[1])]
    band = LineString(band_pts).buffer(_DRIVE_BAND_M)
    placed = 0
    for i in range(n):
        for _ in range(int(fam.draw("furniture_per_room", rng))):
            a = float(fam.draw("furniture_size_m", rng))
            b = float(fam.draw("furniture_size_m", rng)) * 0.5
            w_, h_ = (a, b) if rng.random() < 0.5 else (b, a)
            rx0 = xs[i] + 0.05
            rx1 = xs[i] + lengths[i] - 0.05
            if rx1 - rx0 <= w_ or width - 0.1 <= h_:
                continue
            x = float(rng.uniform(rx0, rx1 - w_))
            y = -half + 0.05 if rng.random() < 0.5 else half - 0.05 - h_
            if band.intersects(box(x, y, x + w_, y + h_)):
                continue
            obstacles.append(box_element(f"furniture{placed}", "box", x, y, x + w_, y + h_))
            placed += 1
    mapping = {"bounds": [rnd(-t - 1.0), rnd(-half - t - 1.0), rnd(total + t + 1.0),
                          rnd(half + t + 1.0)],
               "obstacles": obstacles, "start": start, "goals": {"end": goal},
               "routes": {"main": {"start": start, "goal": goal,
                                   "description": "room to room through the doors"}}}
    factors = {"rooms": n, "room_width_m": rnd(width),
               "door_width_m": rnd(min(dw for _, dw in doors)),
               "max_door_shift_m": rnd(max((abs(doors[k + 1][0] - doors[k][0])
                                            for k in range(len(doors) - 1)), default=0.0)),
               "furniture": placed,
               "route_m": rnd(math.hypot(goal[0] - start[0], goal[1] - start[1]))}
    return SceneDraw(mapping, factors)


def check(world: World, fam: Family, footprint: Footprint) -> None:
    """Reject the draw unless a disc of ``robot_clearance_m`` joins start and goal (in a
    corridor, within the corridor: the rooms off it do not matter)."""
    route = world.route("main")
    clearance = fam.bounds("robot_clearance_m")[0]
    a = footprint.center_at(route.start.as_array())
    b = footprint.center_at(route.goal.as_array())
    window = None
    if fam.generator == "corridor":
        f = world.metadata["factors"]
        half = f["corridor_width_m"] / 2.0 + 0.05     # the factors are rounded to 0.1 mm
        window = (-0.05, -half, f["corridor_length_m"] + 0.05, half)
    if not connected(world, a, b, clearance, _GRID_M, window):
        raise Reject("robot_clearance_m", f"no way {clearance:.2f} m wide from start to goal")
