"""PathAngleCritic: mean |bearing to path[furthest + offset] - motion heading|, only when the
robot's own heading is more than max_angle_to_furthest off that point."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ackernav.control.mppi.critics.path_angle import PathAngleCritic, PathAngleCriticOptions

from ._ctx import context, scored, traj

ATAN_TOL = 1e-4
UP = np.array([[0.0, 0.5 * i, math.pi / 2] for i in range(9)])      # path[4] = (0, 2)
AHEAD = np.array([[0.5 * i, 0.0, 0.0] for i in range(9)])           # path[4] = (2, 0)


def _reference(tr: np.ndarray, target: np.ndarray, direction: int, weight: float) -> np.ndarray:
    bearing = np.arctan2(target[1] - tr[1], target[0] - tr[0])
    heading = tr[2] + (0.0 if direction > 0 else math.pi)
    err = np.abs((bearing - heading + math.pi) % (2.0 * math.pi) - math.pi)
    return np.asarray(weight * err.mean(axis=0))


def test_hand_values_when_path_is_off_heading() -> None:
    # at the origin facing +x: path[4] = (0, 2) lies pi/2 off, beyond 1.0 rad
    yaw = np.array([[0.0, math.pi / 2, -math.pi / 2]] * 3)
    ctx = context(traj(np.zeros((3, 3)), 0.0, yaw), path=UP, pose=(0.0, 0.0, 0.0), dist=4.0)
    costs = scored(PathAngleCritic(PathAngleCriticOptions()), ctx)
    assert costs == pytest.approx([math.pi, 0.0, 2.0 * math.pi], abs=ATAN_TOL)


def test_inactive_when_path_lies_ahead() -> None:
    tr = traj(np.zeros((3, 1)), 0.0, 2.0)       # the rollout itself faces away
    ctx = context(tr, path=AHEAD, pose=(0.0, 0.0, 0.3), dist=4.0)
    assert scored(PathAngleCritic(PathAngleCriticOptions()), ctx)[0] == 0.0
    wide = PathAngleCritic(PathAngleCriticOptions(max_angle_to_furthest=0.2))
    assert scored(wide, ctx)[0] > 0.0


def test_turning_towards_the_path_costs_less() -> None:
    t = np.arange(1, 11) * 0.1
    yaw = np.stack([t, -t], axis=1)             # turning left (towards (0, 2)) vs right
    x = np.stack([np.sin(t), np.sin(t)], axis=1)
    y = np.stack([1.0 - np.cos(t), np.cos(t) - 1.0], axis=1)
    ctx = context(traj(x, y, yaw), path=UP, pose=(0.0, 0.0, 0.0), dist=4.0)
    costs = scored(PathAngleCritic(PathAngleCriticOptions()), ctx)
    assert costs[0] < costs[1]
    assert np.allclose(costs, _reference(ctx.traj, UP[4], 1, 2.0), atol=ATAN_TOL)


def test_reverse_segment_uses_the_reversed_heading() -> None:
    behind = AHEAD * [-1.0, 1.0, 1.0]
    tr = traj(np.zeros((2, 2)), 0.0, np.array([[0.0, math.pi]] * 2))
    # reversing towards a point behind: on heading, inactive
    assert np.all(scored(PathAngleCritic(PathAngleCriticOptions()),
                         context(tr, path=behind, direction=-1, dist=4.0)) == 0.0)
    # reversing with the path ahead: the tail points pi away
    costs = scored(PathAngleCritic(PathAngleCriticOptions()),
                   context(tr, path=AHEAD, direction=-1, dist=4.0))
    assert costs == pytest.approx([2.0 * math.pi, 0.0], abs=ATAN_TOL)


def test_target_index_offset_and_clamp() -> None:
    # target = path[min(furthest + offset, M - 1)]: furthest 1 + 4 -> (0, 2.5); 7 + 4 -> (0, 4)
    tr = traj(np.array([[2.5], [2.5]]), 0.0, 0.0)
    critic = PathAngleCritic(PathAngleCriticOptions())
    ref5 = _reference(tr, UP[5], 1, 2.0)
    ref8 = _reference(tr, UP[8], 1, 2.0)
    assert scored(critic, context(tr, path=UP, furthest=1, dist=4.0)) == pytest.approx(
        ref5, abs=ATAN_TOL)
    assert scored(critic, context(tr, path=UP, furthest=7, dist=4.0)) == pytest.approx(
        ref8, abs=ATAN_TOL)
    assert not np.allclose(ref5, ref8)


def test_inactive_near_goal_or_on_a_one_pose_path() -> None:
    tr = traj(np.zeros((2, 1)), 0.0, 0.0)
    critic = PathAngleCritic(PathAngleCriticOptions(threshold_to_consider=0.5))
    assert scored(critic, context(tr, path=UP, dist=0.49))[0] == 0.0
    assert scored(critic, context(tr, path=UP, dist=0.5))[0] == pytest.approx(
        math.pi, abs=ATAN_TOL)
    assert scored(critic, context(tr, path=UP[4:5], dist=4.0))[0] == 0.0


def test_matches_numpy_reference() -> None:
    rng = np.random.default_rng(5)
    tr = traj(rng.uniform(-2, 2, (12, 40)), rng.uniform(-2, 2, (12, 40)),
              rng.uniform(-math.pi, math.pi, (12, 40)))
    for direction in (1, -1):
        critic = PathAngleCritic(PathAngleCriticOptions(cost_weight=1.5))
        costs = scored(critic, context(tr, path=UP, pose=(0.0, 0.0, math.pi / 2 + 1.2 + (
            0.0 if direction > 0 else math.pi)), direction=direction, dist=4.0))
        assert np.allclose(costs, _reference(tr, UP[4], direction, 1.5), atol=1.5 * ATAN_TOL)


def test_power_applies_to_weighted_cost() -> None:
    tr = traj(np.zeros((2, 1)), 0.0, 0.0)
    costs = scored(PathAngleCritic(PathAngleCriticOptions(cost_power=2)),
                   context(tr, path=UP, dist=4.0))
    assert costs[0] == pytest.approx((2.0 * math.pi / 2) ** 2, abs=1e-3)
