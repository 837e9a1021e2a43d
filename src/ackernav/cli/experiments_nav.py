"""``ackernav experiments avoidance`` (routes 1-4 beside the thesis) and
``ackernav experiments lab`` (lab 2.3.6 through its doors)."""

from __future__ import annotations

import argparse
from typing import Any

from ackernav.cli._backend import add_backend_arguments, on_backend
from ackernav.cli._common import Commands, emit, positive_float
from ackernav.cli.experiments_seeds import add_seed_arguments

__all__ = ["register"]


def _common(p: argparse.ArgumentParser, output: str, trials: int, per: str) -> None:
    add_seed_arguments(p, trials, per)
    p.add_argument("--pose-source", default="amcl",
                   help="ground_truth | odometry | amcl (default amcl)")
    p.add_argument("--noise", default="default", help="default | none | harsh")
    p.add_argument("--max-time-s", type=positive_float, default=None,
                   help="cap each trial's simulated time (default: 3x the planned path time)")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("-o", "--output", default=output, help="run folder (results.jsonl resumes)")
    p.add_argument("--json", action="store_true", help="print one JSON line")
    add_backend_arguments(p)


def add_world_arguments(p: argparse.ArgumentParser) -> None:
    """--map-source, --map-seed, --variants and --agents-yield: the world the robot meets."""
    from ackernav.evaluation.map_source import MAP_SOURCES
    from ackernav.experiments.avoidance import DEFAULT_VARIANTS
    from ackernav.experiments.variants import VARIANTS

    p.add_argument("--map-source", default="slam", choices=MAP_SOURCES,
                   help="the robot's map: the exact raster, the map our SLAM builds from a "
                        "mapping drive (default; cached in the run folder), or a stale map "
                        "of the scene before seeded changes")
    p.add_argument("--map-seed", type=int, default=0,
                   help="seed of the mapping drive / the stale changes (default 0)")
    p.add_argument("--variants", default=",".join(DEFAULT_VARIANTS),
                   help=f"comma-separated, of {', '.join(VARIANTS)} (default: "
                        f"{','.join(DEFAULT_VARIANTS)}): objects placed after mapping, "
                        "walkers who do not wait, a closed route")
    p.add_argument("--agents-yield", action="store_true",
                   help="pedestrians wait for the robot (default: they keep walking)")


def register(commands: Commands) -> None:
    """Add ``experiments avoidance`` and ``experiments lab``."""
    from ackernav.experiments.avoidance import DEFAULT_TRIALS
    from ackernav.experiments.lab import DEFAULT_TRIALS as LAB_TRIALS

    p = commands.command("avoidance", "obstacle avoidance on routes 1-4 (rpp, mppi and the "
                         "thesis's rpp_thesis) beside the thesis's table", group="experiments")
    _common(p, "runs/avoidance", DEFAULT_TRIALS, "per route and controller")
    p.add_argument("--controller", default="both",
                   help="rpp | mppi | both (rpp_thesis always runs as the baseline)")
    p.add_argument("--routes", default="", help="comma-separated subset of route1..route4")
    p.add_argument("--family", default=None,
                   help="drive generated scenes instead: trial s drives the route of scene s "
                        "of this family (corridor, office, outdoor or a family file); --noise "
                        "may list profiles; the summary breaks the rates down by each "
                        "generating factor")
    add_world_arguments(p)
    p.set_defaults(func=on_backend(_avoidance))
    q = commands.command("lab", "lab 2.3.6: room -> door -> corridor -> other room",
                         group="experiments")
    _common(q, "runs/lab", LAB_TRIALS, "per controller")
    q.add_argument("--controller", default="rpp", help="rpp | mppi | both (default rpp)")
    q.add_argument("--baseline", action="store_true", help="also run rpp_thesis (apart)")
    from ackernav.evaluation.map_source import MAP_SOURCES

    q.add_argument("--map-source", default="slam", choices=MAP_SOURCES,
                   help="the robot's map (default slam: built once in the run folder)")
    q.add_argument("--map-seed", type=int, default=0, help="seed of the mapping drive")
    q.set_defaults(func=on_backend(_lab))


def _avoidance(args: argparse.Namespace) -> int:
    from ackernav.experiments.avoidance import run_avoidance
    from ackernav.experiments.report import format_avoidance
    from ackernav.io import write_json

    if args.family is not None:
        return _family(args)
    routes = [r for r in args.routes.split(",") if r] or None
    summary = run_avoidance(args.output, trials=args.trials, seeds=args.seeds,
                            controller=args.controller,
                            pose_source=args.pose_source, noise=args.noise,
                            workers=args.workers, routes=routes, max_time_s=args.max_time_s,
                            variants=[v for v in args.variants.split(",") if v],
                            map_source=args.map_source, map_seed=args.map_seed,
                            agents_yield=args.agents_yield)
    write_json(f"{args.output}/summary.json", summary)
    emit(summary, args.json, format_avoidance(summary))
    return 0


def _family(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ackernav.errors import ConfigError
    from ackernav.experiments.breakdown import format_breakdown
    from ackernav.experiments.families import run_family_avoidance
    from ackernav.experiments.report import format_block
    from ackernav.experiments.seeds import seeds_text
    from ackernav.io import write_json

    if args.routes:
        raise ConfigError("--family and --routes: a family trial drives its scene's own route")
    out = args.output
    if out == "runs/avoidance":
        out = f"runs/avoidance_family_{Path(args.family).stem}"
    s = run_family_avoidance(out, args.family, trials=args.trials, seeds=args.seeds,
                             controller=args.controller, pose_source=args.pose_source,
                             noise=args.noise, workers=args.workers,
                             max_time_s=args.max_time_s,
                             variants=[v for v in args.variants.split(",") if v] or ["plain"],
                             map_source=args.map_source)
    write_json(f"{out}/summary.json", s)
    lines = [f"avoidance on family {s['family']}: {s['trials']} scenes "
             f"({seeds_text(s['seeds'])}), pose source {s['pose_source']}, noise "
             f"{','.join(s['noise'])}",
             "  controller  clean  stop recovered blocked failed /n   coll  time_s  path_m "
             "xte_true rev/10m clear_m"]
    lines += [format_block(n, b) for n, b in s["controllers"].items()]
    lines += format_breakdown(s["breakdown"], s["worst_trials"])
    emit(s, args.json, "\n".join(lines))
    return 0


def _lab(args: argparse.Namespace) -> int:
    from ackernav.experiments.lab import run_lab
    from ackernav.experiments.report import format_block
    from ackernav.io import write_json

    summary: dict[str, Any] = run_lab(args.output, trials=args.trials, seeds=args.seeds,
                                      controller=args.controller, pose_source=args.pose_source,
                                      noise=args.noise, workers=args.workers,
                                      baseline=args.baseline, max_time_s=args.max_time_s,
                                      map_source=args.map_source, map_seed=args.map_seed)
    write_json(f"{args.output}/summary.json", summary)
    from ackernav.experiments.seeds import seeds_text

    rate = summary["reached_rate"]
    lines = [f"lab_236 lab_route: reached {'-' if rate is None else f'{rate:.2f}'}, "
             f"collisions {summary['collision_count']} ({summary['trials']} trials, "
             f"{seeds_text(summary['seeds'])}, pose source {summary['pose_source']})",
             "  controller  clean  stop recovered blocked failed /n   coll  time_s  path_m "
             "xte_true rev/10m clear_m"]
    lines += [format_block(n, b) for n, b in summary["controllers"].items()]
    emit(summary, args.json, "\n".join(lines))
    return 0
