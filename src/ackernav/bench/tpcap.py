"""``ackernav bench tpcap DIR``: the TPCAP parking-planning cases (Case1.csv .. CaseN.csv in
DIR) planned with :func:`ackernav.planning.polygons.plan_in_polygons` for a robot profile,
optionally scaled to a smaller robot. Per case: solved, planning time, length, gear changes,
the end pose's error and the exact swept clearance on the polygons; a picture per case.

The first plan of a process pays for loading (or compiling) the numba kernels: a tiny
generated case is planned first and its time reported as ``first_plan_s``, apart from the
case timings.
"""

from __future__ import annotations

import argparse
import math
import re
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["HELP", "NAME", "add_arguments", "run", "warm_up"]

NAME = "tpcap"
HELP = ("TPCAP parking-planning cases: solved, plan times, exact goal error and exact swept "
        "clearance (for any robot profile, optionally scaled)")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of the benchmark."""
    parser.add_argument("folder", help="folder of TPCAP case files (Case1.csv ...)")
    parser.add_argument("--robot", default="tpcap_car",
                        help="robot profile name or YAML (tpcap_car, hunter2, ...)")
    parser.add_argument("--scale", type=float, default=1.0,
                        help="multiply every case length by this (0.394: the Hunter's turning "
                             "radius, 0.209: its length)")
    parser.add_argument("--resolution", type=float, default=None,
                        help="cell size in metres (default: the robot's width / 40)")
    parser.add_argument("--cases", default="", help="comma list of case numbers (default all)")
    parser.add_argument("--max-planning-time-s", type=float, default=10.0,
                        help="planner time budget per case")
    parser.add_argument("--out", default="runs/bench_tpcap",
                        help="run folder: results.jsonl, summary.json, one picture per case")
    parser.add_argument("--no-pictures", dest="pictures", action="store_false",
                        help="skip the pictures")
    parser.add_argument("--closed-loop", action="store_true",
                        help="also drive each case in the simulator (the navigation stack: "
                             "Hybrid-A*, the controller, re-planning) and report the true "
                             "final pose error")
    parser.add_argument("--controller", default="rpp", choices=("rpp", "mppi"),
                        help="controller of the closed loop")
    parser.add_argument("--pose-source", default="odometry",
                        help="pose source of the closed loop (odometry | amcl | ground_truth)")
    parser.add_argument("--noise", default="none", help="noise profile of the closed loop "
                        "(none | default | harsh)")
    parser.add_argument("--goal-tolerance", default="0.05,2.0", metavar="M,DEG",
                        help="the navigator's goal tolerance in the closed loop")


def _case_files(folder: Path, only: str) -> list[Path]:
    from ackernav.errors import ConfigError

    if not folder.is_dir():
        raise ConfigError(f"{folder}: not a folder of TPCAP case files")
    files = sorted((p for p in folder.iterdir() if re.fullmatch(r"Case\d+\.csv", p.name)),
                   key=lambda p: int(p.stem[4:]))
    if only:
        try:
            want = {int(t) for t in only.split(",") if t.strip()}
        except ValueError:
            raise ConfigError(f"--cases: expected case numbers like 1,7,20, got {only!r}") from None
        files = [p for p in files if int(p.stem[4:]) in want]
    if not files:
        raise ConfigError(f"{folder}: no case files Case<N>.csv found")
    return files


def warm_up(profile: Any) -> float:
    """Plan a tiny generated case at each cell size :func:`plan_in_polygons` tries (loads or
    compiles every planning kernel, builds or loads the heuristic tables); seconds taken."""
    from ackernav.planning.polygons import attempt_resolutions_m, plan_in_polygons

    r = profile.min_turning_radius_m
    side = 6.0 * r
    wall = np.array([[-side, -side], [side, -side], [side, -side + 0.2 * r],
                     [-side, -side + 0.2 * r]])
    t0 = time.perf_counter()
    for res in attempt_resolutions_m(profile):
        for from_goal in (True, False):
            plan_in_polygons(profile, [wall], (0.0, 0.0, 0.0), (2.0 * r, 0.5 * r, 0.3),
                             resolution_m=res, overrides={"reverse_search": from_goal})
    return time.perf_counter() - t0


def _picture(case: Any, res: Any, profile: Any, out: Path, title: str) -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.patches import Rectangle
    except ImportError:
        from ackernav.errors import DependencyMissingError

        raise DependencyMissingError("matplotlib", "viz", "TPCAP pictures") from None
    from ackernav.io import atomic_path

    fig, ax = plt.subplots(figsize=(7, 7))
    x0, y0, x1, y1 = case.region
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ls="--", lw=0.5))
    for poly in case.polygons:
        ax.fill(poly[:, 0], poly[:, 1], color="0.4")
    fp = profile.footprint
    for pose, colour in ((case.start, "tab:green"), (case.goal, "tab:red")):
        c = fp.corners_at(pose)
        ax.fill(c[:, 0], c[:, 1], fill=False, ec=colour, lw=1.0)
    if res is not None:
        p = res.path.poses
        for d, colour in ((1, "tab:blue"), (-1, "tab:orange")):
            m = np.where(res.path.direction == d, 1.0, np.nan)
            ax.plot(p[:, 0] * m, p[:, 1] * m, "-", color=colour, lw=1.2)
        for i in range(0, len(p), max(1, len(p) // 25)):
            c = fp.corners_at(p[i])
            ax.fill(c[:, 0], c[:, 1], fill=False, ec="tab:blue", lw=0.3)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    with atomic_path(out, suffix=".png") as tmp:
        fig.savefig(tmp, dpi=100, bbox_inches="tight")
    plt.close(fig)


def _one(path: Path, args: argparse.Namespace, profile: Any, out: Path) -> dict[str, Any]:
    from ackernav.errors import AckernavError
    from ackernav.interop.tpcap import read_case
    from ackernav.planning.polygons import plan_in_polygons

    case = read_case(path).scaled(args.scale) if args.scale != 1.0 else read_case(path)
    rec: dict[str, Any] = {"case": case.name, "solved": False}
    t0 = time.perf_counter()
    res = None
    try:
        res = plan_in_polygons(profile, case.polygons, case.start, case.goal,
                               region=case.region, resolution_m=args.resolution,
                               overrides={"max_planning_time": args.max_planning_time_s})
    except AckernavError as exc:
        rec.update(plan_ms=(time.perf_counter() - t0) * 1e3, error=type(exc).__name__,
                   message=str(exc))
    if res is not None:
        rec.update(
            solved=bool(res.goal_error_m <= 0.01 and math.degrees(res.goal_yaw_error_rad) <= 1.0
                        and res.min_clearance_m > 0.0),
            plan_ms=(time.perf_counter() - t0) * 1e3, planner_ms=res.stats.planning_ms,
            path_length_m=res.path.length_m, gear_changes=res.path.cusps,
            final_error_m=res.goal_error_m,
            final_yaw_error_deg=math.degrees(res.goal_yaw_error_rad),
            min_clearance_m=res.min_clearance_m, expansions=res.stats.expansions,
            status=res.stats.status, smoothed=res.smoothed, resolution_m=res.resolution_m)
    if args.pictures:
        pic = out / f"{case.name}.png"
        state = (f"{rec['path_length_m']:.1f} m, {rec['gear_changes']} gear changes, "
                 f"{rec['plan_ms']:.0f} ms" if res is not None else rec.get("error", ""))
        _picture(case, res, profile, pic, f"{case.name} ({profile.name}, scale "
                 f"{args.scale:g}): {state}")
        rec["picture"] = str(pic)
    return rec


def _loop_summary(records: list[dict[str, Any]], args: argparse.Namespace) -> dict[str, Any]:
    loops = [r["closed_loop"] for r in records]
    errs = [c["true_final_error_m"] for c in loops if c["true_final_error_m"] is not None]
    yaws = [c["true_final_yaw_error_deg"] for c in loops
            if c["true_final_yaw_error_deg"] is not None]
    return {"closed_loop": {
        "controller": args.controller, "pose_source": args.pose_source, "noise": args.noise,
        "goal_tolerance": args.goal_tolerance,
        "reached_count": sum(bool(c["reached"]) for c in loops),
        "contact_count": sum(int(c["collision_count"] or 0) for c in loops),
        "max_true_final_error_m": max(errs, default=None),
        "max_true_final_yaw_error_deg": max(yaws, default=None),
        "failed": {r["case"]: r["closed_loop"]["failure_reason"] for r in records
                   if not r["closed_loop"]["reached"]}}}


def _closed_loop(path: Path, args: argparse.Namespace, profile: Any) -> dict[str, Any]:
    """Drive the case in the simulator with the navigation stack; the evaluator's record."""
    from ackernav.config import from_mapping
    from ackernav.evaluation.navigation import NavigationJudge, NavigationRequest, run_navigation
    from ackernav.interop.tpcap import case_to_world, read_case
    from ackernav.missions.stack import StackOptions

    tol_m, tol_deg = (float(v) for v in args.goal_tolerance.split(","))
    world = case_to_world(read_case(path).scaled(args.scale))
    route = world.routes["tpcap"]
    nav = {"xy_goal_tolerance": tol_m, "yaw_goal_tolerance": math.radians(tol_deg)}
    opts = from_mapping(StackOptions, {"controller": args.controller,
                                       "pose_source": args.pose_source, "noise": args.noise,
                                       "navigator": nav}, source="bench tpcap")
    req = NavigationRequest(world, profile, opts, goal=route.goal, start=route.start,
                            perturb_start=args.noise != "none",
                            judge=NavigationJudge(xy_tolerance_m=tol_m,
                                                  yaw_tolerance_rad=math.radians(tol_deg)))
    rec = run_navigation(req)
    return {k: rec.get(k) for k in ("outcome", "reached", "failure_reason",
                                    "true_final_error_m", "true_final_yaw_error_deg",
                                    "collision_count", "min_clearance_m", "sim_time_s",
                                    "wall_s")}


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Plan every case; the summary (also written to ``summary.json``)."""
    from ackernav.bench._calib import calib_ms
    from ackernav.errors import ConfigError
    from ackernav.io import append_jsonl, write_json
    from ackernav.planning.polygons import default_resolution_m
    from ackernav.robot.profile import load_profile

    if not (math.isfinite(args.scale) and args.scale > 0.0):
        raise ConfigError(f"--scale: must be a finite number > 0, got {args.scale}")
    if args.resolution is not None and not args.resolution > 0.0:
        raise ConfigError(f"--resolution: must be > 0, got {args.resolution}")
    files = _case_files(Path(args.folder), args.cases)
    profile = load_profile(args.robot)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.jsonl").unlink(missing_ok=True)
    first = warm_up(profile)
    records = []
    for path in files:
        rec = _one(path, args, profile, out)
        if args.closed_loop:
            rec["closed_loop"] = _closed_loop(path, args, profile)
        append_jsonl(out / "results.jsonl", rec)
        print(f"{rec['case']}: solved {rec['solved']}, {rec['plan_ms']:.0f} ms", file=sys.stderr)
        records.append(rec)
    times = [r["plan_ms"] for r in records]
    planned = [r for r in records if "path_length_m" in r]
    summary = {
        "benchmark": NAME,
        "inputs": {"folder": str(args.folder), "cases": [r["case"] for r in records],
                   "robot": profile.name, "scale": args.scale,
                   "resolution_m": args.resolution or default_resolution_m(profile),
                   "min_turning_radius_m": profile.min_turning_radius_m,
                   "max_planning_time_s": args.max_planning_time_s,
                   "solved_means": "end within 0.01 m and 1 deg of the goal, exact swept "
                                   "clearance on the polygons > 0"},
        "solved_count": sum(r["solved"] for r in records),
        "planned_count": len(planned),
        "case_count": len(records),
        "median_plan_ms": statistics.median(times),
        "max_plan_ms": max(times),
        "max_final_error_m": max((r["final_error_m"] for r in planned), default=None),
        "max_final_yaw_error_deg": max((r["final_yaw_error_deg"] for r in planned),
                                       default=None),
        "min_clearance_m": min((r["min_clearance_m"] for r in planned), default=None),
        "first_plan_s": first,
        **(_loop_summary(records, args) if args.closed_loop else {}),
        "failed": {r["case"]: r.get("error", "not within the goal tolerance")
                   for r in records if not r["solved"]},
        "cases": {r["case"]: {k: v for k, v in r.items() if k != "case"} for r in records},
        "calib_ms": calib_ms(),
    }
    write_json(out / "summary.json", summary)
    return summary
