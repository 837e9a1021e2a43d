"""Route variants: objects placed after mapping where a detour fits, a barrier closing the
route, and walkers who do not wait; all reproducible from the seed."""

from __future__ import annotations

from typing import Any

import pytest

from ackernav.errors import ConfigError
from ackernav.evaluation.navigation import way_exists
from ackernav.experiments.variants import route_variant
from ackernav.geometry.se2 import Pose2D
from ackernav.missions.stack import StackOptions
from ackernav.robot.profile import load_profile
from ackernav.world import World, scene_from_mapping

PROFILE = load_profile("hunter2")


def _corridor(width: float = 2.6) -> World:
    wall = {"type": "wall", "width_m": 0.2}
    top = 1.0 + width
    data: dict[str, Any] = {
        "name": "corridor", "bounds": [-1, -1, 23, top + 2],
        "obstacles": [
            {**wall, "name": "s", "points": [[0, 0.9], [22, 0.9]]},
            {**wall, "name": "n", "points": [[0, top + 0.1], [22, top + 0.1]]},
            {**wall, "name": "w", "points": [[0.1, 0.8], [0.1, top + 0.2]]},
            {**wall, "name": "e", "points": [[21.9, 0.8], [21.9, top + 0.2]]},
        ],
        "routes": {"along": {"start": [1.5, 1.0 + width / 2, 0.0],
                             "goal": [20.0, 1.0 + width / 2, 0.0]}},
    }
    return scene_from_mapping(data)


def _check(calls: list[int]) -> Any:
    def check(world: World, start: Pose2D, goal: Pose2D) -> bool:
        calls.append(1)
        return way_exists(world, PROFILE, StackOptions(), start, goal)
    return check


def test_objects_leave_a_detour_and_keep_off_the_ends() -> None:
    world = _corridor(3.0)
    route = world.route("along")
    calls: list[int] = []
    v = route_variant(world, route, "objects", 3, _check(calls), PROFILE.min_turning_radius_m)
    assert v.objects and v.way_exists and calls
    from shapely.geometry import Point
    for ob in v.objects:
        assert ob.name.startswith("unmapped_")
        for p in (route.start, route.goal):
            assert Point(p.x, p.y).distance(ob.shape(32)) >= 2.5
    import dataclasses
    assert way_exists(dataclasses.replace(world, obstacles=(*world.obstacles, *v.objects)),
                      PROFILE, StackOptions(), route.start, route.goal)
    again = route_variant(world, route, "objects", 3, _check([]), PROFILE.min_turning_radius_m)
    assert [o.geometry.wkt for o in again.objects] == [o.geometry.wkt for o in v.objects]


def test_a_barrier_closes_the_corridor_and_the_truth_says_so() -> None:
    world = _corridor(2.6)
    v = route_variant(world, world.route("along"), "blocked", 0, _check([]),
                      PROFILE.min_turning_radius_m)
    assert len(v.objects) == 1 and v.way_exists is False
    _, y0, _, y1 = v.objects[0].geometry.bounds
    assert y0 <= 1.0 and y1 >= 3.6                         # wall to wall
    open_yard = _corridor(9.0)
    w = route_variant(open_yard, open_yard.route("along"), "blocked", 0, _check([]),
                      PROFILE.min_turning_radius_m)
    assert not w.objects and "no cross-section" in w.notes[0]


def test_walkers_walk_once_at_walking_speeds() -> None:
    world = _corridor(4.0)
    v = route_variant(world, world.route("along"), "walkers", 5, _check([]),
                      PROFILE.min_turning_radius_m)
    assert 1 <= len(v.agents) <= 12
    for a in v.agents:
        assert 0.5 <= a.speed_mps <= 1.5 and not a.repeat
        end = a.position(1e4)
        assert a.position(2e4) == end                         # stands for good at its end
    again = route_variant(world, world.route("along"), "walkers", 5, _check([]),
                          PROFILE.min_turning_radius_m)
    assert again.agents == v.agents


def test_an_unknown_variant_is_a_clear_error() -> None:
    world = _corridor()
    with pytest.raises(ConfigError, match=r"--variants: unknown 'boxes'; one of plain"):
        route_variant(world, world.route("along"), "boxes", 0, _check([]))
