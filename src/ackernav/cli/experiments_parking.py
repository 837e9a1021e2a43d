"""``ackernav experiments parking``: the thesis's six virtual and four corridor parking
experiments per method beside its tables, or (``--sweep``) the slot-length sweep."""

from __future__ import annotations

import argparse
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ackernav.cli._backend import add_backend_arguments, on_backend
from ackernav.cli._common import Commands, emit, positive_float
from ackernav.cli.experiments_seeds import add_seed_arguments

__all__ = ["format_parking", "format_sweep", "register"]

_COLS = ("not_detected", "contact", "partly_outside", "very_close", "slightly_deviated",
         "correct")


def register(commands: Commands) -> None:
    """Add ``experiments parking``."""
    from ackernav.experiments.parking import DEFAULT_TRIALS

    p = commands.command("parking", "the thesis's parking experiments (public_parking x 6, "
                         "ETSI corridor x 4) per method beside its tables; --sweep: slot "
                         "lengths 2.125 -> 1.30 m", group="experiments")
    add_seed_arguments(p, DEFAULT_TRIALS, "per experiment and method, or per sweep length")
    p.add_argument("--method", default=None, help="planned | scripted | both (default both; "
                   "planned with --family; the sweep is always planned)")
    p.add_argument("--family", default=None,
                   help="park on generated scenes: trial s runs on scene s of this family (a "
                        "built-in parallel family or a family file); --noise may list "
                        "profiles (default,harsh); the summary breaks the rates down by "
                        "each generating factor")
    p.add_argument("--pose-source", default="amcl",
                   help="ground_truth | odometry | amcl (default amcl)")
    p.add_argument("--noise", default="default", help="default | none | harsh")
    p.add_argument("--sweep", action="store_true",
                   help="park (planned, known slot) in slots 2.125 m and 2.10 -> 1.30 m long, "
                        "1.0 m deep; report min_slot_length_95_m")
    p.add_argument("--experiments", default="",
                   help="comma-separated subset (empty_left, ..., corridor_left_object)")
    p.add_argument("--max-time-s", type=positive_float, default=None,
                   help="cap each trial's simulated time (default 180 s)")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("-o", "--output", default=None,
                   help="run folder, results.jsonl resumes (default runs/parking, "
                        "runs/parking_sweep with --sweep)")
    p.add_argument("--json", action="store_true", help="print one JSON line")
    p.add_argument("--map-source", default="slam", choices=("exact", "slam", "stale"),
                   help="the robot's map for the ten experiments: our SLAM's map of a drive "
                        "along the aisle (default; built once per scene in the run folder), "
                        "the exact raster, or a stale map of the scene before seeded changes")
    p.add_argument("--map-seed", type=int, default=0,
                   help="seed of the mapping drive / the stale changes")
    add_backend_arguments(p)
    p.set_defaults(func=on_backend(_parking))


def _parking(args: argparse.Namespace) -> int:
    from ackernav.errors import ConfigError
    from ackernav.experiments.parking import run_parking_experiments, run_parking_sweep
    from ackernav.io import write_json

    if args.max_time_s is not None and not args.max_time_s > 0:
        raise ConfigError(f"--max-time-s: must be > 0, got {args.max_time_s}")
    if args.family is not None:
        return _family(args)
    if args.method is None:
        args.method = "both"
    if args.sweep:
        out = args.output or "runs/parking_sweep"
        summary = run_parking_sweep(out, trials=args.trials, seeds=args.seeds,
                                    pose_source=args.pose_source,
                                    noise=args.noise, workers=args.workers,
                                    max_time_s=args.max_time_s)
        human = format_sweep(summary)
    else:
        out = args.output or "runs/parking"
        names = [e for e in args.experiments.split(",") if e] or None
        summary = run_parking_experiments(out, trials=args.trials, seeds=args.seeds,
                                          method=args.method,
                                          pose_source=args.pose_source or "amcl",
                                          noise=args.noise, workers=args.workers,
                                          experiments=names, max_time_s=args.max_time_s,
                                          map_source=args.map_source,
                                          map_seed=args.map_seed)
        human = format_parking(summary)
    write_json(f"{out}/summary.json", summary)
    emit(summary, args.json, human)
    return 0


