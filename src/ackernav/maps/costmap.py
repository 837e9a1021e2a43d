"""Nav2-style layered costmaps: static layer, obstacle layer (ray-traced marking and
clearing with memory) and inflation, as a global costmap in the map frame and a rolling
local costmap in the odom frame.

Inflation uses the footprint radii about the footprint centre (``wheelbase/2`` ahead of
base_link, docs/conventions.md): a cell's cost is the cost of putting the footprint *centre*
there; ``footprint_cost`` converts base_link poses to centres itself.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ackernav.config import opt
from ackernav.errors import ConfigError
from ackernav.geometry.footprint import Footprint
from ackernav.maps._kernels import raytrace_update
from ackernav.maps.grid import (
    FREE_SPACE,
    LETHAL_OBSTACLE,
    NO_INFORMATION,
    Costmap2D,
    GridGeometry,
    OccupancyGrid,
)
from ackernav.maps.inflation import inflate
from ackernav.robot.interface import LaserScan

__all__ = ["CostmapOptions", "GlobalCostmap", "LocalCostmap", "costmap_from_grid",
           "static_layer"]

_T = TypeVar("_T", bound=np.generic)


@dataclass(frozen=True)
class CostmapOptions:
    """Costmap parameters (Nav2 names). ``obstacle_memory_s`` 0 keeps a seen obstacle until a
    beam clears it (Nav2); > 0 also forgets marks not refreshed for that long."""

    resolution: float = opt(0.05, gt=0.0, le=10.0)
    width_m: float = opt(9.0, gt=0.0)
    height_m: float = opt(9.0, gt=0.0)
    rolling_window: bool = opt(True)
    track_unknown_space: bool = opt(False)
    inflation_radius: float = opt(0.55, ge=0.0)
    cost_scaling_factor: float = opt(10.0, ge=0.0)
    obstacle_max_range: float = opt(2.5, gt=0.0)
    obstacle_min_range: float = opt(0.0, ge=0.0)
    raytrace_max_range: float = opt(3.0, gt=0.0)
    raytrace_min_range: float = opt(0.0, ge=0.0)
    inf_is_valid: bool = opt(False)
    obstacle_memory_s: float = opt(0.0, ge=0.0)
    lethal_threshold: int = opt(100, ge=1, le=100)

    def __post_init__(self) -> None:
        if self.obstacle_min_range > self.obstacle_max_range:
            raise ConfigError("obstacle_min_range must not exceed obstacle_max_range")
        if self.raytrace_min_range > self.raytrace_max_range:
            raise ConfigError("raytrace_min_range must not exceed raytrace_max_range")


def static_layer(grid: OccupancyGrid, lethal_threshold: int = 100,
                 track_unknown_space: bool = True) -> NDArray[np.uint8]:
    """Nav2 static layer: 254 where occupancy >= threshold, 255 (or 0) where unknown, else 0."""
    d = grid.data
    out = np.zeros(d.shape, np.uint8)
    if track_unknown_space:
        out[d < 0] = NO_INFORMATION
    out[d >= lethal_threshold] = LETHAL_OBSTACLE
    return out


def costmap_from_grid(grid: OccupancyGrid, footprint: Footprint,
                      inflation_radius_m: float = 0.55, cost_scaling_factor: float = 10.0,
                      *, lethal_threshold: int = 100,
                      track_unknown_space: bool = True) -> Costmap2D:
    """Static layer + inflation of an occupancy grid, for planners."""
    layer = static_layer(grid, lethal_threshold, track_unknown_space)
    r_in = footprint.inscribed_radius_center_m
    data = inflate(layer == LETHAL_OBSTACLE, grid.geometry.resolution_m, inflation_radius_m,
                   cost_scaling_factor, r_in, layer == NO_INFORMATION)
    return Costmap2D(grid.geometry, data, inflation_radius_m, cost_scaling_factor, r_in)


class _LayeredCostmap:
    """Shared state and update of the global and local costmaps."""

    def __init__(self, options: CostmapOptions, footprint: Footprint,
                 geometry: GridGeometry, static: NDArray[np.uint8] | None) -> None:
        self.options = options
        self.footprint = footprint
        self._geometry = geometry
        self._static = static
        self._default = NO_INFORMATION if options.track_unknown_space else FREE_SPACE
        shape = (geometry.height, geometry.width)
        self._obstacles = np.full(shape, self._default, np.uint8)
        self._stamp = np.zeros(shape, np.float64)
        self._master = self._combine()
        self._costs = self._inflate(self._master)

    # Public view ----------------------------------------------------------------------
    @property
    def geometry(self) -> GridGeometry:
        """Where the costmap lies now."""
        return self._geometry

    @property
    def costmap(self) -> Costmap2D:
        """The inflated costmap (Nav2 cost values)."""
        r_in = self.footprint.inscribed_radius_center_m
        return Costmap2D(self._geometry, self._costs.copy(), self.options.inflation_radius,
                         self.options.cost_scaling_factor, r_in)

    @property
    def master(self) -> NDArray[np.uint8]:
        """Static and obstacle layers combined, before inflation (a copy)."""
        return self._master.copy()

    @property
    def obstacle_layer(self) -> NDArray[np.uint8]:
        """The obstacle layer: 254 seen, 0 cleared, 255 (or 0) never seen (a copy)."""
        return self._obstacles.copy()

    @property
    def lethal_mask(self) -> NDArray[np.bool_]:
        """Lethal cells of the combined layers."""
        mask: NDArray[np.bool_] = self._master == LETHAL_OBSTACLE
        return mask

    def reset(self) -> None:
        """Forget every observation (Nav2's clear costmap)."""
        self._obstacles[:] = self._default
        self._master = self._combine()
        self._costs = self._inflate(self._master)

    # Update ---------------------------------------------------------------------------
    def update(self, scan: LaserScan, laser_pose: ArrayLike, robot_pose: ArrayLike) -> None:
        """Clear and mark from one scan (laser and robot poses in this costmap's frame)."""
        lp = np.asarray(laser_pose, dtype=float).reshape(3)
        rp = np.asarray(robot_pose, dtype=float).reshape(3)
        self._before_update(rp)
        o, g = self.options, self._geometry
        res = g.resolution_m
        now_s = scan.stamp_ns * 1e-9
        r = scan.ranges.astype(np.float64)
        ang = lp[2] + scan.angle_min + np.arange(r.size) * scan.angle_increment
        hit = np.isfinite(r) & (r >= scan.range_min) & (r <= scan.range_max)
        beyond = (np.isposinf(r) | (np.isfinite(r) & (r > scan.range_max))) if o.inf_is_valid \
            else np.zeros(r.size, np.bool_)
        use = hit | beyond
        rr = np.where(hit, r, min(o.raytrace_max_range, scan.range_max))[use]
        a = ang[use]
        su = (lp[0] - g.origin_x_m) / res
        sw = (lp[1] - g.origin_y_m) / res
        ends = np.empty((rr.size, 2))
        ends[:, 0] = su + rr * np.cos(a) / res
        ends[:, 1] = sw + rr * np.sin(a) / res
        keep_end = hit[use]
        mark = keep_end & (rr >= o.obstacle_min_range) & (rr <= o.obstacle_max_range)
        clear_max = np.full(rr.size, o.raytrace_max_range / res)
        if o.obstacle_memory_s > 0.0:
            old = (self._obstacles == LETHAL_OBSTACLE) & (now_s - self._stamp > o.obstacle_memory_s)
            self._obstacles[old] = self._default
        raytrace_update(self._obstacles, self._stamp, su, sw, np.ascontiguousarray(ends),
                        mark, keep_end, clear_max, o.raytrace_min_range / res,
                        FREE_SPACE, now_s)
        reach = max(o.obstacle_max_range, o.raytrace_max_range) / res
        self._master = self._combine()
        self._refresh_costs((sw - reach, sw + reach, su - reach, su + reach),
                            o.obstacle_memory_s > 0.0)

    # Hooks ----------------------------------------------------------------------------
    def _before_update(self, robot_pose: NDArray[np.float64]) -> None:
        """Move the window (rolling costmaps)."""

    def _refresh_costs(self, window: tuple[float, float, float, float], full: bool) -> None:
        """Re-inflate after an update (the local costmap redoes everything)."""
        self._costs = self._inflate(self._master)

    def _combine(self) -> NDArray[np.uint8]:
        base = self._static.copy() if self._static is not None else np.full(
            self._obstacles.shape, self._default, np.uint8)
        obs = self._obstacles
        take = (obs != NO_INFORMATION) & ((base == NO_INFORMATION) | (obs > base))
        base[take] = obs[take]
        return base

    def _inflate(self, master: NDArray[np.uint8]) -> NDArray[np.uint8]:
        o = self.options
        return inflate(master == LETHAL_OBSTACLE, self._geometry.resolution_m,
                       o.inflation_radius, o.cost_scaling_factor,
                       self.footprint.inscribed_radius_center_m, master == NO_INFORMATION)


class GlobalCostmap(_LayeredCostmap):
    """Costmap in the map frame over a static map (its size and resolution; ``width_m``,
    ``height_m``, ``resolution`` and ``rolling_window`` of the options are not used)."""

    def __init__(self, options: CostmapOptions, static_map: OccupancyGrid,
                 footprint: Footprint) -> None:
        static = static_layer(static_map, options.lethal_threshold, options.track_unknown_space)
        super().__init__(options, footprint, static_map.geometry, static)

    def _refresh_costs(self, window: tuple[float, float, float, float], full: bool) -> None:
        """Re-inflate only the rows and columns an update can have changed."""
        if full:
            self._costs = self._inflate(self._master)
            return
        g = self._geometry
        pad = math.ceil(self.options.inflation_radius / g.resolution_m) + 1
        r0, r1 = math.floor(window[0]) - pad, math.ceil(window[1]) + pad
        c0, c1 = math.floor(window[2]) - pad, math.ceil(window[3]) + pad
        o_r0, o_r1 = max(r0, 0), min(r1, g.height)
        o_c0, o_c1 = max(c0, 0), min(c1, g.width)
        if o_r0 >= o_r1 or o_c0 >= o_c1:
            return
        i_r0, i_r1 = max(o_r0 - pad, 0), min(o_r1 + pad, g.height)
        i_c0, i_c1 = max(o_c0 - pad, 0), min(o_c1 + pad, g.width)
        part = self._inflate(self._master[i_r0:i_r1, i_c0:i_c1])
        self._costs[o_r0:o_r1, o_c0:o_c1] = part[o_r0 - i_r0:o_r1 - i_r0, o_c0 - i_c0:o_c1 - i_c0]


class LocalCostmap(_LayeredCostmap):
    """Rolling window (``width_m`` x ``height_m``) in the odom frame, centred on the robot at
    each update; cells stay aligned to a world grid, so what was seen is kept while it stays
    inside the window (also behind the laser's blind sector)."""

    def __init__(self, options: CostmapOptions, footprint: Footprint,
                 frame_id: str = "odom", robot_pose: ArrayLike = (0.0, 0.0, 0.0)) -> None:
        res = options.resolution
        width = max(1, math.ceil(options.width_m / res - 1e-9))
        height = max(1, math.ceil(options.height_m / res - 1e-9))
        p = np.asarray(robot_pose, dtype=float).reshape(3)
        ox, oy = self._origin_for(p, width, height, res)
        super().__init__(options, footprint, GridGeometry(width, height, res, ox, oy, frame_id),
                         None)

    @staticmethod
    def _origin_for(p: NDArray[np.float64], width: int, height: int,
                    res: float) -> tuple[float, float]:
        return (math.floor(p[0] / res - width / 2.0) * res,
                math.floor(p[1] / res - height / 2.0) * res)

    def _before_update(self, robot_pose: NDArray[np.float64]) -> None:
        if not self.options.rolling_window:
            return
        g = self._geometry
        ox, oy = self._origin_for(robot_pose, g.width, g.height, g.resolution_m)
        dc = round((ox - g.origin_x_m) / g.resolution_m)
        dr = round((oy - g.origin_y_m) / g.resolution_m)
        if dc == 0 and dr == 0:
            return
        self._obstacles = _shift(self._obstacles, dr, dc, self._default)
        self._stamp = _shift(self._stamp, dr, dc, 0.0)
        self._geometry = GridGeometry(g.width, g.height, g.resolution_m,
                                      g.origin_x_m + dc * g.resolution_m,
                                      g.origin_y_m + dr * g.resolution_m, g.frame_id)


def _shift(a: NDArray[_T], dr: int, dc: int, fill: float) -> NDArray[_T]:
    """``a`` seen from an origin moved by (dr, dc) cells; new cells get ``fill``."""
    out = np.full_like(a, fill)
    H, W = a.shape
    if abs(dr) >= H or abs(dc) >= W:
        return out
    src = a[max(dr, 0):H + min(dr, 0), max(dc, 0):W + min(dc, 0)]
    out[max(-dr, 0):H + min(-dr, 0), max(-dc, 0):W + min(-dc, 0)] = src
    return out
