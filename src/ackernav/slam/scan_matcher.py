"""Correlative scan-to-map matching (Olson 2009, as Karto and Cartographer do it): an exact
two-level branch-and-bound search over a window of poses on a blurred likelihood grid,
refined by Gauss-Newton on the bilinearly interpolated grid, with a response and a
covariance."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ackernav.config import opt
from ackernav.slam import _kernels as kern

__all__ = [
    "LikelihoodGrid",
    "MatchResult",
    "ScanMatcher",
    "ScanMatcherOptions",
    "downsample_points",
    "scan_points",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ScanMatcherOptions:
    """Search window, grid and refinement settings of the correlative matcher."""

    resolution_m: float = opt(0.05, gt=0.0, le=1.0, doc="likelihood grid cell size")
    smear_deviation_m: float = opt(0.06, gt=0.0, le=1.0, doc="Gaussian blur of map points")
    search_window_m: float = opt(0.3, ge=0.0, le=20.0, doc="half-width of the xy window")
    search_window_rad: float = opt(0.25, ge=0.0, le=math.pi, doc="half-width of the yaw window")
    coarse_block_cells: int = opt(8, ge=1, le=64, doc="branch-and-bound block (cells)")
    refine_iterations: int = opt(12, ge=0, le=100, doc="Gauss-Newton iterations")
    max_refine_shift_m: float = opt(0.1, ge=0.0, le=5.0, doc="refinement may move this far")
    point_spacing_m: float = opt(0.05, ge=0.0, le=1.0, doc="downsampling voxel of the scan")
    covariance_floor_m: float = opt(0.01, gt=0.0, le=1.0, doc="minimum xy std of a match")
    covariance_floor_rad: float = opt(0.003, gt=0.0, le=1.0, doc="minimum yaw std of a match")


@dataclass(frozen=True)
class MatchResult:
    """Matched pose ``(x, y, yaw)``, correlative response in [0, 1] (mean likelihood of the
    scan points), refined response, a 3x3 covariance of the pose, and the best response of a
    pose farther than the ambiguity radius from it (0 when not searched or below the ratio),
    and whether the best shift lies on the border of the search window."""

    pose: FloatArray
    response: float
    refined_response: float
    covariance: FloatArray
    second_response: float = 0.0
    at_window_edge: bool = False


@dataclass(frozen=True)
class LikelihoodGrid:
    """A blurred hit-likelihood grid and its max-pooled bound grid (immutable)."""

    fine: NDArray[np.float32]
    coarse: NDArray[np.float32]
    origin_x_m: float
    origin_y_m: float
    resolution_m: float
    block: int

    @classmethod
    def from_points(cls, points: ArrayLike, resolution_m: float, sigma_m: float, block: int,
                    margin_m: float) -> LikelihoodGrid:
        """Build the grid covering ``points`` (world ``(N, 2)``) plus ``margin_m``."""
        pts = np.ascontiguousarray(np.asarray(points, dtype=float).reshape(-1, 2))
        if pts.shape[0] == 0:
            pts = np.zeros((1, 2))
        lo = pts.min(axis=0) - margin_m
        hi = pts.max(axis=0) + margin_m
        w = int(math.ceil((hi[0] - lo[0]) / resolution_m)) + 1
        h = int(math.ceil((hi[1] - lo[1]) / resolution_m)) + 1
        fine = np.zeros((h, w), dtype=np.float32)
        radius = max(1, int(math.ceil(3.0 * sigma_m / resolution_m)))
        kern.splat_likelihood(fine, pts, float(lo[0]), float(lo[1]), resolution_m, sigma_m, radius)
        coarse = kern.max_pool(fine, block) if block > 1 else fine
        return cls(fine, coarse, float(lo[0]), float(lo[1]), resolution_m, block)

    def cells(self, points: FloatArray) -> NDArray[np.int64]:
        """(row, col) cells of world points ``(..., 2)``."""
        col = np.floor((points[..., 0] - self.origin_x_m) / self.resolution_m)
        row = np.floor((points[..., 1] - self.origin_y_m) / self.resolution_m)
        return np.stack([row, col], axis=-1).astype(np.int64)


def scan_points(ranges: ArrayLike, angle_min: float, angle_increment: float,
                range_min: float, range_max: float) -> FloatArray:
    """Finite hits with ``range_min <= r <= range_max`` as ``(N, 2)`` laser-frame points."""
    r = np.asarray(ranges, dtype=float)
    a = angle_min + np.arange(r.size) * angle_increment
    ok = np.isfinite(r) & (r >= range_min) & (r <= range_max)
    return np.stack([r[ok] * np.cos(a[ok]), r[ok] * np.sin(a[ok])], axis=1)


def downsample_points(points: FloatArray, spacing_m: float) -> FloatArray:
    """Keep one point per ``spacing_m`` voxel (the first in scan order)."""
    if spacing_m <= 0.0 or points.shape[0] == 0:
        return points
    keys = np.floor(points / spacing_m).astype(np.int64)
    # One int64 key per voxel (same voxels as unique rows of ``keys``, 1-D unique is faster).
    k0 = keys[:, 0] - keys[:, 0].min()
    k1 = keys[:, 1] - keys[:, 1].min()
    _, first = np.unique(k0 * (int(k1.max()) + 1) + k1, return_index=True)
    return points[np.sort(first)]


def _rotated(points: FloatArray, x: float, y: float, yaws: FloatArray) -> FloatArray:
    c = np.cos(yaws)[:, None]
    s = np.sin(yaws)[:, None]
    px, py = points[None, :, 0], points[None, :, 1]
    return np.stack([x + c * px - s * py, y + s * px + c * py], axis=-1)


class ScanMatcher:
    """Match laser-frame points against a :class:`LikelihoodGrid` around a pose guess."""

    def __init__(self, options: ScanMatcherOptions | None = None) -> None:
        self.options = options or ScanMatcherOptions()

    def build_grid(self, points_world: ArrayLike, extra_margin_m: float = 0.0
                   ) -> LikelihoodGrid:
        """The likelihood grid of world points, with room for the search window."""
        o = self.options
        margin = 3.0 * o.smear_deviation_m + o.search_window_m + extra_margin_m + o.resolution_m
        return LikelihoodGrid.from_points(points_world, o.resolution_m, o.smear_deviation_m,
                                          o.coarse_block_cells, margin)

    def match(self, grid: LikelihoodGrid, points: ArrayLike, guess: ArrayLike,
              window_m: float | None = None, window_rad: float | None = None,
              min_response: float = 0.0, ambiguity_radius_m: float = 0.0,
              ambiguity_ratio: float = 1.0, ambiguity_window_m: float | None = None
              ) -> MatchResult | None:
        """Best pose of ``points`` (laser/base frame) near ``guess``; None if no pose in the
        window reaches ``min_response``. With ``ambiguity_radius_m > 0`` the window is searched
        again outside that radius of the best shift (over ``ambiguity_window_m`` about the
        guess when given, else the same window): ``second_response`` is the best there if it
        reaches ``ambiguity_ratio`` x the best response (a repetitive place), else 0."""
        o = self.options
        pts = downsample_points(np.asarray(points, dtype=float).reshape(-1, 2),
                                o.point_spacing_m)
        if pts.shape[0] < 3:
            return None
        g = np.asarray(guess, dtype=float).reshape(3)
        win_m = o.search_window_m if window_m is None else window_m
        win_rad = o.search_window_rad if window_rad is None else window_rad
        res = grid.resolution_m
        reach = float(np.percentile(np.hypot(pts[:, 0], pts[:, 1]), 90))
        step = min(0.05, res / max(reach, res))
        n_half = int(math.ceil(win_rad / step)) if win_rad > 0 else 0
        yaws = g[2] + step * np.arange(-n_half, n_half + 1)
        world = _rotated(pts, float(g[0]), float(g[1]), yaws)
        cells = np.ascontiguousarray(grid.cells(world))
        window = int(math.ceil(win_m / res))
        a, dr, dc, best = kern.bnb_search(grid.fine, grid.coarse, grid.block, cells, window,
                                       float(min_response) - 1e-12)
        if a < 0:
            return None
        second = 0.0
        if ambiguity_radius_m > 0.0:
            wide = window if ambiguity_window_m is None else max(
                window, int(math.ceil(ambiguity_window_m / res)))
            a2, _, _, best2 = kern.bnb_search(grid.fine, grid.coarse, grid.block, cells, wide,
                                              ambiguity_ratio * float(best) - 1e-12, dr, dc,
                                              ambiguity_radius_m / res)
            second = float(best2) if a2 >= 0 else 0.0
        coarse_pose = np.array([g[0] + dc * res, g[1] + dr * res, yaws[a]])
        # a peak on the window's border may be the slope of one outside it
        edge = (window > 0 and max(abs(dr), abs(dc)) >= window - 1) or \
            (n_half > 0 and a in (0, yaws.size - 1))
        return self._refine(grid, pts, coarse_pose, float(best), second, bool(edge))

    def _refine(self, grid: LikelihoodGrid, pts: FloatArray, pose: FloatArray,
                response: float, second: float = 0.0, edge: bool = False) -> MatchResult:
        o = self.options
        grid_args = (grid.fine, grid.origin_x_m, grid.origin_y_m, grid.resolution_m,
                     np.ascontiguousarray(pts))
        _, H0, mean0 = kern.gn_refine(*grid_args, pose, 0)
        refined, H, mean_m = kern.gn_refine(*grid_args, pose, o.refine_iterations)
        moved = math.hypot(refined[0] - pose[0], refined[1] - pose[1])
        if not np.all(np.isfinite(refined)) or moved > o.max_refine_shift_m or mean_m < mean0:
            refined, H, mean_m = pose.copy(), H0, mean0
        refined[2] = (refined[2] + math.pi) % (2 * math.pi) - math.pi
        return MatchResult(refined, response, float(mean_m),
                           self._covariance(H, mean_m, pts.shape[0]), second, edge)

    def _covariance(self, H: FloatArray, mean_m: float, n: int) -> FloatArray:
        """Residual-scaled inverse Gauss-Newton Hessian, floored per axis."""
        o = self.options
        sigma2 = max((1.0 - mean_m) ** 2, 1e-4) * n / max(n - 3, 1)
        floor = np.diag([o.covariance_floor_m ** 2, o.covariance_floor_m ** 2,
                         o.covariance_floor_rad ** 2])
        try:
            cov = sigma2 * np.linalg.inv(H + np.diag([1e-6, 1e-6, 1e-6]))
        except np.linalg.LinAlgError:
            cov = np.diag([1.0, 1.0, 1.0])
        cov = 0.5 * (cov + cov.T)
        w, v = np.linalg.eigh(cov)
        w = np.clip(w, 1e-12, 1e6)
        cov = (v * w) @ v.T
        return np.asarray(cov + floor)