def _family(args: argparse.Namespace) -> int:
    from ackernav.errors import ConfigError
    from ackernav.experiments.breakdown import format_breakdown
    from ackernav.experiments.families import run_family_parking
    from ackernav.experiments.seeds import seeds_text
    from ackernav.io import write_json

    if args.sweep:
        raise ConfigError("--family and --sweep: give one of them")
    out = args.output or f"runs/parking_family_{Path(args.family).stem}"
    s = run_family_parking(out, args.family, trials=args.trials, seeds=args.seeds,
                           method=args.method or "planned", pose_source=args.pose_source,
                           noise=args.noise, workers=args.workers, max_time_s=args.max_time_s,
                           map_source=args.map_source)
    write_json(f"{out}/summary.json", s)
    lines = [f"parking on family {s['family']}: {s['trials']} scenes ({seeds_text(s['seeds'])}),"
             f" pose source {s['pose_source']}, noise {','.join(s['noise'])}"]
    for m, b in s["methods"].items():
        lines.append(f"  {m}: success {_f(b['success_rate'], '.2f')} (correct "
                     f"{b['counts']['correct']}, none_found_ok {b['counts']['none_found_ok']}),"
                     f" contact {b['contact_count']}, not detected {b['not_detected_count']}, "
                     f"aborted {b['aborted_count']}, missed {b['missed_slots']}, false "
                     f"{b['false_slots']}, errors {b['errors']}")
    lines += format_breakdown(s["breakdown"], s["worst_trials"])
    emit(s, args.json, "\n".join(lines))
    return 0


def _f(v: Any, fmt: str = ".1f") -> str:
    return "-" if v is None else format(v, fmt)


def _line(label: str, b: Mapping[str, Any]) -> str:
    counts = b.get("counts", b)
    n = b["trials"]
    done = b.get("completed", None)
    if done is None:
        done = round((b.get("completed_rate") or 0.0) * n)
    cells = " ".join(f"{counts.get(c, 0):>6}" for c in _COLS)
    extra = ""
    if "mean_time_s" in b:
        extra = (f" {_f(b['mean_time_s']):>6} {_f(b['mean_gear_changes']):>5} "
                 f"{b['missed_slots']:>4}/{b['false_slots']:<4}")
    return f"  {label:<9} {n:>3} {done:>5} {cells}{extra}"


_HEAD = ("  method      n  done  notdet contact partly vclose slidev correct  time_s gears "
         "miss/false")


def format_parking(s: Mapping[str, Any]) -> str:
    """Each experiment's table per method beside the thesis's row, then the totals."""
    from ackernav.experiments.seeds import seeds_text

    lines = [f"parking experiments: {s['trials']} trials per experiment and method "
             f"({seeds_text(s['seeds'])}), pose "
             f"source {s['pose_source']}, noise {s['noise']} (thesis: 10 runs each; done = "
             "completed, classes partly..correct)"]
    for name, e in s["experiments"].items():
        lines.append(f"{name} ({e['scene']}, {e['side']})")
        lines.append(_HEAD)
        lines += [_line(m, e[m]) for m in ("planned", "scripted") if m in e]
        lines.append(_line("thesis", e["thesis"]))
    thesis = s["thesis"]
    for group, title in (("virtual", "virtual lot, 6 experiments"),
                         ("corridor", "ETSI corridor, 4 experiments")):
        if group not in s.get("groups", {}):
            continue
        lines.append(f"total: {title}")
        lines.append(_HEAD)
        lines += [_line(m, b) for m, b in s["groups"][group].items()]
        lines.append(_line("thesis", thesis[group]))
    lines.append("all ten experiments:")
    for m, b in s["methods"].items():
        lines.append(f"  {m}: completed {_f(b['completed_rate'], '.2f')}, correct "
                     f"{_f(b['correct_rate'], '.2f')}, contact {b['contact_count']}, not "
                     f"detected {b['not_detected_count']}, missed {b['missed_slots']}, false "
                     f"{b['false_slots']}, time {_f(b['mean_time_s'])} s, gears "
                     f"{_f(b['mean_gear_changes'])}, real time x{_f(b['min_realtime_factor'])}"
                     f" (min) errors {b['errors']}")
    return "\n".join(lines)


def format_sweep(s: Mapping[str, Any]) -> str:
    """Per slot length: correct rate, gear changes, classes; then the 95 % length."""
    from ackernav.experiments.seeds import seeds_text

    lines = [f"slot-length sweep (planned, known slot, {s['trials']} trials per length "
             f"({seeds_text(s['seeds'])}), pose "
             f"source {s['pose_source']}, noise {s['noise']})",
             "  length_m  n  correct  gears(mean/max)  time_s  classes / reasons"]
    for r in s["lengths"]:
        cls = ", ".join(f"{k} {v}" for k, v in r["counts"].items() if v)
        why = "; ".join(r["reasons"])
        lines.append(f"  {r['length_m']:>8.3f} {r['trials']:>2} {_f(r['correct_rate'], '.2f'):>8}"
                     f"  {_f(r['mean_gear_changes']):>6}/{_f(r['max_gear_changes'], 'd'):<6}"
                     f"   {_f(r['mean_time_s']):>6}  {cls}" + (f" / {why}" if why else ""))
    lines.append(f"min_slot_length_95_m: {_f(s['min_slot_length_95_m'], '.3f')} (shortest "
                 "slot such that it and every longer one park correctly in >= 95 % within 8 "
                 "gear changes)")
    return "\n".join(lines)
