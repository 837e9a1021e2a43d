"""SegmentTracker in closed loop with the exact bicycle and the Hunter's steering actuator."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.typing import NDArray

from ackernav.parking.moves import arc_poses
from ackernav.parking.tracker import SegmentTracker, TrackerOptions, steer_curvature
from ackernav.robot.kinematics import arc_step
from ackernav.robot.profile import load_profile

PROFILE = load_profile("hunter2")
L = PROFILE.wheelbase_m
TAU, RATE, ACCEL = 0.1, 1.0, 1.0   # steering lag (s), steering rate (rad/s), accel (m/s^2)


def _closed_loop(poses: NDArray[np.float64], direction: int, start: NDArray[np.float64],
                 pre_steer: bool = True, dt: float = 0.01, control_every: int = 5,
                 options: TrackerOptions | None = None
                 ) -> tuple[NDArray[np.float64], float, bool]:
    """(final pose after stopping, largest distance from the path, done) at 20 Hz control."""
    tr = SegmentTracker(PROFILE, options)
    tr.set_segment(poses, direction)
    pose = np.asarray(start, dtype=float)
    steer = tr.initial_steer() if pre_steer else 0.0
    v = 0.0
    worst = 0.0
    cmd = tr.command(pose, v)
    for k in range(4000):
        if tr.done:
            break
        if k % control_every == 0:
            cmd = tr.command(pose, v)
        # First-order steering lag, rate limited; acceleration limited speed.
        steer += float(np.clip((cmd.steer_rad - steer) / TAU, -RATE, RATE)) * dt
        v += float(np.clip(cmd.v_mps - v, -ACCEL * dt, ACCEL * dt))
        pose = arc_step(pose, v, steer, dt, L)
        worst = max(worst, float(np.min(np.hypot(*(poses[:, :2] - pose[:2]).T))))
    done = tr.done
    while abs(v) > 1e-9:  # brake to a stop at the acceleration limit
        v -= math.copysign(min(abs(v), ACCEL * dt), v)
        pose = arc_step(pose, v, steer, dt, L)
    return pose, worst, done


REVERSE_ARC = arc_poses(np.zeros(3), -1, 1.0 / 1.5, 150, 0.01)  # 1.5 m of a 1.5 m radius


@pytest.mark.parametrize("offset", [[0.0, 0.0, 0.0], [0.0, 0.03, 0.02], [0.02, -0.02, -0.03]])
def test_follows_a_reverse_arc_to_its_end(offset: list[float]) -> None:
    pose, worst, done = _closed_loop(REVERSE_ARC, -1, np.array(offset))
    assert done
    end = REVERSE_ARC[-1]
    assert math.hypot(pose[0] - end[0], pose[1] - end[1]) < 0.02
    assert abs(math.remainder(pose[2] - end[2], 2 * math.pi)) < math.radians(1.5)
    assert worst < 0.04


def test_follows_a_reverse_arc_without_pre_steering() -> None:
    pose, _, done = _closed_loop(REVERSE_ARC, -1, np.zeros(3), pre_steer=False)
    assert done
    end = REVERSE_ARC[-1]
    assert math.hypot(pose[0] - end[0], pose[1] - end[1]) < 0.02


def test_follows_a_forward_s_curve() -> None:
    a = arc_poses(np.zeros(3), 1, 0.6, 100, 0.01)
    b = arc_poses(a[-1], 1, -0.6, 100, 0.01)
    path = np.vstack([a, b[1:]])
    # At the parking speed a steering step needs the steering-rate cap.
    pose, worst, done = _closed_loop(path, 1, np.array([0.0, 0.02, 0.0]),
                                     options=TrackerOptions(steer_rate_cap=True))
    assert done
    assert math.hypot(*(pose[:2] - path[-1, :2])) < 0.02
    assert worst < 0.04


def test_steer_curvature_of_arcs() -> None:
    fwd = arc_poses(np.zeros(3), 1, 0.5, 50, 0.02)
    np.testing.assert_allclose(steer_curvature(fwd, 1), 0.5, rtol=1e-5)  # chords
    rev = arc_poses(np.zeros(3), -1, -0.4, 50, 0.02)
    np.testing.assert_allclose(steer_curvature(rev, -1), -0.4, rtol=1e-5)
    assert steer_curvature(np.zeros((1, 3)), 1).tolist() == [0.0]


def test_initial_steer_speed_profile_and_stop() -> None:
    tr = SegmentTracker(PROFILE)
    tr.set_segment(REVERSE_ARC, -1)
    assert tr.initial_steer() == pytest.approx(math.atan(L / 1.5), rel=1e-5)
    assert tr.length_m == pytest.approx(1.5, abs=1e-4)
    o = tr.options
    cmd = tr.command(np.zeros(3), 0.0)
    assert cmd.v_mps == pytest.approx(-o.speed_mps)
    # Near the end the speed follows sqrt(2 a d), floored at min_speed.
    near = REVERSE_ARC[140]
    tr._index = 135
    cmd = tr.command(near, -0.1)
    remaining = 1.5 - 1.4
    assert abs(cmd.v_mps) == pytest.approx(max(o.min_speed_mps,
                                               math.sqrt(2 * o.decel_mps2 * remaining)), rel=1e-3)
    assert cmd.v_mps < 0
    assert tr.remaining_m(near) == pytest.approx(remaining, abs=1e-6)
    cmd = tr.command(REVERSE_ARC[-1], 0.0)
    assert tr.done
    assert cmd.v_mps == 0.0
    # Steering is clamped to the profile's limit.
    sharp = arc_poses(np.zeros(3), 1, 3.0, 50, 0.01)
    tr.set_segment(sharp, 1)
    assert tr.initial_steer() == pytest.approx(PROFILE.effective_max_central_steer_rad)


def test_driven_back_retraces_what_was_driven() -> None:
    tr = SegmentTracker(PROFILE)
    tr.set_segment(REVERSE_ARC, -1)
    here = REVERSE_ARC[100]
    tr._index = 95
    back = tr.driven_back(here, 0.3)
    assert back is not None
    np.testing.assert_allclose(back[0], here)
    np.testing.assert_allclose(back[-1], REVERSE_ARC[70], atol=1e-9)   # 0.3 m back, 1 cm steps
    tr.set_segment(REVERSE_ARC, -1)
    assert tr.driven_back(REVERSE_ARC[0], 0.3) is None                  # nothing driven yet
