"""Laser odometry: wheel odometry corrected by matching each scan against a local map.

The map is made of keyframes (scan points placed with corrected poses); a keyframe is added
when the robot is more than ``keyframe_distance_m`` (or ``keyframe_heading_rad``) from every
keyframe it has, so a robot that comes back (a parking manoeuvre after the search drive)
is matched against the map it built on its first pass, which keeps its pose consistent with
what it saw there. Between matches the wheel odometry increment predicts the pose. The map
grows incrementally: a new keyframe's points are splatted into a grid on a fixed lattice
(grown in ``grow_m`` steps) and only the coarse cells they touch are pooled again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.geometry.se2 import compose, relative, transform_points, wrap_angle
from ackernav.robot.interface import LaserScan
from ackernav.slam import _kernels as kern
from ackernav.slam.scan_matcher import LikelihoodGrid, ScanMatcher, ScanMatcherOptions

__all__ = ["LaserOdometry", "LaserOdometryOptions"]


@dataclass(frozen=True)
class LaserOdometryOptions:
    """Matcher grid, window, keyframing and acceptance of laser odometry."""

    resolution_m: float = opt(0.02, gt=0.0, le=0.5)
    smear_deviation_m: float = opt(0.02, gt=0.0, le=0.5)
    search_window_m: float = opt(0.10, ge=0.0, le=2.0)
    search_window_rad: float = opt(0.05, ge=0.0, le=1.0)
    point_spacing_m: float = opt(0.03, gt=0.0, le=0.5)
    max_range_m: float = opt(8.0, gt=0.0, le=60.0)
    keyframe_distance_m: float = opt(0.3, gt=0.0, le=10.0)
    keyframe_heading_rad: float = opt(0.15, gt=0.0, le=math.pi)
    max_keyframes: int = opt(200, ge=1, le=10_000)
    min_response: float = opt(0.3, ge=0.0, le=1.0)
    match_every: int = opt(2, ge=1, le=100)
    grow_m: float = opt(4.0, gt=0.0, le=100.0)


class LaserOdometry:
    """Feed ``update(scan, odom_pose)``; read the corrected pose (odom frame at start)."""

    def __init__(self, laser_mount: NDArray[np.float64],
                 options: LaserOdometryOptions | None = None) -> None:
        self.options = options or LaserOdometryOptions()
        o = self.options
        self.matcher = ScanMatcher(ScanMatcherOptions(
            resolution_m=o.resolution_m, smear_deviation_m=o.smear_deviation_m,
            search_window_m=o.search_window_m, search_window_rad=o.search_window_rad,
            point_spacing_m=o.point_spacing_m))
        self.mount = np.asarray(laser_mount, dtype=float)
        self.pose = np.zeros(3)
        self._last_odom: NDArray[np.float64] | None = None
        self._keyframes: list[NDArray[np.float64]] = []
        self._points: list[NDArray[np.float64]] = []
        self._grid: LikelihoodGrid | None = None
        self._n = 0
        self.matches = 0
        self.rejected = 0

    def predict(self, odom_pose: NDArray[np.float64]) -> NDArray[np.float64]:
        """Move the pose by the wheel-odometry increment since the last call."""
        od = np.asarray(odom_pose, dtype=float)
        if self._last_odom is None:
            self.pose = od.copy()
        else:
            self.pose = compose(self.pose, relative(self._last_odom, od))
        self._last_odom = od.copy()
        return self.pose

    def update(self, scan: LaserScan, odom_pose: NDArray[np.float64]) -> NDArray[np.float64]:
        """Predict with odometry, match ``scan`` against the map, maybe add a keyframe."""
        o = self.options
        self.predict(odom_pose)
        self._n += 1
        pts = transform_points(self.mount, scan.points(o.max_range_m))
        if pts.shape[0] < 10:
            return self.pose
        if self._grid is not None and self._n % o.match_every == 0:
            res = self.matcher.match(self._grid, pts, self.pose, min_response=o.min_response)
            if res is None:
                self.rejected += 1
            else:
                self.pose = res.pose
                self.matches += 1
        if self._needs_keyframe():
            self._add_keyframe(pts)
        return self.pose

    def _needs_keyframe(self) -> bool:
        o = self.options
        if not self._keyframes:
            return True
        kf = np.asarray(self._keyframes)
        d = np.hypot(kf[:, 0] - self.pose[0], kf[:, 1] - self.pose[1])
        a = np.abs(np.asarray(wrap_angle(kf[:, 2] - self.pose[2])))
        near = (d < o.keyframe_distance_m) & (a < o.keyframe_heading_rad)
        return not bool(np.any(near))

    def _add_keyframe(self, pts_base: NDArray[np.float64]) -> None:
        o = self.options
        self._keyframes.append(self.pose.copy())
        self._points.append(transform_points(self.pose, pts_base))
        if len(self._keyframes) > o.max_keyframes:
            self._keyframes.pop(0)
            self._points.pop(0)
            self._grid = None  # forget the oldest points: rebuild from the rest
            self._grid = self._splat(np.vstack(self._points))
        else:
            self._grid = self._splat(self._points[-1])

    def _splat(self, pts: NDArray[np.float64]) -> LikelihoodGrid:
        """The map grid with ``pts`` (world) added: the grid grows on its lattice to hold
        them with the matcher's margin, and the coarse grid is re-pooled where they land."""
        mo = self.matcher.options
        res, sigma, block = mo.resolution_m, mo.smear_deviation_m, mo.coarse_block_cells
        margin = 3.0 * sigma + mo.search_window_m + res
        lo = pts.min(axis=0) - margin
        hi = pts.max(axis=0) + margin
        g = self._grid
        if g is None:
            pad = self.options.grow_m
            ox, oy = float(lo[0] - pad), float(lo[1] - pad)
            w = int(math.ceil((hi[0] - ox + pad) / res)) + 1
            h = int(math.ceil((hi[1] - oy + pad) / res)) + 1
            fine = np.zeros((h, w), dtype=np.float32)
            coarse = np.zeros((h, w), dtype=np.float32)
        else:
            fine, coarse, ox, oy = g.fine, g.coarse, g.origin_x_m, g.origin_y_m
            fine, coarse, ox, oy = self._grown(fine, coarse, ox, oy, lo, hi)
        radius = max(1, int(math.ceil(3.0 * sigma / res)))
        kern.splat_likelihood(fine, np.ascontiguousarray(pts), ox, oy, res, sigma, radius)
        if block > 1:
            h, w = fine.shape
            c0 = max(int(math.floor((float(pts[:, 0].min()) - ox) / res)) - radius - block, 0)
            c1 = min(int(math.floor((float(pts[:, 0].max()) - ox) / res)) + radius + 1, w - 1)
            r0 = max(int(math.floor((float(pts[:, 1].min()) - oy) / res)) - radius - block, 0)
            r1 = min(int(math.floor((float(pts[:, 1].max()) - oy) / res)) + radius + 1, h - 1)
            pooled = kern.max_pool(np.ascontiguousarray(fine[r0:r1 + block, c0:c1 + block]),
                                   block)
            coarse[r0:r1 + 1, c0:c1 + 1] = pooled[:r1 - r0 + 1, :c1 - c0 + 1]
        else:
            coarse = fine
        return LikelihoodGrid(fine, coarse, ox, oy, res, block)

    def _grown(self, fine: NDArray[np.float32], coarse: NDArray[np.float32], ox: float,
               oy: float, lo: NDArray[np.float64], hi: NDArray[np.float64]
               ) -> tuple[NDArray[np.float32], NDArray[np.float32], float, float]:
        """The grids enlarged (on the same lattice, by at least ``grow_m``) to cover
        [lo, hi]; unchanged if they already do."""
        res = self.matcher.options.resolution_m
        h, w = fine.shape
        steps = int(math.ceil(self.options.grow_m / res))
        left = max(int(math.ceil((ox - lo[0]) / res)), 0)
        down = max(int(math.ceil((oy - lo[1]) / res)), 0)
        right = max(int(math.ceil((hi[0] - (ox + (w - 1) * res)) / res)), 0)
        up = max(int(math.ceil((hi[1] - (oy + (h - 1) * res)) / res)), 0)
        if not (left or down or right or up):
            return fine, coarse, ox, oy
        left, down, right, up = (steps + n if n else 0 for n in (left, down, right, up))
        big_f = np.zeros((h + down + up, w + left + right), dtype=np.float32)
        big_c = np.zeros_like(big_f)
        big_f[down:down + h, left:left + w] = fine
        big_c[down:down + h, left:left + w] = coarse
        # New cells are 0 and the grids are >= 0, so pooled values at the old border hold.
        return big_f, big_c, ox - left * res, oy - down * res
