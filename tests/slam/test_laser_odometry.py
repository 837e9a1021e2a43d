"""Laser odometry against ground truth in the simulator with realistic noise."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ackernav.geometry.se2 import compose, inverse, relative
from ackernav.robot.interface import SteerCommand
from ackernav.robot.profile import load_profile
from ackernav.sim import SimOptions, Simulator
from ackernav.slam.laser_odometry import LaserOdometry
from ackernav.world import load_world

PROFILE = load_profile("hunter2")
MOUNT = np.array([PROFILE.laser_mount.x_m, PROFILE.laser_mount.y_m,
                  PROFILE.laser_mount.yaw_rad])


@pytest.mark.parametrize("seed", [0, 3])
def test_laser_odometry_beats_wheel_odometry_over_6_m(seed: int) -> None:
    sim = Simulator(load_world("public_parking"), PROFILE, SimOptions(noise="default"))
    obs, info = sim.reset(seed)
    to_odom = inverse(sim.odom_origin.as_array())
    lo = LaserOdometry(MOUNT)
    truth = compose(to_odom, info.true_pose.as_array())
    pose = lo.predict(obs.odom.pose)
    for _ in range(400):
        scans = [s for s in obs.scans if abs(s.stamp_ns - obs.stamp_ns) < 2_000_000]
        pose = lo.update(scans[-1], obs.odom.pose) if scans else lo.predict(obs.odom.pose)
        truth = compose(to_odom, info.true_pose.as_array())
        if truth[0] >= 6.0:
            break
        obs, info = sim.step(SteerCommand(0.5, 0.0), 0.05)
    assert truth[0] >= 6.0
    lo_err = math.hypot(pose[0] - truth[0], pose[1] - truth[1])
    wheel = obs.odom.pose
    wheel_err = math.hypot(wheel[0] - truth[0], wheel[1] - truth[1])
    assert lo_err < 0.05
    assert abs(math.remainder(pose[2] - truth[2], 2 * math.pi)) < math.radians(1.0)
    assert wheel_err > 0.10
    assert wheel_err > 3.0 * lo_err
    assert lo.matches >= 100
    assert lo.rejected == 0
    # A keyframe about every 0.3 m of travel.
    assert 18 <= len(lo._keyframes) <= 23


def test_predict_follows_the_odometry_increments() -> None:
    lo = LaserOdometry(MOUNT)
    a = np.array([1.0, 2.0, 0.3])
    assert lo.predict(a) == pytest.approx(a)
    lo.pose = np.array([0.0, 0.0, 0.0])  # a correction moved the estimate
    b = compose(a, np.array([0.5, 0.1, 0.2]))
    out = lo.predict(b)
    np.testing.assert_allclose(out, [0.5, 0.1, 0.2], atol=1e-12)
    np.testing.assert_allclose(relative(a, b), out, atol=1e-12)


@pytest.mark.parametrize("max_keyframes", [200, 5])
def test_incremental_grid_equals_a_full_splat_on_its_lattice(max_keyframes: int) -> None:
    from ackernav.slam import _kernels as kern
    from ackernav.slam.laser_odometry import LaserOdometryOptions

    sim = Simulator(load_world("public_parking"), PROFILE, SimOptions(noise="default"))
    obs, _ = sim.reset(1)
    lo = LaserOdometry(MOUNT, LaserOdometryOptions(max_keyframes=max_keyframes, grow_m=1.0))
    for k in range(160):
        if obs.scans:
            lo.update(obs.scans[-1], obs.odom.pose)
        obs, _ = sim.step(SteerCommand(0.5, 0.15 * math.sin(k / 20)), 0.05)
    g = lo._grid
    assert g is not None
    mo = lo.matcher.options
    fine = np.zeros_like(g.fine)
    radius = max(1, math.ceil(3.0 * mo.smear_deviation_m / mo.resolution_m))
    kern.splat_likelihood(fine, np.vstack(lo._points), g.origin_x_m, g.origin_y_m,
                          g.resolution_m, mo.smear_deviation_m, radius)
    np.testing.assert_array_equal(g.fine, fine)
    np.testing.assert_array_equal(g.coarse, kern.max_pool(fine, g.block))
    # Every map point lies inside the grid with the search margin around it.
    pts = np.vstack(lo._points)
    margin = 3 * mo.smear_deviation_m + mo.search_window_m
    assert pts[:, 0].min() - margin >= g.origin_x_m
    assert pts[:, 1].min() - margin >= g.origin_y_m
    assert pts[:, 0].max() + margin <= g.origin_x_m + g.fine.shape[1] * g.resolution_m
    assert pts[:, 1].max() + margin <= g.origin_y_m + g.fine.shape[0] * g.resolution_m
