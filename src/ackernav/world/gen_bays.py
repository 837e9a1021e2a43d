"""The ``bays`` generator: car parks of perpendicular (90 deg) or angled (60, 45 deg) bays.

The aisle runs along +x, centred on y = 0, ``aisle_width_m`` between the rows' front lines
(the bays' mouths). A row is ``bays_per_row`` bays side by side, each ``bay_width_m`` across
and ``bay_depth_m`` along its axis; an angled bay's axis makes ``layout``'s angle with the
aisle, leaning so that a car driving along +x turns in by less than 90 deg. ``free_bays`` of
them are empty; the others hold a neighbour (a car, van, short box, motorbike, bin or pillar,
sizes as in the parallel generator) standing ``kerb_offset_m`` off the bay's back, aligned
with its axis. ``kerb: wall`` puts a wall behind the row's deepest corners.

The free bays are the scene's parking rows (explicit slot lists): a bay is a ``Slot`` whose
frame has x across the bay and +y from its back towards the aisle (``length_m`` the width,
``depth_m`` the depth), as docs/outcomes.md measures bays. ``metadata.factors.layout`` says
that the slots are bays.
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
    polygon_element,
    rnd,
)
from ackernav.world.family import Family, KeySpec, length_key
from ackernav.world.gen_parallel import NEIGHBOUR_KINDS, NEIGHBOUR_SIZE_KEYS

__all__ = ["LAYOUTS", "SCHEMA", "build"]

#: Bay layouts and their angle to the aisle (degrees).
LAYOUTS: dict[str, float] = {"perpendicular": 90.0, "angled_60": 60.0, "angled_45": 45.0}

SCHEMA: dict[str, KeySpec] = {
    "layout": KeySpec("choice", dict.fromkeys(LAYOUTS, 1), choices=tuple(LAYOUTS)),
    "rows": KeySpec("choice", {"right": 1, "left": 1, "both": 1},
                    choices=("right", "left", "both")),
    "target_side": KeySpec("choice", {"right": 1, "left": 1}, choices=("right", "left")),
    "aisle_width_m": KeySpec("float", [2.6, 5.0], lo=1.0, hi=20.0),
    "bay_width_m": length_key([1.0, 1.3], hi=10.0),
    "bay_depth_m": length_key([1.8, 2.6], hi=10.0),
    "bays_per_row": KeySpec("int", [4, 10], lo=1, hi=100),
    "free_bays": KeySpec("int", [0, 3], lo=0, hi=100),
    "neighbours": KeySpec("choice", dict.fromkeys(NEIGHBOUR_KINDS, 1), choices=NEIGHBOUR_KINDS),
    "kerb_offset_m": KeySpec("float", [0.0, 0.3], lo=0.0, hi=2.0),
    "side_margin_m": KeySpec("float", [0.05, 0.2], lo=0.0, hi=2.0,
                             doc="a neighbour keeps this much from each side of its bay"),
    "max_protrusion_m": KeySpec("float", 0.2, lo=0.0, hi=2.0),
    "kerb": KeySpec("choice", {"wall": 1, "none": 1}, choices=("wall", "none")),
    "kerb_thickness_m": length_key([0.1, 0.2], hi=2.0),
    "row_shift_m": KeySpec("float", [-1.5, 1.5], lo=-20.0, hi=20.0),
    "start_along_m": KeySpec("float", [-3.0, 1.0], lo=-20.0, hi=50.0),
    "start_yaw_deg": KeySpec("float", [-10.0, 10.0], lo=-45.0, hi=45.0),
    "start_margin_m": KeySpec("float", 0.35, lo=0.0, hi=5.0),
    **NEIGHBOUR_SIZE_KEYS,
}
_GOAL_BEYOND_M = 2.5
_MARGIN_M = 1.0


def _d(fam: Family, rng: np.random.Generator, key: str) -> float:
    return rnd(float(fam.draw(key, rng)))


def _row(fam: Family, rng: np.random.Generator, side: str, x0: float, aisle: float,
         angle: float, width: float, depth: float, kerb: bool) -> dict[str, Any]:
    sign = -1.0 if side == "right" else 1.0
    front = sign * aisle / 2.0
    # The bay's back-to-front direction, and across it (the slot frame's +y and +x).
    phi = math.pi - angle if side == "right" else math.pi + angle
    uy = np.array([math.cos(phi), math.sin(phi)])
    ux = np.array([math.cos(phi - math.pi / 2), math.sin(phi - math.pi / 2)])
    pitch = width / math.sin(angle)
    # A bay's corners about its centre; the row stands so that the frontmost corner of each
    # bay touches the front line.
    corners = np.array([sx * ux * width / 2.0 + sy * uy * depth / 2.0
                        for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
    ahead = float(corners[:, 1].max() if side == "right" else -corners[:, 1].min())
    reach = ahead + float(-corners[:, 1].min() if side == "right" else corners[:, 1].max())
    n = int(fam.draw("bays_per_row", rng))
    n_free = min(int(fam.draw("free_bays", rng)), n)
    free = set(int(i) for i in rng.choice(n, size=n_free, replace=False))
    max_prot = _d(fam, rng, "max_protrusion_m")
    obstacles: list[dict[str, Any]] = []
    slots: list[dict[str, Any]] = []
    kinds: list[str] = []
    protrusion = 0.0
    for k in range(n):
        centre = np.array([x0 + (k + 0.5) * pitch, front + sign * ahead])
        mouth = centre + uy * depth / 2.0
        if k in free:
            i = len(slots)
            slots.append({"name": f"{side}_{i}", "index": i,
                          "pose": [float(centre[0]), float(centre[1]), phi - math.pi / 2],
                          "length_m": width, "depth_m": depth, "occupant": "free"})
            continue
        kind = str(fam.draw("neighbours", rng))
        margin = _d(fam, rng, "side_margin_m")
        if kind in ("pillar", "bin"):
            size = _d(fam, rng, "pillar_diameter_m" if kind == "pillar" else "bin_size_m")
            length, across = size, size
        else:
            length, across = _d(fam, rng, f"{kind}_length_m"), _d(fam, rng, f"{kind}_depth_m")
        across = min(across, width - 2.0 * margin)
        length = min(length, depth + max_prot)
        off = min(_d(fam, rng, "kerb_offset_m"), max(0.0, depth + max_prot - length))
        protrusion = max(protrusion, (off + length - depth) * math.sin(angle))
        c = mouth - uy * depth + uy * (off + length / 2.0)      # along the bay's axis
        name = f"{side}_{k}_{kind}"
        kinds.append(kind)
        if kind == "pillar":
            obstacles.append(circle_element(name, "parked", c[0], c[1], min(length, across) / 2))
            continue
        pts = [(c + sx * ux * across / 2.0 + sy * uy * length / 2.0).tolist()
               for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
        obstacles.append(polygon_element(name, "parked", pts))
    # An angled bay's corners reach beyond the row's first and last centres.
    kx0 = x0 + 0.5 * pitch + float(corners[:, 0].min()) - 0.5
    kx1 = x0 + (n - 0.5) * pitch + float(corners[:, 0].max()) + 0.5
    back = front + sign * reach
    kerb_t = _d(fam, rng, "kerb_thickness_m") if kerb else 0.0
    if kerb:
        y0, y1 = sorted((back, back + sign * kerb_t))
        obstacles.append(box_element(f"{side}_kerb", "kerb", kx0, y0, kx1, y1))
    return {"obstacles": obstacles, "row": {"name": side, "side": side, "slots": slots},
            "x0": kx0, "x1": kx1, "outer": back + sign * kerb_t, "protrusion": protrusion,
            "kinds": kinds, "slots": slots}


def build(fam: Family, rng: np.random.Generator, footprint: Footprint) -> SceneDraw:
    """Draw one bay car park."""
    layout = str(fam.draw("layout", rng))
    angle = math.radians(LAYOUTS[layout])
    rows_kind = str(fam.draw("rows", rng))
    sides = ("right", "left") if rows_kind == "both" else (rows_kind,)
    target = str(fam.draw("target_side", rng)) if rows_kind == "both" else rows_kind
    aisle = _d(fam, rng, "aisle_width_m")
    width = _d(fam, rng, "bay_width_m")
    depth = _d(fam, rng, "bay_depth_m")
    kerb = fam.draw("kerb", rng) == "wall"
    shift = _d(fam, rng, "row_shift_m")
    rows = {s: _row(fam, rng, s, 0.0 if s == "right" or len(sides) == 1 else shift, aisle,
                    angle, width, depth, kerb) for s in sides}
    obstacles = [ob for r in rows.values() for ob in r["obstacles"]]
    x_first = min(r["x0"] for r in rows.values())
    x_last = max(r["x1"] for r in rows.values())
    yaw = math.radians(_d(fam, rng, "start_yaw_deg"))
    sx = x_first + _d(fam, rng, "start_along_m")
    fx0, _, fy0, fy1 = footprint_extent(footprint, yaw)
    margin = _d(fam, rng, "start_margin_m")
    low = -aisle / 2.0 + (rows["right"]["protrusion"] if "right" in rows else 0.0)
    high = aisle / 2.0 - (rows["left"]["protrusion"] if "left" in rows else 0.0)
    y_lo, y_hi = low + margin - fy0, high - margin - fy1
    if y_lo > y_hi:
        raise Reject("aisle_width_m", f"a {aisle:.2f} m aisle leaves no room for the start "
                                      f"pose with {margin:.2f} m margins")
    sy = float(rng.uniform(y_lo, y_hi))
    gx = x_last + _GOAL_BEYOND_M
    ys = [r["outer"] for r in rows.values()] + [-aisle / 2.0, aisle / 2.0]
    bounds = [rnd(min(sx + fx0, x_first) - _MARGIN_M), rnd(min(ys) - _MARGIN_M),
              rnd(gx + footprint.front_m + _MARGIN_M), rnd(max(ys) + _MARGIN_M)]
    start = [rnd(sx), rnd(sy), rnd(yaw)]
    goal = [rnd(gx), 0.0, 0.0]
    tgt = rows[target]
    mapping: dict[str, Any] = {
        "bounds": bounds, "obstacles": obstacles,
        "parking_rows": [r["row"] for r in rows.values()], "start": start,
        "goals": {"aisle_end": goal},
        "routes": {"aisle": {"start": start, "goal": goal,
                             "description": "drive down the aisle past the bays"}},
    }
    factors = {"layout": layout, "bay_angle_deg": LAYOUTS[layout], "rows": rows_kind,
               "target_side": target, "aisle_width_m": rnd(aisle), "bay_width_m": width,
               "bay_depth_m": depth, "kerb": "wall" if kerb else "none",
               "free_slots": len(tgt["slots"]),
               "neighbour_kinds": sorted(set(tgt["kinds"])),
               "start_yaw_deg": round(math.degrees(yaw), 2)}
    return SceneDraw(mapping, factors)
