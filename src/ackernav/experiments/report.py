"""Aggregate navigation trial records into per-controller blocks and print them beside the
thesis's rows (docs/outcomes.md)."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Mapping
from typing import Any

from ackernav.experiments.thesis import AVOIDANCE_CLASSES

__all__ = ["aggregate", "format_avoidance", "format_block", "outcome_of"]


def outcome_of(record: Mapping[str, Any]) -> str:
    """A record's outcome class; a trial that raised counts as ``failed``."""
    out = record.get("outcome")
    return str(out) if out in AVOIDANCE_CLASSES else "failed"


def _mean(values: Iterable[Any]) -> float | None:
    vals = [float(v) for v in values if v is not None and math.isfinite(float(v))]
    return sum(vals) / len(vals) if vals else None


def _min(values: Iterable[Any]) -> float | None:
    vals = [float(v) for v in values if v is not None and math.isfinite(float(v))]
    return min(vals) if vals else None


def _max(values: Iterable[Any]) -> float | None:
    vals = [float(v) for v in values if v is not None and math.isfinite(float(v))]
    return max(vals) if vals else None


def aggregate(records: list[Mapping[str, Any]]) -> dict[str, Any]:
    """One block: rates, counts per outcome class and means over the trials.

    Means of ``cross_track_rms_m``, ``steer_reversals_per_10m`` and ``path_length_m`` are over
    every trial that has them; ``mean_time_to_goal_s`` over reached trials; ``min_clearance_m``
    is the smallest over trials (``mean_min_clearance_m`` its mean).
    """
    n = len(records)
    classes = Counter(outcome_of(r) for r in records)
    ok = [r for r in records if "error" not in r]
    reached = [r for r in ok if r.get("reached")]
    reasons = Counter(str(r.get("failure_reason") or r.get("error") or "")
                      for r in records if outcome_of(r) == "failed")
    # A trial succeeds when it reaches the goal, or, where the evaluator finds no way left,
    # when it stops with no contact and reports the route blocked.
    good = [r for r in ok if r.get("reached") or r.get("outcome") == "blocked"]
    with_way = [r for r in ok if r.get("way_exists", True) is not False]
    block: dict[str, Any] = {
        "trials": n,
        "reached_rate": len(reached) / n if n else None,
        "success_rate": len(good) / n if n else None,
        "reached_rate_where_a_way_exists": (sum(1 for r in with_way if r.get("reached"))
                                            / len(with_way) if with_way else None),
        "pedestrian_contacts": sum(1 for r in ok for c in (r.get("contacts") or [])
                                   if c.get("kind") == "agent"),
        "collision_count": sum(int(r.get("collision_count") or 0) for r in ok),
        "recovery_rate": (sum(1 for r in ok if (r.get("recovery_count") or 0) > 0) / n
                          if n else None),
        "recovery_count": sum(int(r.get("recovery_count") or 0) for r in ok),
        # Against the path, of the pose the controller follows (its estimate) and of the truth.
        "cross_track_rms_m": _mean(r.get("cross_track_rms_m") for r in ok),
        "cross_track_rms_true_m": _mean(r.get("cross_track_rms_true_m") for r in ok),
        "true_final_error_m": _mean(r.get("true_final_error_m") for r in ok),
        "max_true_final_error_m": _max(r.get("true_final_error_m") for r in ok),
        "min_agent_distance_m": _min(r.get("min_agent_distance_m") for r in ok),
        "steer_reversals_per_10m": _mean(r.get("steer_reversals_per_10m") for r in ok),
        "mean_time_to_goal_s": _mean(r.get("time_to_goal_s") for r in reached),
        "mean_path_length_m": _mean(r.get("path_length_m") for r in ok),
        "min_clearance_m": _min(r.get("min_clearance_m") for r in ok),
        "mean_min_clearance_m": _mean(r.get("min_clearance_m") for r in ok),
        "longest_monitor_stop_s": _max(r.get("longest_monitor_stop_s") for r in ok),
        "mean_realtime_factor": _mean(r.get("realtime_factor") for r in ok),
        "errors": n - len(ok),
        "failure_reasons": dict(reasons),
    }
    for k in AVOIDANCE_CLASSES:
        block[k] = classes.get(k, 0)
    return block


def _f(value: Any, fmt: str) -> str:
    width = int(fmt.split(".", maxsplit=1)[0] or 0)
    return "-".rjust(width) if value is None else format(value, fmt)


def format_block(name: str, b: Mapping[str, Any]) -> str:
    """One table line: classes, collisions and the quality metrics of a block."""
    return (f"  {name:<11} {b['reached_clean']:>5} {b['reached_after_stop']:>5} "
            f"{b['reached_after_recovery']:>9} {b.get('blocked', 0):>7} "
            f"{b['failed']:>6} /{b['trials']:<3} {b['collision_count']:>4} "
            f"{_f(b['mean_time_to_goal_s'], '7.1f')} {_f(b['mean_path_length_m'], '7.1f')} "
            f"{_f(b['cross_track_rms_true_m'], '7.3f')} "
            f"{_f(b['steer_reversals_per_10m'], '7.2f')} {_f(b['min_clearance_m'], '7.2f')}")


_HEADER = ("  controller  clean  stop recovered blocked failed /n   coll  time_s  path_m "
           "xte_true rev/10m clear_m")


def _seeds(summary: Mapping[str, Any]) -> str:
    from ackernav.experiments.seeds import seeds_text

    return f" ({seeds_text(summary['seeds'])})" if summary.get("seeds") else ""


def format_avoidance(summary: Mapping[str, Any]) -> str:
    """The human report: one table per route (ours and the thesis's row), then totals."""
    lines = [f"avoidance: pose source {summary['pose_source']}, noise {summary['noise']}, "
             f"{summary['trials']} trial(s) per route and controller"
             f"{_seeds(summary)}"]
    thesis = summary["thesis"]["routes"]
    for route, blocks in summary["routes"].items():
        scene = summary["inputs"]["scenes"].get(route.split("/", 1)[0], "?")
        lines.append(f"{route} ({scene})")
        lines.append(_HEADER)
        for name, b in blocks.items():
            if name != "thesis":
                lines.append(format_block(name, b))
        t = thesis.get(route.split("/", 1)[0])
        if t is not None:
            lines.append(f"  {'thesis':<11} {t['reached_clean']:>5} {'':>5} "
                         f"{t['reached_after_recovery']:>9} {'':>7} {t['failed']:>6} "
                         f"/{t['trials']:<3}"
                         "    (Nav2 SmacHybrid + RPP, inflation 0.5 m; stop or recovery)")
    lines.append("all routes")
    lines.append(_HEADER)
    for name, b in summary["controllers"].items():
        lines.append(format_block(name, b))
    tt = summary["thesis"]["tables_total"]
    lines.append(f"  {'thesis':<11} {tt['reached_clean']:>5} {'':>5} "
                 f"{tt['reached_after_recovery']:>9} {'':>7} "
                 f"{tt['failed']:>6} /{tt['trials']:<3}    (text: "
                 f"{summary['thesis']['text_total']['reached']}/40 reached)")
    return "\n".join(lines)
