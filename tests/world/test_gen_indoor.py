"""Corridors and offices: door widths in range, a way from start to goal, and the free-space
check itself."""

from __future__ import annotations

import pytest

from ackernav.world._gen_common import connected
from ackernav.world.generate import generate_scene
from ackernav.world.scene_file import scene_from_mapping


@pytest.mark.parametrize("family", ["corridor", "office"])
def test_doors_and_the_way_through(family: str) -> None:
    seen_doors = 0
    for seed in range(15):
        w = generate_scene(family, seed)
        f = w.metadata["factors"]
        if f["door_width_m"] is not None:
            seen_doors += 1
            assert 0.9 <= f["door_width_m"] <= 1.2
        r = w.route("main")
        assert connected(w, (r.start.x, r.start.y), (r.goal.x, r.goal.y), 0.40, 0.05)
        assert r.goal.x - r.start.x > 5.0
    assert seen_doors >= 10


def test_office_rooms_and_shift() -> None:
    fs = [generate_scene("office", s).metadata["factors"] for s in range(15)]
    assert {f["rooms"] for f in fs} <= {2, 3, 4} and len({f["rooms"] for f in fs}) > 1
    assert all(4.0 <= f["room_width_m"] <= 8.0 for f in fs)


def _wall_with_gap(gap_m: float) -> object:
    top = 5.0 + gap_m / 2
    return scene_from_mapping({
        "bounds": [0, 0, 10, 10], "start": [1.5, 5.0, 0.0],
        "obstacles": [{"type": "box", "center": [5.0, (5.0 - gap_m / 2) / 2],
                       "size_m": [0.2, 5.0 - gap_m / 2]},
                      {"type": "box", "center": [5.0, (top + 10.0) / 2],
                       "size_m": [0.2, 10.0 - top]}]})


def test_connected_needs_room_for_the_disc() -> None:
    wide, narrow = _wall_with_gap(1.0), _wall_with_gap(0.7)
    assert connected(wide, (2, 5), (8, 5), 0.4, 0.05)  # type: ignore[arg-type]
    assert not connected(narrow, (2, 5), (8, 5), 0.4, 0.05)  # type: ignore[arg-type]
    assert not connected(wide, (2, 5), (20, 5), 0.4, 0.05)  # type: ignore[arg-type]
