"""The navigation stack's pose pipeline: pose sources through make_pose_source, refinement
and smoothing switches."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ackernav.errors import ConfigError
from ackernav.geometry.se2 import Pose2D, compose
from ackernav.maps.raster import rasterize_world
from ackernav.missions.stack import NavParts, StackOptions, build_navigation, stack_options
from ackernav.robot import load_profile
from ackernav.robot.interface import Observation, Twist
from ackernav.sim import SimOptions, Simulator
from ackernav.sim.simulator import SimRobot
from ackernav.world import load_world


def _parts(o: StackOptions, seed: int, perturb_start: bool = False
           ) -> tuple[SimRobot, NavParts, Observation, Pose2D]:
    """A reset SimRobot and the navigation parts on the exact map, the pose source reset at
    the NOMINAL start (all a robot is told)."""
    world = load_world("public_parking")
    profile = load_profile("hunter2")
    robot = SimRobot(Simulator(world, profile, SimOptions(noise=o.noise)))
    nominal = world.start_pose
    obs = robot.reset(seed, start=nominal, perturb_start=perturb_start)
    truth = robot.true_pose if o.pose_source == "ground_truth" else None
    parts = build_navigation(rasterize_world(world, o.map_resolution_m), profile, o, seed,
                             nominal, truth)
    parts.pose_source.reset_at(nominal, obs)
    return robot, parts, obs, nominal


def test_amcl_is_the_default_pose_source() -> None:
    assert StackOptions().pose_source == "amcl"
    assert stack_options().pose_source == "amcl"


@pytest.mark.parametrize("source", ["ground_truth", "odometry"])
def test_pose_sources_start_at_the_true_pose(source: str) -> None:
    # No start perturbation (noise none): the nominal start the source is given is the
    # true one.
    o = stack_options(pose_source=source, noise="none")
    robot, parts, obs, _ = _parts(o, seed=3)
    assert parts.pose_source.name == source
    for _ in range(20):
        obs = robot.step(Twist(0.4, 0.1), 0.05)
    pose, raw = parts.navigation_pose(obs, 0.05)
    truth = robot.true_pose().as_array()
    assert np.allclose(raw, truth, atol=1e-6 if source == "ground_truth" else 0.01)
    assert np.allclose(pose[:2], truth[:2], atol=0.02)
    assert parts.nav_pose is not None
    assert (parts.nav_pose.refiner is None if source == "ground_truth"
            else parts.nav_pose.refiner is not None)


def test_odometry_starts_at_the_nominal_start_not_the_perturbed_true_one() -> None:
    # The robot is told the nominal start only: dead reckoning starts there, whatever the
    # simulator drew as the true start.
    o = stack_options(pose_source="odometry", noise="default")
    robot, parts, obs, nominal = _parts(o, seed=3, perturb_start=True)
    true_start = robot.true_pose()
    assert robot.last_info is not None and robot.last_info.start_pose == true_start
    assert math.hypot(true_start.x - nominal.x, true_start.y - nominal.y) > 0.01 or \
        abs(true_start.yaw - nominal.yaw) > math.radians(0.5)
    raw = parts.pose_source.update(obs)
    assert raw == pytest.approx(nominal.as_array(), abs=1e-9)
    assert not np.allclose(raw, true_start.as_array(), atol=1e-3)
    # map -> odom maps the odometry of the reset onto the nominal start.
    assert compose(parts.pose_source.map_to_odom, obs.odom.pose) == pytest.approx(
        nominal.as_array(), abs=1e-9)


def test_navigation_parts_of_the_default_stack() -> None:
    o = StackOptions(noise="none")
    _, parts, _, _ = _parts(o, seed=0)
    assert parts.nominal_speed_mps == pytest.approx(0.5)
    assert parts.nav_pose is not None and parts.nav_pose.refiner is not None
    assert parts.nav_pose.smoother.options.enabled
    # Before a tick the navigator's map -> odom is the smoother's (zeros before one).
    assert np.array_equal(parts.navigation_map_to_odom, np.zeros(3))


def test_ground_truth_needs_the_simulators_truth() -> None:
    world = load_world("public_parking")
    with pytest.raises(ConfigError, match="only in the simulator"):
        build_navigation(rasterize_world(world, 0.05), load_profile("hunter2"),
                         StackOptions(pose_source="ground_truth"), 0, world.start_pose)


def test_stock_localisation_switches() -> None:
    o = stack_options(pose_source="amcl", pose_smoother={"enabled": False},
                      scan_refiner={"enabled": False})
    _, parts, obs, _ = _parts(o, seed=0)
    assert parts.nav_pose is not None
    assert parts.nav_pose.refiner is None and not parts.nav_pose.smoother.options.enabled
    pose, raw = parts.navigation_pose(obs, 0.05)
    assert np.allclose(pose, raw)           # stock: the controller sees AMCL's pose as is


def test_without_a_pose_pipeline_the_navigator_drives_on_the_source() -> None:
    # nav_pose None (the parking mission's aisle drive): the raw pose and its transform.
    from dataclasses import replace

    o = stack_options(pose_source="amcl")
    robot, parts, obs, _ = _parts(o, seed=0)
    bare = replace(parts, nav_pose=None)
    obs = robot.step(Twist(0.3, 0.0), 0.05)
    pose, raw = bare.navigation_pose(obs, 0.05)
    assert np.array_equal(pose, raw)
    assert np.array_equal(bare.navigation_map_to_odom, parts.pose_source.map_to_odom)


def test_navigation_pose_is_deterministic_and_better_than_amcl() -> None:
    # The same trial twice gives the same figures (determinism), and the refined, smoothed
    # pose the navigator drives on is closer to the truth than AMCL's own estimate.
    from ackernav.evaluation.navigation import NavigationRequest, run_navigation
    from ackernav.geometry.se2 import Pose2D
    from ackernav.missions.stack import StackOptions

    req = NavigationRequest(load_world("public_parking"), load_profile("hunter2"),
                            StackOptions(pose_source="amcl"), seed=1,
                            goal=Pose2D(9.0, 4.3, 0.0))
    a, b = run_navigation(req), run_navigation(req)
    for key in ("sim_time_s", "navigation_pose_rms_m", "localization_rms_m", "path_length_m"):
        assert a[key] == b[key], key
    assert a["navigation_pose_rms_m"] < 0.03
    assert a["navigation_pose_rms_m"] < a["localization_rms_m"]
    assert a["path_length_m"] == pytest.approx(4.7, abs=0.2)
