"""Refine a localiser's pose by matching the current scan to the static map (Gauss-Newton).

AMCL's estimate is the mean of a particle cloud: a few centimetres off at best, and about a
tenth of a metre in corridors, which is the whole margin of a door 0.2 m wider than the
robot. The refiner minimises the squared signed distance (zero on obstacle boundaries) of the
scan's points to the static map's obstacles with a Gaussian prior at the previous refined
pose carried by odometry (the localiser's pose at the start, or once the two are more than
``max_divergence_m`` apart while the scans stop matching), so directions the scan does not
constrain (along a corridor) follow odometry. Points farther than ``inlier_distance_m`` from
any mapped obstacle (walkers, unmapped boxes) are ignored. A
result with too few inliers, a large residual or a correction beyond the limits is dropped
and the localiser's pose is used unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.maps.grid import OccupancyGrid

__all__ = ["ScanPoseRefiner", "ScanRefinerOptions"]

F = NDArray[np.float64]


@dataclass(frozen=True)
class ScanRefinerOptions:
    """Matching limits; ``enabled: false`` passes the localiser's pose through."""

    enabled: bool = opt(True)
    max_points: int = opt(240, ge=10, le=100_000)
    iterations: int = opt(8, ge=1, le=100)
    inlier_distance_m: float = opt(0.15, gt=0.0, le=2.0)
    point_sigma_m: float = opt(0.03, gt=0.0, le=1.0)
    prior_sigma_xy_m: float = opt(0.15, gt=0.0, le=10.0)
    prior_sigma_yaw_rad: float = opt(0.05, gt=0.0, le=3.2)
    min_inliers: int = opt(40, ge=3, le=100_000)
    max_mean_residual_m: float = opt(0.04, gt=0.0, le=1.0)
    max_correction_m: float = opt(0.3, gt=0.0, le=5.0)
    max_correction_rad: float = opt(0.15, gt=0.0, le=3.2)
    # Start again from the localiser once the two disagree by more than ``max_divergence_m``
    # and no scan has matched for ``max_missed_matches`` calls (or by three times as much).
    max_divergence_m: float = opt(1.0, gt=0.0, le=100.0)
    max_missed_matches: int = opt(40, ge=0, le=100_000)
    occupied_threshold: int = opt(65, ge=1, le=100)


class ScanPoseRefiner:
    """Scan-to-map pose refinement on ``grid``'s signed distance field."""

    def __init__(self, grid: OccupancyGrid, options: ScanRefinerOptions | None = None) -> None:
        from scipy.ndimage import distance_transform_edt

        self.options = options or ScanRefinerOptions()
        g = grid.geometry
        self._res = g.resolution_m
        self._origin = np.array([g.origin_x_m, g.origin_y_m])
        occ = np.asarray(grid.data) >= self.options.occupied_threshold
        half = 0.5 * self._res
        outside = distance_transform_edt(~occ) * self._res - half
        inside = distance_transform_edt(occ) * self._res - half
        self._sdf = np.where(occ, -inside, outside).astype(np.float64)
        gy, gx = np.gradient(self._sdf, self._res)
        self._gx, self._gy = gx, gy
        self.accepted = 0
        self.rejected = 0
        self.missed = 0          # consecutive rejections

    def _sample(self, xy: F) -> tuple[F, F, F]:
        from scipy.ndimage import map_coordinates

        c = (xy - self._origin) / self._res - 0.5
        coords = np.stack([c[:, 1], c[:, 0]])
        d = map_coordinates(self._sdf, coords, order=1, mode="nearest")
        gx = map_coordinates(self._gx, coords, order=1, mode="nearest")
        gy = map_coordinates(self._gy, coords, order=1, mode="nearest")
        return d, gx, gy

    def refine(self, prior: F, guess: F, points_base: F) -> F | None:
        """The refined pose near ``prior`` (map frame) from ``guess``, or
        None when the match is not trustworthy; ``points_base`` are scan points (N, 2)."""
        o = self.options
        if not o.enabled:
            return None
        pts = np.asarray(points_base, dtype=float).reshape(-1, 2)
        if len(pts) < o.min_inliers:
            self._reject()
            return None
        if len(pts) > o.max_points:
            pts = pts[np.linspace(0, len(pts) - 1, o.max_points).astype(np.int64)]
        p0 = np.asarray(prior, dtype=float)
        p = np.asarray(guess, dtype=float).copy()
        w_pt = 1.0 / o.point_sigma_m**2
        lam = np.diag([1.0 / o.prior_sigma_xy_m**2] * 2 + [1.0 / o.prior_sigma_yaw_rad**2])
        inl = np.zeros(len(pts), dtype=bool)
        r = np.zeros(len(pts))
        for _ in range(o.iterations):
            c, s = math.cos(p[2]), math.sin(p[2])
            wx = c * pts[:, 0] - s * pts[:, 1] + p[0]
            wy = s * pts[:, 0] + c * pts[:, 1] + p[1]
            r, gx, gy = self._sample(np.stack([wx, wy], axis=1))
            inl = np.abs(r) < o.inlier_distance_m
            if np.count_nonzero(inl) < o.min_inliers:
                self._reject()
                return None
            dth = gx * (-s * pts[:, 0] - c * pts[:, 1]) + gy * (c * pts[:, 0] - s * pts[:, 1])
            jac = np.stack([gx, gy, dth], axis=1)[inl]
            ri = r[inl]
            dp = p - p0
            dp[2] = (dp[2] + math.pi) % (2.0 * math.pi) - math.pi
            h = w_pt * jac.T @ jac + lam
            grad = w_pt * jac.T @ ri + lam @ dp
            step = -np.linalg.solve(h, grad)
            p = p + step
            if abs(step[0]) + abs(step[1]) < 1e-4 and abs(step[2]) < 1e-4:
                break
        if np.count_nonzero(inl) < o.min_inliers or float(np.mean(np.abs(r[inl]))) > (
                o.max_mean_residual_m):
            self._reject()
            return None
        dyaw = (p[2] - p0[2] + math.pi) % (2.0 * math.pi) - math.pi
        if math.hypot(p[0] - p0[0], p[1] - p0[1]) > o.max_correction_m or abs(dyaw) > (
                o.max_correction_rad):
            self._reject()
            return None
        p[2] = (p[2] + math.pi) % (2.0 * math.pi) - math.pi
        self.accepted += 1
        self.missed = 0
        return p

    def _reject(self) -> None:
        """Count a rejected match."""
        self.rejected += 1
        self.missed += 1
