"""The ``parallel`` generator: car parks and streets with parallel slots along an aisle.

The aisle runs along +x with its centre line at y = 0. A row stands on the right (y < 0) or
the left (y > 0) of it, or one on each side; ``aisle_width_m`` is the distance between the
rows' front lines (the slot fronts). Along a row: a sequence of places, each a parked
neighbour or a free slot, first and last always a neighbour, so every free slot is bounded at
both ends. With ``separators: present`` a separator stands between every two places (a
marked car park); without, a free slot is exactly the gap between its two neighbours' ends
and two free slots are never adjacent (they would be one gap). A neighbour stands
``kerb_offset_m`` off the back line (clipped so it sticks out of the slot front by at most
``max_protrusion_m``). With ``kerb: wall`` a kerb wall runs behind the row; with ``none``
(a street) only the parked objects are visible. A one-sided aisle has a wall or nothing
(``far_side``) opposite the row.

Free slots are the scene's parking rows (explicit slot lists, every slot free): the truth the
parking evaluator judges against. The robot starts in the aisle before or beside the row,
heading along it within ``start_yaw_deg``; ``aisle_end`` is beyond the last place.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ackernav.geometry.footprint import Footprint
from ackernav.world._gen_common import (
    Reject,
    SceneDraw,
    box_element,
    circle_element,
    footprint_extent,
    rnd,
)
from ackernav.world.family import Family, KeySpec, length_key

__all__ = ["NEIGHBOUR_KINDS", "SCHEMA", "build"]

#: Kinds of parked neighbour; pillars and bins of ``round`` shape are circles.
NEIGHBOUR_KINDS = ("car", "van", "short_box", "motorbike", "bin", "pillar")

#: Sizes of the neighbours' kinds (length along the row, depth from the kerb), shared with
#: the bay car parks.
NEIGHBOUR_SIZE_KEYS: dict[str, KeySpec] = {
    "car_length_m": length_key([1.6, 2.1], hi=10.0),
    "car_depth_m": length_key([0.8, 0.95], hi=5.0),
    "van_length_m": length_key([2.2, 2.6], hi=10.0),
    "van_depth_m": length_key([0.95, 1.1], hi=5.0),
    "short_box_length_m": length_key([1.0, 1.3], hi=10.0),
    "short_box_depth_m": length_key([0.6, 0.9], hi=5.0),
    "motorbike_length_m": length_key([0.9, 1.1], hi=10.0),
    "motorbike_depth_m": length_key([0.3, 0.45], hi=5.0),
    "bin_size_m": length_key([0.5, 0.7], hi=5.0),
    "pillar_diameter_m": length_key([0.4, 0.6], hi=5.0),
}

SCHEMA: dict[str, KeySpec] = {
    "rows": KeySpec("choice", {"right": 1, "left": 1, "both": 1},
                    choices=("right", "left", "both"), doc="sides of the aisle with a row"),
    "target_side": KeySpec("choice", {"right": 1, "left": 1}, choices=("right", "left"),
                           doc="the side to park on when both have a row"),
    "aisle_width_m": KeySpec("float", [2.6, 5.0], lo=1.0, hi=20.0),
    "slot_length_m": length_key([1.45, 2.6], hi=20.0),
    "slot_depth_m": length_key([0.8, 1.3], hi=5.0),
    "free_slots": KeySpec("int", [0, 3], lo=0, hi=50, doc="free slots per row"),
    "neighbours_per_row": KeySpec("int", [2, 6], lo=2, hi=50),
    "neighbours": KeySpec("choice", dict.fromkeys(NEIGHBOUR_KINDS, 1), choices=NEIGHBOUR_KINDS),
    "neighbour_gap_m": KeySpec("float", [0.2, 0.8], lo=0.0, hi=5.0,
                               doc="between two neighbours (or their separator margins)"),
    "kerb_offset_m": KeySpec("float", [0.0, 0.3], lo=0.0, hi=2.0),
    "max_protrusion_m": KeySpec("float", 0.2, lo=0.0, hi=2.0),
    "kerb": KeySpec("choice", {"wall": 1, "none": 1}, choices=("wall", "none")),
    "kerb_thickness_m": length_key([0.1, 0.2], hi=2.0),
    "separators": KeySpec("choice", {"present": 1, "none": 1}, choices=("present", "none")),
    "separator_thickness_m": length_key([0.05, 0.1], hi=1.0),
    "separator_depth_fraction": length_key([0.6, 1.0], hi=1.0),
    "far_side": KeySpec("choice", {"wall": 1, "open": 1}, choices=("wall", "open")),
    "row_shift_m": KeySpec("float", [-1.5, 1.5], lo=-20.0, hi=20.0,
                           doc="where the left row starts along x, from the right row"),
    "start_along_m": KeySpec("float", [-3.0, 1.0], lo=-20.0, hi=50.0,
                             doc="start x from the first row's start"),
    "start_yaw_deg": KeySpec("float", [-10.0, 10.0], lo=-45.0, hi=45.0),
    "start_margin_m": KeySpec("float", 0.35, lo=0.0, hi=5.0,
                              doc="start footprint to the aisle edges, at least"),
    **NEIGHBOUR_SIZE_KEYS,
}

_GOAL_BEYOND_M = 2.5      # aisle_end: this far past the last place (as in public_parking)
_KERB_EXTRA_M = 1.5       # the kerb wall runs this far past each row end
_WALL_M = 0.15            # thickness of the far-side wall
_MARGIN_M = 1.0           # scene bounds beyond everything


def _neighbour(fam: Family, rng: np.random.Generator) -> tuple[str, float, float]:
    """(kind, length along the row, depth) of one neighbour; circles have length = depth."""
    kind = str(fam.draw("neighbours", rng))
    if kind == "pillar":
        d = _d(fam, rng, "pillar_diameter_m")
        return kind, d, d
    if kind == "bin":
        s = _d(fam, rng, "bin_size_m")
        return kind, s, s
    return kind, _d(fam, rng, f"{kind}_length_m"), _d(fam, rng, f"{kind}_depth_m")


def _d(fam: Family, rng: np.random.Generator, key: str) -> float:
    """A number draw rounded to 0.1 mm: edges built as sums of such draws stay exact."""
    return rnd(float(fam.draw(key, rng)))


def _sequence(n_neigh: int, n_free: int, adjacent_ok: bool, rng: np.random.Generator
              ) -> list[bool]:
    """Places along a row, True = free slot; neighbours at both ends."""
    if adjacent_ok:
        inner = [True] * n_free + [False] * (n_neigh - 2)
        order = rng.permutation(len(inner))
        return [False, *[inner[i] for i in order], False]
    n_free = min(n_free, n_neigh - 1)
    gaps = set(int(g) for g in rng.choice(n_neigh - 1, size=n_free, replace=False))
    out: list[bool] = []
    for k in range(n_neigh):
        out.append(False)
        if k in gaps:
            out.append(True)
    return out


def _row(fam: Family, rng: np.random.Generator, side: str, x0: float, aisle: float,
         depth: float, kerb: bool, separators: bool) -> dict[str, Any]:
    """One row's elements, free slots and facts."""
    sign = -1.0 if side == "right" else 1.0
    front = sign * aisle / 2.0                   # y of the slot fronts
    back = front + sign * depth                  # y of the back (kerb) line
    n_neigh = int(fam.draw("neighbours_per_row", rng))
    n_free = int(fam.draw("free_slots", rng))
    places = _sequence(n_neigh, n_free, separators, rng)
    t_sep = _d(fam, rng, "separator_thickness_m") if separators else 0.0
    s_len = rnd(depth * _d(fam, rng, "separator_depth_fraction")) if separators else 0.0
    max_prot = _d(fam, rng, "max_protrusion_m")
    obstacles: list[dict[str, Any]] = []
    slots: list[dict[str, Any]] = []
    kinds: list[str] = []
    slot_neighbours: list[tuple[str, str]] = []
    protrusion = 0.0
    x = x0

    def separator(k: int, xs: float) -> None:
        y0, y1 = sorted((back, back - sign * s_len))
        obstacles.append(box_element(f"{side}_separator{k}", "separator", xs, y0, xs + t_sep,
                                     y1))

    if separators:
        separator(0, x)
        x += t_sep
    prev_free = False
    for k, free in enumerate(places):
        if free:
            length = _d(fam, rng, "slot_length_m")
            i = len(slots)
            slots.append({"name": f"{side}_{i}", "index": i,
                          "pose": [x + length / 2.0, back - sign * depth / 2.0,
                                   0.0 if side == "right" else math.pi],
                          "length_m": length, "depth_m": depth,
                          "occupant": "free"})
            slot_neighbours.append((kinds[-1], ""))
            x += length
        else:
            kind, length, obj_depth = _neighbour(fam, rng)
            obj_depth = min(obj_depth, depth + max_prot)
            gap = _d(fam, rng, "neighbour_gap_m")
            if separators:
                lead = rnd(gap * float(rng.uniform(0.2, 0.8)))
                place = length + gap
            else:
                lead = gap if (k > 0 and not prev_free) else 0.0
                place = lead + length
            room = max(0.0, depth + max_prot - obj_depth)
            off = min(_d(fam, rng, "kerb_offset_m"), room)
            protrusion = max(protrusion, off + obj_depth - depth)
            ya, yb = back - sign * off, back - sign * (off + obj_depth)
            xa = x + lead
            name = f"{side}_{k}_{kind}"
            if kind == "pillar":
                obstacles.append(circle_element(name, "parked", xa + length / 2.0,
                                                (ya + yb) / 2.0, length / 2.0))
            else:
                y0, y1 = sorted((ya, yb))
                obstacles.append(box_element(name, "parked", xa, y0, xa + length, y1))
            kinds.append(kind)
            slot_neighbours = [(a, b or kind) for a, b in slot_neighbours]
            x += place
        prev_free = free
        if separators:
            separator(k + 1, x)
            x += t_sep
    x_end = x
    kerb_t = _d(fam, rng, "kerb_thickness_m") if kerb else 0.0
    if kerb:
        y0, y1 = sorted((back, back + sign * kerb_t))
        obstacles.append(box_element(f"{side}_kerb", "kerb", x0 - _KERB_EXTRA_M, y0,
                                     x_end + _KERB_EXTRA_M, y1))
    return {"obstacles": obstacles, "row": {"name": side, "side": side, "slots": slots},
            "x0": x0, "x1": x_end, "outer": back + sign * kerb_t, "protrusion": protrusion,
            "kinds": kinds, "slots": slots, "slot_neighbours": slot_neighbours, "back": back}


