"""Walls from an occupancy grid (a Nav2 map file a user made of their building).

``RasterWalls`` keeps the map's cells as they are: every occupied cell is a closed square
``[x0 + col res, x0 + (col + 1) res] x [y0 + row res, y0 + (row + 1) res]`` (row 0 is the
lowest y, as in nav_msgs). The simulator's laser and contacts read the cells directly
(``sim/raster.py``); everything that asks shapely about obstacles (validation, clearance,
pictures) sees the same squares as ``map`` obstacles, one per tile of ``tile_m``, each the
exact union of its tile's occupied squares.

Cells: a value of at least ``occupied_min_percent`` is a wall; unknown (-1) is free space
(``unknown: free``, the default: nothing is there to be seen) or a wall (``unknown:
occupied``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import box

from ackernav.errors import ConfigError
from ackernav.world.model import Obstacle

__all__ = ["RasterWalls", "UnknownCells", "load_raster_walls", "wall_tiles"]

UnknownCells = Literal["free", "occupied"]


@dataclass(frozen=True, eq=False)
class RasterWalls:
    """Occupied cells ``(height, width)`` (row 0 lowest y) of a grid with its lower-left
    corner at ``(origin_x_m, origin_y_m)``; ``map_path`` is the map YAML as the scene names it
    (resolved against the scene's folder when loading)."""

    name: str
    occupied: NDArray[np.bool_]
    resolution_m: float
    origin_x_m: float
    origin_y_m: float
    map_path: str = ""
    unknown: UnknownCells = "free"
    occupied_min_percent: int = 65
    tile_m: float = 2.0

    def __post_init__(self) -> None:
        occ = np.ascontiguousarray(self.occupied, dtype=np.bool_)
        if occ.ndim != 2 or occ.size == 0:
            raise ConfigError(f"raster walls {self.name!r}: occupied cells must be a non-empty "
                              f"(height, width) array, got shape {occ.shape}")
        if not (math.isfinite(self.resolution_m) and self.resolution_m > 0.0):
            raise ConfigError(f"raster walls {self.name!r}: resolution_m must be > 0, got "
                              f"{self.resolution_m}")
        occ.setflags(write=False)
        object.__setattr__(self, "occupied", occ)

    @property
    def height(self) -> int:
        """Rows (along y)."""
        return int(self.occupied.shape[0])

    @property
    def width(self) -> int:
        """Columns (along x)."""
        return int(self.occupied.shape[1])

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of the whole grid."""
        r = self.resolution_m
        return (self.origin_x_m, self.origin_y_m, self.origin_x_m + self.width * r,
                self.origin_y_m + self.height * r)

    @property
    def tile_cells(self) -> int:
        """Cells along one side of an obstacle tile."""
        return max(1, round(self.tile_m / self.resolution_m))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, RasterWalls):
            return NotImplemented
        return (self.name, self.resolution_m, self.origin_x_m, self.origin_y_m, self.unknown,
                self.occupied_min_percent, self.tile_m, self.occupied.shape) == (
            other.name, other.resolution_m, other.origin_x_m, other.origin_y_m, other.unknown,
            other.occupied_min_percent, other.tile_m, other.occupied.shape) and bool(
            np.array_equal(self.occupied, other.occupied))

    def __hash__(self) -> int:
        return hash((self.name, self.resolution_m, self.occupied.shape,
                     self.occupied.tobytes()))

    def tile_name(self, tx: int, ty: int) -> str:
        """The obstacle name of tile (tx, ty)."""
        return f"{self.name}@{tx},{ty}"


def load_raster_walls(map_yaml: str | Path, *, name: str = "walls",
                      unknown: UnknownCells = "free", occupied_min_percent: int = 65,
                      tile_m: float = 2.0, written_as: str | None = None) -> RasterWalls:
    """Walls from a Nav2 map file (YAML + PGM/PNG), read as nav2_map_server does."""
    from ackernav.maps.mapfile import load_map

    grid = load_map(map_yaml)
    data = grid.data.astype(np.int16)
    occ = data >= occupied_min_percent
    if unknown == "occupied":
        occ |= (data < 0) | (data > 100)
    g = grid.geometry
    return RasterWalls(name, occ, g.resolution_m, g.origin_x_m, g.origin_y_m,
                       str(map_yaml) if written_as is None else written_as, unknown,
                       occupied_min_percent, tile_m)


def _tile_polygon(walls: RasterWalls, col0: int, row0: int, cells: NDArray[np.bool_]) -> Any:
    """The exact union of the closed squares of ``cells`` (the tile whose lower-left cell is
    (row0, col0)), built from horizontal runs merged as a coverage (the squares share edges
    only). Corners are ``origin + index * resolution`` as the laser and contacts use them."""
    x0, y0, res = walls.origin_x_m, walls.origin_y_m, walls.resolution_m
    boxes = []
    for i in range(cells.shape[0]):
        line = np.concatenate([[False], cells[i], [False]])
        edges = np.flatnonzero(line[1:] != line[:-1])
        row = row0 + i
        for a, b in zip(edges[::2], edges[1::2], strict=True):
            boxes.append(box(x0 + (col0 + a) * res, y0 + row * res, x0 + (col0 + b) * res,
                             y0 + (row + 1) * res))
    return shapely.coverage_union_all(boxes)


def wall_tiles(walls: RasterWalls) -> tuple[Obstacle, ...]:
    """One ``map`` obstacle per tile holding occupied cells (row-major from the lower left),
    its geometry the exact union of the tile's squares."""
    t = walls.tile_cells
    out: list[Obstacle] = []
    for ty in range(math.ceil(walls.height / t)):
        for tx in range(math.ceil(walls.width / t)):
            cells = walls.occupied[ty * t:(ty + 1) * t, tx * t:(tx + 1) * t]
            if not cells.any():
                continue
            geom = _tile_polygon(walls, tx * t, ty * t, cells)
            out.append(Obstacle(walls.tile_name(tx, ty), "map", geom))
    return tuple(out)
