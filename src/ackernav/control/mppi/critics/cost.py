"""CostCritic: Nav2's costmap critic with footprint checks where a collision is possible."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.control._collision import outline_points
from ackernav.control.mppi._kernels import cost_cost
from ackernav.control.mppi.critics._base import CriticContext
from ackernav.geometry.footprint import Footprint

__all__ = ["CostCritic", "CostCriticOptions"]


@dataclass(frozen=True)
class CostCriticOptions:
    """Nav2 CostCritic parameters; the inflation pair must match the local costmap's."""

    enabled: bool = opt(True)
    cost_weight: float = opt(3.81, ge=0.0)
    cost_power: int = opt(1, ge=1, le=4)
    critical_cost: float = opt(300.0, ge=0.0)
    collision_cost: float = opt(1_000_000.0, gt=0.0)
    consider_footprint: bool = opt(True)
    near_goal_distance: float = opt(0.5, ge=0.0)
    trajectory_point_step: int = opt(2, ge=1, le=16)
    inflation_radius: float = opt(0.55, gt=0.0)
    cost_scaling_factor: float = opt(10.0, gt=0.0)
    n_circles: int = opt(5, ge=1, le=20)


class CostCritic:
    """Mean centre cost over every ``trajectory_point_step``-th point times weight / 254
    (Nav2); samples whose footprint touches a lethal cell get ``collision_cost`` as it is
    (Nav2 scales it by weight / points as well, which lets a colliding rollout keep weight).

    The footprint test is exact on the outline, prefiltered by ``n_circles`` circles covering
    the rectangle: their centre costs tell from the inflation model (the costmap's
    ``inflation_radius`` and ``cost_scaling_factor``) whether a lethal cell can be near."""

    def __init__(self, options: CostCriticOptions, footprint: Footprint,
                 resolution_m: float = 0.05) -> None:
        self.options = options
        self.footprint = footprint
        self.last_collisions = 0
        o = options
        r_in = footprint.inscribed_radius_center_m
        # One cell more than the geometry: a cell's cost is its centre's distance, so an
        # obstacle cell may be up to a cell nearer the outline than its cost says.
        r_out = footprint.circumscribed_radius_center_m + resolution_m
        if not o.consider_footprint:
            possible = 253.0
        elif o.inflation_radius >= r_out:
            possible = 252.0 * math.exp(-o.cost_scaling_factor * (r_out - r_in))
        else:
            possible = 0.0     # inflation too small for Nav2's shortcut: always test
        n = o.n_circles
        half = footprint.length_m / (2.0 * n)
        r_c = math.hypot(half, footprint.width_m / 2.0) + resolution_m
        xs = -footprint.rear_m + half * (1.0 + 2.0 * np.arange(n))
        if r_c > o.inflation_radius:
            circle_cost = 0.0   # circles reach beyond the inflation: always test the outline
        elif r_c <= r_in:
            circle_cost = 253.0
        else:
            circle_cost = math.floor(252.0 * math.exp(-o.cost_scaling_factor * (r_c - r_in)))
        outline = outline_points(footprint, resolution_m)
        self._shape = np.concatenate([np.stack([xs, np.zeros(n)], axis=1), outline])
        self._q = np.array([footprint.center_offset_m, o.cost_weight / 254.0,
                            float(o.cost_power), o.critical_cost, o.collision_cost, possible,
                            float(o.trajectory_point_step), 0.0, float(n), circle_cost])

    def score(self, ctx: CriticContext, costs: NDArray[np.float64]) -> None:
        """Add the costmap cost per sample (nothing without a costmap)."""
        if ctx.grid is None:
            self.last_collisions = 0
            return
        self._q[7] = 1.0 if ctx.dist_to_goal_m < self.options.near_goal_distance else 0.0
        self.last_collisions = cost_cost(ctx.traj, ctx.grid, ctx.grid_geometry, self._shape,
                                         self._q, costs)
