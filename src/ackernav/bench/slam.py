"""``ackernav bench slam``: mapping drives in the simulator (ATE aligned by the start pose, map
agreement with the rasterised scene, real-time factor of the whole loop), CARMEN logs with
perturbed odometry (RPE over 1 m pairs, real-time factor) and g2o pose graphs (objective vs
SE-Sync's published optima)."""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path
from typing import Any

from ackernav.cli._common import non_negative_float, non_negative_int

__all__ = ["HELP", "NAME", "add_arguments", "run"]

NAME = "slam"
HELP = ("SLAM: simulated mapping drives, the Intel / ACES / FR079 / MIT infinite corridor / "
        "Freiburg campus logs (or any CARMEN log) and the intel / MITb pose graphs")
_ROUTES = "campus_buildings:route1,justice_park:route4"

_LOGS = {"intel": "intel/intel-corrected.log.gz", "aces": "aces/aces-corrected.log.gz",
         "fr079": "fr079/freiburg-079-corrected.log.gz",
         "corridor": "mit-infinite-corridor/infinite-corridor-corrected.log.gz",
         "campus": "fr-campus/freiburg-campus-corrected.log.gz"}
_G2O = {"intel": "intel/intel.g2o", "MITb": "mit-killian/MITb.g2o"}
# SE-Sync (Rosen et al., IJRR 2019), Table 2: certified optima of its own objective
# sum kappa ||R_j - R_i R_ij||_F^2 + tau ||t_j - t_i - R_i t_ij||^2 (kappa = I33,
# tau = 2 / tr(I_t^-1)); this is neither chi2 nor chi2 / 2.
_PUBLISHED_SESYNC = {"intel": 52.348, "MITb": 61.150}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options to run one log, a prefix, or skip parts."""
    parser.add_argument("--routes", default=_ROUTES,
                        help="comma list of SCENE:ROUTE mapping drives ('' for none)")
    parser.add_argument("--sim-distance", type=non_negative_float, default=0.0,
                        help="fast: drive only the first M metres of each route (0: all)")
    parser.add_argument("--sim-noise", default="default", choices=("default", "none", "harsh"))
    parser.add_argument("--logs", default=",".join(_LOGS),
                        help=f"comma list of {', '.join(_LOGS)} ('' for none)")
    parser.add_argument("--log", action="append", default=[], metavar="FILE",
                        help="also any CARMEN log (its logged poses are the reference; "
                        "repeatable)")
    parser.add_argument("--perturb-odometry", default="0.05,2", metavar="FRACTION,DEG_PER_M",
                        help="odometry noise: translation std per metre, yaw deg per metre")
    parser.add_argument("--g2o", default="intel,MITb", help="comma list ('' for none)")
    parser.add_argument("--scans", type=non_negative_int, default=0,
                        help="first N scans of each log")
    parser.add_argument("--seed", type=int, default=0, help="odometry noise seed")
    parser.add_argument("--data", default="",
                        help="folder of the SLAM data (default: slam/ of the datasets folder, "
                        "the repository's data/ or $ACKERNAV_DATA)")
    parser.add_argument("--pictures", default="", help="folder for map PNGs (optional)")


def _data_file(folder: str, relative: str) -> Path:
    """A SLAM data file: under ``--data`` when given, else ``slam/`` of the datasets folder."""
    from ackernav.datasets import dataset
    from ackernav.errors import ConfigError

    if not folder:
        return dataset(Path("slam") / relative)
    path = Path(folder) / relative
    if not path.exists():
        raise ConfigError(f"--data {folder}: {relative} not found in it")
    return path


def _log(name: str, path: Path, args: argparse.Namespace) -> dict[str, Any]:
    import numpy as np

    from ackernav.cli.slam import _perturbation
    from ackernav.slam.carmen import read_carmen
    from ackernav.slam.evaluation import (
        absolute_trajectory_error,
        perturb_odometry,
        relative_pose_error,
    )
    from ackernav.slam.offline import map_log

    frac, deg = _perturbation(args.perturb_odometry) or (0.0, 0.0)
    log = read_carmen(path)
    if args.scans > 0:
        log = log.head(args.scans)
    odom = perturb_odometry(log.laser_poses, np.random.default_rng(args.seed), frac,
                            math.radians(deg))
    rss0 = _peak_rss_mb()
    t0 = time.perf_counter()
    mapper = map_log(log, odom)
    elapsed = time.perf_counter() - t0
    est = mapper.poses()
    rpe_m, rpe_rad, pairs = relative_pose_error(log.laser_poses, est, 1.0)
    odo_m, odo_rad, _ = relative_pose_error(log.laser_poses, odom, 1.0)
    duration = log.duration_s
    if args.pictures:
        from ackernav.viz.slam import draw_slam
        Path(args.pictures).mkdir(parents=True, exist_ok=True)
        draw_slam(Path(args.pictures) / f"slam_{name}.png", mapper.build_grid(), est,
                  mapper.keyframe_poses, mapper.loop_closures, log.laser_poses, name)
    return {"file": str(path), "ate_m": absolute_trajectory_error(log.laser_poses, est),
            "rpe_m": rpe_m, "rpe_deg": math.degrees(rpe_rad),
            "realtime_factor": None if duration is None else duration / max(elapsed, 1e-9),
            "time_s": elapsed, "duration_s": duration, "has_stamps": log.has_stamps,
            "peak_rss_mb": _peak_rss_mb(), "peak_rss_mb_before": rss0,
            "scans": len(log.scans), "pairs": pairs,
            "odometry_ate_m": absolute_trajectory_error(log.laser_poses, odom),
            "odometry_rpe_m": odo_m, "odometry_rpe_deg": math.degrees(odo_rad),
            **mapper.stats}


def _peak_rss_mb() -> float:
    """Peak resident memory of this process so far (MiB; Linux reports KiB)."""
    import resource
    import sys

    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / (1024.0 * 1024.0) if sys.platform == "darwin" else peak / 1024.0


def _drive(spec: str, args: argparse.Namespace) -> dict[str, Any]:
    from ackernav.evaluation.mapping import map_agreement, run_mapping
    from ackernav.maps.raster import rasterize_world
    from ackernav.missions.mapping import MappingOptions
    from ackernav.world import load_world

    scene, _, route = spec.partition(":")
    world = load_world(scene)
    result = run_mapping(world, route, args.seed, args.sim_noise,
                         options=MappingOptions(max_distance_m=args.sim_distance))
    agreement = map_agreement(result.grid, rasterize_world(world, 0.05), result.start)
    if args.pictures:
        from ackernav.viz.slam import draw_slam
        Path(args.pictures).mkdir(parents=True, exist_ok=True)
        draw_slam(Path(args.pictures) / f"slam_{scene}_{route}.png", result.grid,
                  result.estimate, result.mapper.keyframe_poses, result.mapper.loop_closures,
                  result.truth_in_map, f"{scene} {route}")
    return {"ate_m": result.ate_m(), "odometry_ate_m": result.ate_m(result.odometry),
            "map_agreement": agreement["map_agreement"],
            "occupied_precision_1cell": agreement["occupied_precision_1cell"],
            "known_cells": int(agreement["known_cells"]),
            "realtime_factor": result.realtime_factor, "sim_time_s": result.sim_time_s,
            "wall_s": result.wall_s, "distance_m": result.distance_m,
            "reached_goal": result.reached_goal, "contacts": result.contacts,
            **result.mapper.stats}


def _sim(specs: list[str], args: argparse.Namespace) -> dict[str, Any]:
    if not specs:
        return {"status": "not run (--routes '')"}
    by_route = {spec: _drive(spec, args) for spec in specs}
    runs = list(by_route.values())
    return {"ate_m": max(r["ate_m"] for r in runs),
            "map_agreement": min(r["map_agreement"] for r in runs),
            "realtime_factor": sum(r["sim_time_s"] for r in runs)
            / max(sum(r["wall_s"] for r in runs), 1e-9),
            "by_route": by_route}


def _graph(name: str, path: Path) -> dict[str, Any]:
    import dataclasses

    import numpy as np

    from ackernav.slam.g2o import read_g2o
    from ackernav.slam.pose_graph import PoseGraphOptions, optimize, sesync_objective

    g = read_g2o(path).graph
    res = optimize(g, PoseGraphOptions(initialization="chordal"))
    # SE-Sync's objective: the same solver on the graph with SE-Sync's isotropic weights
    tau = 2.0 / np.trace(np.linalg.inv(g.information[:, :2, :2]), axis1=1, axis2=2)
    iso = np.zeros_like(g.information)
    iso[:, 0, 0] = iso[:, 1, 1] = tau
    iso[:, 2, 2] = 2.0 * g.information[:, 2, 2]
    res_se = optimize(dataclasses.replace(g, information=iso),
                      PoseGraphOptions(initialization="chordal"))
    f_se = sesync_objective(res_se.poses, g)
    pub = _PUBLISHED_SESYNC[name]
    return {"objective": res.chi2, "time_s": res.time_s, "iterations": res.iterations,
            "objective_convention": "chi2 = sum e^T Omega e",
            "sesync_objective": f_se, "sesync_published": pub,
            "sesync_relative_gap": (f_se - pub) / pub, "sesync_time_s": res_se.time_s,
            "vertices": g.num_vertices, "edges": g.num_edges}


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Run the selected logs and graphs."""
    from ackernav.bench._calib import calib_ms

    routes = [n for n in args.routes.split(",") if n]
    for spec in routes:
        if ":" not in spec:
            raise SystemExit(f"--routes: {spec!r} is not SCENE:ROUTE")
    logs = [n for n in args.logs.split(",") if n]
    graphs = [n for n in args.g2o.split(",") if n]
    for n in logs:
        if n not in _LOGS:
            raise SystemExit(f"unknown log {n!r}; choose from {', '.join(_LOGS)}")
    for n in graphs:
        if n not in _G2O:
            raise SystemExit(f"unknown graph {n!r}; choose from {', '.join(_G2O)}")
    log_files = {n: _data_file(args.data, _LOGS[n]) for n in logs}
    for extra in args.log:
        if not Path(extra).is_file():
            from ackernav.errors import ConfigError
            raise ConfigError(f"--log {extra}: file not found")
        log_files[Path(extra).name] = Path(extra)
    graph_files = {n: _data_file(args.data, _G2O[n]) for n in graphs}
    return {
        "inputs": {"routes": routes, "sim_distance_m": args.sim_distance or "all",
                   "sim_noise": args.sim_noise, "sim_summary": "ate_m: worst route (aligned "
                   "by the start pose), map_agreement: worst route (cells both maps know), "
                   "realtime_factor: total sim time / total wall time of sim+follower+SLAM",
                   "logs": list(log_files), "g2o": graphs, "scans": args.scans or "all",
                   "seed": args.seed, "perturb_odometry": args.perturb_odometry,
                   "noise": "FRACTION of distance on x, y; DEG_PER_M on yaw (white, per "
                   "scan increment)", "rpe_pairs_m": 1.0,
                   "ate": "RMS after a rigid 2D alignment to the logged poses",
                   "realtime_factor": "log duration / wall time; null for a time-free log",
                   "peak_rss_mb": "peak resident memory of the process after the log"},
        "sim": _sim(routes, args),
        "logs": {n: _log(n, path, args) for n, path in log_files.items()},
        "g2o": {n: _graph(n, path) for n, path in graph_files.items()},
        "calib_ms": calib_ms(),
    }
