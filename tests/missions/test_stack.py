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
