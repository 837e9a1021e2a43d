"""Parking outcome classes from constructed final poses in public_parking."""

from __future__ import annotations

import math

import pytest

from ackernav.evaluation.outcome import (
    COMPLETED_CLASSES,
    OUTCOME_CLASSES,
    ContactRecord,
    ParkingOutcome,
    class_counts,
    classify,
    contact_side,
    slot_offsets,
)
from ackernav.geometry.se2 import Pose2D
from ackernav.robot.profile import load_profile
from ackernav.world import load_world

FP = load_profile("hunter2").footprint
WORLD = load_world("public_parking")
SLOT = next(s for s in WORLD.slots if s.name == "right_1")
LEFT = next(s for s in WORLD.slots if s.name == "left_2")


def _base_pose(slot_name: str, lon: float, lat: float, head_deg: float,
               flip: bool = False) -> Pose2D:
    """base_link pose whose footprint centre is at (lon, lat) in the slot frame, heading
    ``head_deg`` from the row (``flip``: facing the other way along the row)."""
    slot = next(s for s in WORLD.slots if s.name == slot_name)
    c, s = math.cos(slot.pose.yaw), math.sin(slot.pose.yaw)
    cx, cy = slot.pose.x + c * lon - s * lat, slot.pose.y + s * lon + c * lat
    yaw = slot.pose.yaw + math.radians(head_deg) + (math.pi if flip else 0.0)
    off = FP.center_offset_m
    return Pose2D(cx - off * math.cos(yaw), cy - off * math.sin(yaw), yaw)


def _classify(pose: Pose2D, contacts: tuple[ContactRecord, ...] = (),
              detected: bool = True) -> ParkingOutcome:
    return classify(WORLD, FP, pose, list(contacts), detected)


def test_correct_with_measured_offsets() -> None:
    out = _classify(_base_pose("right_1", 0.08, -0.04, 2.5))
    assert out.outcome == "correct"
    assert out.slot == "right_1"
    assert out.longitudinal_offset_m == pytest.approx(0.08, abs=1e-9)
    assert out.lateral_offset_m == pytest.approx(-0.04, abs=1e-9)
    assert out.heading_error_deg == pytest.approx(2.5, abs=1e-9)
    assert out.contact_side is None
    assert out.completed
    # Clearance: the kerb face is at y = 1.8, the footprint's lowest corner is the nearest.
    low = min(y for _, y in FP.polygon_at(_base_pose("right_1", 0.08, -0.04, 2.5)
                                          .as_array()).exterior.coords)
    assert out.min_clearance_m == pytest.approx(low - 1.8, abs=1e-9)


@pytest.mark.parametrize(("lon", "lat", "head"), [
    (0.0, 0.06, 0.0),     # lateral just outside 0.05
    (0.0, -0.06, 0.0),
    (0.11, 0.0, 0.0),     # longitudinal just outside 0.10
    (-0.11, 0.0, 0.0),
    (0.0, 0.0, 3.2),      # heading just outside 3 deg
    (0.0, 0.0, -3.2),
])
def test_slightly_deviated_just_outside_the_correct_bounds(lon: float, lat: float,
                                                           head: float) -> None:
    out = _classify(_base_pose("right_1", lon, lat, head))
    assert out.outcome == "slightly_deviated"
    assert out.completed


def test_correct_bounds_are_inclusive_inside() -> None:
    for lon, lat, head in ((0.099, 0.049, 2.9), (-0.099, -0.049, -2.9)):
        assert _classify(_base_pose("right_1", lon, lat, head)).outcome == "correct"


def test_very_close_to_the_kerb_and_to_a_separator() -> None:
    # Lowest footprint edge 0.02 m above the kerb face (y = 1.8).
    lat = -(0.5 - FP.width_m / 2 - 0.02)
    out = _classify(_base_pose("right_1", 0.0, lat, 0.0))
    assert out.outcome == "very_close"
    assert out.min_clearance_m == pytest.approx(0.02, abs=1e-9)
    # 0.04 m from the kerb is not very close (but deviated).
    out = _classify(_base_pose("right_1", 0.0, lat + 0.02, 0.0))
    assert out.outcome == "slightly_deviated"
    assert out.min_clearance_m == pytest.approx(0.04, abs=1e-9)
    # Near the separator at the slot's end.
    lon = SLOT.length_m / 2 - FP.length_m / 2 - 0.01
    out = _classify(_base_pose("right_1", lon, 0.0, 0.0))
    assert out.outcome == "very_close"
    assert out.min_clearance_m == pytest.approx(0.01, abs=1e-9)


def test_partly_outside_towards_the_aisle() -> None:
    lat = 0.5 - FP.width_m / 2 + 0.01   # the aisle-side edge 1 cm beyond the slot front
    out = _classify(_base_pose("right_1", 0.0, lat, 0.0))
    assert out.outcome == "partly_outside"
    assert out.completed
    inside = _classify(_base_pose("right_1", 0.0, lat - 0.02, 0.0))
    assert inside.outcome == "slightly_deviated"


