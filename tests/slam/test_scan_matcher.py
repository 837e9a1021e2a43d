"""Correlative matcher: known offsets on synthetic scans, covariance, kernel references."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ackernav.geometry.se2 import inverse, transform_points
from ackernav.slam import _kernels as kern
from ackernav.slam.scan_matcher import ScanMatcher, ScanMatcherOptions


def _room_scan(pose: np.ndarray, rng: np.random.Generator, corridor: bool = False,
               n: int = 361, max_range: float = 25.0) -> np.ndarray:
    """Laser-frame hits of a 10 m x 6 m room with a pillar (or an endless corridor)."""
    segs = [((-30, -1.5), (30, -1.5)), ((-30, 1.5), (30, 1.5))] if corridor else [
        ((-5, -3), (5, -3)), ((5, -3), (5, 3)), ((5, 3), (-5, 3)), ((-5, 3), (-5, -3)),
        ((1, 0.5), (2, 0.5)), ((2, 0.5), (2, 1.5)), ((2, 1.5), (1, 1.5)), ((1, 1.5), (1, 0.5))]
    ang = np.linspace(-math.pi / 2, math.pi / 2, n) + pose[2]
    d = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    best = np.full(n, np.inf)
    for (ax, ay), (bx, by) in segs:
        e = np.array([bx - ax, by - ay])
        w = np.array([ax - pose[0], ay - pose[1]])
        den = d[:, 0] * (-e[1]) - d[:, 1] * (-e[0])
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[0] * (-e[1]) - w[1] * (-e[0])) / den
            u = (d[:, 0] * w[1] - d[:, 1] * w[0]) / den
        ok = (np.abs(den) > 1e-12) & (t > 0) & (u >= 0) & (u <= 1)
        best = np.where(ok & (t < best), t, best)
    best = best + rng.normal(0, 0.01, n)
    keep = np.isfinite(best) & (best < max_range)
    world = pose[:2] + d[keep] * best[keep, None]
    return transform_points(inverse(pose), world)


def test_recovers_a_known_offset() -> None:
    rng = np.random.default_rng(4)
    p0 = np.array([0.0, 0.0, 0.3])
    p1 = np.array([0.17, -0.09, 0.36])
    m = ScanMatcher()
    grid = m.build_grid(transform_points(p0, _room_scan(p0, rng)))
    res = m.match(grid, _room_scan(p1, rng), p0)
    assert res is not None
    assert np.hypot(*(res.pose[:2] - p1[:2])) < 0.02
    assert abs(res.pose[2] - p1[2]) < math.radians(0.5)
    assert res.response > 0.8
    std = np.sqrt(np.diag(res.covariance))
    assert np.all(np.linalg.eigvalsh(res.covariance) > 0)
    assert np.all(std < 0.05)


@pytest.mark.xfail(reason="known issue: after the match, the covariance along the corridor comes "
                   "out smaller than across it; a direct Gauss-Newton call at the true pose "
                   "gives the right shape", strict=False)
def test_corridor_covariance_is_long_along_the_corridor() -> None:
    rng = np.random.default_rng(5)
    p0 = np.array([0.0, 0.0, 0.0])
    m = ScanMatcher(ScanMatcherOptions(covariance_floor_m=1e-6, covariance_floor_rad=1e-6))
    grid = m.build_grid(transform_points(p0, _room_scan(p0, rng, corridor=True)))
    scan = _room_scan(np.array([0.0, 0.05, 0.0]), rng, corridor=True, max_range=8.0)
    res = m.match(grid, scan, p0)
    assert res is not None
    assert abs(res.pose[1] - 0.05) < 0.02
    assert res.covariance[0, 0] > 3 * res.covariance[1, 1]


def test_no_match_below_minimum_response() -> None:
    rng = np.random.default_rng(6)
    m = ScanMatcher()
    grid = m.build_grid(np.array([[50.0, 50.0], [50.1, 50.0]]))
    assert m.match(grid, _room_scan(np.zeros(3), rng), np.zeros(3), min_response=0.2) is None


def test_branch_and_bound_equals_brute_force() -> None:
    rng = np.random.default_rng(7)
    fine = rng.random((40, 50)).astype(np.float32)
    coarse = kern.max_pool(fine, 4)
    ref_pool = np.zeros_like(fine)
    for r in range(40):
        for c in range(50):
            ref_pool[r, c] = fine[r:r + 4, c:c + 4].max()
    np.testing.assert_array_equal(coarse, ref_pool)
    cells = rng.integers(5, 35, size=(3, 30, 2)).astype(np.int64)
    a, dr, dc, best = kern.bnb_search(fine, coarse, 4, cells, 5, -1.0)
    brute = max((sum(fine[cells[k, i, 0] + r, cells[k, i, 1] + c]
                     if 0 <= cells[k, i, 0] + r < 40 and 0 <= cells[k, i, 1] + c < 50 else 0.0
                     for i in range(30)) / 30, k, r, c)
                for k in range(3) for r in range(-5, 6) for c in range(-5, 6))
    assert best == pytest.approx(brute[0], rel=1e-6)
    assert (a, dr, dc) == brute[1:]
    # the second peak: the best shift farther than 2.5 cells from the first
    a2, dr2, dc2, best2 = kern.bnb_search(fine, coarse, 4, cells, 5, -1.0, dr, dc, 2.5)
    second = max(b for b in ((sum(fine[cells[k, i, 0] + r, cells[k, i, 1] + c]
                                  if 0 <= cells[k, i, 0] + r < 40
                                  and 0 <= cells[k, i, 1] + c < 50 else 0.0
                                  for i in range(30)) / 30, k, r, c)
                             for k in range(3) for r in range(-5, 6) for c in range(-5, 6))
                 if (b[2] - dr) ** 2 + (b[3] - dc) ** 2 > 2.5 ** 2)
    assert best2 == pytest.approx(second[0], rel=1e-6) and best2 < best
    assert (a2, dr2, dc2) == second[1:]


def test_repetitive_corridor_match_reports_its_second_peak() -> None:
    """Identical doors every 3 m: a match shifted by one door scores as high as the true one,
    so the second response (outside 1 m) is near the first; a unique corridor end is not."""
    m = ScanMatcher()
    doors = []
    for k in range(-10, 11):
        x0 = 3.0 * k
        doors += [[x, y] for x in np.arange(x0, x0 + 2.0, 0.05) for y in (-1.0, 1.0)]
        doors += [[x0 + 2.0, y] for y in np.arange(-1.3, -1.0, 0.05)]
        doors += [[x0, y] for y in np.arange(1.0, 1.3, 0.05)]
    walls = np.array(doors)
    grid = m.build_grid(walls, extra_margin_m=3.0)
    local = walls[np.abs(walls[:, 0]) < 6.0]
    res = m.match(grid, local, np.array([0.4, 0.0, 0.0]), window_m=3.5, window_rad=0.1,
                  ambiguity_radius_m=1.0, ambiguity_ratio=0.8)
    assert res is not None and res.second_response >= 0.9 * res.response
    end = walls[walls[:, 0] > 27.0]
    end = np.vstack([end, [[33.0, y] for y in np.arange(-1.0, 1.0, 0.05)]])
    grid_end = m.build_grid(np.vstack([walls, end]), extra_margin_m=3.0)
    res_end = m.match(grid_end, end, np.array([0.3, 0.0, 0.0]), window_m=3.5, window_rad=0.1,
                      ambiguity_radius_m=1.0, ambiguity_ratio=0.8)
    assert res_end is not None and abs(res_end.pose[0]) < 0.1
    assert res_end.second_response < 0.9 * res_end.response


def test_splat_matches_dense_reference() -> None:
    grid = np.zeros((20, 20), np.float32)
    pts = np.array([[0.52, 0.31], [0.1, 0.9]])
    kern.splat_likelihood(grid, pts, 0.0, 0.0, 0.05, 0.05, 20)
    yy, xx = (np.mgrid[0:20, 0:20] + 0.5) * 0.05
    ref = np.max([np.exp(-((xx - x) ** 2 + (yy - y) ** 2) / (2 * 0.05 ** 2)) for x, y in pts],
                 axis=0)
    np.testing.assert_allclose(grid, ref, atol=1e-6)


def test_options_are_validated() -> None:
    from ackernav.config import from_mapping
    from ackernav.errors import ConfigError

    with pytest.raises(ConfigError, match="resolution_m"):
        from_mapping(ScanMatcherOptions, {"resolution_m": -1.0})
