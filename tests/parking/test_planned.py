"""End-to-end parallel parking in the simulator: detect with ScanGaps, park with
PlannedManoeuvre, classify from ground truth."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from numpy.typing import NDArray

from ackernav.evaluation.outcome import ContactRecord, ParkingOutcome, classify
from ackernav.geometry.se2 import Pose2D, compose
from ackernav.parking.detection import DetectedSlot, Side
from ackernav.parking.planned import PlannedManoeuvre
from ackernav.parking.scan_gaps import ScanGapsDetector
from ackernav.robot.interface import LaserScan, Odometry, SteerCommand, Twist
from ackernav.robot.profile import load_profile
from ackernav.sim import SimOptions, Simulator
from ackernav.slam.laser_odometry import LaserOdometry
from ackernav.world import load_world

PROFILE = load_profile("hunter2")
DT = 0.05


@dataclass
class Trial:
    """The result of one search-and-park run."""

    found: DetectedSlot | None
    manoeuvre: PlannedManoeuvre
    outcome: ParkingOutcome
    final_estimate: NDArray[np.float64]
    sim_s: float


def _park(pose_source: str, scenario: str = "public_parking", max_s: float = 120.0) -> Trial:
    world = load_world(scenario)
    sim = Simulator(world, PROFILE, SimOptions(noise="none"))
    obs, info = sim.reset(0)
    m = PROFILE.laser_mount
    lo = LaserOdometry(np.array([m.x_m, m.y_m, m.yaw_rad]))
    det = ScanGapsDetector(sides=("right",))

    def estimate(slot: DetectedSlot) -> DetectedSlot | None:
        near = [s for s in det.estimate() if s.side == slot.side]
        if not near:
            return None
        return min(near, key=lambda s: math.hypot(s.pose.x - slot.pose.x, s.pose.y - slot.pose.y))

    man = PlannedManoeuvre(PROFILE, estimator=estimate)
    found: DetectedSlot | None = None
    contacts: list[ContactRecord] = []
    t = 0.0
    pose = obs.odom.pose
    while t < max_s:
        # Only the scans taken at the end of the step, where the pose is known.
        scans = [s for s in obs.scans if abs(s.stamp_ns - obs.stamp_ns) < 2_000_000]
        if pose_source == "laser_odometry":
            pose = lo.update(scans[-1], obs.odom.pose) if scans else lo.predict(obs.odom.pose)
        else:
            pose = obs.odom.pose
        for scan in scans:
            new = det.update(scan, pose)
            if new and found is None:
                found = new[0]
                man.start(found, pose, t)
        if found is None:
            # Drive straight along the aisle at 0.5 m/s, holding the starting lane.
            steer = float(np.clip(-1.0 * pose[1] - 1.5 * pose[2], -0.4, 0.4))
            cmd: Twist | SteerCommand = SteerCommand(0.5, steer)
        else:
            cmd = man.tick(t, pose, obs.odom, obs.scans)
            if man.status != "active":
                break
        obs, info = sim.step(cmd, DT)
        t += DT
        contacts += [ContactRecord(c.obstacle, c.kind) for c in info.contacts]
    slot = None
    if found is not None:
        in_world = compose(sim.odom_origin.as_array(), found.pose.as_array())
        slot = min(world.slots, key=lambda s: math.hypot(s.pose.x - in_world[0],
                                                         s.pose.y - in_world[1]))
    out = classify(world, PROFILE.footprint, info.true_pose, contacts, found is not None, slot)
    return Trial(found, man, out, pose, t)


@pytest.fixture(scope="module")
def odometry_trial() -> Trial:
    return _park("odometry")


def test_parks_correctly_in_the_first_free_slot(odometry_trial: Trial) -> None:
    trial = odometry_trial
    assert trial.found is not None
    assert trial.manoeuvre.status == "done"
    assert trial.manoeuvre.reason == "parked"
    out = trial.outcome
    assert out.slot == "right_0"
    assert out.outcome == "correct"
    assert out.contact_side is None
    assert abs(out.lateral_offset_m) < 0.05
    assert abs(out.longitudinal_offset_m) < 0.10
    assert abs(out.heading_error_deg) < 3.0
    assert out.min_clearance_m > 0.03
    # Within the gear budget, and the manoeuvre's own error estimate is within its bounds.
    assert 1 <= trial.manoeuvre.gear_changes <= trial.manoeuvre.options.max_gear_changes
    lon, lat, head = trial.manoeuvre.error(trial.final_estimate)
    o = trial.manoeuvre.options
    assert abs(lon) <= o.done_longitudinal_m
    assert abs(lat) <= o.done_lateral_m
    assert abs(head) <= o.done_heading_deg
    assert trial.sim_s < 90.0


def test_parks_correctly_with_laser_odometry() -> None:
    trial = _park("laser_odometry")
    assert trial.manoeuvre.status == "done"
    assert trial.manoeuvre.reason == "parked"
    assert trial.outcome.outcome == "correct"
    assert abs(trial.outcome.lateral_offset_m) < 0.05


def test_start_aborts_when_no_manoeuvre_fits() -> None:
    man = PlannedManoeuvre(PROFILE)
    slot = DetectedSlot(Pose2D(3.0, -2.0, 0.0), 0.9, 1.0, "right", 0)
    man.start(slot, np.zeros(3), 0.0)
    assert man.status == "aborted"
    assert "0.90 m x 1.00 m" in man.reason
    odom = Odometry(0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert man.tick(0.05, np.zeros(3), odom, ()) == SteerCommand(0.0, 0.0)


def test_canonical_frame_round_trip_and_mirroring() -> None:
    man = PlannedManoeuvre(PROFILE)
    poses = np.array([[1.0, -0.5, 0.1], [3.2, 0.4, -0.3]])
    cases: tuple[tuple[Side, float], ...] = (("right", 0.2), ("left", math.pi - 0.1))
    for side, yaw in cases:
        slot = DetectedSlot(Pose2D(4.0, 2.0 if side == "left" else -2.0, yaw), 2.1, 1.0, side, 0)
        man._set_slot(slot)
        canon = man.to_canonical(poses)
        np.testing.assert_allclose(man.from_canonical(canon), poses, atol=1e-12)
        # The target base_link pose is the origin: the footprint centre on the slot centre.
        c = PROFILE.footprint.center_offset_m
        target = np.array([4.0 - c * math.cos(yaw), slot.pose.y - c * math.sin(yaw), yaw])
        np.testing.assert_allclose(man.to_canonical(target), 0.0, atol=1e-12)
        # +y of the canonical frame points to the aisle: away from the slot's kerb side.
        towards_aisle = target + np.array([-math.sin(yaw), math.cos(yaw), 0.0]) * (
            1.0 if side == "right" else -1.0) * 0.1
        assert man.to_canonical(towards_aisle)[1] == pytest.approx(0.1)


def test_parks_in_the_second_slot_when_the_first_is_occupied() -> None:
    trial = _park("odometry", "public_parking_first_occupied")
    assert trial.found is not None
    assert trial.manoeuvre.reason == "parked"
    assert trial.outcome.slot == "right_1"
    assert trial.outcome.outcome == "correct"
    assert abs(trial.outcome.lateral_offset_m) < 0.05


def test_gear_changes_count_direction_switches_not_moves() -> None:
    from ackernav.parking.moves import Move
    from ackernav.parking.planned import _gear_changes

    def mv(d: int) -> Move:
        return Move(d, np.zeros((2, 3)), (0.0,))

    # Two reverse lane-change arcs, then a shuffle: the approach drove forward.
    moves = [mv(-1), mv(-1), mv(-1), mv(1), mv(-1), mv(1), mv(-1)]
    assert _gear_changes(moves, 1) == 5
    assert _gear_changes(moves, -1) == 4
    assert _gear_changes([], 1) == 0


@pytest.mark.parametrize("length", [1.4, 1.45, 1.5])
def test_short_slot_plans_within_the_gear_budget(length: float) -> None:
    # More moves than gear changes: same-direction moves (stop and re-steer) are free.
    man = PlannedManoeuvre(PROFILE)
    slot = DetectedSlot(Pose2D(4.0, -2.0, 0.0), length, 1.0, "right", 0)
    man.start(slot, np.array([0.0, -0.6, 0.0]), 0.0)
    assert man.status == "active", man.reason
    assert len(man.plan) >= 6
    from ackernav.parking.planned import _gear_changes

    assert _gear_changes(man.plan, 1) <= man.options.max_gear_changes


def _scan_of(points_world: NDArray[np.float64], pose: NDArray[np.float64]) -> LaserScan:
    """A 0.1 deg scan from base_link ``pose`` whose beams end at ``points_world``."""
    m = PROFILE.laser_mount
    laser = compose(pose, np.array([m.x_m, m.y_m, m.yaw_rad]))
    c, s = math.cos(laser[2]), math.sin(laser[2])
    d = points_world - laser[:2]
    local = np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1)
    n = 3600
    inc = 2 * math.pi / n
    ranges = np.full(n, np.inf, dtype=np.float32)
    idx = np.round((np.arctan2(local[:, 1], local[:, 0]) + math.pi) / inc).astype(int) % n
    ranges[idx] = np.hypot(local[:, 0], local[:, 1])
    return LaserScan(0, -math.pi, math.pi - inc, inc, 0.0, 0.025, 0.05, 30.0, ranges)


STILL = Odometry(0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
#: The given slot (placed from drifting odometry), and where the kerb really is: 12 cm
#: inside the given slot's box.
GIVEN = DetectedSlot(Pose2D(4.0, -2.0, 0.0), 2.1, 1.0, "right", 0, detector="given")
KERB = np.stack([np.linspace(3.2, 4.8, 40), np.full(40, -2.5 + 0.12)], axis=1)
BOX = np.stack([np.repeat(np.linspace(3.85, 4.15, 7), 7),
                np.tile(np.linspace(-1.85, -2.15, 7), 7)], axis=1)  # in the slot's middle


@pytest.mark.parametrize("refined", [False, True])
def test_intrusion_ignores_the_kerb_of_a_misplaced_slot_but_not_an_obstacle(
        refined: bool) -> None:
    truth = DetectedSlot(Pose2D(4.0, -2.0 + 0.12, 0.0), 2.1, 1.0, "right", 0,
                         detector="scan_gaps")
    man = PlannedManoeuvre(PROFILE, estimator=(lambda s: truth) if refined else None)
    man.start(GIVEN, np.zeros(3), 0.0)
    assert man.status == "active"
    # Unconfirmed, the check keeps clear of where the walls may be; refined, the kerb is
    # where the slot says.
    man.tick(0.0, np.zeros(3), STILL, [_scan_of(KERB, np.zeros(3))])
    assert man.status == "active", man.reason
    man.tick(0.05, np.zeros(3), STILL, [_scan_of(np.vstack([KERB, BOX]), np.zeros(3))])
    assert man.status == "aborted"
    assert man.reason == "an obstacle entered the slot"


def test_confirmed_slot_with_the_kerb_inside_its_box_aborts() -> None:
    # The old behaviour, kept for a slot the detector itself reported: its walls are where
    # it says, so points 12 cm inside them are an obstacle.
    slot = DetectedSlot(Pose2D(4.0, -2.0, 0.0), 2.1, 1.0, "right", 0, detector="scan_gaps")
    man = PlannedManoeuvre(PROFILE)
    man.start(slot, np.zeros(3), 0.0)
    man.tick(0.0, np.zeros(3), STILL, [_scan_of(KERB, np.zeros(3))])
    assert man.status == "aborted"


def test_a_held_move_is_given_up_and_replanned_then_aborted() -> None:
    # The robot never moves (a collision monitor holds it): after ``stall_s`` the move is
    # given up and the manoeuvre re-plans from where the robot stands; after
    # ``max_stalls`` it aborts, standing.
    man = PlannedManoeuvre(PROFILE)
    man.start(GIVEN, np.zeros(3), 0.0)
    o = man.options
    replans, t, moving = man.replans, 0.0, 0
    while man.status == "active" and t < 200.0:
        cmd = man.tick(t, np.zeros(3), STILL, ())
        moving += abs(cmd.v_mps) > 0.0
        t += 0.05
    assert moving > 0
    assert man.stalls >= 1
    assert man.replans > replans
    assert man.status in ("aborted", "done")
    if man.status == "aborted":
        assert man.stalls == o.max_stalls + 1
        assert "held still" in man.reason
    assert man.tick(t, np.zeros(3), STILL, ()) == SteerCommand(0.0, 0.0)


def test_the_shortest_slot_comes_from_the_gear_budget() -> None:
    from dataclasses import replace

    from ackernav.parking.planned import PlannedOptions

    base = PlannedOptions()
    lengths = [PlannedManoeuvre(PROFILE, replace(base, limit_reserve_gear_changes=r))
               .shortest_slot_m(1.0) for r in (1, 2, 3)]
    # More gear changes kept for corrections: a longer slot needed; all longer than the
    # robot and the sweep's measured limit (1.45 m parked 5/5) is within reach.
    assert PROFILE.footprint.length_m < lengths[0] < lengths[1] < lengths[2] < 1.5
    assert 1.38 < lengths[1] < 1.45


def test_a_held_move_resumes_mid_move() -> None:
    from ackernav.parking.moves import Move, arc_poses
    from ackernav.parking.planned import _resume

    a = Move(-1, arc_poses(np.zeros(3), -1, 0.5, 100, 0.01), (0.3,))
    b = Move(1, arc_poses(a.poses[-1], 1, -0.5, 50, 0.01), (-0.3,))
    queue = _resume(a.poses[40] + np.array([0.0, 0.003, 0.0]), [a, b], 0.2)
    assert len(queue) == 2 and queue[0].direction == -1 and queue[1] is b
    np.testing.assert_allclose(queue[0].poses[0], a.poses[40])
    assert _resume(a.poses[-1], [a, b], 0.2)[0] is b          # at a cusp: the next move
    assert _resume(np.array([5.0, 5.0, 0.0]), [a, b], 0.2) == []
