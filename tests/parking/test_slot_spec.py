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
