"""ConstraintCritic: weight * (sum over time of |v| (|steer| - steer_max) / L * dt) ** power,
the yaw rate the sampled steering asks beyond the turning limit, at the clamped speed."""

from __future__ import annotations

import numpy as np
import pytest

from ackernav.control.mppi.critics import CriticContext
from ackernav.control.mppi.critics.constraint import ConstraintCritic, ConstraintCriticOptions

from ._ctx import context, scored, traj

VMIN, VMAX, DMAX, L = -0.35, 0.5, 0.375, 0.65      # DMAX exact in float32


def _critic(**options: float) -> ConstraintCritic:
    return ConstraintCritic(ConstraintCriticOptions(**options),  # type: ignore[arg-type]
                            VMIN, VMAX, DMAX, L)


def _raw(v: list[float], steer: list[float], T: int = 4) -> np.ndarray:
    """Samples held constant over ``T`` steps."""
    raw = np.empty((2, T, len(v)), np.float32)
    raw[0], raw[1] = np.asarray(v), np.asarray(steer)
    return raw


def _ctx(raw: np.ndarray, dt: float = 0.05) -> CriticContext:
    _, T, B = raw.shape
    return context(traj(np.zeros((T, B)), 0.0), raw=raw, dt=dt)


def _reference(raw: np.ndarray, dt: float, weight: float) -> np.ndarray:
    r = raw.astype(np.float64)
    v = np.clip(r[0], VMIN, VMAX)
    excess = np.maximum(np.abs(r[1]) - DMAX, 0.0)
    return np.asarray(weight * np.sum(np.abs(v) * excess / L * dt, axis=0))


def test_within_limits_costs_nothing() -> None:
    raw = _raw([0.5, -0.35, 0.0, 0.3], [0.375, -0.375, 0.9, 0.0])
    assert np.all(scored(_critic(), _ctx(raw)) == 0.0)


def test_hand_values_beyond_the_steering_limit() -> None:
    raw = _raw([0.4, 0.4, -0.25, 0.4], [0.5, -0.5, 0.5, 0.6])
    one = 4.0 * 4 * 0.4 * 0.125 / L * 0.05            # weight * T * |v| * excess / L * dt
    costs = scored(_critic(), _ctx(raw))
    assert costs[0] == pytest.approx(one, rel=1e-6)
    assert costs[1] == pytest.approx(one, rel=1e-6)                    # symmetric in steer
    assert costs[2] == pytest.approx(one * 0.25 / 0.4, rel=1e-6)       # |v| while reversing
    assert costs[3] > costs[0]                                         # more excess, more cost


def test_speeds_are_clamped_not_penalised() -> None:
    # beyond vx_max / vx_min alone costs nothing (the rollout clamps it); with excess steering
    # the clamped speed counts
    raw = _raw([2.0, -2.0, 2.0, -2.0], [0.0, 0.0, 0.5, 0.5])
    costs = scored(_critic(), _ctx(raw))
    assert costs[:2] == pytest.approx([0.0, 0.0])
    ref = _reference(_raw([0.5, -0.35, 0.5, -0.35], [0.0, 0.0, 0.5, 0.5]), 0.05, 4.0)
    assert costs == pytest.approx(ref, rel=1e-6)


def test_uses_context_dt_and_adds_to_costs() -> None:
    raw = _raw([0.4], [0.5])
    a = scored(_critic(), _ctx(raw, dt=0.05))
    b = scored(_critic(), _ctx(raw, dt=0.1), start=3.0)
    assert b[0] - 3.0 == pytest.approx(2.0 * a[0])


def test_matches_numpy_reference() -> None:
    rng = np.random.default_rng(7)
    raw = np.empty((2, 30, 50), np.float32)
    raw[0] = rng.uniform(-1.0, 1.0, (30, 50))
    raw[1] = rng.uniform(-0.8, 0.8, (30, 50))
    costs = scored(_critic(cost_weight=2.0), _ctx(raw, dt=0.05))
    ref = _reference(raw, 0.05, 2.0)
    assert np.allclose(costs, ref, rtol=1e-9)
    assert np.count_nonzero(ref) > 40


def test_power_applies_to_weighted_cost() -> None:
    raw = _raw([0.4], [0.5])
    one = float(scored(_critic(), _ctx(raw))[0])
    assert scored(_critic(cost_power=2), _ctx(raw))[0] == pytest.approx(one**2, rel=1e-6)
