"""Tests for the map -> odom smoother."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ackernav.navigation.pose_smoother import MapOdomSmoother, PoseSmootherOptions


def test_first_call_passes_through() -> None:
    s = MapOdomSmoother()
    pose = s.pose(np.array([1.0, 2.0, 0.3]), np.array([0.5, 0.0, 0.0]), 0.05)
    assert pose[0] == pytest.approx(1.0 + 0.5 * math.cos(0.3))
    assert pose[1] == pytest.approx(2.0 + 0.5 * math.sin(0.3))
    assert pose[2] == pytest.approx(0.3)


def test_a_step_is_spread_and_rate_limited() -> None:
    o = PoseSmootherOptions(time_constant_s=1.0, max_linear_rate_mps=0.05,
                            max_angular_rate_radps=0.03)
    s = MapOdomSmoother(o)
    odom = np.zeros(3)
    s.pose(np.zeros(3), odom, 0.05)
    target = np.array([0.04, 0.0, 0.02])      # an AMCL correction of 4 cm and 0.02 rad
    xs, yaws = [], []
    for _ in range(200):
        p = s.pose(target, odom, 0.05)
        xs.append(p[0])
        yaws.append(p[2])
    steps = np.diff(np.concatenate([[0.0], xs]))
    assert steps.max() <= 0.05 * 0.05 + 1e-12           # never faster than the rate limit
    assert np.diff(np.concatenate([[0.0], yaws])).max() <= 0.03 * 0.05 + 1e-12
    assert xs[0] < 0.01                                  # not taken at once
    assert xs[-1] == pytest.approx(0.04, abs=1e-4)        # but converges
    assert yaws[-1] == pytest.approx(0.02, abs=1e-4)


def test_large_jump_snaps() -> None:
    s = MapOdomSmoother(PoseSmootherOptions(snap_distance_m=0.5))
    s.pose(np.zeros(3), np.zeros(3), 0.05)
    p = s.pose(np.array([2.0, 0.0, 0.0]), np.zeros(3), 0.05)
    assert p[0] == pytest.approx(2.0)


def test_disabled_is_stock() -> None:
    s = MapOdomSmoother(PoseSmootherOptions(enabled=False))
    s.pose(np.zeros(3), np.zeros(3), 0.05)
    p = s.pose(np.array([0.04, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]), 0.05)
    assert p[0] == pytest.approx(1.04)
    assert s.map_to_odom[0] == pytest.approx(0.04)
