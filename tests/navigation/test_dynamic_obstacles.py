"""Moving-obstacle tracking: static points are explained, walkers are predicted, jitter is not."""

from __future__ import annotations

import math

import numpy as np

from ackernav.maps.raster import rasterize_world
from ackernav.navigation.dynamic_obstacles import DynamicObstacleTracker
from ackernav.robot import load_profile
from ackernav.world import load_world

PROFILE = load_profile("hunter2")
WORLD = load_world("public_parking")
GRID = rasterize_world(WORLD, 0.05)


def _walker(x: float, y: float) -> np.ndarray:
    ang = np.linspace(0, 2 * math.pi, 12, endpoint=False)
    return np.stack([x + 0.3 * np.cos(ang), y + 0.3 * np.sin(ang)], axis=1)


def test_static_map_points_are_explained() -> None:
    tracker = DynamicObstacleTracker(GRID)
    kerb = WORLD.slots[0].polygon().exterior.coords[0]  # a corner on the kerb side
    pts = np.array([[kerb[0], kerb[1]], [13.0, 4.3]])    # a map corner, an aisle point
    assert tracker.explained(pts).tolist() == [True, False]


def test_a_crossing_walker_is_predicted_to_conflict() -> None:
    tracker = DynamicObstacleTracker(GRID)
    robot = np.array([10.0, 4.3, 0.0])
    for k in range(30):  # walks across the aisle at 0.5 m/s towards the robot's path
        t = 0.05 * k
        tracker.update(t, _walker(12.0, 3.0 + 0.5 * t))
    ttc = tracker.time_to_conflict(robot, 0.5, 0.0, PROFILE.footprint, PROFILE.wheelbase_m)
    assert 0.0 <= ttc < 3.0
    speed = float(np.hypot(*tracker.tracks[0].v))
    assert abs(speed - 0.5) < 0.1


def test_jitter_without_travel_is_not_a_mover() -> None:
    tracker = DynamicObstacleTracker(GRID)
    rng = np.random.default_rng(0)
    robot = np.array([10.0, 4.3, 0.0])
    for k in range(40):  # an unmapped object shaking by 5 cm (localisation error)
        tracker.update(0.05 * k, _walker(11.5, 4.3) + rng.normal(0, 0.05, 2))
    ttc = tracker.time_to_conflict(robot, 0.5, 0.0, PROFILE.footprint, PROFILE.wheelbase_m)
    assert math.isinf(ttc)


def test_update_flags_the_points_of_confirmed_movers_only() -> None:
    tracker = DynamicObstacleTracker(GRID)
    kerb = WORLD.slots[0].polygon().exterior.coords[0]
    static = np.array([[kerb[0], kerb[1]]])            # explained by the map
    box = np.array([[11.0, 6.0], [11.05, 6.0]])         # unmapped but still
    masks = []
    for k in range(30):
        t = 0.05 * k
        pts = np.vstack([static, box, _walker(12.0, 3.0 + 0.5 * t)])
        masks.append(tracker.update(t, pts))
    assert masks[0].shape == (15,) and not masks[0].any()  # not yet confirmed
    last = masks[-1]
    assert not last[:3].any() and last[3:].all()
