"""The navigation stack's pose pipeline: pose sources through make_pose_source, refinement
and smoothing switches."""

from __future__ import annotations

import numpy as np
import pytest

from ackernav.missions.stack import build_stack, stack_options
from ackernav.robot import load_profile
from ackernav.robot.interface import Twist
from ackernav.world import load_world


@pytest.mark.parametrize("source", ["ground_truth", "odometry"])
def test_pose_sources_start_at_the_true_pose(source: str) -> None:
    world = load_world("public_parking")
    o = stack_options(pose_source=source, noise="none")
    stack, obs, info = build_stack(world, load_profile("hunter2"), o, seed=3)
    assert stack.pose_source.name == source
    for _ in range(20):
        obs, info = stack.sim.step(Twist(0.4, 0.1), 0.05)
    pose, raw = stack.navigation_pose(obs, info, 0.05)
    truth = info.true_pose.as_array()
    assert np.allclose(raw, truth, atol=1e-6 if source == "ground_truth" else 0.01)
    assert np.allclose(pose[:2], truth[:2], atol=0.02)
    assert stack.refiner is None if source == "ground_truth" else stack.refiner is not None


def test_stock_localisation_switches() -> None:
    world = load_world("public_parking")
    o = stack_options(pose_source="amcl", pose_smoother={"enabled": False},
                      scan_refiner={"enabled": False})
    stack, obs, info = build_stack(world, load_profile("hunter2"), o, seed=0)
    assert stack.refiner is None and not stack.smoother.options.enabled
    pose, raw = stack.navigation_pose(obs, info, 0.05)
    assert np.allclose(pose, raw)           # stock: the controller sees AMCL's pose as is


def test_navigation_pose_is_deterministic_and_better_than_amcl() -> None:
    # The same trial twice gives the same figures (determinism), and the refined, smoothed
    # pose the navigator drives on is closer to the truth than AMCL's own estimate.
    from ackernav.geometry.se2 import Pose2D
    from ackernav.missions.goto import NavigationRequest, run_navigation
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
