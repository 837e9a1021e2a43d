"""The navigator's pose pipeline: stock pass-through, scan refinement toward the map, reset."""

from __future__ import annotations

import numpy as np

from ackernav.geometry.se2 import compose, inverse
from ackernav.maps.raster import rasterize_world
from ackernav.navigation.navigation_pose import NavigationPose
from ackernav.navigation.pose_smoother import MapOdomSmoother, PoseSmootherOptions
from ackernav.navigation.scan_refiner import ScanPoseRefiner
from ackernav.robot import load_profile
from ackernav.robot.interface import Observation, Twist
from ackernav.sim import SimOptions, Simulator
from ackernav.world import load_world


def _ticks(n: int) -> tuple[Simulator, list[tuple[Observation, np.ndarray]]]:
    world = load_world("public_parking")
    sim = Simulator(world, load_profile("hunter2"), SimOptions(noise="none"))
    obs, info = sim.reset(0, world.start_pose, perturb_start=False)
    out = [(obs, info.true_pose.as_array())]
    for _ in range(n):
        obs, info = sim.step(Twist(0.4, 0.0), 0.05)
        out.append((obs, info.true_pose.as_array()))
    return sim, out


def _mount() -> np.ndarray:
    m = load_profile("hunter2").laser_mount
    return np.array([m.x_m, m.y_m, m.yaw_rad])


def test_stock_passes_the_localiser_through() -> None:
    _, ticks = _ticks(5)
    np_ = NavigationPose(None, MapOdomSmoother(PoseSmootherOptions(enabled=False)), _mount())
    m2o = np.array([0.3, -0.2, 0.05])
    for obs, _ in ticks:
        raw = compose(m2o, obs.odom.pose)
        assert np.allclose(np_.update(raw, m2o, obs, 0.05), raw, atol=1e-12)
    assert np.allclose(np_.map_to_odom, m2o)


def test_a_biased_localiser_is_pulled_onto_the_map() -> None:
    # The localiser is 0.12 m and 0.03 rad off; matching the scans to the map removes most
    # of it from the first scan on (the smoother takes its first transform as is).
    sim, ticks = _ticks(60)
    grid = rasterize_world(sim.world, 0.05)
    np_ = NavigationPose(ScanPoseRefiner(grid), MapOdomSmoother(), _mount())
    true_m2o = compose(ticks[0][1], inverse(ticks[0][0].odom.pose))
    bias = compose(np.array([0.08, 0.09, 0.03]), true_m2o)
    errs, raw_errs = [], []
    for obs, truth in ticks:
        raw = compose(bias, obs.odom.pose)
        pose = np_.update(raw, bias, obs, 0.05)
        errs.append(float(np.hypot(*(pose[:2] - truth[:2]))))
        raw_errs.append(float(np.hypot(*(raw[:2] - truth[:2]))))
    assert min(raw_errs) > 0.1
    assert max(errs) < 0.04
    assert np_.refiner is not None and np_.refiner.accepted > 40
    assert np.allclose(compose(np_.map_to_odom, ticks[-1][0].odom.pose), pose, atol=1e-9)
    np_.reset()
    assert np.array_equal(np_.map_to_odom, np.zeros(3))
    obs, _ = ticks[-1]
    raw = compose(bias, obs.odom.pose)
    np_.refiner = None
    assert np.allclose(np_.update(raw, bias, obs, 0.05), raw, atol=1e-12)  # starts afresh
