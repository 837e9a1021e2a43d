"""SE(2) footprint cost of many ``base_link`` poses on a ``Costmap2D`` (numba).

For each pose: if the cost at the footprint centre (``wheelbase/2`` ahead of base_link,
docs/conventions.md) is below the cost the inflation gives at the circumscribed radius, the
centre cost is returned (Nav2's shortcut; as in Nav2 it can miss a lethal cell up to one
cell diagonal beyond the circumscribed circle, under a footprint corner: pass ``full=True``
to rule it out). Otherwise the result is 254 if a lethal cell's open square meets the
footprint rectangle (lethal takes precedence over unknown), else the maximum cost over those
cells, with cells outside the grid counting as unknown (255). Where the costmap's inflation
does not reach that radius (or is not recorded) every pose gets the full check.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ackernav.errors import ConfigError
from ackernav.geometry.footprint import Footprint
from ackernav.maps._kernels import footprint_costs
from ackernav.maps.grid import Costmap2D
from ackernav.maps.inflation import inflation_cost

__all__ = ["footprint_cost", "shortcut_threshold"]


def shortcut_threshold(costmap: Costmap2D, footprint: Footprint) -> int:
    """Centre cost from which the full footprint is checked (0: always)."""
    reach = footprint.circumscribed_radius_center_m
    if costmap.inflation_radius_m < reach or costmap.cost_scaling_factor <= 0.0:
        return 0
    return inflation_cost(reach, costmap.inflation_radius_m, costmap.cost_scaling_factor,
                          costmap.inscribed_radius_m)


def footprint_cost(costmap: Costmap2D, footprint: Footprint, poses: ArrayLike,
                   *, full: bool = False) -> NDArray[np.uint8]:
    """Cost ``(N,)`` of the footprint at base_link poses ``(N, 3)`` (``full``: no shortcut)."""
    p = np.ascontiguousarray(np.asarray(poses, dtype=np.float64).reshape(-1, 3))
    if np.asarray(poses).ndim not in (1, 2) or np.asarray(poses).shape[-1] != 3:
        raise ConfigError(f"footprint_cost: poses must be (N, 3), got {np.shape(poses)}")
    g = costmap.geometry
    threshold = 0 if full else shortcut_threshold(costmap, footprint)
    out: NDArray[np.uint8] = footprint_costs(
        costmap.data, p, np.ascontiguousarray(footprint.corners()), footprint.center_offset_m,
        g.origin_x_m, g.origin_y_m, g.resolution_m, threshold)
    return out
