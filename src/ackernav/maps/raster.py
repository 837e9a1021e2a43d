"""Exact rasterisation of a ``World`` into an ``OccupancyGrid``.

Rule: a cell is occupied (100) iff its open square (the cell without its border) meets an
obstacle (polygon, wall, exact circle, and moving agents at ``t_s`` when given); free (0)
otherwise. A shape that only touches a cell's border does not occupy it. For polygons this
is "the boundary crosses the open cell or the cell centre is inside"; for circles "the
distance from the centre to the cell square is below the radius". Raster walls (a scene's
walls from a map file) are marked from their cells directly by the same rule (a grid cell is
occupied iff its open square meets an occupied closed square), in integer arithmetic where
the grids line up: a grid of the map's own resolution and alignment gets its cells exactly.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from shapely.geometry.base import BaseGeometry

from ackernav.errors import ConfigError
from ackernav.limits import check_grid_cells
from ackernav.maps._kernels import mark_circle, mark_polygon_rings
from ackernav.maps.grid import GridGeometry, OccupancyGrid
from ackernav.world.model import World
from ackernav.world.raster_walls import RasterWalls

__all__ = ["grid_geometry_for", "mark_raster_walls", "rasterize_geometry", "rasterize_world"]

_SNAP = 1e-9  # cell-index round-off below which two grids' lines are the same line


def grid_geometry_for(bounds: tuple[float, float, float, float], resolution_m: float,
                      frame_id: str = "map", what: str = "grid") -> GridGeometry:
    """A grid with its origin at (xmin, ymin) covering ``bounds`` (xmin, ymin, xmax, ymax);
    refused before anything is allocated if it exceeds the grid-cell limit (``what`` names
    it in the message)."""
    xmin, ymin, xmax, ymax = (float(b) for b in bounds)
    if not (math.isfinite(resolution_m) and resolution_m > 0):
        raise ConfigError(f"{what}: resolution_m must be a finite number > 0, got {resolution_m}")
    if not all(math.isfinite(b) for b in (xmin, ymin, xmax, ymax)):
        raise ConfigError(f"{what}: bounds {list(bounds)} must be finite")
    if not (xmax > xmin and ymax > ymin):
        raise ConfigError(f"{what}: bounds {list(bounds)} must have xmax > xmin and ymax > ymin")
    fw, fh = (xmax - xmin) / resolution_m, (ymax - ymin) / resolution_m
    check_grid_cells(math.ceil(fw - 1e-9) if math.isfinite(fw) else fw,
                     math.ceil(fh - 1e-9) if math.isfinite(fh) else fh,
                     f"{what} at {resolution_m} m a cell over {xmax - xmin:.6g} x "
                     f"{ymax - ymin:.6g} m", "use a coarser resolution or a smaller scene")
    width = max(1, math.ceil(fw - 1e-9))
    height = max(1, math.ceil(fh - 1e-9))
    return GridGeometry(width, height, float(resolution_m), xmin, ymin, frame_id)


def _rings(geom: BaseGeometry) -> list[list[NDArray[np.float64]]]:
    """Per polygon part: its rings as (K, 2) coordinate arrays."""
    parts = []
    for poly in getattr(geom, "geoms", [geom]):
        if poly.geom_type == "Polygon" and not poly.is_empty:
            parts.append([np.asarray(r.coords, dtype=float)
                          for r in [poly.exterior, *poly.interiors]])
        elif poly.geom_type in ("MultiPolygon", "GeometryCollection"):
            parts.extend(_rings(poly))
    return parts


def rasterize_geometry(out: NDArray[np.bool_], geometry: GridGeometry, geom: BaseGeometry,
                       radius_m: float = 0.0) -> None:
    """Set the cells of ``out`` met by a polygon, or by a circle (``geom`` a Point)."""
    ox, oy, res = geometry.origin_x_m, geometry.origin_y_m, geometry.resolution_m
    if radius_m > 0.0:
        mark_circle(out, (geom.x - ox) / res, (geom.y - oy) / res, radius_m / res)
        return
    for rings in _rings(geom):
        seg = np.vstack([np.hstack([r[:-1], r[1:]]) for r in rings])
        seg = (seg - np.array([ox, oy, ox, oy])) / res
        mark_polygon_rings(out, np.ascontiguousarray(seg))


def _overlap_range(n_out: int, out_origin: float, out_res: float, src_origin: float,
                   src_res: float) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Per output cell (along one axis), the first and one-past-last source cell whose
    closed interval meets the output cell's open interval."""
    def index(edge: NDArray[np.float64]) -> NDArray[np.float64]:
        q = (edge - src_origin) / src_res
        r = np.rint(q)
        return np.where(np.abs(q - r) < _SNAP, r, q)

    j = np.arange(n_out, dtype=float)
    lo = np.floor(index(out_origin + j * out_res)).astype(np.int64)
    hi = np.ceil(index(out_origin + (j + 1) * out_res)).astype(np.int64)
    return lo, hi


def mark_raster_walls(out: NDArray[np.bool_], geometry: GridGeometry, walls: RasterWalls) -> None:
    """Set the cells of ``out`` whose open squares meet an occupied square of ``walls``."""
    occ = walls.occupied
    h, w = occ.shape
    sat = np.zeros((h + 1, w + 1), np.int64)  # summed-area table of the occupied cells
    sat[1:, 1:] = np.cumsum(np.cumsum(occ, axis=0), axis=1)
    c0, c1 = _overlap_range(geometry.width, geometry.origin_x_m, geometry.resolution_m,
                            walls.origin_x_m, walls.resolution_m)
    r0, r1 = _overlap_range(geometry.height, geometry.origin_y_m, geometry.resolution_m,
                            walls.origin_y_m, walls.resolution_m)
    c0, c1 = np.clip(c0, 0, w), np.clip(c1, 0, w)
    r0, r1 = np.clip(r0, 0, h), np.clip(r1, 0, h)
    count = (sat[r1][:, c1] - sat[r0][:, c1] - sat[r1][:, c0] + sat[r0][:, c0])
    out |= count > 0


def rasterize_world(world: World, resolution_m: float = 0.05, padding_m: float = 1.0,
                    bounds: tuple[float, float, float, float] | None = None,
                    t_s: float | None = None) -> OccupancyGrid:
    """Occupancy (100 occupied / 0 free, frame "map") of ``world``'s static obstacles (and its
    agents at ``t_s``) over ``bounds`` or the world's bounds grown by ``padding_m``; a grid over
    the cell limit is refused before it is allocated (:mod:`ackernav.limits`)."""
    if bounds is None:
        xmin, ymin, xmax, ymax = world.bounds
        bounds = (xmin - padding_m, ymin - padding_m, xmax + padding_m, ymax + padding_m)
    geometry = grid_geometry_for(bounds, resolution_m,
                                 what=f"{world.source}: map of scene {world.name!r}")
    occ = np.zeros((geometry.height, geometry.width), dtype=np.bool_)
    for ob in world.obstacles:
        if ob.kind != "map":  # the raster walls' tiles: marked from their cells below
            rasterize_geometry(occ, geometry, ob.geometry, ob.radius_m)
    if world.raster_walls is not None:
        mark_raster_walls(occ, geometry, world.raster_walls)
    if t_s is not None:
        from shapely.geometry import Point

        for cx, cy, r in world.agent_circles(t_s):
            rasterize_geometry(occ, geometry, Point(cx, cy), float(r))
    data = np.where(occ, 100, 0).astype(np.int8)
    return OccupancyGrid(geometry, data)
