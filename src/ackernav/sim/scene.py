"""Flat, oriented scene geometry and its bucket grid, built once per ``World`` and cached.

Polygon edges are re-oriented so every obstacle lies on the left of its edges (exterior
rings counter-clockwise, holes clockwise); the laser kernel then skips back faces. The grid
buckets every edge and circle by the cells it touches, for ray casting and contacts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from shapely.geometry.polygon import orient

from ackernav.sim._kernels import build_grid
from ackernav.world.model import World

__all__ = ["SceneGeometry", "scene_geometry"]

_CACHE_KEY = "_ackernav_sim_scene_geometry"


@dataclass(frozen=True)
class SceneGeometry:
    """Kernel-ready arrays of one World's static obstacles and their bucket grid."""

    segments: NDArray[np.float64]       # (S, 4) oriented edges
    segment_owner: NDArray[np.int64]    # (S,) index into world.obstacles
    circles: NDArray[np.float64]        # (C, 3)
    circle_owner: NDArray[np.int64]     # (C,)
    grid: NDArray[np.float64]           # (origin_x, origin_y, cell_m, nx, ny)
    cell_start: NDArray[np.int64]
    cell_items: NDArray[np.int64]

    @property
    def item_count(self) -> int:
        """Segments plus circles."""
        return int(self.segments.shape[0] + self.circles.shape[0])

    def owner(self, item: int) -> int:
        """Obstacle index of a kernel item number (segments first, then circles)."""
        ns = self.segments.shape[0]
        if item < ns:
            return int(self.segment_owner[item])
        return int(self.circle_owner[item - ns])


def _oriented_edges(world: World) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    rows: list[NDArray[np.float64]] = []
    owners: list[NDArray[np.int64]] = []
    for k, ob in enumerate(world.obstacles):
        if ob.is_circle or ob.kind == "map":  # raster walls: their cells, sim/raster.py
            continue
        for poly in getattr(ob.geometry, "geoms", [ob.geometry]):
            good = orient(poly, 1.0)
            for ring in [good.exterior, *good.interiors]:
                c = np.asarray(ring.coords, dtype=float)
                e = np.hstack([c[:-1], c[1:]])
                e = e[np.hypot(e[:, 2] - e[:, 0], e[:, 3] - e[:, 1]) > 1e-12]
                rows.append(e)
                owners.append(np.full(e.shape[0], k, dtype=np.int64))
    if not rows:
        return np.zeros((0, 4)), np.zeros(0, np.int64)
    return np.vstack(rows), np.concatenate(owners)


def _build(world: World, cell_m: float) -> SceneGeometry:
    segs, seg_owner = _oriented_edges(world)
    circles = np.ascontiguousarray(world.circles, dtype=float).reshape(-1, 3)
    circle_owner = np.asarray(world.circle_owner, dtype=np.int64)
    xs = [world.bounds[0], world.bounds[2]]
    ys = [world.bounds[1], world.bounds[3]]
    if segs.size:
        xs += [float(segs[:, [0, 2]].min()), float(segs[:, [0, 2]].max())]
        ys += [float(segs[:, [1, 3]].min()), float(segs[:, [1, 3]].max())]
    if circles.size:
        xs += [float((circles[:, 0] - circles[:, 2]).min()),
               float((circles[:, 0] + circles[:, 2]).max())]
        ys += [float((circles[:, 1] - circles[:, 2]).min()),
               float((circles[:, 1] + circles[:, 2]).max())]
    x0, y0 = min(xs) - cell_m, min(ys) - cell_m
    nx = max(1, math.ceil((max(xs) + cell_m - x0) / cell_m))
    ny = max(1, math.ceil((max(ys) + cell_m - y0) / cell_m))
    grid = np.array([x0, y0, cell_m, float(nx), float(ny)])
    start, items = build_grid(np.ascontiguousarray(segs), circles, grid)
    return SceneGeometry(np.ascontiguousarray(segs), seg_owner, circles, circle_owner, grid,
                         start, items)


def scene_geometry(world: World, cell_m: float = 2.0) -> SceneGeometry:
    """The cached SceneGeometry of ``world`` (built on first use, kept on the World)."""
    cache: dict[float, SceneGeometry] = world.__dict__.setdefault(_CACHE_KEY, {})
    if cell_m not in cache:
        cache[cell_m] = _build(world, cell_m)
    return cache[cell_m]