def build(fam: Family, rng: np.random.Generator, footprint: Footprint) -> SceneDraw:
    """Draw one car park or street."""
    rows_kind = str(fam.draw("rows", rng))
    sides = ("right", "left") if rows_kind == "both" else (rows_kind,)
    target = str(fam.draw("target_side", rng)) if rows_kind == "both" else rows_kind
    aisle = _d(fam, rng, "aisle_width_m")
    depth = _d(fam, rng, "slot_depth_m")
    kerb = fam.draw("kerb", rng) == "wall"
    separators = fam.draw("separators", rng) == "present"
    shift = _d(fam, rng, "row_shift_m")
    rows = {s: _row(fam, rng, s, 0.0 if s == "right" or len(sides) == 1 else shift, aisle,
                    depth, kerb, separators) for s in sides}
    obstacles = [ob for r in rows.values() for ob in r["obstacles"]]
    x_first = min(r["x0"] for r in rows.values())
    x_last = max(r["x1"] for r in rows.values())
    far = str(fam.draw("far_side", rng)) if len(sides) == 1 else "none"
    # The start: anywhere across the aisle that keeps the margin from both edges (and from
    # whatever sticks out of the rows), heading along it.
    yaw = math.radians(_d(fam, rng, "start_yaw_deg"))
    sx = x_first + _d(fam, rng, "start_along_m")
    fx0, _fx1, fy0, fy1 = footprint_extent(footprint, yaw)
    margin = _d(fam, rng, "start_margin_m")
    low = -aisle / 2.0 + rows["right"]["protrusion"] if "right" in rows else -aisle / 2.0
    high = aisle / 2.0 - rows["left"]["protrusion"] if "left" in rows else aisle / 2.0
    y_lo, y_hi = low + margin - fy0, high - margin - fy1
    if y_lo > y_hi:
        raise Reject("aisle_width_m", f"a {aisle:.2f} m aisle leaves no room for the start "
                                      f"pose with {margin:.2f} m margins")
    sy = float(rng.uniform(y_lo, y_hi))
    gx = x_last + _GOAL_BEYOND_M
    xs = [sx + fx0, x_first - _KERB_EXTRA_M, gx - footprint.rear_m]
    xe = [gx + footprint.front_m, x_last + _KERB_EXTRA_M]
    ys = [r["outer"] for r in rows.values()] + [-aisle / 2.0 - _WALL_M, aisle / 2.0 + _WALL_M]
    bounds = [rnd(min(xs) - _MARGIN_M), rnd(min(ys) - _MARGIN_M), rnd(max(xe) + _MARGIN_M),
              rnd(max(ys) + _MARGIN_M)]
    if far == "wall":   # the far side of a one-sided aisle, over the scene's whole length
        y = aisle / 2.0 if sides[0] == "right" else -aisle / 2.0 - _WALL_M
        obstacles.append(box_element("far_wall", "wall", bounds[0], y, bounds[2], y + _WALL_M))
    start = [rnd(sx), rnd(sy), rnd(yaw)]
    goal = [rnd(gx), 0.0, 0.0]
    tgt = rows[target]
    first = next((s for s in tgt["slots"] if s["pose"][0] + s["length_m"] / 2 > sx), None)
    i_first = tgt["slots"].index(first) if first is not None else None
    mapping: dict[str, Any] = {
        "bounds": bounds,
        "obstacles": obstacles,
        "parking_rows": [r["row"] for r in rows.values()],
        "start": start,
        "goals": {"aisle_end": goal},
        "routes": {"aisle": {"start": start, "goal": goal,
                             "description": "drive down the aisle past the rows"}},
    }
    factors = {
        "rows": rows_kind, "target_side": target, "aisle_width_m": rnd(aisle),
        "slot_depth_m": rnd(depth), "kerb": "wall" if kerb else "none",
        "separators": "present" if separators else "none",
        "far_side": far,
        "free_slots": len(tgt["slots"]),
        "slot_length_m": None if first is None else first["length_m"],
        "slot_neighbours": [] if i_first is None else list(tgt["slot_neighbours"][i_first]),
        "neighbour_kinds": sorted(set(tgt["kinds"])),
        "free_slot_lengths_m": {s: [sl["length_m"] for sl in r["slots"]]
                                for s, r in rows.items()},
        "start_yaw_deg": round(math.degrees(yaw), 2),
        # How far across the start is from the target row's back line (the kerb, if any).
        "back_line_distance_m": rnd(abs(tgt["back"] - sy)),
    }
    return SceneDraw(mapping, factors)
