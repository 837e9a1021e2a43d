"""Hand-given slots ``x,y,yaw,length,depth``: parsed strictly, checked against the scene."""

from __future__ import annotations

import pytest

from ackernav.errors import ConfigError
from ackernav.parking.slot_spec import check_slot_geometry, parse_slot
from ackernav.world import load_world


def test_parse_slot() -> None:
    assert parse_slot("1,2,0.5,2.0,1.0") == (1.0, 2.0, 0.5, 2.0, 1.0)
    assert parse_slot(" -1, 2e0, -0.5, 2, 1 ") == (-1.0, 2.0, -0.5, 2.0, 1.0)


@pytest.mark.parametrize(("text", "message"), [
    ("1,2,0,0,1", "--slot: length and depth must be positive, got 0.0, 1.0"),
    ("1,2,0,2,-1", "--slot: length and depth must be positive, got 2.0, -1.0"),
    ("1,2,0,-2,1", "length and depth must be positive"),
    ("1,2,0,inf,1", "--slot: expected five finite numbers"),
    ("1,2,0,2,nan", "--slot: expected five finite numbers"),
    ("-inf,2,0,2,1", "--slot: expected five finite numbers"),
    ("1,2,0,2", "--slot: expected five finite numbers"),
    ("1,2,0,2,1,0", "--slot: expected five finite numbers"),
    ("1,2,x,2,1", "--slot: expected five numbers x,y,yaw,length,depth, got '1,2,x,2,1'"),
    ("", "--slot: expected five numbers"),
])
def test_bad_slots_are_refused(text: str, message: str) -> None:
    with pytest.raises(ConfigError) as info:
        parse_slot(text)
    assert message in str(info.value)


def test_what_names_the_argument() -> None:
    with pytest.raises(ConfigError, match=r"^/park: length and depth"):
        parse_slot("1,2,0,0,1", "/park")


def test_slot_geometry() -> None:
    world = load_world("public_parking")
    slot = next(s for s in world.slots if s.name == "right_0")
    check_slot_geometry(world, (slot.pose.x, slot.pose.y, slot.pose.yaw, slot.length_m,
                                slot.depth_m))          # a scene slot is valid
    check_slot_geometry(world, (8.0, 4.3, 0.0, 2.0, 1.0))   # open aisle
    with pytest.raises(ConfigError, match="overlaps wall 'perimeter_west' of public_parking"):
        check_slot_geometry(world, (1.0, 2.0, 0.0, 2.0, 1.0))


def test_a_given_slot_must_be_free_and_hold_the_robot() -> None:
    from ackernav.robot.profile import load_profile

    fp = load_profile("hunter2").footprint
    world = load_world("public_parking_first_occupied")
    taken = next(s for s in world.slots if s.name == "right_0")
    with pytest.raises(ConfigError, match=r"overlaps parked 'right_0_car' .*give a free slot"):
        check_slot_geometry(world, (taken.pose.x, taken.pose.y, taken.pose.yaw,
                                    taken.length_m, taken.depth_m), footprint=fp)
    free = next(s for s in world.slots if s.name == "right_1")
    spec = (free.pose.x, free.pose.y, free.pose.yaw, free.length_m, free.depth_m)
    check_slot_geometry(world, spec, footprint=fp)
    with pytest.raises(ConfigError, match=r"^--slot: the slot 0.90 x 1.00 m is smaller than "
                                          r"the robot \(0.980 x 0.745 m\)"):
        check_slot_geometry(world, (*spec[:3], 0.9, 1.0), footprint=fp)
    with pytest.raises(ConfigError, match="smaller than the robot"):
        check_slot_geometry(world, (*spec[:3], 2.0, 0.7), footprint=fp)
