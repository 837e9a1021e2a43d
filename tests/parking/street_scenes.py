"""Small parametrised parallel-parking scenes for the parking tests: a street of parked
objects on the right of a straight aisle, one free gap among them, with or without a kerb
wall, and a row of parked cars (or a wall) across the aisle."""

from __future__ import annotations

import math
from typing import Any

from ackernav.world.model import World
from ackernav.world.scene_file import scene_from_mapping

__all__ = ["street"]

_BACK_M = 0.025   # parked objects stand this far off the kerb line


def _box(name: str, x0: float, y0: float, x1: float, y1: float) -> dict[str, Any]:
    return {"type": "polygon", "kind": "parked", "name": name,
            "points": [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]}


def street(gap_m: float = 2.5, *, kerb_wall: bool = False, neighbour_depth_m: float = 0.95,
           neighbour_length_m: float = 1.9, spacing_m: float = 0.6, n_before: int = 3,
           n_after: int = 2, slot_depth_m: float = 1.0, aisle_m: float = 4.0,
           start_offset_m: float = 0.0, far_side: str = "cars") -> World:
    """A right-hand row along +x with its kerb line at y = 0: ``n_before`` objects, a free
    gap of ``gap_m`` (the slot: ``slot_depth_m`` deep from the kerb), ``n_after`` objects;
    objects are ``neighbour_length_m`` x ``neighbour_depth_m`` boxes ``spacing_m`` apart,
    ``_BACK_M`` off the kerb. The aisle is ``aisle_m`` wide from the slots' front line; the
    robot starts ``start_offset_m`` from the aisle centre towards the far side."""
    x = 3.0
    obstacles: list[dict[str, Any]] = []
    slots: list[dict[str, Any]] = []
    d, ln = neighbour_depth_m, neighbour_length_m

    def car(i: int) -> None:
        nonlocal x
        obstacles.append(_box(f"car{i}", x, _BACK_M, x + ln, _BACK_M + d))
        slots.append({"name": f"right_{len(slots)}", "index": len(slots),
                      "pose": [x + ln / 2, slot_depth_m / 2, 0.0], "length_m": ln + 0.04,
                      "depth_m": slot_depth_m, "occupant": "car"})
        x += ln

    for i in range(n_before):
        car(i)
        x += spacing_m
    x += gap_m - spacing_m
    free_x = x - gap_m / 2
    slots.append({"name": f"right_{len(slots)}", "index": len(slots),
                  "pose": [free_x, slot_depth_m / 2, 0.0], "length_m": gap_m,
                  "depth_m": slot_depth_m, "occupant": "free"})
    for i in range(n_after):
        car(n_before + i)
        x += spacing_m
    end = x + 3.0
    y_far = slot_depth_m + aisle_m
    if kerb_wall:
        obstacles.append({"type": "polygon", "kind": "kerb", "name": "kerb",
                          "points": [[0.0, -0.1], [end, -0.1], [end, 0.0], [0.0, 0.0]]})
    if far_side == "cars":
        xf = 0.5
        k = 0
        while xf + 1.9 < end:
            obstacles.append(_box(f"far{k}", xf, y_far, xf + 1.9, y_far + 0.95))
            xf += 1.9 + 0.7
            k += 1
    else:
        obstacles.append({"type": "polygon", "kind": "wall", "name": "far_wall",
                          "points": [[0.0, y_far], [end, y_far], [end, y_far + 0.2],
                                     [0.0, y_far + 0.2]]})
    y_lane = slot_depth_m + aisle_m / 2 + start_offset_m
    y_mid = slot_depth_m + aisle_m / 2
    data = {
        "name": "street",
        "description": f"street, {gap_m:.2f} m gap, kerb wall {kerb_wall}",
        "bounds": [-1.0, -1.5, end + 1.0, y_far + 2.0],
        "obstacles": obstacles,
        "parking_rows": [{"name": "right", "side": "right", "slots": slots}],
        "start": [0.8, y_lane, 0.0],
        "goals": {"aisle_end": [end - 0.5, y_mid, 0.0]},
    }
    _ = math
    return scene_from_mapping(data, source="<test street>")
