"""PathFollowCritic: weight * distance of each final pose to path[furthest + offset]."""

from __future__ import annotations

import numpy as np
import pytest

from ackernav.control.mppi.critics.path_follow import PathFollowCritic, PathFollowCriticOptions

from ._ctx import context, scored, straight_path, traj

PATH = straight_path(21, step=0.1)      # x = 0.0 .. 2.0


def _ends(*xy: tuple[float, float]) -> np.ndarray:
    """Rollouts of three points; only the last point is placed at ``xy``."""
    x = np.array([[0.0] * len(xy), [5.0] * len(xy), [p[0] for p in xy]])
    y = np.array([[0.0] * len(xy), [-5.0] * len(xy), [p[1] for p in xy]])
    return traj(x, y)


def test_target_is_offset_from_furthest() -> None:
    # furthest 3 + offset 5: the target is path[8] = (0.8, 0)
    ctx = context(_ends((0.8, 0.3), (0.8, 0.0), (1.1, 0.4)), path=PATH, furthest=3, dist=2.0)
    costs = scored(PathFollowCritic(PathFollowCriticOptions()), ctx)
    assert costs == pytest.approx([1.5, 0.0, 2.5])


def test_end_nearer_the_target_costs_less() -> None:
    ctx = context(_ends((0.7, 0.0), (0.2, 0.0)), path=PATH, furthest=3, dist=2.0)
    costs = scored(PathFollowCritic(PathFollowCriticOptions()), ctx)
    assert costs[0] < costs[1]


def test_only_the_final_pose_counts() -> None:
    a = _ends((0.8, 0.3))
    b = a.copy()
    b[0, :2], b[1, :2] = 7.0, 7.0
    critic = PathFollowCritic(PathFollowCriticOptions())
    assert scored(critic, context(a, path=PATH, furthest=3, dist=2.0)) == pytest.approx(
        scored(critic, context(b, path=PATH, furthest=3, dist=2.0)))


def test_target_clamped_to_path_end() -> None:
    ctx = context(_ends((2.0, 0.0), (1.6, 0.0)), path=PATH, furthest=18, dist=2.0)
    assert scored(PathFollowCritic(PathFollowCriticOptions()), ctx) == pytest.approx([0.0, 2.0])


def test_skips_blocked_path_points() -> None:
    valid = np.ones(len(PATH), bool)
    valid[8:10] = False                  # path[8], path[9] on lethal cost: target path[10]
    ctx = context(_ends((1.0, 0.0)), path=PATH, valid=valid, furthest=3, dist=2.0)
    assert scored(PathFollowCritic(PathFollowCriticOptions()), ctx) == pytest.approx([0.0])
    valid[8:] = False                    # nothing free ahead: the path end
    ctx = context(_ends((2.0, 0.0)), path=PATH, valid=valid, furthest=3, dist=2.0)
    assert scored(PathFollowCritic(PathFollowCriticOptions()), ctx) == pytest.approx([0.0])


def test_inactive_near_goal_or_on_a_one_pose_path() -> None:
    critic = PathFollowCritic(PathFollowCriticOptions(threshold_to_consider=1.4))
    tr = _ends((0.8, 1.0))
    assert scored(critic, context(tr, path=PATH, dist=1.39))[0] == 0.0
    assert scored(critic, context(tr, path=PATH, furthest=3, dist=1.4))[0] == pytest.approx(5.0)
    assert scored(critic, context(tr, path=PATH[:1], dist=2.0))[0] == 0.0


def test_matches_numpy_reference() -> None:
    rng = np.random.default_rng(4)
    tr = traj(rng.uniform(-1, 3, (6, 50)), rng.uniform(-1, 1, (6, 50)))
    critic = PathFollowCritic(PathFollowCriticOptions(cost_weight=2.0, offset_from_furthest=2))
    costs = scored(critic, context(tr, path=PATH, furthest=7, dist=5.0))
    ref = 2.0 * np.hypot(tr[0, -1] - PATH[9, 0], tr[1, -1] - PATH[9, 1])
    assert np.allclose(costs, ref, rtol=1e-12)


def test_power_applies_to_weighted_cost() -> None:
    critic = PathFollowCritic(PathFollowCriticOptions(cost_power=2))
    costs = scored(critic, context(_ends((0.8, 0.3)), path=PATH, furthest=3, dist=2.0))
    assert costs[0] == pytest.approx((5.0 * 0.3) ** 2)
