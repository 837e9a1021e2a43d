"""Kernel-ready arrays of a World's raster walls, built once per World and cached.

``cheb`` is each cell's Chebyshev distance in cells to the nearest occupied cell (0 on
occupied cells, capped at 255: a smaller free block is still free), ``exposed`` the faces of
each occupied cell with free space across (bits left 1, right 2, down 4, up 8; the grid's
outside is free), ``tiles`` the slot of each tile's ``map`` obstacle (-1 where a tile has
none) and ``tile_owner`` the slot's index into ``world.obstacles``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.ndimage import distance_transform_cdt

from ackernav.world.model import World
from ackernav.world.raster_walls import RasterWalls

__all__ = ["RasterGeometry", "chebyshev_cells", "raster_geometry"]

_CACHE_KEY = "_ackernav_sim_raster_geometry"
_CHEB_CAP = 255  # uint8


@dataclass(frozen=True)
class RasterGeometry:
    """Cells of one World's raster walls for the laser and contact kernels."""

    cheb: NDArray[np.uint8]          # (H, W)
    exposed: NDArray[np.uint8]       # (H, W)
    grid: NDArray[np.float64]        # (origin_x, origin_y, cell_m, W, H)
    tiles: NDArray[np.int64]         # (TH, TW) slot or -1
    tile_cells: int
    tile_owner: NDArray[np.int64]    # (slots,) index into world.obstacles


def chebyshev_cells(occupied: NDArray[np.bool_]) -> NDArray[np.uint8]:
    """Chebyshev distance in cells from every cell to the nearest occupied one, capped."""
    if not occupied.any():
        return np.full(occupied.shape, _CHEB_CAP, np.uint8)
    d: NDArray[np.int64] = np.asarray(distance_transform_cdt(~occupied, metric="chessboard"),
                                      dtype=np.int64)
    return np.minimum(d, _CHEB_CAP).astype(np.uint8)


def _exposed(occupied: NDArray[np.bool_]) -> NDArray[np.uint8]:
    pad = np.pad(occupied, 1, constant_values=False)
    out = np.zeros(occupied.shape, np.uint8)
    core = pad[1:-1, 1:-1]
    for bit, nb in ((1, pad[1:-1, :-2]), (2, pad[1:-1, 2:]), (4, pad[:-2, 1:-1]),
                    (8, pad[2:, 1:-1])):
        out |= np.where(core & ~nb, bit, 0).astype(np.uint8)
    return out


def _build(world: World, walls: RasterWalls) -> RasterGeometry:
    t = walls.tile_cells
    th, tw = -(-walls.height // t), -(-walls.width // t)
    tiles = np.full((th, tw), -1, np.int64)
    owners: list[int] = []
    index = {ob.name: k for k, ob in enumerate(world.obstacles) if ob.kind == "map"}
    for ty in range(th):
        for tx in range(tw):
            k = index.get(walls.tile_name(tx, ty))
            if k is not None:
                tiles[ty, tx] = len(owners)
                owners.append(k)
    grid = np.array([walls.origin_x_m, walls.origin_y_m, walls.resolution_m,
                     float(walls.width), float(walls.height)])
    return RasterGeometry(np.ascontiguousarray(chebyshev_cells(walls.occupied)),
                          _exposed(walls.occupied), grid, tiles, t,
                          np.asarray(owners, dtype=np.int64))


def raster_geometry(world: World) -> RasterGeometry | None:
    """The cached RasterGeometry of ``world``'s raster walls (None without any)."""
    walls = world.raster_walls
    if walls is None:
        return None
    cached: RasterGeometry | None = world.__dict__.get(_CACHE_KEY)
    if cached is None:
        cached = _build(world, walls)
        world.__dict__[_CACHE_KEY] = cached
    return cached
