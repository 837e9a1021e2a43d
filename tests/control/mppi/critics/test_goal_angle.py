"""GoalAngleCritic: weight * mean |yaw - goal yaw| (wrapped), within threshold_to_consider."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ackernav.control.mppi.critics.goal_angle import GoalAngleCritic, GoalAngleCriticOptions

from ._ctx import context, scored, traj

ATAN_TOL = 1e-4     # the kernel's polynomial atan2 is good to 1e-5 rad per point


def _reference(tr: np.ndarray, goal_yaw: float, weight: float) -> np.ndarray:
    err = np.abs((tr[2] - goal_yaw + math.pi) % (2.0 * math.pi) - math.pi)
    return np.asarray(weight * err.mean(axis=0))


def test_hand_values() -> None:
    yaw = np.array([[0.0, math.pi / 2, 3.0, -math.pi / 2], [0.0, math.pi / 2, 3.0, 0.0]])
    ctx = context(traj(np.zeros((2, 4)), 0.0, yaw), goal=(5.0, 5.0, 0.0), dist=0.2)
    costs = scored(GoalAngleCritic(GoalAngleCriticOptions()), ctx)
    assert costs == pytest.approx([0.0, 3.0 * math.pi / 2, 9.0, 3.0 * math.pi / 4], abs=ATAN_TOL)


def test_wraps_across_pi() -> None:
    # yaw 3.0 against goal yaw -3.0 is 2 pi - 6 = 0.283 rad apart, not 6
    ctx = context(traj(np.zeros((3, 1)), 0.0, 3.0), goal=(0.0, 0.0, -3.0), dist=0.2)
    costs = scored(GoalAngleCritic(GoalAngleCriticOptions(cost_weight=1.0)), ctx)
    assert costs[0] == pytest.approx(2.0 * math.pi - 6.0, abs=ATAN_TOL)


def test_aligned_rollout_costs_less() -> None:
    yaw = np.stack([np.linspace(0.5, 0.0, 10), np.linspace(0.5, 1.0, 10)], axis=1)
    ctx = context(traj(np.zeros((10, 2)), 0.0, yaw), goal=(0.0, 0.0, 0.0), dist=0.1)
    costs = scored(GoalAngleCritic(GoalAngleCriticOptions()), ctx)
    assert costs[0] < costs[1]
    assert costs[0] == pytest.approx(3.0 * 0.25, abs=ATAN_TOL)
    assert costs[1] == pytest.approx(3.0 * 0.75, abs=ATAN_TOL)


def test_threshold_to_consider() -> None:
    tr = traj(np.zeros((2, 1)), 0.0, 1.0)
    critic = GoalAngleCritic(GoalAngleCriticOptions(threshold_to_consider=0.5))
    assert scored(critic, context(tr, dist=0.51))[0] == 0.0
    assert scored(critic, context(tr, dist=0.5))[0] == pytest.approx(3.0, abs=ATAN_TOL)


def test_matches_numpy_reference() -> None:
    rng = np.random.default_rng(2)
    tr = traj(np.zeros((15, 60)), 0.0, rng.uniform(-4.0, 4.0, (15, 60)))
    costs = scored(GoalAngleCritic(GoalAngleCriticOptions(cost_weight=2.5)),
                   context(tr, goal=(0.0, 0.0, 2.9), dist=0.0))
    assert np.allclose(costs, _reference(tr, 2.9, 2.5), atol=2.5 * ATAN_TOL)


def test_power_applies_to_weighted_cost() -> None:
    tr = traj(np.zeros((2, 1)), 0.0, 1.0)
    costs = scored(GoalAngleCritic(GoalAngleCriticOptions(cost_power=2)), context(tr, dist=0.1))
    assert costs[0] == pytest.approx((3.0 * 1.0) ** 2, abs=1e-3)
