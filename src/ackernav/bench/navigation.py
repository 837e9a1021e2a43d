"""``ackernav bench navigation``: closed-loop real-time factor of the whole stack (40 Hz laser,
10 Hz local costmap, 1 Hz replanning, 20 Hz controller, pose source) on route 1."""

from __future__ import annotations

import argparse
import dataclasses
import time
from typing import Any

from ackernav.bench._calib import calib_ms

__all__ = ["HELP", "NAME", "add_arguments", "run"]

NAME = "navigation"
HELP = "closed-loop navigation real-time factor (rpp and mppi) on route 1, default noise"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of the benchmark."""
    parser.add_argument("--scene", default="campus_buildings")
    parser.add_argument("--route", default="route1", help="route (ignored with --goal)")
    parser.add_argument("--goal", default=None, help="goal x,y,yaw instead of the route")
    parser.add_argument("--controllers", default="rpp,mppi")
    parser.add_argument("--pose-source", default="amcl",
                        help="ground_truth | odometry | amcl (default amcl)")
    parser.add_argument("--noise", default="default")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--max-time-s", type=float, default=None,
                        help="stop after this much simulated time (default: the whole route)")


def _one(controller: str, args: argparse.Namespace) -> dict[str, Any]:
    from ackernav.config import from_mapping
    from ackernav.evaluation.navigation import NavigationRequest, run_navigation
    from ackernav.geometry.se2 import parse_pose
    from ackernav.missions.stack import StackOptions
    from ackernav.robot.profile import load_profile
    from ackernav.world import load_world

    world = load_world(args.scene)
    options = from_mapping(StackOptions, {"controller": controller,
                                          "pose_source": args.pose_source,
                                          "noise": args.noise}, source="bench navigation")
    goal = parse_pose(args.goal, "--goal") if args.goal else None
    req = NavigationRequest(world, load_profile("hunter2"), options, seed=args.seed,
                            route=None if goal else args.route, goal=goal)
    if args.max_time_s is not None:
        req = dataclasses.replace(req, max_time_s=float(args.max_time_s))
    t0 = time.perf_counter()
    s = run_navigation(req)
    wall = time.perf_counter() - t0
    return {"realtime_factor": s["sim_time_s"] / wall if wall > 0 else None,
            "sim_time_s": s["sim_time_s"], "wall_s": wall, "outcome": s["outcome"],
            "failure_reason": s["failure_reason"], "path_length_m": s["path_length_m"],
            "replans": s["replans"], "collision_count": s["collision_count"]}


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Warm the kernels on a 1 s run, then time each controller once over the route."""
    import copy

    names = [c for c in args.controllers.split(",") if c]
    warm = copy.copy(args)
    warm.max_time_s = 1.0
    out: dict[str, Any] = {}
    for name in names:
        _one(name, warm)  # numba compilation and caches are not part of the figure
        out[name] = _one(name, args)
    out["inputs"] = {"scene": args.scene, "route": None if args.goal else args.route,
                     "goal": args.goal, "pose_source": args.pose_source, "noise": args.noise,
                     "seed": args.seed, "max_time_s": args.max_time_s,
                     "rates_hz": {"laser": 40, "local_costmap": 10, "replan": 1,
                                  "controller": 20},
                     "wall": "whole trial incl. stack construction (raster, costmaps), "
                             "after a 1 s warm-up run", "threads": "one process"}
    out["calib_ms"] = calib_ms()
    return out
