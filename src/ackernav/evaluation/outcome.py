"""Parking outcome classes (docs/outcomes.md), computed from the truth.

First matching class wins: ``contact`` (with ``contact_side``), ``none_found_ok`` (no
parkable free slot existed and none was reported: a success), ``not_detected``, ``aborted``
(the manoeuvre or the mission gave up), ``partly_outside`` (finished, not inside),
``very_close``, ``slightly_deviated``, ``correct``. Offsets are measured
from the footprint centre to the slot centre in the slot frame (x along the row, +y towards
the aisle). The heading error is taken modulo pi: a robot parked facing either way along the
row is aligned.

A slot deeper than it is long is a *bay* (perpendicular or angled, :func:`bay_type`): the
robot parks along its axis (the slot frame's y, kerb to mouth), nose-in or tail-in. Its
offsets are taken in the same slot frame (lateral across the bay, along x; longitudinal
along the axis, along y), its heading error from the axis, and ``correct`` needs the heading
within ``bay_heading_deg``, the lateral offset within ``bay_lateral_m``, the footprint
inside the bay and its mouth-side end within ``bay_mouth_m`` of the mouth.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from ackernav.geometry.footprint import Footprint
from ackernav.geometry.se2 import Pose2D, relative
from ackernav.parking.outcome import OutcomeBounds
from ackernav.world.model import Slot, World

__all__ = ["BAY_TYPES", "COMPLETED_CLASSES", "OUTCOME_CLASSES", "SUCCESS_CLASSES",
           "ContactRecord", "ParkingOutcome", "bay_type", "class_counts", "classify",
           "contact_side", "slot_offsets"]

#: The kinds of slot: along the row, at right angles to it, at an angle to it.
BAY_TYPES = ("parallel", "perpendicular", "angled")
_PERPENDICULAR_TOLERANCE_DEG = 10.0   # a bay within this of square to its row

OUTCOME_CLASSES = ("contact", "none_found_ok", "not_detected", "aborted", "partly_outside",
                   "very_close", "slightly_deviated", "correct")
OutcomeClass = Literal["contact", "none_found_ok", "not_detected", "aborted",
                       "partly_outside", "very_close", "slightly_deviated", "correct"]
#: The classes in which the manoeuvre finished (``completed``).
COMPLETED_CLASSES = ("partly_outside", "very_close", "slightly_deviated", "correct")
#: The classes that count as a success of the trial.
SUCCESS_CLASSES = ("none_found_ok", "correct")


@dataclass(frozen=True)
class ContactRecord:
    """A touch during the trial: which obstacle (name, kind)."""

    obstacle: str
    kind: str


@dataclass(frozen=True)
class ParkingOutcome:
    """The class of one parking trial and the measured offsets."""

    outcome: OutcomeClass
    slot: str | None
    heading_error_deg: float
    lateral_offset_m: float
    longitudinal_offset_m: float
    min_clearance_m: float
    contact_side: str | None = None
    bay_type: str = "parallel"
    mouth_gap_m: float = math.nan   # bays: the footprint's mouth-side end to the mouth

    @property
    def completed(self) -> bool:
        """The manoeuvre finished without contact (classes 5-8)."""
        return self.outcome in COMPLETED_CLASSES


def contact_side(kind: str) -> str:
    """back (kerb wall), side (slot ends: separators, parked objects) or front (aisle)."""
    if kind == "kerb":
        return "back"
    if kind in ("separator", "parked"):
        return "side"
    return "front"


def bay_type(world: World, slot: Slot) -> str:
    """``parallel`` (the slot is at least as long along the row as it is deep),
    ``perpendicular`` (deeper than long, square to its row within 10 deg) or ``angled``.
    The row's direction is the line through its slots' centres (a row of one slot: the
    scene's start heading, along the aisle; with no start either, square)."""
    if slot.length_m >= slot.depth_m:
        return "parallel"
    row = next((r for r in world.parking_rows if slot in r.slots), None)
    if row is None or len(row.slots) < 2:
        if world.start is None and not world.routes:
            return "perpendicular"
        row_yaw = world.start_pose.yaw
    else:
        a, b = row.slots[0].pose, row.slots[-1].pose
        row_yaw = math.atan2(b.y - a.y, b.x - a.x)
    off = abs((slot.pose.yaw - row_yaw + math.pi / 2) % math.pi - math.pi / 2)
    return "perpendicular" if math.degrees(off) <= _PERPENDICULAR_TOLERANCE_DEG else "angled"


def slot_offsets(slot: Slot, footprint: Footprint, pose: Pose2D,
                 bay: bool = False) -> tuple[float, float, float]:
    """(longitudinal m, lateral m, heading error deg mod 180) of the footprint centre: in
    a parallel slot along and across the row; in a bay (``bay``) along its axis (slot y)
    and across it (slot x), the heading from the axis."""
    centre = footprint.center_at(pose.as_array())
    rel = relative(slot.pose.as_array(), centre)
    axis = math.pi / 2 if bay else 0.0
    err = (float(rel[2]) - axis + math.pi / 2) % math.pi - math.pi / 2
    if bay:
        return float(rel[1]), float(rel[0]), math.degrees(err)
    return float(rel[0]), float(rel[1]), math.degrees(err)


def classify(world: World, footprint: Footprint, final_pose: Pose2D,
             contacts: Sequence[ContactRecord], detected: bool, slot: Slot | None = None,
             bounds: OutcomeBounds | None = None, *, parkable_exists: bool = True,
             finished: bool = True, searched_to_end: bool = True) -> ParkingOutcome:
    """Classify a trial from the truth: final pose, contacts, whether a slot was reported,
    whether a parkable free slot existed, whether the manoeuvre finished (False: it or the
    mission gave up) and whether the search drove the aisle to its end (False: it gave up,
    so finding nothing is not ``none_found_ok``). ``slot`` defaults to the slot nearest the
    final footprint centre."""
    b = bounds or OutcomeBounds()
    centre = footprint.center_at(final_pose.as_array())
    if slot is None and world.slots:
        slot = min(world.slots, key=lambda s: math.hypot(s.pose.x - centre[0],
                                                         s.pose.y - centre[1]))
    poly = footprint.polygon_at(final_pose.as_array())
    clearance = min((ob.distance(poly) for ob in world.obstacles), default=math.inf)
    nan = math.nan
    kind = "parallel" if slot is None else bay_type(world, slot)
    bay = kind != "parallel"
    lon, lat, head = (nan, nan, nan) if slot is None else slot_offsets(slot, footprint,
                                                                      final_pose, bay)
    mouth = nan
    if slot is not None and bay:
        # How far the footprint's mouth-side end stays inside the mouth (slot frame y).
        ys = [relative(slot.pose.as_array(), [x, y, 0.0])[1]
              for x, y in list(poly.exterior.coords)[:-1]]
        mouth = slot.depth_m / 2 - max(ys)

    def out(cls: OutcomeClass, side: str | None = None) -> ParkingOutcome:
        return ParkingOutcome(cls, slot.name if slot else None, head, lat, lon, clearance,
                              side, kind, mouth)

    if contacts:
        return out("contact", contact_side(contacts[0].kind))
    if not detected:
        if parkable_exists:
            return out("not_detected")
        return out("none_found_ok" if searched_to_end else "aborted")
    if not finished:
        return out("aborted")
    if slot is None or not slot.polygon().buffer(1e-9).contains(poly):
        return out("partly_outside")
    if clearance < b.very_close_m:
        return out("very_close")
    if bay:
        if (abs(head) <= b.bay_heading_deg and abs(lat) <= b.bay_lateral_m
                and mouth <= b.bay_mouth_m):
            return out("correct")
        return out("slightly_deviated")
    if (abs(head) <= b.correct_heading_deg and abs(lat) <= b.correct_lateral_m
            and abs(lon) <= b.correct_longitudinal_m):
        return out("correct")
    return out("slightly_deviated")


def class_counts(outcomes: Sequence[ParkingOutcome]) -> dict[str, int]:
    """Counts per class, every class present (zeros included)."""
    counts = dict.fromkeys(OUTCOME_CLASSES, 0)
    for o in outcomes:
        counts[o.outcome] += 1
    return counts



