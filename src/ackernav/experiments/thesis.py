"""The thesis's published results as data (the thesis's tables 1-16).

Avoidance: per route, the outcome of each of the 10 runs (tables 1-4) in our outcome classes.
Parking: per experiment, the class of each run (tables 5-10 virtual, 12-15 real) in the
parking classes of docs/outcomes.md (``contact_<side>`` keeps the wall that was touched).
"""

from __future__ import annotations

from collections import Counter
from typing import Any

__all__ = [
    "AVOIDANCE_CLASSES",
    "AVOIDANCE_ROUTES",
    "AVOIDANCE_RUNS",
    "AVOIDANCE_TOTALS",
    "PARKING_CLASSES",
    "PARKING_REAL",
    "PARKING_VIRTUAL",
    "avoidance_row",
    "avoidance_thesis",
    "parking_counts",
]

#: Navigation classes (docs/outcomes.md). The thesis's tables do not tell a stop from a
#: recovery: its "after a stop or recovery" runs are counted as ``reached_after_recovery``.
AVOIDANCE_CLASSES = ("reached_clean", "reached_after_stop", "reached_after_recovery", "blocked",
                     "failed")

#: route -> built-in scene (thesis section 4.7: scene 1, 1, 2, 3).
AVOIDANCE_ROUTES: dict[str, str] = {
    "route1": "campus_buildings",
    "route2": "campus_buildings",
    "route3": "tourism_car_park",
    "route4": "justice_park",
}

_C, _R, _F = "reached_clean", "reached_after_recovery", "failed"

#: route -> the class of runs 1-10 (tables 1-4, Nav2 SmacHybrid + RPP, inflation 0.5 m).
AVOIDANCE_RUNS: dict[str, tuple[str, ...]] = {
    "route1": (_R, _R, _R, _F, _F, _C, _C, _C, _C, _C),
    "route2": (_C, _R, _R, _C, _C, _C, _R, _C, _R, _R),
    "route3": (_C, _C, _F, _F, _F, _C, _C, _C, _C, _C),
    "route4": (_C, _C, _C, _C, _C, _F, _C, _C, _C, _C),
}

#: The text's totals (its 35/40 counts route 1 as 9 reached; table 1 lists 8).
AVOIDANCE_TOTALS: dict[str, Any] = {
    "reached": 35, "trials": 40, "reached_rate": 0.875, "recovery_used": 13,
    "recovery_helped": 8, "recovery_helped_rate": 0.6154,
    "note": "thesis text; table 1 itself lists 8 reached on route 1 (per-route rows follow "
            "the tables)",
}


def avoidance_row(route: str) -> dict[str, Any]:
    """The thesis's row for ``route``: counts per class out of ``trials`` (10)."""
    runs = AVOIDANCE_RUNS[route]
    counts = Counter(runs)
    row: dict[str, Any] = {k: counts.get(k, 0) for k in AVOIDANCE_CLASSES}
    row["trials"] = len(runs)
    row["reached_rate"] = (row[_C] + row[_R]) / len(runs)
    row["recovery_rate"] = row[_R] / len(runs)
    return row


def avoidance_thesis() -> dict[str, Any]:
    """Per-route rows, their sum over the tables, and the text's totals."""
    routes = {r: avoidance_row(r) for r in AVOIDANCE_RUNS}
    table = {k: sum(row[k] for row in routes.values()) for k in (*AVOIDANCE_CLASSES, "trials")}
    table["reached_rate"] = (table[_C] + table[_R]) / table["trials"]
    return {"routes": routes, "tables_total": table, "text_total": dict(AVOIDANCE_TOTALS),
            "setup": "Nav2 SmacPlannerHybrid + Regulated Pure Pursuit (0.6 m/s, 0.6 m "
                     "lookahead), inflation 0.5 m, CoppeliaSim"}


PARKING_CLASSES = ("not_detected", "contact", "partly_outside", "very_close",
                   "slightly_deviated", "correct")

