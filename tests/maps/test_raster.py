"""Exact rasterisation against shapely (interior of the cell meets the obstacle)."""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Point, Polygon

from ackernav.geometry.se2 import Pose2D
from ackernav.maps.raster import grid_geometry_for, rasterize_geometry, rasterize_world
from ackernav.world.model import Agent, Obstacle, World


def _shapely_cells(geometry, geom):
    r, c = np.mgrid[0:geometry.height, 0:geometry.width]
    res, ox, oy = geometry.resolution_m, geometry.origin_x_m, geometry.origin_y_m
    boxes = shapely.box(ox + c * res, oy + r * res, ox + (c + 1) * res, oy + (r + 1) * res)
    return shapely.relate_pattern(geom, boxes, "T********")


def test_random_polygons_with_holes_match_shapely():
    g = grid_geometry_for((-1.0, 0.5, 4.0, 4.5), 0.1)
    rng = np.random.default_rng(3)
    for trial in range(12):
        poly = shapely.make_valid(Polygon(rng.random((8, 2)) * [5, 4] + [-1, 0.5])).buffer(0)
        if trial % 2:
            poly = poly.difference(Point(1.5, 2.5).buffer(0.6))
        out = np.zeros((g.height, g.width), bool)
        rasterize_geometry(out, g, poly)
        assert np.array_equal(out, _shapely_cells(g, poly)), trial


def test_grid_aligned_box_touching_borders_is_not_grown():
    g = grid_geometry_for((0.0, 0.0, 2.0, 2.0), 0.25)
    sq = shapely.box(0.5, 0.5, 1.0, 1.25)
    out = np.zeros((g.height, g.width), bool)
    rasterize_geometry(out, g, sq)
    assert out.sum() == 2 * 3
    assert np.array_equal(out, _shapely_cells(g, sq))


def test_circles_exact():
    g = grid_geometry_for((0.0, 0.0, 3.0, 3.0), 0.05)
    out = np.zeros((g.height, g.width), bool)
    rasterize_geometry(out, g, Point(1.234, 1.5), 0.5)
    r, c = np.mgrid[0:g.height, 0:g.width]
    x0, y0 = c * 0.05, r * 0.05
    dx = np.maximum.reduce([x0 - 1.234, np.zeros_like(x0), 1.234 - (x0 + 0.05)])
    dy = np.maximum.reduce([y0 - 1.5, np.zeros_like(y0), 1.5 - (y0 + 0.05)])
    assert np.array_equal(out, dx**2 + dy**2 < 0.25)
    # and agrees with a fine polygon away from the circle's edge
    approx = _shapely_cells(g, Point(1.234, 1.5).buffer(0.5, 256))
    assert (out != approx).sum() <= 8


def test_rasterize_world_bounds_padding_agents():
    world = World("w", "", (0.0, 0.0, 4.0, 3.0),
                  obstacles=(Obstacle("b", "box", shapely.box(1.0, 1.0, 2.0, 1.5)),
                             Obstacle("t", "circle", Point(3.0, 2.0), 0.25)),
                  agents=(Agent("p", ((0.5, 2.5), (0.5, 2.6)), 0.0, 0.2),),
                  start=Pose2D(0.5, 0.5, 0.0))
    grid = rasterize_world(world, resolution_m=0.1, padding_m=1.0)
    g = grid.geometry
    assert (g.width, g.height, g.origin_x_m, g.origin_y_m, g.frame_id) == (60, 50, -1.0, -1.0,
                                                                           "map")
    assert grid.data.dtype == np.int8 and set(np.unique(grid.data)) == {0, 100}
    assert (grid.data[g.world_to_cell([1.5, 1.25])[0], g.world_to_cell([1.5, 1.25])[1]]) == 100
    box_cells = (grid.data == 100).sum()
    with_agent = rasterize_world(world, resolution_m=0.1, padding_m=1.0, t_s=0.0)
    assert (with_agent.data == 100).sum() > box_cells
    assert (rasterize_world(world, 0.1, bounds=(0.0, 0.0, 4.0, 3.0)).data == 100).sum() == \
        box_cells


def test_raster_walls_give_their_own_cells_back():
    from ackernav.world.raster_walls import RasterWalls, wall_tiles

    rng = np.random.default_rng(0)
    occ = rng.random((70, 90)) < 0.1
    walls = RasterWalls("walls", occ, 0.05, -1.3, 0.35)
    world = World("w", "", walls.extent, wall_tiles(walls), raster_walls=walls)
    for pad in (0.0, 1.0, 0.35):  # whole cells of padding: the grids line up
        grid = rasterize_world(world, 0.05, padding_m=pad)
        k = round(pad / 0.05)
        assert (grid.data == 100).sum() == occ.sum()
        assert np.array_equal(grid.data[k:k + 70, k:k + 90] == 100, occ)
    # another resolution: exactly the cells whose open squares meet an occupied square
    coarse = rasterize_world(world, 0.08, padding_m=0.3)
    union = shapely.union_all([t.geometry for t in world.obstacles])
    g = coarse.geometry
    r, c = np.mgrid[0:g.height, 0:g.width]
    x0, y0 = g.origin_x_m + c * 0.08, g.origin_y_m + r * 0.08
    eps = 1e-9  # the open square, shrunk a hair so that touching borders do not count
    cells = shapely.box(x0 + eps, y0 + eps, x0 + 0.08 - eps, y0 + 0.08 - eps)
    assert np.array_equal(coarse.data == 100, shapely.intersects(cells, union))
