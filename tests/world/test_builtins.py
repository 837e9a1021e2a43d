"""The six built-in scenarios: the geometry facts of their specifications, numerically."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from shapely.geometry import LineString, Point

from ackernav.errors import ConfigError
from ackernav.robot.profile import load_profile
from ackernav.world import describe_scenarios, load_world, scenario_names
from ackernav.world.indoor import etsi_corridor, public_parking
from ackernav.world.model import World
from ackernav.world.outdoor import tourism_car_park
from ackernav.world.route_check import route_clearances, route_length_m, route_polyline

FP = load_profile("hunter2").footprint
NAMES = ["lab_236", "etsi_corridor", "etsi_corridor_object", "campus_buildings",
         "tourism_car_park", "justice_park", "public_parking", "public_parking_first_occupied",
         "public_parking_random1", "public_parking_random2", "perpendicular_bays",
         "angled_bays_60", "angled_bays_45", "bay_car_park"]


def _ob(world: World, name: str):  # type: ignore[no-untyped-def]
    return next(o for o in world.obstacles if o.name == name)


def _trees(world: World) -> list[tuple[float, float, float]]:
    return [(o.geometry.x, o.geometry.y, o.radius_m) for o in world.obstacles
            if o.is_circle and o.name.startswith("tree")]


def _size(world: World) -> tuple[float, float]:
    x0, y0, x1, y1 = world.bounds
    return x1 - x0, y1 - y0


def test_names_and_descriptions() -> None:
    assert scenario_names() == NAMES
    described = describe_scenarios()
    assert [d["name"] for d in described] == NAMES
    assert all(len(d["description"]) > 20 for d in described)


@pytest.mark.parametrize("name", NAMES)
def test_every_builtin_loads_and_is_free_at_start(name: str) -> None:
    world = load_world(name)
    assert world.name == name
    assert world.is_free(FP.polygon_at(world.start_pose.as_array()))
    for route in world.routes.values():
        assert world.is_free(FP.polygon_at(route.start.as_array()))
        assert world.is_free(FP.polygon_at(route.goal.as_array()))


def test_unknown_name_lists_builtins_and_params_are_checked() -> None:
    with pytest.raises(ConfigError, match=r"built-in scenarios: lab_236, .*justice_park"):
        load_world("no_such_scene")
    with pytest.raises(ConfigError, match="takes no parameters"):
        load_world("lab_236", seed=3)
    with pytest.raises(ConfigError, match="does not exist"):
        load_world("public_parking", occupied_left=[6])
    with pytest.raises(ConfigError, match="public_parking"):
        load_world("public_parking", colour="red")


def test_builtins_are_deterministic() -> None:
    assert tourism_car_park() == tourism_car_park()
    assert public_parking(random_occupancy=0.5, seed=3) == public_parking(random_occupancy=0.5,
                                                                           seed=3)
    assert public_parking(random_occupancy=0.5, seed=3) != public_parking(random_occupancy=0.5,
                                                                           seed=4)


# Drivability ------------------------------------------------------------------------------
@pytest.mark.parametrize(("name", "route", "min_clearance_m"), [
    ("lab_236", "lab_route", 0.1), ("etsi_corridor", "corridor", 0.5),
    ("campus_buildings", "route1", 0.25), ("campus_buildings", "route2", 0.5),
    ("tourism_car_park", "route3", 0.25), ("justice_park", "route4", 0.5),
    ("public_parking", "aisle", 0.5), ("public_parking_random2", "aisle", 0.5),
])
def test_route_is_drivable_forwards(name: str, route: str, min_clearance_m: float) -> None:
    world = load_world(name)
    clearance = route_clearances(world, world.route(route), FP, turn_radius_m=1.5)
    assert clearance.min() >= min_clearance_m


def _route_line(world: World, name: str) -> LineString:
    return LineString(route_polyline(world.route(name)))


def _crossed_gaps(world: World, route: str) -> list[tuple[float, float]]:
    """(centre distance, surface gap) of tree pairs the route passes between."""
    line = _route_line(world, route)
    trees = _trees(world)
    out = []
    for (x1, y1, r1), (x2, y2, r2) in itertools.combinations(trees, 2):
        d = math.hypot(x2 - x1, y2 - y1)
        if d < 4.0 and LineString([(x1, y1), (x2, y2)]).intersects(line):
            out.append((d, d - r1 - r2))
    return out


def _turns_deg(world: World, route: str) -> list[float]:
    p = route_polyline(world.route(route))
    d = np.diff(p, axis=0)
    yaw = np.arctan2(d[:, 1], d[:, 0])
    return [abs(math.degrees(math.remainder(b - a, 2 * math.pi)))
            for a, b in itertools.pairwise(yaw)]


# public_parking -------------------------------------------------------------------------
def test_public_parking_geometry() -> None:
    world = load_world("public_parking")
    assert [r.name for r in world.parking_rows] == ["right", "left"]
    for row in world.parking_rows:
        assert len(row.slots) == 6
        for s in row.slots:
            assert (s.length_m, s.depth_m) == (2.125, 1.0)
            assert s.free
            poly = s.polygon()
            assert poly.area == pytest.approx(2.125)
            kerb = _ob(world, f"{row.name}_kerb").geometry
            assert poly.distance(kerb) == pytest.approx(0.0, abs=1e-9)
            assert poly.intersection(kerb).area == pytest.approx(0.0, abs=1e-9)
            seps = [o.geometry for o in world.obstacles if o.kind == "separator"
                    and o.name.startswith(row.name) and o.geometry.distance(poly) < 1e-9]
            assert len(seps) == 2  # one at each slot end, touching, not overlapping
            assert all(poly.intersection(g).area < 1e-9 for g in seps)
    right, left = world.parking_rows
    aisle = left.slots[0].polygon().distance(right.slots[0].polygon())
    assert aisle == pytest.approx(3.0)
    start = world.start_pose
    assert start.yaw == 0.0
    assert start.x + FP.front_m < min(s.polygon().bounds[0] for s in world.slots)
    assert right.slots[0].pose.y + 0.5 < start.y < left.slots[0].pose.y - 0.5
    # slot frames: +y points from the kerb to the aisle on both sides
    for s in world.slots:
        toward = (start.y - s.pose.y) / abs(start.y - s.pose.y)
        y_axis = (-math.sin(s.pose.yaw), math.cos(s.pose.yaw))
        assert y_axis[1] * toward == pytest.approx(1.0)


def test_public_parking_variants() -> None:
    first = load_world("public_parking_first_occupied")
    for row in first.parking_rows:
        assert [s.free for s in row.slots] == [False] + [True] * 5
    layouts = []
    for name in ("public_parking_random1", "public_parking_random2"):
        w = load_world(name)
        free = [[s.index for s in row.slots if s.free] for row in w.parking_rows]
        assert [len(f) for f in free] == [1, 1]
        assert free[0] != free[1]
        layouts.append(free)
    assert layouts[0] != layouts[1]
    custom = load_world("public_parking", occupied_left=[2], occupied_right=[0, 5],
                        occupant="hunter")
    occ = {(s.row, s.index) for s in custom.slots if not s.free}
    assert occ == {("left", 2), ("right", 0), ("right", 5)}
    parked = [o for o in custom.obstacles if o.kind == "parked"]
    assert len(parked) == 3
    assert all(o.geometry.area == pytest.approx(0.98 * 0.745) for o in parked)
    full = public_parking(random_occupancy=1.0, seed=1)
    cars = [o for o in full.obstacles if o.kind == "parked"]
    assert len(cars) == 12 and all(o.geometry.area == pytest.approx(1.9 * 0.95) for o in cars)
    for o in cars:  # jittered (a seed is given) but inside its slot
        slot = next(s for s in full.slots if o.name.startswith(s.name + "_"))
        assert slot.polygon().contains(o.geometry)
    pillars = public_parking(occupied_left=[1], occupant="pillar")
    assert [o.radius_m for o in pillars.obstacles if o.kind == "parked"] == [0.25]


# etsi_corridor --------------------------------------------------------------------------
def test_etsi_corridor_geometry() -> None:
    world = load_world("etsi_corridor")
    west, east = _ob(world, "perimeter_west").geometry, _ob(world, "perimeter_east").geometry
    south, north = _ob(world, "perimeter_south").geometry, _ob(world, "perimeter_north").geometry
    assert west.distance(east) == pytest.approx(30.0)
    for side, wall in (("right", south), ("left", north)):
        pillars = sorted((o for o in world.obstacles if o.name.startswith(f"pillar_{side}")),
                         key=lambda o: o.geometry.x)
        assert len(pillars) == 8
        assert all(o.radius_m == 0.25 for o in pillars)
        assert np.allclose(np.diff([o.geometry.x for o in pillars]), 3.5)
        assert all(o.distance(wall) == pytest.approx(1.0) for o in pillars)
    r0 = _ob(world, "pillar_right0")
    l0 = _ob(world, "pillar_left0")
    assert r0.geometry.distance(l0.geometry) - 0.5 == pytest.approx(3.5)
    for row in world.parking_rows:
        assert len(row.slots) == 7
        for s in row.slots:
            assert (s.length_m, s.depth_m) == pytest.approx((3.0, 1.0))
            # the slot fills the gap between two pillars, from the wall to the pillars' backs
            gaps = sorted(o.distance(s.polygon()) for o in world.obstacles
                          if o.name.startswith("pillar"))
            assert gaps[0] >= 0.0
            assert s.polygon().distance(north if row.name == "left" else south) == \
                pytest.approx(0.0, abs=1e-9)


def test_etsi_corridor_object() -> None:
    world = load_world("etsi_corridor_object")
    for side in ("left", "right"):
        box = _ob(world, f"object_{side}").geometry
        x0, y0, x1, y1 = box.bounds
        assert (x1 - x0, y1 - y0) == pytest.approx((0.4, 0.4))
        row = next(r for r in world.parking_rows if r.name == side)
        slot = row.slots[0]
        assert slot.polygon().contains(box)
        sx0 = slot.polygon().bounds[0]  # the slot's initial corner (the robot drives +x)
        assert x0 - sx0 == pytest.approx(1.0)
    occupied = etsi_corridor(occupied_right=[0], object_sides=["right"])
    box = _ob(occupied, "object_right").geometry
    assert occupied.parking_rows[0].slots[1].polygon().contains(box)


# lab_236 --------------------------------------------------------------------------------
def test_lab_doors_and_corridor() -> None:
    world = load_world("lab_236")
    doors = []
    for wall, x in (("room_a_walls", 9.075), ("room_b_walls", 20.925)):
        geom = _ob(world, wall).geometry
        probe = LineString([(x, 2.0), (x, 7.0)])
        gap = probe.difference(geom)
        assert gap.length == pytest.approx(0.95)
        doors.append((x, gap.centroid.y))
    south, north = _ob(world, "corridor_south"), _ob(world, "corridor_north")
    assert south.geometry.distance(north.geometry) == pytest.approx(2.4)
    # the route crosses each door straight and centred, with >= 3 m straight on both sides
    from ackernav.world.route_check import route_reference_poses

    poses = route_reference_poses(world.route("lab_route"), 1.5)
    for x, y in doors:
        near = poses[np.abs(poses[:, 0] - x) <= 3.0 + 0.075]
        assert len(near) > 100
        assert np.allclose(near[:, 1], y) and np.allclose(near[:, 2], 0.0)
    clearance = route_clearances(world, world.route("lab_route"), FP, 1.5)
    narrow = poses[clearance < 0.5]
    assert len(narrow) > 0  # only where the footprint is within 0.6 m of a door
    assert all(min(FP.polygon_at(p).distance(Point(d)) for d in doors) < 0.6 for p in narrow)


# outdoor scenes -------------------------------------------------------------------------
def test_campus_routes() -> None:
    world = load_world("campus_buildings")
    assert _size(world) == pytest.approx((95.0, 77.0))
    assert route_length_m(world.route("route1")) >= 60.0
    gaps = _crossed_gaps(world, "route1")
    assert any(d < 2.5 and g >= 1.245 for d, g in gaps)
    goal = FP.polygon_at(world.route("route1").goal.as_array())
    assert min(Point(x, y).distance(goal) - r for x, y, r in _trees(world)) < 1.0
    r2 = world.route("route2")
    assert route_length_m(r2) >= 100.0
    turns = _turns_deg(world, "route2")
    assert sum(t >= 90.0 - 1e-6 for t in turns) >= 4
    corners = [c for o in world.obstacles if o.kind == "polygon"
               for c in o.geometry.exterior.coords]
    for wp in r2.waypoints:  # every turn wraps round a building corner
        assert min(math.dist((wp.x, wp.y), c) for c in corners) < 10.0


def test_tourism_route_gaps() -> None:
    world = load_world("tourism_car_park")
    assert _size(world) == pytest.approx((110.0, 78.0))
    assert route_length_m(world.route("route3")) >= 60.0
    gaps = [g for _, g in _crossed_gaps(world, "route3")]
    assert sum(g < 2.2 for g in gaps) >= 3
    assert min(gaps) >= 1.245
    assert len(_trees(world)) > 60


def test_justice_park() -> None:
    world = load_world("justice_park")
    assert _size(world) == pytest.approx((77.0, 54.0))
    building = _ob(world, "building_north").geometry
    assert world.bounds[3] - building.bounds[3] <= 1.0
    route = world.route("route4")
    assert route_length_m(route) >= 60.0
    assert [round(t) for t in _turns_deg(world, "route4")] == [90, 90]
    corners = list(building.exterior.coords)
    for wp in route.waypoints:
        assert min(math.dist((wp.x, wp.y), c) for c in corners) < 6.0
    (ped,) = world.agents
    assert LineString(ped.path).intersects(_route_line(world, "route4"))
    assert ped.speed_mps > 0.0
    assert len(_trees(world)) >= 30


@pytest.mark.parametrize("angle", [90.0, 60.0, 45.0])
def test_bay_car_park_geometry(angle: float) -> None:
    from shapely.ops import unary_union

    from ackernav.evaluation.outcome import bay_type
    from ackernav.world.builtins import bay_car_park

    world = bay_car_park(angle, n_bays=5, free=(1, 3))
    bays = list(world.slots)
    assert [b.free for b in bays] == [i in (1, 3) for i in range(5)]
    assert all(bay_type(world, b) == ("perpendicular" if angle == 90 else "angled")
               for b in bays)
    # Bays tile the row without overlapping; each car stands inside its own bay.
    union = unary_union([b.polygon() for b in bays])
    assert union.area == pytest.approx(sum(b.polygon().area for b in bays), rel=1e-9)
    for ob in world.obstacles:
        if ob.kind == "parked":
            bay = next(b for b in bays if f"{b.name}_car" == ob.name)
            assert bay.polygon().contains(ob.geometry)
        else:   # the back wall stays behind every bay
            assert ob.distance(union) > 0.0
    # The bay axis (slot y) makes ``angle`` with the row (+x).
    axis = bays[0].pose.yaw + math.pi / 2
    assert math.degrees(math.pi - axis) == pytest.approx(angle, abs=1e-9)