@pytest.mark.parametrize(("kind", "side"), [
    ("kerb", "back"), ("separator", "side"), ("parked", "side"), ("wall", "front"),
    ("agent", "front"), ("box", "front"),
])
def test_contact_side_mapping(kind: str, side: str) -> None:
    assert contact_side(kind) == side
    out = _classify(_base_pose("right_1", 0.0, 0.0, 0.0), (ContactRecord("x", kind),))
    assert out.outcome == "contact"
    assert out.contact_side == side
    assert not out.completed


def test_first_contact_decides_the_side() -> None:
    contacts = (ContactRecord("right_separator1", "separator"), ContactRecord("k", "kerb"))
    assert _classify(_base_pose("right_1", 0.0, 0.0, 0.0), contacts).contact_side == "side"


def test_contact_wins_over_everything() -> None:
    # A contact decides the class even when no slot was reported (contact is first).
    out = _classify(_base_pose("right_1", 0.0, 0.0, 0.0), (ContactRecord("k", "kerb"),),
                    detected=False)
    assert out.outcome == "contact"
    assert out.contact_side == "back"
    assert not out.completed
    out = classify(WORLD, FP, _base_pose("right_1", 0.0, 0.0, 0.0),
                   [ContactRecord("k", "kerb")], True, parkable_exists=False, finished=False)
    assert out.outcome == "contact"


def test_not_detected_wins_over_the_final_pose() -> None:
    out = _classify(_base_pose("right_1", 0.0, 0.0, 0.0), detected=False)
    assert out.outcome == "not_detected"
    assert out.contact_side is None
    assert not out.completed
    # Also over an unfinished manoeuvre.
    out = classify(WORLD, FP, _base_pose("right_1", 0.0, 0.0, 0.0), [], False,
                   finished=False)
    assert out.outcome == "not_detected"


def test_nothing_reported_where_nothing_was_parkable_is_none_found_ok() -> None:
    out = classify(WORLD, FP, _base_pose("right_1", 0.0, 0.0, 0.0), [], False,
                   parkable_exists=False)
    assert out.outcome == "none_found_ok"
    assert not out.completed
    # A report where nothing was parkable is judged on the final pose as usual.
    out = classify(WORLD, FP, _base_pose("right_1", 0.0, 0.0, 0.0), [], True,
                   parkable_exists=False)
    assert out.outcome == "correct"


def test_an_unfinished_manoeuvre_is_aborted_whatever_the_pose() -> None:
    for pose in (_base_pose("right_1", 0.0, 0.0, 0.0),                  # would be correct
                 _base_pose("right_1", 0.0, 0.5 - FP.width_m / 2 + 0.01, 0.0)):  # outside
        out = classify(WORLD, FP, pose, [], True, finished=False)
        assert out.outcome == "aborted"
        assert not out.completed
        assert out.slot == "right_1"


def test_heading_error_is_taken_modulo_pi() -> None:
    out = _classify(_base_pose("right_1", 0.02, 0.01, 1.0, flip=True))
    assert out.outcome == "correct"
    assert out.heading_error_deg == pytest.approx(1.0, abs=1e-9)
    assert out.longitudinal_offset_m == pytest.approx(0.02, abs=1e-9)
    out = _classify(_base_pose("right_1", 0.0, 0.0, -2.0, flip=True))
    assert out.heading_error_deg == pytest.approx(-2.0, abs=1e-9)
    _, _, head = slot_offsets(SLOT, FP, _base_pose("right_1", 0.0, 0.0, 89.0))
    assert head == pytest.approx(89.0, abs=1e-9)
    _, _, head = slot_offsets(SLOT, FP, _base_pose("right_1", 0.0, 0.0, 91.0))
    assert head == pytest.approx(-89.0, abs=1e-9)


def test_left_row_slot_frame_points_to_the_aisle() -> None:
    pose = _base_pose("left_2", -0.03, 0.04, 1.5)
    out = _classify(pose)
    assert out.slot == "left_2"
    assert out.outcome == "correct"
    assert out.lateral_offset_m == pytest.approx(0.04, abs=1e-9)
    assert out.longitudinal_offset_m == pytest.approx(-0.03, abs=1e-9)
    # +lateral is towards the aisle, i.e. towards smaller world y for the left row.
    assert FP.center_at(pose.as_array())[1] < LEFT.pose.y


