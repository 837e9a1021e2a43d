"""Rates broken down by the factors that generated each trial's scene, and the worst trials.

Each record carries ``factors`` (the scene's ``metadata.factors`` plus the trial's own:
``noise``, the method or controller). A number factor is put in a band (fixed edges per
factor where the family ranges are known, :data:`BANDS`; else four equal bands over the
values seen); a text factor is its own group; a list factor (the neighbour kinds) counts the
trial in the group of each member. Every group reports its trials, success rate and counts of
each outcome class, so a failing factor shows where it fails.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable, Iterable, Mapping, Sequence
from itertools import pairwise
from typing import Any

__all__ = ["BANDS", "band_of", "breakdown", "format_breakdown", "worst_trials"]

#: Band edges (metres, counts) of the number factors whose family ranges are known.
BANDS: dict[str, tuple[float, ...]] = {
    "slot_length_m": (1.45, 1.70, 2.00, 2.30, 2.60),
    "slot_depth_m": (0.80, 0.95, 1.10, 1.30),
    "aisle_width_m": (2.6, 3.2, 3.8, 4.4, 5.0),
    "back_line_distance_m": (1.5, 2.5, 3.0, 3.5, 4.0, 6.5),
    "door_width_m": (0.9, 1.0, 1.1, 1.2),
    "corridor_width_m": (1.8, 2.2, 2.6, 3.0),
    "room_width_m": (4.0, 5.0, 6.0, 7.0, 8.0),
    "start_yaw_deg": (-10.0, -5.0, 0.0, 5.0, 10.0),
    "route_m": (0.0, 15.0, 25.0, 35.0, 50.0),
    "trees": (0.0, 10.0, 20.0, 35.0, 50.0),
}
#: Factors that are bookkeeping, not causes (left out of the breakdown).
_SKIP = ("free_slot_lengths_m", "area_m2")
_AUTO_BANDS = 4


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(float(v))


def band_of(value: float, edges: Sequence[float]) -> str:
    """``"lo-hi"`` of the band holding ``value`` (the last band includes its top; values
    outside the edges get ``"<lo"`` or ``">hi"``)."""
    if value < edges[0]:
        return f"<{edges[0]:.4g}"
    if value > edges[-1]:
        return f">{edges[-1]:.4g}"
    for lo, hi in pairwise(edges):
        if value < hi or hi == edges[-1]:
            return f"{lo:.4g}-{hi:.4g}"
    return f"{edges[-2]:.4g}-{edges[-1]:.4g}"


def _auto_edges(values: Sequence[float]) -> tuple[float, ...] | None:
    lo, hi = min(values), max(values)
    if hi <= lo:
        return None
    step = (hi - lo) / _AUTO_BANDS
    return (*(lo + k * step for k in range(_AUTO_BANDS)), hi)


def _groups(records: Sequence[Mapping[str, Any]], factor: str
            ) -> dict[str, list[Mapping[str, Any]]]:
    values = [r.get("factors", {}).get(factor) for r in records]
    numbers = [float(v) for v in values if _is_number(v)]
    ints = all(isinstance(v, int) and not isinstance(v, bool) for v in values
               if v is not None)
    distinct = {v for v in values if _is_number(v)}
    edges = BANDS.get(factor)
    if edges is None and numbers and not (ints and len(distinct) <= 8):
        edges = _auto_edges(numbers)
    out: dict[str, list[Mapping[str, Any]]] = {}
    for r, v in zip(records, values, strict=True):
        if isinstance(v, list | tuple):
            keys = sorted({str(x) for x in v if x}) or ["none"]
        elif v is None:
            keys = ["none"]
        elif _is_number(v) and edges is not None:
            keys = [band_of(float(v), edges)]
        else:
            keys = [str(v)]
        for k in keys:
            out.setdefault(k, []).append(r)
    return dict(sorted(out.items()))


def breakdown(records: Sequence[Mapping[str, Any]], success: Callable[[Mapping[str, Any]], bool],
              outcome: Callable[[Mapping[str, Any]], str],
              factors: Iterable[str] | None = None) -> dict[str, dict[str, dict[str, Any]]]:
    """Per factor and group: trials, successes, success rate and outcome counts."""
    names = list(factors) if factors is not None else sorted(
        {k for r in records for k in r.get("factors", {})} - set(_SKIP))
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for name in names:
        groups = _groups(records, name)
        out[name] = {g: {"trials": len(rs), "successes": sum(1 for r in rs if success(r)),
                         "success_rate": (sum(1 for r in rs if success(r)) / len(rs)),
                         "outcomes": dict(Counter(outcome(r) for r in rs))}
                     for g, rs in groups.items()}
    return out


def worst_trials(records: Sequence[Mapping[str, Any]], severity: Callable[[Mapping[str, Any]],
                 float], rerun: Callable[[Mapping[str, Any]], str], count: int = 5,
                 keys: Sequence[str] = ()) -> list[dict[str, Any]]:
    """The ``count`` trials of highest ``severity`` (ties: lowest ``min_clearance_m``), each
    with its seed, ``keys`` of its record, its factors and the command that re-runs it."""
    def order(r: Mapping[str, Any]) -> tuple[float, float]:
        c: Any = r.get("min_clearance_m")
        return (-severity(r), float(c) if _is_number(c) else math.inf)

    out = []
    for r in sorted(records, key=order)[:count]:
        row: dict[str, Any] = {"trial_id": r.get("trial_id"), "seed": r.get("seed")}
        row.update({k: r.get(k) for k in keys})
        row["factors"] = r.get("factors", {})
        row["rerun"] = rerun(r)
        out.append(row)
    return out


def format_breakdown(tables: Mapping[str, Mapping[str, Mapping[str, Mapping[str, Any]]]],
                     worst: Sequence[Mapping[str, Any]]) -> list[str]:
    """Text lines: per method or controller and factor, each group's success rate, trials
    and outcome counts; then the worst trials with their re-run commands."""
    lines = []
    for who, table in tables.items():
        lines.append(f"{who}: breakdown by factor (success rate, trials, outcomes):")
        for factor, groups in table.items():
            lines.append(f"  {factor}")
            for g, b in groups.items():
                outs = ", ".join(f"{k} {v}" for k, v in sorted(b["outcomes"].items()))
                lines.append(f"    {g:<14} {b['success_rate']:>5.2f} {b['trials']:>4}  {outs}")
    lines.append("worst trials:")
    for w in worst:
        why = w.get("failure_reason") or ""
        clear: Any = w.get("min_clearance_m")
        ctext = "-" if not _is_number(clear) else f"{float(clear):.3f}"
        lines.append(f"  seed {w['seed']}: {w.get('outcome')} (min clearance {ctext} m"
                     + (f", {why}" if why else "") + ")")
        lines.append(f"    {w['rerun']}")
    return lines
