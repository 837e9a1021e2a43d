"""Grid records: ``OccupancyGrid`` (nav_msgs/OccupancyGrid meaning) and ``Costmap2D`` (Nav2
cost values). Row 0 is the lowest y (as in nav_msgs); cell (row, col) covers
``[origin + col * res, origin + (col + 1) * res)`` along x, likewise along y. Origins here
have zero yaw (Nav2 and slam_toolbox ignore map yaw as well)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ackernav.errors import ConfigError
from ackernav.limits import check_grid_cells

__all__ = [
    "FREE_SPACE",
    "INSCRIBED_INFLATED_OBSTACLE",
    "LETHAL_OBSTACLE",
    "NO_INFORMATION",
    "Costmap2D",
    "GridGeometry",
    "OccupancyGrid",
]

FREE_SPACE = 0
INSCRIBED_INFLATED_OBSTACLE = 253
LETHAL_OBSTACLE = 254
NO_INFORMATION = 255


@dataclass(frozen=True)
class GridGeometry:
    """Size, resolution and origin (world position of cell (0, 0)'s lower-left corner)."""

    width: int
    height: int
    resolution_m: float
    origin_x_m: float
    origin_y_m: float
    frame_id: str = "map"

    def __post_init__(self) -> None:
        where = f"grid in frame {self.frame_id!r}"
        if not (math.isfinite(self.resolution_m) and self.resolution_m > 0.0):
            raise ConfigError(f"{where}: resolution_m must be a finite number > 0, got "
                              f"{self.resolution_m}")
        if not (math.isfinite(self.origin_x_m) and math.isfinite(self.origin_y_m)):
            raise ConfigError(f"{where}: the origin must be finite, got "
                              f"({self.origin_x_m}, {self.origin_y_m})")
        if self.width < 1 or self.height < 1:
            raise ConfigError(f"{where}: width and height must be >= 1 cell, got "
                              f"{self.width} x {self.height}")
        check_grid_cells(self.width, self.height,
                         f"{where} at {self.resolution_m} m a cell",
                         "use a coarser resolution or a smaller area")

    def world_to_cell(self, xy: ArrayLike) -> NDArray[np.int64]:
        """Cells ``(..., 2)`` as (row, col) of points ``(..., 2)``; may be outside the grid."""
        p = np.asarray(xy, dtype=float)
        col = np.floor((p[..., 0] - self.origin_x_m) / self.resolution_m).astype(np.int64)
        row = np.floor((p[..., 1] - self.origin_y_m) / self.resolution_m).astype(np.int64)
        return np.stack([row, col], axis=-1)

    def cell_to_world(self, rc: ArrayLike) -> NDArray[np.float64]:
        """Cell centres ``(..., 2)`` as (x, y) of cells (row, col)."""
        c = np.asarray(rc, dtype=float)
        x = self.origin_x_m + (c[..., 1] + 0.5) * self.resolution_m
        y = self.origin_y_m + (c[..., 0] + 0.5) * self.resolution_m
        return np.stack([x, y], axis=-1)

    def contains(self, rc: ArrayLike) -> NDArray[np.bool_]:
        """True where (row, col) lies inside the grid."""
        c = np.asarray(rc)
        return (c[..., 0] >= 0) & (c[..., 0] < self.height) & (c[..., 1] >= 0) & (
            c[..., 1] < self.width)

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, xmax, ymin, ymax) for drawing."""
        return (self.origin_x_m, self.origin_x_m + self.width * self.resolution_m,
                self.origin_y_m, self.origin_y_m + self.height * self.resolution_m)


@dataclass(frozen=True)
class OccupancyGrid:
    """int8 cells: -1 unknown, 0..100 occupancy probability in percent."""

    geometry: GridGeometry
    data: NDArray[np.int8]

    def __post_init__(self) -> None:
        g = self.geometry
        if self.data.shape != (g.height, g.width):
            raise ValueError(f"grid data shape {self.data.shape} != (height, width) "
                             f"({g.height}, {g.width})")
        if self.data.dtype != np.int8:
            raise ValueError(f"grid data must be int8, got {self.data.dtype}")


@dataclass(frozen=True)
class Costmap2D:
    """uint8 Nav2 costs: 0 free .. 252 inflated, 253 inscribed, 254 lethal, 255 unknown.
    The optional inflation parameters record how ``data`` was inflated (0 = unknown)."""

    geometry: GridGeometry
    data: NDArray[np.uint8]
    inflation_radius_m: float = 0.0
    cost_scaling_factor: float = 0.0
    inscribed_radius_m: float = 0.0

    def __post_init__(self) -> None:
        g = self.geometry
        if self.data.shape != (g.height, g.width):
            raise ValueError(f"costmap data shape {self.data.shape} != (height, width) "
                             f"({g.height}, {g.width})")
        if self.data.dtype != np.uint8:
            raise ValueError(f"costmap data must be uint8, got {self.data.dtype}")

    def cost_at(self, xy: ArrayLike) -> NDArray[np.uint8]:
        """Cost at world points ``(..., 2)``; outside the grid counts as unknown (255)."""
        rc = self.geometry.world_to_cell(xy)
        inside = self.geometry.contains(rc)
        out = np.full(rc.shape[:-1], NO_INFORMATION, dtype=np.uint8)
        out[inside] = self.data[rc[inside][:, 0], rc[inside][:, 1]]
        return out
