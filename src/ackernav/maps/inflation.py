"""Nav2 inflation: 254 lethal, 253 within the inscribed radius, 252 exp(-k (d - r_in)) out
to the inflation radius, 0 beyond; from an exact Euclidean distance transform (numba).

Distances ``d`` are between cell centres (Nav2's rule). A cell is inflated iff
``d <= inflation_radius_m`` (1e-9 m tolerance). Unknown cells stay 255 unless they lie within
the inscribed radius of a lethal cell, where they become 253 (Nav2, ``inflate_unknown`` off).
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numpy.typing import NDArray

from ackernav.errors import ConfigError
from ackernav.maps._kernels import inflate_lut

__all__ = ["cost_lut", "inflate", "inflation_cost"]

_HUGE_D2 = 1 << 62  # "no bound" for a squared cell distance


def inflation_cost(distance_m: float, inflation_radius_m: float, cost_scaling_factor: float,
                   inscribed_radius_m: float) -> int:
    """Nav2's cost of a cell ``distance_m`` from the nearest lethal cell."""
    if distance_m <= 0.0:
        return 254
    if distance_m > inflation_radius_m + 1e-9:
        return 0
    if distance_m <= inscribed_radius_m:
        return 253
    return int(252.0 * math.exp(-cost_scaling_factor * (distance_m - inscribed_radius_m)))


def cost_lut(resolution_m: float, inflation_radius_m: float, cost_scaling_factor: float,
             inscribed_radius_m: float, max_d2: int | None = None) -> NDArray[np.uint8]:
    """Cost by squared cell distance 0..maxd2, where maxd2 is the last one inflated, or less
    where every cost beyond is 0 anyway (the table's end means cost 0): past the distance
    where ``252 exp(-k (d - r_in))`` drops below 1, and past ``max_d2`` (the largest squared
    distance within the grid), so a huge radius costs no huge table."""
    r2 = (inflation_radius_m / resolution_m) ** 2
    if math.isfinite(r2) and r2 < _HUGE_D2:
        maxd2 = int(math.floor(r2 + 1e-6))
        while maxd2 > 0 and math.sqrt(maxd2) * resolution_m > inflation_radius_m + 1e-9:
            maxd2 -= 1
    else:
        maxd2 = _HUGE_D2
    if cost_scaling_factor > 0.0:
        zero_beyond_m = inscribed_radius_m + math.log(252.0) / cost_scaling_factor
        maxd2 = min(maxd2, math.ceil((zero_beyond_m / resolution_m) ** 2) + 1)
    if max_d2 is not None:
        maxd2 = min(maxd2, max(max_d2, 0))
    if maxd2 >= _HUGE_D2:
        raise ConfigError(f"inflation radius {inflation_radius_m} m with cost_scaling_factor 0 "
                          "needs the grid's size (max_d2) to bound its table")
    if cost_scaling_factor == 0.0:  # no exponential: the same rule, as arrays
        d = np.sqrt(np.arange(maxd2 + 1, dtype=np.float64)) * resolution_m
        flat: NDArray[np.uint8] = np.where(d <= inscribed_radius_m, 253, 252).astype(np.uint8)
        flat[0] = 254
        return flat
    lut = np.array([inflation_cost(math.sqrt(d2) * resolution_m, inflation_radius_m,
                                   cost_scaling_factor, inscribed_radius_m)
                    for d2 in range(maxd2 + 1)], dtype=np.uint8)
    return lut


@functools.lru_cache(maxsize=32)
def _cost_lut_cached(resolution_m: float, inflation_radius_m: float, cost_scaling_factor: float,
                     inscribed_radius_m: float, max_d2: int) -> NDArray[np.uint8]:
    """:func:`cost_lut`, once per parameter set (costmaps inflate at 10 Hz)."""
    return cost_lut(resolution_m, inflation_radius_m, cost_scaling_factor, inscribed_radius_m,
                    max_d2)


def inflate(lethal_mask: NDArray[np.bool_], resolution_m: float, inflation_radius_m: float,
            cost_scaling_factor: float, inscribed_radius_m: float,
            unknown_mask: NDArray[np.bool_] | None = None) -> NDArray[np.uint8]:
    """Nav2 costs (uint8, same shape) of a lethal mask, keeping unknown cells 255."""
    lethal = np.ascontiguousarray(lethal_mask, dtype=np.bool_)
    if lethal.ndim != 2:
        raise ConfigError(f"inflate: lethal_mask must be 2-D, got shape {lethal.shape}")
    if not resolution_m > 0 or not inflation_radius_m >= 0 or not cost_scaling_factor >= 0 \
            or not inscribed_radius_m >= 0 or not math.isfinite(resolution_m + cost_scaling_factor
                                                               + inscribed_radius_m):
        raise ConfigError("inflate: resolution_m must be > 0 and inflation_radius_m, "
                          "cost_scaling_factor, inscribed_radius_m >= 0")
    if unknown_mask is None:
        unknown = np.zeros_like(lethal)
    else:
        unknown = np.ascontiguousarray(unknown_mask, dtype=np.bool_)
        if unknown.shape != lethal.shape:
            raise ConfigError(f"inflate: unknown_mask shape {unknown.shape} != "
                              f"lethal_mask shape {lethal.shape}")
    h, w = lethal.shape
    lut = _cost_lut_cached(resolution_m, inflation_radius_m, cost_scaling_factor,
                           inscribed_radius_m, (h - 1) ** 2 + (w - 1) ** 2)
    out: NDArray[np.uint8] = inflate_lut(lethal, unknown & ~lethal, lut)
    return out
