"""The parking mission's own pieces: the parking monitor's obstacle memory, the search's
first report and the missed-slot count."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ackernav.geometry.se2 import Pose2D, compose, inverse
from ackernav.missions.park import (
    ParkingRequest,
    _detection_quality,
    _parking_memory,
    run_parking,
)
from ackernav.parking.detection import DetectedSlot
from ackernav.robot.interface import LaserScan
from ackernav.robot.profile import load_profile
from ackernav.world import load_world


class _Memory:
    """A detector stand-in whose hit memory is a fixed set of points."""

    def __init__(self, points: NDArray[np.float64]) -> None:
        self.points = points
        self.asked: list[tuple[float, float, float]] = []

    def points_near(self, xy: NDArray[np.float64], radius_m: float) -> NDArray[np.float64]:
        self.asked.append((float(xy[0]), float(xy[1]), radius_m))
        return self.points[np.hypot(*(self.points - xy).T) < radius_m]


def test_memory_is_the_scan_plus_the_detector_hits_in_base_link() -> None:
    pose = np.array([2.0, 1.0, math.pi / 2])
    mem = _Memory(np.array([[2.0, 0.0], [2.5, 1.0], [9.0, 9.0]]))  # the last is far away
    mount = np.array([0.5, 0.0, 0.0])
    scan = LaserScan(0, 0.0, 0.0, 1.0, 0.0, 0.025, 0.05, 30.0,
                     np.array([1.0], dtype=np.float32))
    pts = _parking_memory(mem, pose, [scan], mount)  # type: ignore[arg-type]
    # The beam: 1 m straight ahead of a laser 0.5 m ahead of base_link.
    np.testing.assert_allclose(pts[0], [1.5, 0.0], atol=1e-6)
    # Remembered hits: 1 m behind the robot (it faces +y) and 0.5 m to its right.
    np.testing.assert_allclose(pts[1:], [[-1.0, 0.0], [0.0, -0.5]], atol=1e-9)
    assert mem.asked == [(2.0, 1.0, 2.5)]
    # No scan this tick: the memory alone.
    assert _parking_memory(mem, pose, [], mount).shape == (2, 2)  # type: ignore[arg-type]


def test_search_reports_the_first_corridor_slot_before_passing_it() -> None:
    # etsi_corridor, right, seed 0: a lone range-noise hit off the wall used to split
    # right_0, so the robot drove past it and parked in right_1 (one missed slot).
    req = ParkingRequest(load_world("etsi_corridor"), load_profile("hunter2"), "right",
                         seed=0, max_time_s=5.0)
    r = run_parking(req)
    assert r["detected"] and r["slot"] == "right_0"
    assert r["missed_slots"] == 0 and r["false_slots"] == 0
    assert 2.9 < r["detected_length_m"] < 3.1 and 0.95 < r["detected_depth_m"] < 1.15


def test_missed_counts_free_slots_from_the_start_to_the_chosen_one() -> None:
    world = load_world("public_parking")
    req = ParkingRequest(world, load_profile("hunter2"), "right")
    slots = {s.name: s for s in world.slots}
    # The search starts 1.1 m past right_1's centre: right_0 and right_1 lie behind it.
    origin = np.array([slots["right_1"].pose.x + 1.1, slots["right_1"].pose.y + 2.0, 0.0])
    chosen = DetectedSlot(Pose2D.from_array(compose(inverse(origin),
                                                    slots["right_3"].pose.as_array())),
                          2.1, 1.0, "right", 0)
    assert _detection_quality(req, origin, [chosen], chosen) == (1, 0)  # right_2
    assert _detection_quality(req, origin, [], None) == (4, 0)  # right_2 .. right_5
