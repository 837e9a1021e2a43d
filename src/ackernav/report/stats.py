"""The numbers a report shows: rates with Wilson 95 % intervals, class counts per group,
worst trials first."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

from ackernav.report.runs import SUCCESS, classes_of, outcome_of, spec_of

__all__ = ["Z95", "class_counts", "factor_table", "numbers", "rate", "wilson", "worst"]

#: The normal quantile of a two-sided 95 % interval.
Z95 = 1.959963984540054


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial rate (well behaved at 0 and n successes)."""
    if n <= 0:
        return (0.0, 1.0)
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def rate(kind: str, records: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Success rate over ``records`` with its 95 % interval."""
    ok = sum(1 for r in records if outcome_of(kind, r) in SUCCESS[kind])
    lo, hi = wilson(ok, len(records))
    return {"successes": ok, "trials": len(records),
            "rate": ok / len(records) if records else None, "ci95": (lo, hi)}


def class_counts(kind: str, records: Iterable[Mapping[str, Any]]) -> dict[str, int]:
    """Trials per outcome class (every class, zeros included)."""
    counts = dict.fromkeys(classes_of(kind), 0)
    for r in records:
        counts[outcome_of(kind, r)] = counts.get(outcome_of(kind, r), 0) + 1
    return counts


#: Settings shown as factors when they vary between a folder's trials.
_SETTINGS = ("pose_source", "noise", "max_time_s", "profile")


def _factor_values(record: Mapping[str, Any], kind: str) -> dict[str, Any]:
    """The factors a trial varies: the experiment's own labels, and any ``factors`` mapping
    a trial records (generated scene families)."""
    spec = spec_of(record)
    keys = {"parking": ("experiment", "method"), "parking_sweep": ("sweep_length_m",),
            "avoidance": ("route", "config"), "lab": ("config",),
            "localization": ("kind",)}[kind]
    out = {k: record.get(k, spec.get(k)) for k in keys}
    # Settings too: a folder may hold trials of several (each trial id names its own).
    raw = spec.get("stack")
    stack: Mapping[str, Any] = raw if isinstance(raw, Mapping) else {}
    for k in _SETTINGS:
        value = spec.get(k, stack.get(k))
        if value is not None:
            out[k] = value
    for source in (spec.get("factors"), record.get("factors")):
        if isinstance(source, Mapping):
            out.update({str(k): v for k, v in source.items()})
    return {k: v for k, v in out.items() if v is not None}


def factor_table(kind: str, records: Sequence[Mapping[str, Any]]
                 ) -> dict[str, dict[str, dict[str, Any]]]:
    """factor -> value -> rate block, for every factor with more than one value."""
    groups: dict[str, dict[str, list[Mapping[str, Any]]]] = {}
    for r in records:
        for k, v in _factor_values(r, kind).items():
            groups.setdefault(k, {}).setdefault(str(v), []).append(r)
    return {k: {v: rate(kind, rs) for v, rs in sorted(vals.items())}
            for k, vals in groups.items() if len(vals) > 1}


def numbers(records: Iterable[Mapping[str, Any]], *keys: str) -> list[float]:
    """The finite values of ``keys`` over the records."""
    out = []
    for r in records:
        for key in keys:
            v = r.get(key)
            if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
                out.append(float(v))
    return out


def _badness(kind: str) -> Callable[[Mapping[str, Any]], tuple[int, float]]:
    classes = classes_of(kind)
    if kind in ("parking", "parking_sweep"):
        # contact first, then not found, aborted, outside ... correct last; success last.
        order = {c: i for i, c in enumerate(classes)}
        order["error"] = -1
        order["none_found_ok"] = len(classes)
        error_keys: tuple[str, ...] = ("lateral_offset_m", "longitudinal_offset_m")
    else:
        order = {c: -i for i, c in enumerate(classes)}   # failed worst, clean best
        order["failed"] = -len(classes)
        error_keys = ("true_final_error_m",)

    def key(r: Mapping[str, Any]) -> tuple[int, float]:
        err = sum(abs(v) for v in numbers([r], *error_keys))
        return (order.get(outcome_of(kind, r), 0), -err)

    return key


def worst(kind: str, records: Sequence[Mapping[str, Any]], n: int) -> list[Mapping[str, Any]]:
    """The ``n`` worst trials: worst class first, then the largest final error."""
    return sorted(records, key=_badness(kind))[:max(n, 0)]
