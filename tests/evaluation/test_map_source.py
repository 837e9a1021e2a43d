"""Map sources: the exact raster of the world as mapped, a SLAM map from a mapping drive
(cached, moved into the world frame), and a stale map of the world before seeded changes."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from ackernav.errors import ConfigError
from ackernav.evaluation.map_source import MapRequest, _to_world, build_map, stale_world
from ackernav.geometry.se2 import Pose2D
from ackernav.maps.grid import GridGeometry, OccupancyGrid
from ackernav.maps.raster import rasterize_world
from ackernav.robot.profile import load_profile
from ackernav.world import World, scene_from_mapping

PROFILE = load_profile("hunter2")


def _hall() -> World:
    wall = {"type": "wall", "width_m": 0.2}
    data: dict[str, Any] = {
        "name": "hall", "bounds": [-1, -1, 17, 7],
        "obstacles": [
            {**wall, "name": "s", "points": [[0, 0.1], [16, 0.1]]},
            {**wall, "name": "n", "points": [[0, 5.9], [16, 5.9]]},
            {**wall, "name": "w", "points": [[0.1, 0], [0.1, 6]]},
            {**wall, "name": "e", "points": [[15.9, 0], [15.9, 6]]},
            {"type": "box", "name": "crate", "center": [6, 1.2], "size_m": [1.0, 0.8]},
            {"type": "box", "name": "cart", "center": [10, 4.8], "size_m": [1.2, 0.6]},
            {"type": "circle", "name": "bin", "center": [4, 4.9], "radius_m": 0.3},
        ],
        "routes": {"along": {"start": [1.5, 3.0, 0.0], "goal": [13.0, 3.0, 0.0]}},
    }
    return scene_from_mapping(data)


def test_exact_is_the_raster_of_the_world_as_mapped_and_agrees_fully() -> None:
    hall = _hall()
    built = build_map(hall, hall, MapRequest("exact"), PROFILE, None)
    assert np.array_equal(built.grid.data, rasterize_world(hall, 0.05).data)
    assert built.info["map_agreement"] == 1.0 and built.info["map_source"] == "exact"


def test_stale_changes_are_seeded_listed_and_keep_off_the_route() -> None:
    hall = _hall()
    route = hall.route("along")
    a, changes = stale_world(hall, 4, 0.4, route)
    b, again = stale_world(hall, 4, 0.4, route)
    assert changes == again and [o.name for o in a.obstacles] == [o.name for o in b.obstacles]
    kinds = {c["change"] for c in changes}
    assert "removed_after_mapping" in kinds                      # phantoms: at least one
    names = {o.name for o in a.obstacles}
    for c in changes:
        if c["change"] == "added_after_mapping":
            assert c["object"] not in names
        else:
            assert c["object"] in names
    for wall in ("s", "n", "w", "e"):                             # walls never move
        assert wall in names
    phantoms = [o for o in a.obstacles if o.name.startswith("phantom")]
    from shapely.geometry import LineString
    line = LineString([(1.5, 3.0), (13.0, 3.0)])
    assert all(line.distance(p.geometry) >= 1.0 for p in phantoms)
    built = build_map(hall, hall, MapRequest("stale", seed=4, stale_fraction=0.4), PROFILE,
                      route)
    assert built.info["stale_changes"] == changes and built.info["map_agreement"] < 1.0


def test_a_map_in_the_start_frame_lands_where_the_world_has_it() -> None:
    g = GridGeometry(40, 20, 0.1, -1.0, -1.0)
    data = np.zeros((20, 40), np.int8)
    data[10, 30] = 100                                   # the cell at (2.05, 0.05) in map frame
    grid = OccupancyGrid(g, data)
    shifted = _to_world(grid, Pose2D(5.0, 2.0, 0.0))
    x0, _, y0, _ = shifted.geometry.extent
    assert (x0, y0) == pytest.approx((4.0, 1.0)) and np.array_equal(shifted.data, data)
    turned = _to_world(grid, Pose2D(5.0, 2.0, math.pi / 2))
    tg = turned.geometry
    rc = np.argwhere(turned.data == 100)
    assert len(rc) == 1
    xy = tg.cell_to_world(rc)[0]
    assert xy == pytest.approx((5.0 - 0.05, 2.0 + 2.05), abs=0.1)   # x -> y after a left turn


def test_slam_maps_are_driven_once_then_read_from_the_cache(tmp_path: Path) -> None:
    hall = _hall()
    req = MapRequest("slam", seed=1, cache_dir=tmp_path)
    first = build_map(hall, hall, req, PROFILE, hall.route("along"))
    assert first.info["map_cached"] is False and first.info["map_agreement"] > 0.9
    assert first.info["slam_ate_m"] < 0.15
    again = build_map(hall, hall, req, PROFILE, hall.route("along"))
    assert again.info["map_cached"] is True
    assert np.array_equal(again.grid.data, first.grid.data)
    assert again.grid.geometry == first.grid.geometry
    other = build_map(hall, hall, MapRequest("slam", seed=2, cache_dir=tmp_path), PROFILE,
                      hall.route("along"))
    assert other.info["map_cache"] != first.info["map_cache"]
    # Places as they lie on the map: the start exactly (the map's own origin), the rest moved
    # by the map's local error (within the drive's error), the same from the cache.
    start, goal = hall.route("along").start, hall.route("along").goal
    s = first.to_map(start)
    assert math.hypot(s.x - start.x, s.y - start.y) < 1e-6
    g = first.to_map(goal)
    assert math.hypot(g.x - goal.x, g.y - goal.y) < 0.3
    assert again.to_map(goal) == g
    exact = build_map(hall, hall, MapRequest("exact"), PROFILE, None)
    assert exact.to_map(goal) == goal


def test_bad_requests_are_one_line_errors() -> None:
    with pytest.raises(ConfigError, match=r"--map-source: unknown 'lidar'; one of exact, slam"):
        MapRequest("lidar")
    with pytest.raises(ConfigError, match="resolution_m"):
        MapRequest("exact", resolution_m=0.0)
    hall = _hall()
    import dataclasses
    bare = dataclasses.replace(hall, routes={})
    with pytest.raises(ConfigError, match="no route to drive"):
        build_map(bare, bare, MapRequest("slam", cache_dir=Path("/nonexistent")), PROFILE, None)
