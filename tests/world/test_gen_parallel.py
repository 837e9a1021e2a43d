"""The parallel generator: free slots in range, empty and bounded by neighbours, the kerb
and separators as drawn, the start in the aisle, the evaluator's view of the free slots."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from shapely.geometry import box

from ackernav.evaluation.parking import parkable_slots
from ackernav.world.gen_parallel import NEIGHBOUR_KINDS
from ackernav.world.generate import generate_scene

_SEEDS = range(40)


def _scenes(family: str) -> list:  # type: ignore[type-arg]
    return [generate_scene(family, s) for s in _SEEDS]


@pytest.mark.parametrize("family", ["parallel_car_park", "street"])
def test_free_slots_are_in_range_empty_and_bounded(family: str) -> None:
    total_free = 0
    for w in _scenes(family):
        f = w.metadata["factors"]
        assert 2.6 - 1e-9 <= f["aisle_width_m"] <= 5.0 + 1e-9 or family == "street"
        assert 0.8 <= f["slot_depth_m"] <= 1.3
        for slot in w.slots:
            total_free += 1
            assert slot.free and 1.45 <= slot.length_m <= 2.6
            inner = slot.polygon().buffer(-1e-6)
            assert all(w.obstacles[k].distance(inner) > 0 for k in w.obstacles_near(inner))
            # Something stands at each end of the slot, within a separator's width.
            c, s = math.cos(slot.pose.yaw), math.sin(slot.pose.yaw)
            for end in (-1.0, 1.0):
                x = slot.pose.x + c * end * (slot.length_m / 2 + 0.06)
                y = slot.pose.y + s * end * (slot.length_m / 2 + 0.06)
                probe = box(x - 0.06, y - slot.depth_m / 2, x + 0.06, y + slot.depth_m / 2)
                assert not w.is_free(probe), (w.name, slot.name, end)
        kinds = {o.name.split("_", 2)[2] for o in w.obstacles if o.kind == "parked"}
        assert kinds <= set(NEIGHBOUR_KINDS)
        assert set(f["neighbour_kinds"]) <= kinds
        has_kerb = any(o.kind == "kerb" for o in w.obstacles)
        assert has_kerb == (f["kerb"] == "wall")
        has_sep = any(o.kind == "separator" for o in w.obstacles)
        assert has_sep == (f["separators"] == "present")
    assert total_free > 20


def test_every_factor_value_occurs() -> None:
    fs = [w.metadata["factors"] for w in _scenes("parallel_car_park")]
    assert {f["kerb"] for f in fs} == {"wall", "none"}
    assert {f["separators"] for f in fs} == {"present", "none"}
    assert {f["rows"] for f in fs} == {"left", "right", "both"}
    assert 0 in {f["free_slots"] for f in fs}          # scenes with no free slot
    assert set().union(*(f["neighbour_kinds"] for f in fs)) == set(NEIGHBOUR_KINDS)
    yaws = [abs(f["start_yaw_deg"]) for f in fs]
    assert max(yaws) <= 10.0 and max(yaws) > 5.0


def test_without_separators_free_slots_never_touch() -> None:
    for w in _scenes("street"):
        for row in w.parking_rows:
            ends = sorted((s.pose.x - s.length_m / 2, s.pose.x + s.length_m / 2)
                          for s in row.slots)
            assert all(b[0] - a[1] > 0.1 for a, b in itertools.pairwise(ends))


def test_the_start_is_in_the_aisle_and_the_goal_beyond_the_rows() -> None:
    for w in _scenes("parallel_car_park"):
        f = w.metadata["factors"]
        assert abs(w.start_pose.y) < f["aisle_width_m"] / 2
        goal = w.goals["aisle_end"]
        assert all(goal.x > s.pose.x + s.length_m / 2 for s in w.slots)


def test_the_evaluator_sees_the_target_sides_free_slots() -> None:
    for w in _scenes("parallel_car_park")[:15]:
        f = w.metadata["factors"]
        origin = np.array([w.start_pose.x, w.start_pose.y, w.start_pose.yaw])
        found = parkable_slots(w, f["target_side"], origin, 1.45)
        row = next(r for r in w.parking_rows if r.side == f["target_side"])
        ahead = [s for s in row.slots if s.pose.x + s.length_m / 2 > w.start_pose.x]
        assert [s.name for s in found] == [s.name for s in ahead]
        assert f["free_slots"] == len(row.slots)
        assert (f["slot_length_m"] is None) == (not ahead)


def test_a_family_file_narrows_the_draws(tmp_path: Path) -> None:
    path = tmp_path / "one.yaml"
    path.write_text("generator: parallel\nrows: right\nkerb: wall\nseparators: none\n"
                    "free_slots: 1\nneighbours: van\nslot_length_m: [2.0, 2.1]\n")
    for seed in range(5):
        w = generate_scene(path, seed)
        f = w.metadata["factors"]
        assert f["rows"] == "right" and f["neighbour_kinds"] == ["van"]
        assert len(w.slots) == 1 and 2.0 <= w.slots[0].length_m <= 2.1
        assert w.metadata["family"] == "one" and w.metadata["family_source"] == str(path)
