"""PreferForwardCritic: weight * distance driven against the segment's direction."""

from __future__ import annotations

import numpy as np
import pytest

from ackernav.control.mppi.critics.prefer_forward import (
    PreferForwardCritic,
    PreferForwardCriticOptions,
)

from ._ctx import context, scored, traj


def _rollouts() -> np.ndarray:
    # T = 10: forward 0.3 m/s, reverse -0.2 m/s, half reverse (-0.4 then +0.4), standing still
    v = np.zeros((10, 4))
    v[:, 0] = 0.3
    v[:, 1] = -0.2
    v[:5, 2], v[5:, 2] = -0.4, 0.4
    return traj(np.zeros((10, 4)), 0.0, 0.0, v)


def test_penalises_reversing_on_a_forward_segment() -> None:
    costs = scored(PreferForwardCritic(PreferForwardCriticOptions()),
                   context(_rollouts(), direction=1, dist=3.0, dt=0.05))
    # 5 * (0.2 m/s * 10 * 0.05 s) = 0.5; 5 * (0.4 * 5 * 0.05) = 0.5
    assert costs == pytest.approx([0.0, 0.5, 0.5, 0.0])


def test_penalises_forward_motion_on_a_reverse_segment() -> None:
    costs = scored(PreferForwardCritic(PreferForwardCriticOptions()),
                   context(_rollouts(), direction=-1, dist=3.0, dt=0.05))
    assert costs == pytest.approx([0.75, 0.0, 0.5, 0.0])


def test_scales_with_dt_and_weight() -> None:
    critic = PreferForwardCritic(PreferForwardCriticOptions(cost_weight=2.0))
    costs = scored(critic, context(_rollouts(), dist=3.0, dt=0.1), start=1.0)
    assert costs == pytest.approx([1.0, 1.4, 1.4, 1.0])


def test_threshold_to_consider() -> None:
    critic = PreferForwardCritic(PreferForwardCriticOptions(threshold_to_consider=0.5))
    assert np.all(scored(critic, context(_rollouts(), dist=0.49)) == 0.0)
    assert scored(critic, context(_rollouts(), dist=0.5))[1] == pytest.approx(0.5)


def test_matches_numpy_reference() -> None:
    rng = np.random.default_rng(3)
    tr = traj(np.zeros((20, 30)), 0.0, 0.0, rng.uniform(-0.5, 0.5, (20, 30)))
    for direction in (1, -1):
        costs = scored(PreferForwardCritic(PreferForwardCriticOptions(cost_weight=3.0)),
                       context(tr, direction=direction, dist=2.0, dt=0.05))
        ref = 3.0 * np.sum(np.maximum(-direction * tr[3], 0.0) * 0.05, axis=0)
        assert np.allclose(costs, ref, rtol=1e-12)


def test_power_applies_to_weighted_cost() -> None:
    costs = scored(PreferForwardCritic(PreferForwardCriticOptions(cost_power=2)),
                   context(_rollouts(), dist=3.0, dt=0.05))
    assert costs[1] == pytest.approx((5.0 * 0.1) ** 2)
