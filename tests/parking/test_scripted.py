"""The thesis's parking script on synthetic odometry: its phases, their commands and the
conditions that end them, with the geometry taken from the robot profile."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
import pytest
from numpy.typing import NDArray

from ackernav.geometry.se2 import Pose2D, wrap_angle
from ackernav.parking.detection import DetectedSlot, Side
from ackernav.parking.scripted import PHASES, ScriptedManoeuvre, ScriptedOptions
from ackernav.robot.interface import LaserScan, Odometry, Twist
from ackernav.robot.kinematics import arc_step
from ackernav.robot.profile import RobotProfile, load_profile

HUNTER = load_profile("hunter2")
THESIS = load_profile("hunter2_thesis")
DT = 0.05
N_BEAMS = 1081
HALF = 2.356194
INC = 2 * HALF / (N_BEAMS - 1)
# The synthetic row (odometry frame = slot frame): the detected slot's centre at the origin,
# 1.0 m of gap reported (so it began at x = -0.5), 1.0 m deep (front line 0.5 m from the
# centre towards the aisle, kerb 0.5 m the other way); its far edge at x = 1.5; the robot's
# rear axle 2.0 m from the slot's centre line, heading along the row.
EDGE_X = 1.5
AISLE_Y = 2.0
DEPTH = 1.0


@dataclass
class Run:
    """Every tick of one synthetic run."""

    man: ScriptedManoeuvre
    sign: float
    phases: list[str] = field(default_factory=list)
    poses: list[NDArray[np.float64]] = field(default_factory=list)
    cmds: list[Twist] = field(default_factory=list)

    def ticks(self, phase: str) -> list[int]:
        return [i for i, p in enumerate(self.phases) if p == phase]

    def first(self, phase: str) -> int:
        return self.ticks(phase)[0]

    def local(self, i: int) -> NDArray[np.float64]:
        """Pose i mirrored so that the aisle is at +y for either side."""
        p = self.poses[i]
        return np.array([p[0], self.sign * p[1], self.sign * p[2]])


def _scan(k: int, side: Side, r: float) -> LaserScan:
    ranges = np.full(N_BEAMS, np.inf, np.float32)
    angle = -math.pi / 2 if side == "right" else math.pi / 2
    ranges[round((angle + HALF) / INC)] = r
    return LaserScan(k * 50_000_000, -HALF, HALF, INC, 0.0, 0.025, 0.02, 30.0, ranges)


def _odom(k: int, pose: NDArray[np.float64]) -> Odometry:
    return Odometry(k * 50_000_000, float(pose[0]), float(pose[1]), float(pose[2]), 0.0, 0.0,
                    0.0)


def _beam(pose: NDArray[np.float64], profile: RobotProfile, sign: float, edge: bool) -> float:
    """The side beam over the synthetic row: the kerb inside the gap, the front line (the
    slot ends) before it and from ``EDGE_X`` on; ``edge`` False keeps the gap open."""
    x, y, yaw = (float(v) for v in pose)
    lx = x + profile.laser_mount.x_m * math.cos(yaw)
    ly = sign * (y + profile.laser_mount.x_m * math.sin(yaw))
    closed = lx < -0.5 or (edge and lx >= EDGE_X)   # the gap reported from x = -0.5
    wall = ly - DEPTH / 2 if closed else ly + DEPTH / 2
    return wall / math.cos(yaw)


def _drive(profile: RobotProfile = HUNTER, side: Side = "right",
           options: ScriptedOptions | None = None, edge: bool = True, x0: float = 0.2,
           max_ticks: int = 4000) -> Run:
    sign = 1.0 if side == "right" else -1.0
    man = ScriptedManoeuvre(options, profile=profile)
    slot = DetectedSlot(Pose2D(0.0, 0.0, 0.0), 1.0, DEPTH, side, 0, detector="side_beams")
    pose = np.array([x0, sign * AISLE_Y, 0.0])
    man.start(slot, pose, 0.0)
    run = Run(man, sign)
    for k in range(max_ticks):
        scan = _scan(k, side, _beam(pose, profile, sign, edge))
        odom = _odom(k, pose)
        cmd = man.tick(k * DT, pose, odom, [scan])
        assert isinstance(cmd, Twist)
        run.phases.append(man.phase)   # the phase that gave this command
        run.poses.append(pose.copy())
        run.cmds.append(cmd)
        if man.status != "active":
            break
        if cmd.v_mps != 0.0:
            delta = math.atan(profile.wheelbase_m * cmd.omega_radps / cmd.v_mps)
            pose = arc_step(pose, cmd.v_mps, delta, DT, profile.wheelbase_m)
    return run


def _full_lock_omega(v: float, profile: RobotProfile) -> float:
    return v * math.tan(profile.effective_max_central_steer_rad) / profile.wheelbase_m


def _rear_corner_y(q: NDArray[np.float64], profile: RobotProfile) -> float:
    """The highest (aisle-most) rear corner's y in the mirrored slot frame."""
    fp = profile.footprint
    c, s = math.cos(q[2]), math.sin(q[2])
    return max(float(q[1]) - s * fp.rear_m + c * cy for cy in (fp.width_m / 2, -fp.width_m / 2))


