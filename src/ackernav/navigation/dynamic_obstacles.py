"""Moving obstacles: scan points the static map does not explain, clustered, tracked from
scan to scan with a constant-velocity estimate, and checked against the robot's own
predicted sweep so the robot yields *before* a pedestrian crosses its path (a collision
monitor that only looks at where things are now lets a walker run into the robot's side).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from ackernav.config import opt
from ackernav.geometry.footprint import Footprint
from ackernav.maps.grid import OccupancyGrid
from ackernav.robot.kinematics import arc_step

__all__ = ["DynamicObstacleOptions", "DynamicObstacleTracker", "Track"]


@dataclass(frozen=True)
class DynamicObstacleOptions:
    """Association, velocity smoothing and prediction horizon."""

    static_tolerance_m: float = opt(0.25, gt=0.0, le=2.0)
    cluster_cell_m: float = opt(0.3, gt=0.0, le=5.0)
    max_range_m: float = opt(8.0, gt=0.0, le=100.0)
    association_m: float = opt(0.6, gt=0.0, le=5.0)
    velocity_smoothing: float = opt(0.5, gt=0.0, le=1.0)
    min_speed_mps: float = opt(0.3, ge=0.0, le=10.0)
    min_hits: int = opt(8, ge=1, le=1000)
    min_travel_m: float = opt(0.4, ge=0.0, le=10.0)
    horizon_s: float = opt(3.0, gt=0.0, le=20.0)
    step_s: float = opt(0.1, gt=0.0, le=1.0)
    radius_m: float = opt(0.35, gt=0.0, le=5.0)
    margin_m: float = opt(0.3, ge=0.0, le=5.0)
    max_track_age_s: float = opt(0.5, gt=0.0, le=10.0)


@dataclass
class Track:
    """One tracked moving cluster (map frame)."""

    xy: NDArray[np.float64]
    v: NDArray[np.float64] = field(default_factory=lambda: np.zeros(2))
    t_s: float = 0.0
    hits: int = 1
    origin: NDArray[np.float64] = field(default_factory=lambda: np.zeros(2))


class DynamicObstacleTracker:
    """Tracks clusters of unmapped scan points and predicts conflicts with the robot."""

    def __init__(self, static_map: OccupancyGrid, options: DynamicObstacleOptions | None = None
                 ) -> None:
        self.options = options or DynamicObstacleOptions()
        g = static_map.geometry
        occupied = static_map.data >= 65
        self._dist = ndimage.distance_transform_edt(~occupied) * g.resolution_m
        self._geometry = g
        self.tracks: list[Track] = []

    def explained(self, pts: NDArray[np.float64]) -> NDArray[np.bool_]:
        """True for points within ``static_tolerance_m`` of an obstacle of the static map."""
        rc = self._geometry.world_to_cell(pts)
        inside = self._geometry.contains(rc)
        d = np.full(len(pts), np.inf)
        d[inside] = self._dist[rc[inside, 0], rc[inside, 1]]
        return np.asarray(d <= self.options.static_tolerance_m, dtype=bool)

    def is_mover(self, track: Track) -> bool:
        """A track seen often enough, moving now, and displaced from where it was first seen
        (jitter of a static obstacle gives a velocity but no displacement)."""
        o = self.options
        return (track.hits >= o.min_hits and float(np.hypot(*track.v)) >= o.min_speed_mps
                and float(np.hypot(*(track.xy - track.origin))) >= o.min_travel_m)

    def update(self, t_s: float, points_map: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Add one scan's points (map frame); returns which of them belong to a mover (the
        navigator keeps those out of its costmaps: a walker is yielded to, not planned
        round, and does not leave a trail of marks)."""
        o = self.options
        all_pts = np.asarray(points_map, dtype=float).reshape(-1, 2)
        unmapped = ~self.explained(all_pts)
        pts = all_pts[unmapped]
        centres: list[NDArray[np.float64]] = []
        labels = np.zeros(len(pts), dtype=np.int64)
        if len(pts):
            # Single-linkage clusters: points closer than cluster_cell_m belong together.
            from scipy.sparse import coo_matrix
            from scipy.sparse.csgraph import connected_components
            from scipy.spatial import cKDTree

            pairs = cKDTree(pts).query_pairs(o.cluster_cell_m, output_type="ndarray")
            n = len(pts)
            graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])),
                               shape=(n, n)) if len(pairs) else coo_matrix((n, n))
            _, labels = connected_components(graph, directed=False)
            for k in range(int(labels.max()) + 1):
                centres.append(pts[labels == k].mean(axis=0))
        alive = [tr for tr in self.tracks if t_s - tr.t_s <= o.max_track_age_s]
        new_tracks: list[Track] = []
        used = set()
        moving = np.zeros(len(centres), dtype=bool)
        for k, c in enumerate(centres):
            best, best_d = None, o.association_m
            for i, tr in enumerate(alive):
                if i in used:
                    continue
                pred = tr.xy + tr.v * (t_s - tr.t_s)
                d = float(np.hypot(*(c - pred)))
                if d < best_d:
                    best, best_d = i, d
            if best is None:
                new_tracks.append(Track(c.copy(), np.zeros(2), t_s, 1, c.copy()))
                continue
            used.add(best)
            tr = alive[best]
            dt = t_s - tr.t_s
            if dt > 1e-6:
                a = o.velocity_smoothing
                tr.v = (1 - a) * tr.v + a * (c - tr.xy) / dt
            tr.xy, tr.t_s, tr.hits = c.copy(), t_s, tr.hits + 1
            new_tracks.append(tr)
            moving[k] = self.is_mover(tr)
        self.tracks = new_tracks
        mask = np.zeros(len(all_pts), dtype=bool)
        if len(pts):
            mask[np.flatnonzero(unmapped)] = moving[labels]
        return mask

    def movers(self) -> NDArray[np.float64]:
        """The moving tracks as rows ``x, y, vx, vy`` (map frame)."""
        rows = [(*tr.xy, *tr.v) for tr in self.tracks if self.is_mover(tr)]
        return np.asarray(rows, dtype=float).reshape(-1, 4)

    def time_to_conflict(self, pose: NDArray[np.float64], v_mps: float, steer_rad: float,
                         footprint: Footprint, wheelbase_m: float) -> float:
        """Seconds until a moving track, at constant velocity, comes within its radius plus
        the margin of the robot's footprint driven at (v, steer); inf if not in the horizon."""
        o = self.options
        movers = [tr for tr in self.tracks if self.is_mover(tr)]
        if not movers:
            return math.inf
        n = int(o.horizon_s / o.step_s)
        p = np.asarray(pose, dtype=float)
        reach = o.radius_m + o.margin_m
        for i in range(n + 1):
            t = i * o.step_s
            if i:
                p = arc_step(p, v_mps, steer_rad, o.step_s, wheelbase_m)
            c, s = math.cos(p[2]), math.sin(p[2])
            for tr in movers:
                q = tr.xy + tr.v * t
                dx, dy = q[0] - p[0], q[1] - p[1]
                lx, ly = c * dx + s * dy, -s * dx + c * dy
                ex = max(-footprint.rear_m - lx, 0.0, lx - footprint.front_m)
                ey = max(abs(ly) - footprint.width_m / 2, 0.0)
                if math.hypot(ex, ey) < reach:
                    return t
        return math.inf