def test_default_slot_is_the_nearest_to_the_footprint_centre() -> None:
    out = _classify(_base_pose("right_3", 0.3, 0.0, 0.0))
    assert out.slot == "right_3"
    explicit = classify(WORLD, FP, _base_pose("right_3", 0.3, 0.0, 0.0), [], True, SLOT)
    assert explicit.slot == "right_1"
    assert explicit.outcome == "partly_outside"
    assert explicit.longitudinal_offset_m == pytest.approx(
        WORLD.slots[3].pose.x + 0.3 - SLOT.pose.x, abs=1e-9)


def test_class_counts_has_every_class() -> None:
    outs = [_classify(_base_pose("right_1", 0.0, 0.0, 0.0)),
            _classify(_base_pose("right_1", 0.0, 0.0, 0.0)),
            _classify(_base_pose("right_1", 0.0, 0.0, 0.0), detected=False),
            _classify(_base_pose("right_1", 0.0, 0.0, 5.0))]
    counts = class_counts(outs)
    assert list(counts) == list(OUTCOME_CLASSES)
    assert counts == {"contact": 0, "none_found_ok": 0, "not_detected": 1, "aborted": 0,
                      "partly_outside": 0, "very_close": 0, "slightly_deviated": 1,
                      "correct": 2}
    assert class_counts([]) == dict.fromkeys(OUTCOME_CLASSES, 0)


def test_classes_in_order_of_precedence_and_the_completed_ones() -> None:
    from ackernav.evaluation import outcome
    from ackernav.parking.outcome import OutcomeBounds

    assert OUTCOME_CLASSES == ("contact", "none_found_ok", "not_detected", "aborted",
                               "partly_outside", "very_close", "slightly_deviated", "correct")
    assert OUTCOME_CLASSES[4:] == COMPLETED_CLASSES
    assert outcome.OutcomeBounds is OutcomeBounds   # re-exported, not a copy


def _bay_pose(world_name: str, bay: str, across: float, along: float, head_deg: float,
              nose_in: bool = True) -> tuple[Pose2D, object]:
    """base_link pose whose footprint centre is ``across`` / ``along`` the bay's axis from
    its centre (slot frame x / y), heading ``head_deg`` off the axis, nose-in or tail-in."""
    world = load_world(world_name)
    slot = next(s for s in world.slots if s.name == bay)
    c, s = math.cos(slot.pose.yaw), math.sin(slot.pose.yaw)
    cx, cy = slot.pose.x + c * across - s * along, slot.pose.y + s * across + c * along
    yaw = slot.pose.yaw + (-math.pi / 2 if nose_in else math.pi / 2) + math.radians(head_deg)
    off = FP.center_offset_m
    return Pose2D(cx - off * math.cos(yaw), cy - off * math.sin(yaw), yaw), world


@pytest.mark.parametrize("scene", ["perpendicular_bays", "angled_bays_60", "angled_bays_45"])
@pytest.mark.parametrize("nose_in", [True, False])
def test_bay_classes(scene: str, nose_in: bool) -> None:
    expected_type = "perpendicular" if scene == "perpendicular_bays" else "angled"
    # Centred across the bay, its mouth-side end 0.05 m inside the mouth, 4 deg off.
    along = 1.6 / 2 - FP.length_m / 2 - 0.05
    pose, world = _bay_pose(scene, "bay_4", 0.06, along, 4.0, nose_in)
    out = classify(world, FP, pose, [], True)
    assert (out.outcome, out.slot, out.bay_type) == ("correct", "bay_4", expected_type)
    assert out.lateral_offset_m == pytest.approx(0.06, abs=1e-9)
    assert out.longitudinal_offset_m == pytest.approx(along, abs=1e-9)
    assert out.heading_error_deg == pytest.approx(4.0, abs=1e-9)
    assert 0.0 < out.mouth_gap_m <= 0.10
    # Heading 6 deg off the axis, or 0.12 m across, or too deep (0.2 m inside the mouth).
    for args in ((0.0, along, 6.0), (0.12, along, 0.0), (0.0, along - 0.15, 0.0)):
        pose, _ = _bay_pose(scene, "bay_4", *args, nose_in=nose_in)
        assert classify(world, FP, pose, [], True).outcome == "slightly_deviated", args
    # Sticking out of the mouth.
    pose, _ = _bay_pose(scene, "bay_4", 0.0, along + 0.1, 0.0, nose_in)
    assert classify(world, FP, pose, [], True).outcome == "partly_outside"


def test_parallel_slots_keep_their_type() -> None:
    out = _classify(_base_pose("right_1", 0.0, 0.0, 0.0))
    assert out.bay_type == "parallel" and math.isnan(out.mouth_gap_m)


def test_a_lone_bay_takes_the_aisle_from_the_start_heading() -> None:
    from ackernav.evaluation.outcome import bay_type
    from ackernav.world.builtins import bay_car_park

    for angle, kind in ((60.0, "angled"), (90.0, "perpendicular")):
        world = bay_car_park(angle, n_bays=1, free=(0,))
        assert bay_type(world, world.slots[0]) == kind
