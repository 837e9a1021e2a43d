"""A short mapping drive in a small scene, judged on the truth: the map agrees with the
scene, the trajectory error is low and far below the odometry's, and the map is in the first
pose's odom frame; a keyboard session maps what the keys drove."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from ackernav.evaluation.mapping import TeleopMapping, map_agreement, run_mapping
from ackernav.geometry.se2 import Pose2D
from ackernav.maps.grid import GridGeometry, OccupancyGrid
from ackernav.maps.raster import rasterize_world
from ackernav.missions.mapping import MappingOptions
from ackernav.world import World, scene_from_mapping


def _yard() -> World:
    wall = {"type": "wall", "width_m": 0.2}
    data: dict[str, Any] = {
        "name": "yard",
        "bounds": [-1, -1, 25, 15],
        "obstacles": [
            {**wall, "name": "s", "points": [[0, 0.1], [24, 0.1]]},
            {**wall, "name": "n", "points": [[0, 13.9], [24, 13.9]]},
            {**wall, "name": "w", "points": [[0.1, 0], [0.1, 14]]},
            {**wall, "name": "e", "points": [[23.9, 0], [23.9, 14]]},
            {"type": "box", "name": "b1", "center": [8, 6.5], "size_m": [3, 1.5], "yaw_rad": 0.3},
            {"type": "box", "name": "b2", "center": [14, 1.6], "size_m": [1, 1]},
            {"type": "circle", "name": "t1", "center": [12, 9], "radius_m": 0.4},
            {"type": "circle", "name": "t2", "center": [20, 7], "radius_m": 0.3},
            {"type": "polygon", "name": "hut", "points": [[2, 9], [5, 9], [5, 12], [2, 12]]},
        ],
        "routes": {"loop": {"start": [3, 3.5, 0], "goal": [18, 11, math.pi / 2],
                            "waypoints": [[18, 3.5]]}},
    }
    return scene_from_mapping(data)


@pytest.fixture(scope="module")
def drive() -> Any:
    world = _yard()
    return world, run_mapping(world, "loop", seed=3, noise="default",
                              options=MappingOptions(max_distance_m=14.0))


def test_short_drive_maps_the_scene(drive: Any) -> None:
    world, r = drive
    assert r.distance_m == pytest.approx(14.0, abs=0.6)
    assert r.contacts == 0
    assert r.estimate.shape == r.truth.shape == r.odometry.shape
    np.testing.assert_allclose(r.estimate[0], 0.0, atol=1e-12)  # map frame = first pose
    ate, odo = r.ate_m(), r.ate_m(r.odometry)
    assert ate <= 0.05
    assert odo > 2.0 * ate  # the default noise drifts; SLAM corrects it
    a = map_agreement(r.grid, rasterize_world(world, 0.05), r.start)
    assert a["map_agreement"] >= 0.95
    assert a["occupied_precision_1cell"] >= 0.8
    assert a["known_cells"] > 20000
    assert r.realtime_factor > 0.0


def test_agreement_drops_when_the_map_is_misplaced(drive: Any) -> None:
    world, r = drive
    truth = rasterize_world(world, 0.05)
    good = map_agreement(r.grid, truth, r.start)["occupied_precision_1cell"]
    s = r.start
    moved = map_agreement(r.grid, truth, Pose2D(s.x + 0.5, s.y, s.yaw + 0.05))
    assert moved["occupied_precision_1cell"] < good - 0.3


def test_map_agreement_of_a_known_grid() -> None:
    geo = GridGeometry(10, 10, 0.1, 0.0, 0.0)
    truth = OccupancyGrid(geo, np.zeros((10, 10), np.int8))
    truth.data[5, :] = 100
    built = OccupancyGrid(geo, np.full((10, 10), -1, np.int8))
    built.data[4:7, :] = 0
    built.data[5, :5] = 100  # half of the wall seen, the rest wrongly free
    a = map_agreement(built, truth, Pose2D(0.0, 0.0, 0.0))
    assert a["known_cells"] == 30
    assert a["map_agreement"] == pytest.approx(25 / 30)
    assert a["occupied_precision_1cell"] == 1.0


def test_unknown_route_is_an_error() -> None:
    from ackernav.errors import ConfigError

    with pytest.raises(ConfigError, match="unknown route 'nope'"):
        run_mapping(_yard(), "nope")


def test_teleop_session_maps_what_the_keys_drove() -> None:
    from ackernav.sim.teleop import TeleopState, key_script

    world = _yard()
    session = TeleopMapping(world, seed=5, start=Pose2D(3.0, 3.5, 0.0))
    state = TeleopState.for_profile(session.profile)
    for keys in key_script("up*6 5s left*2 5s right*2 space 1s", 0.05):
        for key in keys:
            state = state.press(key)
        if state.quit:
            break
        session.step(state.command)
    r = session.finish()
    assert r.route_name == "teleop" and r.contacts == 0
    assert session.steps == 220 and r.sim_time_s == pytest.approx(11.0)
    assert r.distance_m == pytest.approx(0.6 * 10.0, abs=0.6)
    assert r.ate_m() <= 0.05
    a = map_agreement(r.grid, rasterize_world(world, 0.05), r.start)
    assert a["map_agreement"] >= 0.95 and a["occupied_precision_1cell"] >= 0.9
