"""Exact rasterisation of a ``World`` into an ``OccupancyGrid``.

Rule: a cell is occupied (100) iff its open square (the cell without its border) meets an
obstacle (polygon, wall, exact circle, and moving agents at ``t_s`` when given); free (0)
otherwise. A shape that only touches a cell's border does not occupy it. For polygons this
is "the boundary crosses the open cell or the cell centre is inside"; for circles "the
distance from the centre to the cell square is below the radius".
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

__all__ = ["grid_geometry_for", "rasterize_geometry", "rasterize_world"]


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
        rasterize_geometry(occ, geometry, ob.geometry, ob.radius_m)
    if t_s is not None:
        from shapely.geometry import Point

        for cx, cy, r in world.agent_circles(t_s):
            rasterize_geometry(occ, geometry, Point(cx, cy), float(r))
    data = np.where(occ, 100, 0).astype(np.int8)
    return OccupancyGrid(geometry, data)
