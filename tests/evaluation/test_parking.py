"""Parking trials judged on the truth, and the parking mission's own pieces they rely on:
the parking monitor's obstacle memory, the search's first report and the missed-slot count."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from ackernav.evaluation.parking import (
    ParkingRequest,
    _detection_quality,
    parkable_slots,
    run_parking,
)
from ackernav.geometry.se2 import Pose2D, compose, inverse
from ackernav.maps.raster import rasterize_world
from ackernav.missions.park import (
    ParkingTask,
    ParkMission,
    ParkMissionOptions,
    aisle_goal,
    build_park_mission,
)
from ackernav.parking.detection import DetectedSlot
from ackernav.robot.interface import LaserScan, Observation, Odometry, SteerCommand, Twist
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


@dataclass
class _Monitor:
    """A collision monitor stand-in keeping the points it was given."""

    action: str = "pass"
    seen: list[NDArray[np.float64]] = field(default_factory=list)

    def filter(self, command: Twist, points_base: NDArray[np.float64]) -> Any:
        self.seen.append(np.asarray(points_base, dtype=float))
        return SimpleNamespace(action=self.action, command=command)


def _park_mission(method: str = "planned") -> ParkMission:
    world = load_world("public_parking")
    task = ParkingTask("right", aisle_goal(world), method)
    return build_park_mission(rasterize_world(world, 0.05), load_profile("hunter2"), task,
                              world.start_pose, "odometry", 0)


def _obs(scans: tuple[LaserScan, ...] = ()) -> Observation:
    return Observation(0, Odometry(0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), scans)


def test_monitor_sees_the_scan_plus_the_detector_hits_in_base_link() -> None:
    mission = _park_mission()
    mem = _Memory(np.array([[2.0, 0.0], [2.5, 1.0], [9.0, 9.0]]))  # the last is far away
    monitor = _Monitor()
    mission.detector = mem           # type: ignore[assignment]
    mission.monitor = monitor        # type: ignore[assignment]
    mission.parts.laser_mount = np.array([0.5, 0.0, 0.0])
    mission.det_pose = np.array([2.0, 1.0, math.pi / 2])   # the manoeuvre's own frame
    scan = LaserScan(0, 0.0, 0.0, 1.0, 0.0, 0.025, 0.05, 30.0,
                     np.array([1.0], dtype=np.float32))
    cmd = SteerCommand(0.3, 0.1)
    assert mission._monitored(cmd, _obs((scan,))) is cmd
    pts = monitor.seen[-1]
    # The beam: 1 m straight ahead of a laser 0.5 m ahead of base_link.
    np.testing.assert_allclose(pts[0], [1.5, 0.0], atol=1e-6)
    # Remembered hits: 1 m behind the robot (it faces +y) and 0.5 m to its right.
    np.testing.assert_allclose(pts[1:], [[-1.0, 0.0], [0.0, -0.5]], atol=1e-9)
    assert mem.asked == [(2.0, 1.0, ParkMissionOptions().memory_radius_m)]
    assert ParkMissionOptions().memory_radius_m == 2.5
    # No scan this tick: the memory alone.
    mission._monitored(cmd, _obs())
    assert monitor.seen[-1].shape == (2, 2)
    assert mission.monitor_stops == 0


def test_monitor_stop_holds_the_steering_and_counts() -> None:
    mission = _park_mission()
    mission.detector = _Memory(np.zeros((0, 2)))   # type: ignore[assignment]
    monitor = _Monitor(action="stop")
    mission.monitor = monitor                        # type: ignore[assignment]
    out = mission._monitored(SteerCommand(-0.2, 0.35), _obs())
    assert out == SteerCommand(0.0, 0.35) and mission.monitor_stops == 1
    assert mission._monitored(Twist(0.3, 0.1), _obs()) == SteerCommand(0.0, 0.0)
    assert mission.monitor_stops == 2
    # Standing still is never filtered.
    calls = len(monitor.seen)
    still = SteerCommand(0.0, 0.2)
    assert mission._monitored(still, _obs()) is still and len(monitor.seen) == calls


def test_the_real_monitor_stops_for_a_remembered_hit_behind_the_robot() -> None:
    # Reversing towards a wall the laser cannot see any more (the detector's memory).
    mission = _park_mission()
    assert mission.monitor is not None
    fp = load_profile("hunter2").footprint
    mission.det_pose = np.zeros(3)
    # 1 cm behind the rear bumper: within the tight monitor's 2 cm stop margin.
    mission.detector = _Memory(np.array([[-fp.rear_m - 0.01, 0.0]]))  # type: ignore[assignment]
    out = mission._monitored(SteerCommand(-0.3, 0.0), _obs())
    assert out == SteerCommand(0.0, 0.0) and mission.monitor_stops == 1
    # Driving away from it passes.
    cmd = SteerCommand(0.3, 0.0)
    assert mission._monitored(cmd, _obs()) is cmd


def test_the_thesis_method_has_no_monitor() -> None:
    mission = _park_mission("scripted")
    assert mission.monitor is None
    cmd = SteerCommand(-0.5, 0.4)
    assert mission._monitored(cmd, _obs()) is cmd


def test_search_reports_the_first_corridor_slot_before_passing_it() -> None:
    # etsi_corridor, right, seed 0: a lone range-noise hit off the wall used to split
    # right_0, so the robot drove past it and parked in right_1 (one missed slot).
    req = ParkingRequest(load_world("etsi_corridor"), load_profile("hunter2"), "right",
                         seed=0, max_time_s=5.0)
    r = run_parking(req)
    assert r["detected"] and r["slot"] == "right_0"
    assert r["missed_slots"] == 0 and r["false_slots"] == 0
    assert 2.9 < r["detected_length_m"] < 3.1 and 0.95 < r["detected_depth_m"] < 1.15
    assert r["parkable_free_slots"][0] == "right_0"
    # Stopped by the time limit mid-manoeuvre: the mission had not finished (aborted).
    assert r["end_reason"].startswith("timeout") and r["mission_status"] == "active"
    assert r["outcome"] == "aborted" and not r["success"] and not r["completed"]
    assert 0.0 < r["min_clearance_m"] <= r["final_clearance_m"]
    assert r["min_agent_distance_m"] == math.inf   # no pedestrians in the corridor


def _mission_stand_in(reported: list[DetectedSlot], chosen: DetectedSlot | None,
                      slot: Any = None) -> Any:
    return SimpleNamespace(reported=[(r, np.zeros(3)) for r in reported], chosen=chosen,
                           task=SimpleNamespace(slot=slot))


def _search_past_right_1() -> tuple[Any, dict[str, Any], NDArray[np.float64], DetectedSlot]:
    """public_parking, a search that starts 1.1 m past right_1's centre (right_0 and right_1
    lie behind it) and chose right_3: (world, slots by name, origin, the choice)."""
    world = load_world("public_parking")
    slots = {s.name: s for s in world.slots}
    origin = np.array([slots["right_1"].pose.x + 1.1, slots["right_1"].pose.y + 2.0, 0.0])
    chosen = DetectedSlot(Pose2D.from_array(compose(inverse(origin),
                                                    slots["right_3"].pose.as_array())),
                          2.1, 1.0, "right", 0)
    return world, slots, origin, chosen


def test_missed_counts_free_slots_from_the_start_to_the_chosen_one() -> None:
    world, slots, origin, chosen = _search_past_right_1()
    parkable = parkable_slots(world, "right", origin, 2.0)
    assert [s.name for s in parkable] == ["right_2", "right_3", "right_4", "right_5"]
    assert _detection_quality(world, origin, parkable,
                              _mission_stand_in([chosen], chosen)) == (1, 0)  # right_2
    assert _detection_quality(world, origin, parkable,
                              _mission_stand_in([], None)) == (4, 0)  # right_2 .. right_5
    # A known slot: no search to judge.
    assert _detection_quality(world, origin, parkable,
                              _mission_stand_in([], chosen, slot=(0, 0, 0, 2, 1))) == (0, 0)
    # A report where no free slot is (2 m out in the aisle) is a false slot.
    aisle = slots["right_4"].pose.as_array() + np.array([0.0, 2.0, 0.0])
    wrong = DetectedSlot(Pose2D.from_array(compose(inverse(origin), aisle)), 2.1, 1.0,
                         "right", 0)
    assert _detection_quality(world, origin, parkable,
                              _mission_stand_in([wrong, chosen], chosen))[1] == 1


@pytest.mark.parametrize("min_length_m", [2.0, 99.0])
def test_parkable_slots_are_free_long_enough_and_ahead(min_length_m: float) -> None:
    world = load_world("public_parking")
    s = world.start_pose
    parkable = parkable_slots(world, "right", s.as_array(), min_length_m)
    right = {x.name for row in world.parking_rows if row.side == "right" for x in row.slots}
    assert all(p.free and p.name in right for p in parkable)
    assert bool(parkable) is (min_length_m < 10.0)


def test_a_full_car_park_is_none_found_ok_and_the_robot_stays_out_of_the_slots() -> None:
    world = load_world("public_parking", occupied_left=tuple(range(6)),
                       occupied_right=tuple(range(6)))
    r = run_parking(ParkingRequest(world, load_profile("hunter2"), "right", seed=0))
    assert r["outcome"] == "none_found_ok" and r["success"]
    assert r["mission_status"] == "none_found" and r["reported_slots"] == 0
    assert r["parkable_free_slots"] == [] and r["false_slots"] == 0
    # No motion into a slot: the footprint never came near the parked cars.
    assert r["min_clearance_m"] > 0.5


def test_slots_beyond_an_unparkable_chosen_slot_are_not_missed() -> None:
    # The robot chose right_3, which is not parkable (left out of the list, as a slot with a
    # box in it is): right_4 and right_5 beyond it were never passed, right_2 before it was.
    world, _, origin, chosen = _search_past_right_1()
    parkable = [s for s in parkable_slots(world, "right", origin, 2.0) if s.name != "right_3"]
    assert _detection_quality(world, origin, parkable,
                              _mission_stand_in([chosen], chosen)) == (1, 0)  # right_2 only
