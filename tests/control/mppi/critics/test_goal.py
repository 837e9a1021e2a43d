"""GoalCritic: weight * mean distance to the goal, only within threshold_to_consider."""

from __future__ import annotations

import numpy as np
import pytest

from ackernav.control.mppi.critics.goal import GoalCritic, GoalCriticOptions

from ._ctx import context, scored, traj


def _reference(tr: np.ndarray, goal: np.ndarray, weight: float, power: int) -> np.ndarray:
    d = np.hypot(tr[0] - goal[0], tr[1] - goal[1])
    return np.asarray(weight * d.mean(axis=0) ** power)


def test_hand_values() -> None:
    # sample 0 sits 1 m from the goal; sample 1 runs x = 0, 1, 2, 3 (mean distance 1.5)
    x = np.array([[1.0, 0.0], [1.0, 1.0], [1.0, 2.0], [1.0, 3.0]])
    ctx = context(traj(x, 0.0), goal=(0.0, 0.0, 0.0), dist=1.0)
    assert scored(GoalCritic(GoalCriticOptions()), ctx) == pytest.approx([5.0, 7.5])
    c2 = GoalCritic(GoalCriticOptions(cost_weight=2.0))
    assert scored(c2, ctx, start=10.0) == pytest.approx([12.0, 13.0])   # adds, no reset


def test_nearer_end_costs_less() -> None:
    t = np.linspace(0.05, 1.0, 20)[:, None]
    towards = traj(np.hstack([t, -t]), 0.0)          # sample 0 towards (1, 0), sample 1 away
    ctx = context(towards, goal=(1.0, 0.0, 0.0), dist=1.0)
    costs = scored(GoalCritic(GoalCriticOptions()), ctx)
    assert costs[0] < costs[1]
    assert costs[0] == pytest.approx(5.0 * np.mean(1.0 - t))


def test_threshold_to_consider() -> None:
    tr = traj(np.full((3, 1), 2.0), 0.0)
    critic = GoalCritic(GoalCriticOptions(threshold_to_consider=1.4))
    assert scored(critic, context(tr, dist=1.41))[0] == 0.0
    assert scored(critic, context(tr, dist=1.4))[0] == pytest.approx(10.0)
    assert scored(critic, context(tr, dist=0.0))[0] == pytest.approx(10.0)


def test_uses_the_context_goal_only() -> None:
    # the goal is the active segment's end (a cusp); the path plays no part
    tr = traj(np.full((2, 1), 3.0), 4.0)
    a = scored(GoalCritic(GoalCriticOptions()), context(tr, goal=(0.0, 0.0, 1.0), dist=0.5))
    b = scored(GoalCritic(GoalCriticOptions()), context(
        tr, goal=(0.0, 0.0, -2.0), dist=0.5, path=np.array([[9.0, 9.0, 0.0], [9.5, 9.0, 0.0]])))
    assert a == pytest.approx([25.0])
    assert b == pytest.approx(a)


def test_matches_numpy_reference() -> None:
    rng = np.random.default_rng(1)
    tr = traj(rng.uniform(-3, 3, (12, 40)), rng.uniform(-3, 3, (12, 40)))
    goal = np.array([0.4, -0.7, 0.3])
    costs = scored(GoalCritic(GoalCriticOptions(cost_weight=1.7)), context(tr, goal=goal, dist=1.0))
    assert np.allclose(costs, _reference(tr, goal, 1.7, 1), rtol=1e-12)


def test_power_applies_to_weighted_cost() -> None:
    tr = traj(np.full((2, 1), 2.0), 0.0)
    costs = scored(GoalCritic(GoalCriticOptions(cost_power=2)), context(tr, dist=1.0))
    assert costs[0] == pytest.approx((5.0 * 2.0) ** 2)