# The thesis's walls: "pared lateral" runs along the robot's side as it parks, the slot's deep
# side (our kerb, ``back``); "pared trasera del puesto" is hit "en el momento del retroceso"
# when a detected slot is too short, the slot's rear end (our ``side``).
_ND, _LAT, _CF, _TRAS = "not_detected", "contact_back", "contact_front", "contact_side"
_PO, _VC, _SD, _OK = "partly_outside", "very_close", "slightly_deviated", "correct"

#: Virtual car park (tables 5-10): experiment -> (scene, side, classes of runs 1-10).
PARKING_VIRTUAL: dict[str, dict[str, Any]] = {
    "empty_left": {"scene": "public_parking", "side": "left",
                   "runs": (_LAT, _LAT, _CF, _SD, _OK, _PO, _OK, _OK, _PO, _PO)},
    "empty_right": {"scene": "public_parking", "side": "right",
                    "runs": (_PO, _PO, _SD, _ND, _TRAS, _TRAS, _OK, _LAT, _OK, _OK)},
    "first_occupied_left": {"scene": "public_parking_first_occupied", "side": "left",
                            "runs": (_LAT, _PO, _LAT, _OK, _PO, _SD, _OK, _PO, _OK, _SD)},
    "first_occupied_right": {"scene": "public_parking_first_occupied", "side": "right",
                             "runs": (_LAT, _LAT, _LAT, _OK, _PO, _LAT, _PO, _SD, _OK, _SD)},
    "random1": {"scene": "public_parking_random1", "side": "left",
                "runs": (_OK, _SD, _SD, _LAT, _LAT, _OK, _OK, _LAT, _LAT, _SD)},
    "random2": {"scene": "public_parking_random2", "side": "right",
                "runs": (_PO, _PO, _SD, _LAT, _SD, _OK, _PO, _SD, _PO, _SD)},
}

#: Real ETSI corridor (tables 12-15): experiment -> (scene, side, classes of its runs).
PARKING_REAL: dict[str, dict[str, Any]] = {
    "right": {"scene": "etsi_corridor", "side": "right",
              "runs": (_LAT, _OK, _OK, _OK, _ND, _LAT, _SD, _SD, _ND, _PO, _VC, _OK, _OK)},
    "right_object": {"scene": "etsi_corridor_object", "side": "right",
                     "runs": (_PO, _ND, _SD, _SD, _OK, _OK, _SD, _SD, _OK, _SD)},
    "left": {"scene": "etsi_corridor", "side": "left",
             "runs": (_SD, _ND, _LAT, _SD, _SD, _OK, _SD, _OK, _VC, _SD)},
    "left_object": {"scene": "etsi_corridor_object", "side": "left",
                    "runs": (_LAT, _SD, _LAT, _OK, _OK, _PO)},
}


def parking_counts(experiments: dict[str, dict[str, Any]] | None = None,
                   names: tuple[str, ...] | None = None) -> dict[str, Any]:
    """Counts per parking class (``contact`` sums every side) over the chosen experiments.

    ``experiments`` defaults to the virtual ones; ``completed`` is classes 3-6.
    """
    table = PARKING_VIRTUAL if experiments is None else experiments
    runs = [c for n, e in table.items() if names is None or n in names for c in e["runs"]]
    counts = Counter("contact" if c.startswith("contact") else c for c in runs)
    out: dict[str, Any] = {k: counts.get(k, 0) for k in PARKING_CLASSES}
    out["contact_side"] = Counter(runs).get(_TRAS, 0)
    out["contact_front"] = Counter(runs).get(_CF, 0)
    out["contact_back"] = Counter(runs).get(_LAT, 0)
    out["trials"] = len(runs)
    completed = sum(out[k] for k in PARKING_CLASSES[2:])
    out["completed"] = completed
    out["completed_rate"] = completed / len(runs) if runs else None
    out["correct_rate"] = out["correct"] / len(runs) if runs else None
    return out