def test_defaults_are_the_thesis_commands() -> None:
    o = ScriptedOptions()
    assert (o.turn_out_v_mps, o.turn_out_omega_radps) == (0.1, 0.45)
    assert o.back_in_v_mps == -0.3
    assert (o.counter_v_mps, o.counter_omega_radps) == (-0.2, -0.3)
    assert (o.align_forward_v_mps, o.align_reverse_v_mps, o.align_omega_radps) == (
        0.2, -0.2, -0.3)
    # The far edge is found with the detector's own thresholds.
    assert (o.edge.min_depth_m, o.edge.max_range_m, o.edge.max_depth_jump_m) == (
        0.745, 4.0, 2.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        o.nearly_aligned_deg = 1.0  # type: ignore[misc]


def test_without_a_profile_the_script_uses_the_hunter() -> None:
    assert ScriptedManoeuvre().profile.name == "hunter2"
    assert ScriptedManoeuvre(profile=THESIS).profile is THESIS


def test_phases_run_in_the_thesis_order_with_four_gear_changes() -> None:
    run = _drive()
    order = [p for i, p in enumerate(run.phases) if i == 0 or run.phases[i - 1] != p]
    assert order == [*PHASES, "done"]
    assert run.man.status == "done" and run.man.reason == "script finished"
    assert run.man.gear_changes == 4
    assert run.cmds[-1] == Twist(0.0, 0.0)


def test_approach_drives_straight_until_the_rear_axle_reaches_the_far_edge() -> None:
    run = _drive()
    o = ScriptedOptions()
    for i in run.ticks("approach"):
        assert run.cmds[i] == Twist(o.approach_v_mps, 0.0)
    # The edge is where the laser stood at the first shallow reading: within one tick of
    # travel of the true edge (the detector's 3 confirming cycles do not move it).
    step = o.approach_v_mps * DT
    assert run.man.far_edge_x_m is not None
    assert EDGE_X <= run.man.far_edge_x_m <= EDGE_X + step + 1e-9
    # The script turns with the rear axle abreast of the edge, not where the slot was
    # reported (x0 = 0.2 m).
    i = run.first("turn_out")
    assert run.man.far_edge_x_m <= run.poses[i][0] <= run.man.far_edge_x_m + step + 1e-9
    assert run.poses[i - 1][0] < run.man.far_edge_x_m


def test_a_slot_handed_over_before_the_gap_still_finds_its_far_edge() -> None:
    # A known slot (the mission's --slot) may be handed over with the laser short of the
    # gap: the row's front line there is not the far edge.
    run = _drive(x0=-1.6)
    assert run.man.far_edge_x_m == pytest.approx(EDGE_X, abs=0.006)
    assert run.poses[run.first("turn_out")][0] == pytest.approx(EDGE_X, abs=0.011)


def test_turn_out_is_full_lock_away_until_the_axis_points_at_the_slot_centre() -> None:
    run = _drive()
    w = _full_lock_omega(0.1, HUNTER)
    for i in run.ticks("turn_out"):
        assert run.cmds[i].v_mps == pytest.approx(0.1)
        assert run.cmds[i].omega_radps == pytest.approx(w)   # away from a right slot: +
    end = run.first("back_in")
    assert run.man.far_edge_x_m is not None
    target = ((-0.5 + run.man.far_edge_x_m) / 2, 0.0)        # mid-gap, half the depth

    def miss(q: NDArray[np.float64]) -> float:
        bearing = math.atan2(target[1] - q[1], target[0] - q[0])
        return float(wrap_angle(q[2] - math.pi - bearing))

    assert miss(run.local(end)) >= 0.0 > miss(run.local(end - 1))
    # A turn of about 50 deg from this aisle offset, not a fixed 40 deg.
    assert math.degrees(run.local(end)[2]) == pytest.approx(51.0, abs=2.0)


def test_back_in_is_straight_until_both_rear_corners_are_behind_the_front_line() -> None:
    run = _drive()
    for i in run.ticks("back_in"):
        assert run.cmds[i] == Twist(-0.3, 0.0)
    end = run.first("counter_steer")
    assert _rear_corner_y(run.local(end), HUNTER) <= DEPTH / 2
    assert _rear_corner_y(run.local(end - 1), HUNTER) > DEPTH / 2


def test_counter_steer_reverses_at_full_lock_until_nearly_aligned() -> None:
    run = _drive()
    w = _full_lock_omega(-0.2, HUNTER)
    for i in run.ticks("counter_steer"):
        assert run.cmds[i].v_mps == pytest.approx(-0.2)
        assert run.cmds[i].omega_radps == pytest.approx(w) and w < 0.0   # clockwise
    end = run.first("align_1")
    tol = math.radians(ScriptedOptions().nearly_aligned_deg)
    assert run.local(end)[2] <= tol < run.local(end - 1)[2]


def test_alignment_moves_share_the_rest_of_the_heading_and_end_on_the_row() -> None:
    run = _drive()
    residual = run.local(run.first("align_1"))[2]
    assert residual > 0.0
    for name, v in (("align_1", 0.2), ("align_2", -0.2), ("align_3", 0.2)):
        for i in run.ticks(name):
            assert run.cmds[i].v_mps == pytest.approx(v)
            assert run.cmds[i].omega_radps == pytest.approx(_full_lock_omega(
                v, HUNTER) if v < 0 else -_full_lock_omega(v, HUNTER))
    per_tick = _full_lock_omega(0.2, HUNTER) * DT
    for k, name in enumerate(("align_2", "align_3", "done"), start=1):
        heading = run.local(run.first(name))[2]
        assert residual * (3 - k) / 3 - per_tick <= heading <= residual * (3 - k) / 3
    assert abs(run.local(len(run.poses) - 1)[2]) <= per_tick


def test_geometry_comes_from_the_profile() -> None:
    hunter, thesis = _drive(HUNTER), _drive(THESIS)
    # Full lock of each profile: the thesis's model turns wider (0.76 m wheelbase).
    i_h, i_t = hunter.first("turn_out"), thesis.first("turn_out")
    assert hunter.cmds[i_h].omega_radps == pytest.approx(_full_lock_omega(0.1, HUNTER))
    assert thesis.cmds[i_t].omega_radps == pytest.approx(_full_lock_omega(0.1, THESIS))
    assert thesis.cmds[i_t].omega_radps < hunter.cmds[i_h].omega_radps
    # The rear corners that end the straight reverse use each profile's overhang.
    e_h, e_t = hunter.first("counter_steer"), thesis.first("counter_steer")
    assert _rear_corner_y(thesis.local(e_t), THESIS) <= DEPTH / 2
    assert _rear_corner_y(thesis.local(e_t - 1), THESIS) > DEPTH / 2
    assert hunter.local(e_h)[1] != pytest.approx(thesis.local(e_t)[1], abs=0.02)
    # With a longer rear overhang the corners cross the front line sooner.
    long_rear = dataclasses.replace(HUNTER, rear_overhang_m=0.4, front_overhang_m=0.0,
                                    length_m=HUNTER.wheelbase_m + 0.4)
    deep = _drive(long_rear)
    assert len(deep.ticks("back_in")) < len(hunter.ticks("back_in"))
    # The beam's position is the profile's laser mount: the edge is found where it is.
    moved = dataclasses.replace(HUNTER, laser_mount=dataclasses.replace(HUNTER.laser_mount,
                                                                        x_m=0.2))
    other = _drive(moved)
    assert other.man.far_edge_x_m == pytest.approx(EDGE_X, abs=0.006)
    assert other.poses[other.first("turn_out")][0] == pytest.approx(EDGE_X, abs=0.011)


def test_left_side_mirrors_every_angular_sign() -> None:
    right, left = _drive(side="right"), _drive(side="left")
    assert left.phases == right.phases
    for a, b in zip(right.cmds, left.cmds, strict=True):
        assert b.v_mps == pytest.approx(a.v_mps)
        assert b.omega_radps == pytest.approx(-a.omega_radps)
    for p, q in zip(right.poses, left.poses, strict=True):
        assert q == pytest.approx(np.array([p[0], -p[1], -p[2]]), abs=1e-9)


def test_no_far_edge_aborts_after_the_longest_approach() -> None:
    o = ScriptedOptions()
    run = _drive(edge=False)
    assert run.man.status == "aborted" and "far edge" in run.man.reason
    travelled = run.poses[-1][0] - run.poses[0][0]
    assert o.approach_max_m < travelled <= o.approach_max_m + 2 * o.approach_v_mps * DT
    assert run.cmds[-1] == Twist(0.0, 0.0)


def test_a_phase_that_never_ends_moves_on_after_its_timeout() -> None:
    o = ScriptedOptions()
    man = ScriptedManoeuvre(o, profile=HUNTER)
    slot = DetectedSlot(Pose2D(0.0, 0.0, 0.0), 1.0, DEPTH, "right", 0)
    pose = np.array([0.2, AISLE_Y, 0.0])
    man.start(slot, pose, 0.0)
    odom = _odom(0, pose)
    scan = _scan(0, "right", _beam(pose, HUNTER, 1.0, edge=False))
    man.tick(o.phase_timeout_s, pose, odom, [scan])   # stands still: never moved
    assert man.phase == "approach"
    man.tick(o.phase_timeout_s + DT, pose, odom, [scan])
    assert man.phase == "turn_out" and man.status == "active"
