"""``ackernav experiments localization [--trials N | --seeds A:B] [--parts ...]
[--compare-tuned] [--json]``."""

from __future__ import annotations

import argparse
from collections.abc import Mapping
from typing import Any

from ackernav.cli._backend import add_backend_arguments, on_backend
from ackernav.cli._common import Commands, emit, positive_float
from ackernav.cli.experiments_seeds import add_seed_arguments

__all__ = ["format_localization", "register"]


def register(commands: Commands) -> None:
    """Add ``experiments localization``."""
    from ackernav.experiments.localization import DEFAULT_TRIALS, PARTS

    p = commands.command(
        "localization", "AMCL against the ground truth: closed loop (the stack drives routes "
        "1-4 on its own estimate, raw and refined pose apart), each motion model open loop "
        "(perturbed start, first D m) and global localisation (campus_buildings, "
        "justice_park)", group="experiments")
    add_seed_arguments(p, DEFAULT_TRIALS, "per route of each part and per global scene")
    p.add_argument("--parts", default=",".join(PARTS),
                   help=f"comma list of {', '.join(PARTS)} (default all)")
    p.add_argument("--compare-tuned", action="store_true",
                   help="closed loop: also run the tuned laser model (180 beams, sigma_hit "
                        "0.05, z_hit 0.9, z_rand 0.1, update_min_d 0.1) beside the stack's "
                        "own AMCL options, as closed_loop_tuned")
    p.add_argument("--max-distance-m", type=positive_float, default=40.0,
                   help="motion models: evaluate the first D m of each route (default 40; "
                        "the closed loop drives the whole route)")
    p.add_argument("--global-distance-m", type=positive_float, default=20.0,
                   help="global localisation: drive D m (default 20; converged = within "
                        "0.5 m / 10 deg to the end, reached within 10 m)")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("--amcl", default="", help="motion models and global: YAML of AMCL "
                   "options replacing the tuned laser settings (robot_model_type is set per "
                   "model; the closed loop keeps the stack's)")
    p.add_argument("--nav2-laser", action="store_true",
                   help="motion models and global: Nav2's default laser model (60 beams, "
                        "sigma_hit 0.2, z_hit 0.5, update_min_d 0.25) instead of the tuned one")
    p.add_argument("-o", "--output", default="runs/experiments/localization",
                   help="run folder (results.jsonl is resumed)")
    p.add_argument("--json", action="store_true", help="print one JSON line")
    add_backend_arguments(p)
    p.set_defaults(func=on_backend(_run))


def _run(args: argparse.Namespace) -> int:
    from ackernav.config import load_yaml
    from ackernav.experiments.localization import run_experiment
    from ackernav.io import write_json

    amcl: dict[str, Any] | None = None
    if args.nav2_laser:
        amcl = {}
    if args.amcl:
        data = load_yaml(args.amcl)
        amcl = {**(amcl or {}), **dict(data)}
    parts = [p.strip() for p in args.parts.split(",") if p.strip()]
    summary = run_experiment(args.output, trials=args.trials, seeds=args.seeds,
                             max_distance_m=args.max_distance_m,
                             global_distance_m=args.global_distance_m, workers=args.workers,
                             amcl=amcl, parts=parts, compare_tuned=args.compare_tuned)
    write_json(f"{args.output}/summary.json", summary)
    emit(summary, args.json, format_localization(summary))
    return 0


def _m(v: Any, fmt: str = ".3f", unit: str = " m") -> str:
    return "n/a" if v is None else f"{v:{fmt}}{unit}"


def _closed(label: str, b: Mapping[str, Any], i: Mapping[str, Any]) -> list[str]:
    n = b["trials"]
    lines = [f"{label} (closed loop, {i['max_beams']} beams, sigma_hit {i['sigma_hit']}, "
             f"{i['min_particles']}-{i['max_particles']} particles, {i['robot_model_type']}): "
             f"raw AMCL RMS {_m(b['amcl_error_rms_m'])} (max {_m(b['amcl_error_max_m'])}, "
             f"diverged {b['amcl_diverged_count']}/{n}), refined RMS "
             f"{_m(b['refined_error_rms_m'])} (max {_m(b['refined_error_max_m'])}, diverged "
             f"{b['refined_diverged_count']}/{n}), reached {_m(b['reached_rate'], '.2f', '')}"]
    for route, r in b["per_route"].items():
        lines.append(f"  {route}: raw {_m(r['amcl_error_rms_m'])} / max "
                     f"{_m(r['amcl_error_max_m'])}, refined {_m(r['refined_error_rms_m'])} / "
                     f"max {_m(r['refined_error_max_m'])}, diverged raw "
                     f"{r['amcl_diverged_count']} / refined {r['refined_diverged_count']} of "
                     f"{r['trials']}")
    return lines


def format_localization(s: Mapping[str, Any]) -> str:
    """The human report: closed loop first (per route), then each motion model, then global."""
    from ackernav.experiments.seeds import seeds_text

    inputs = s["inputs"]
    lines = [f"localisation ({seeds_text(s['seeds'])}; {s['failed_trials']} of {s['trials']} "
             "trials raised)"]
    for key in ("closed_loop", "closed_loop_tuned"):
        if key in s:
            label = "stack AMCL" if key == "closed_loop" else "tuned AMCL"
            lines += _closed(label, s[key], inputs[key])
    if "motion_models" in s:
        i = inputs["motion_models"]
        lines.append(f"motion models (open loop, driving on the truth, first "
                     f"{i['max_distance_m']:g} m, {i['max_beams']} beams, sigma_hit "
                     f"{i['sigma_hit']}):")
        for model, m in s["motion_models"].items():
            lines.append(f"{model:>14}: mean position error {_m(m['mean_pos_err_m'])}, "
                         f"heading {_m(m['mean_yaw_err_deg'], '.2f', ' deg')}, diverged "
                         f"{m['diverged_count']}/{m['trials']}")
    if "global" in s:
        g = s["global"]
        lines.append(f"global (open loop): converged {_m(g['converged_rate'], '.2f', '')} "
                     f"within {inputs['eval']['global_window_m']:g} m ({g['trials']} trials)")
    return "\n".join(lines)
