"""Inflation against a scipy distance_transform_edt reference."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.ndimage import distance_transform_edt

from ackernav.errors import ConfigError
from ackernav.maps.inflation import inflate, inflation_cost


def _reference(lethal, unknown, res, radius, k, r_in):
    d = distance_transform_edt(~lethal) * res
    ref = np.vectorize(lambda x: inflation_cost(x, radius, k, r_in))(d).astype(np.uint8)
    return np.where(unknown & ~lethal & (ref < 253), 255, ref).astype(np.uint8)


@pytest.mark.parametrize("res,radius,k", [(0.05, 0.65, 10.0), (0.05, 0.55, 3.0),
                                          (0.1, 1.0, 1.0), (0.025, 0.3, 10.0)])
def test_matches_scipy_reference(res, radius, k):
    rng = np.random.default_rng(1)
    lethal = rng.random((120, 170)) < 0.01
    unknown = rng.random((120, 170)) < 0.05
    got = inflate(lethal, res, radius, k, 0.3725, unknown)
    assert np.array_equal(got, _reference(lethal, unknown, res, radius, k, 0.3725))


def test_nav2_values():
    lethal = np.zeros((41, 41), bool)
    lethal[20, 20] = True
    c = inflate(lethal, 0.05, 0.55, 10.0, 0.3725)
    assert c[20, 20] == 254
    assert c[20, 27] == 253  # 0.35 m <= inscribed
    assert c[20, 28] == int(252 * np.exp(-10 * (0.40 - 0.3725)))  # 191
    assert c[20, 31] == int(252 * np.exp(-10 * (0.55 - 0.3725)))  # at the radius
    assert c[20, 32] == 0  # beyond 0.55 m
    assert c[20, 0] == 0


def test_empty_and_unknown():
    lethal = np.zeros((5, 6), bool)
    unknown = np.zeros((5, 6), bool)
    unknown[0, 0] = True
    c = inflate(lethal, 0.05, 0.55, 10.0, 0.3, unknown)
    assert c[0, 0] == 255 and c.sum() == 255


def test_bad_input():
    with pytest.raises(ConfigError, match="2-D"):
        inflate(np.zeros(5, bool), 0.05, 0.5, 10.0, 0.3)
    with pytest.raises(ConfigError, match="unknown_mask shape"):
        inflate(np.zeros((5, 5), bool), 0.05, 0.5, 10.0, 0.3, np.zeros((4, 5), bool))
    with pytest.raises(ConfigError):
        inflate(np.zeros((5, 5), bool), 0.0, 0.5, 10.0, 0.3)


def _brute_lut(res, radius, k, r_in, n):
    from ackernav.maps.inflation import inflation_cost

    return np.array([inflation_cost(np.sqrt(d2) * res if d2 else 0.0, radius, k, r_in)
                     for d2 in range(n)], np.uint8)


@pytest.mark.parametrize("res, radius, k, r_in", [
    (0.05, 0.55, 10.0, 0.3725), (0.05, 3.0, 3.0, 0.3725), (0.1, 50.0, 10.0, 0.2),
    (0.05, 2.0, 0.0, 0.3725), (0.025, 0.7, 1.0, 0.0)])
def test_the_table_stops_only_where_every_cost_beyond_is_zero(res, radius, k, r_in):
    from ackernav.maps.inflation import cost_lut

    lut = cost_lut(res, radius, k, r_in)
    n = int((radius / res) ** 2) + 50
    brute = _brute_lut(res, radius, k, r_in, max(n, lut.size))
    assert np.array_equal(lut, brute[:lut.size])
    assert not brute[lut.size:].any()


def test_a_huge_radius_inflates_like_the_grid_diagonal_without_a_huge_table():
    from ackernav.maps.inflation import inflate

    rng = np.random.default_rng(3)
    lethal = rng.random((40, 60)) < 0.02
    for k in (0.0, 10.0):
        huge = inflate(lethal, 0.05, 1e6, k, 0.3)   # 4e14 entries before
        diag = inflate(lethal, 0.05, 0.05 * np.hypot(40, 60), k, 0.3)
        assert np.array_equal(huge, diag)
        inf = inflate(lethal, 0.05, float("inf"), k, 0.3)
        assert np.array_equal(inf, diag)
