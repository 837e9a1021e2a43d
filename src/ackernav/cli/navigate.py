"""``ackernav navigate NAME|PATH (--goal x,y,yaw | --route NAME) -o run/``: drive to a goal
(or along a route) in the simulator and write the run folder (summary.json, trace.npz,
run.png, run.gif with ``--gif``, run/run.mcap unless ``--no-record``).

``--robot can:CHANNEL --laser ros2 (--map map.yaml | NAME) --start x,y,yaw`` drives the
Hunter instead (:func:`ackernav.missions.goto.drive`; summary.json and run/run.mcap)."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path
from typing import Any

from ackernav.cli._common import (
    Commands,
    emit,
    non_negative_float,
    non_negative_int,
    positive_float,
)

__all__ = ["register"]


def register(commands: Commands) -> None:
    """Add ``navigate``."""
    p = commands.command("navigate", "drive to a goal or along a route in the simulator "
                         "(plan, follow, replan, recover) and write the run folder")
    p.add_argument("scenario", nargs="?", default=None,
                   help="built-in scene or scene file (on a robot: or --map)")
    target = p.add_mutually_exclusive_group(required=True)
    target.add_argument("--goal", default=None, help="goal pose x,y,yaw (m, m, rad)")
    target.add_argument("--route", default=None, help="route of the scene (start, waypoints, "
                        "goal)")
    p.add_argument("--start", default=None, help="start pose x,y,yaw (default: the scene's or "
                   "the route's)")
    p.add_argument("--controller", default="rpp", help="rpp | mppi (default rpp)")
    p.add_argument("--preset", default=None, help="controller preset (thesis)")
    p.add_argument("--set", dest="params", action="append", default=[], metavar="KEY=VALUE",
                   help="controller option override (repeatable), e.g. lookahead_dist=0.8")
    p.add_argument("--inflation-radius-m", type=non_negative_float, default=None,
                   help="costmap inflation radius (default: the stack's)")
    p.add_argument("--pose-source", default="amcl",
                   help="amcl | odometry | ground_truth (default amcl; ground_truth is for "
                        "debugging in the simulator only)")
    p.add_argument("--noise", default="default", help="default | none | harsh")
    p.add_argument("--stock-localization", action="store_true",
                   help="drive on the pose source's pose as is (stock Nav2: no scan-to-map "
                        "refinement, no smoothing of map -> odom)")
    p.add_argument("--no-perturb", action="store_true",
                   help="start exactly at the start pose (no +-0.2 m / 5 deg perturbation)")
    p.add_argument("--profile", default="hunter2", help="robot profile name or YAML")
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--max-time-s", type=positive_float, default=None,
                   help="cap the simulated time (default: 3x the planned path time)")
    p.add_argument("--gif", action="store_true", help="also write run.gif")
    p.add_argument("--map", dest="map_file", default=None,
                   help="Nav2 map YAML to navigate on (with --robot can:...)")
    from ackernav.cli._robot import add_robot_arguments

    add_robot_arguments(p)
    p.add_argument("--no-record", action="store_true", help="do not write run/run.mcap")
    from ackernav.interop.foxglove.arguments import add_live_arguments

    add_live_arguments(p)
    p.add_argument("--map-source", default="exact", choices=("exact", "slam", "stale"),
                   help="in the simulator, the robot's map: the scene's exact raster "
                        "(default), the map our SLAM builds driving the route (cached in "
                        "~/.cache/ackernav/maps), or a stale map of the scene before seeded "
                        "changes")
    p.add_argument("--map-seed", type=int, default=0,
                   help="seed of the mapping drive / the stale changes")
    p.add_argument("--agents-yield", action="store_true",
                   help="the scene's pedestrians wait for the robot (default: they walk on)")
    p.add_argument("-o", "--output", required=True, help="run folder")
    p.add_argument("--json", action="store_true", help="print one JSON line")
    p.set_defaults(func=_run)


def parse_params(items: list[str]) -> dict[str, Any]:
    """``KEY=VALUE`` strings to a mapping; values are read as YAML scalars."""

    from ackernav.config import parse_yaml
    from ackernav.errors import ConfigError

    out: dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ConfigError(f"--set: expected KEY=VALUE, got {item!r}")
        out[key.strip()] = parse_yaml(value, f"--set {key.strip()}")
    return out


def request_from_args(args: argparse.Namespace) -> Any:
    """The NavigationRequest of the command line, every name and option checked."""
    from ackernav.config import from_mapping
    from ackernav.control import controller_names, make_controller
    from ackernav.errors import ConfigError
    from ackernav.evaluation.navigation import NavigationRequest
    from ackernav.geometry.se2 import parse_pose
    from ackernav.missions.stack import StackOptions
    from ackernav.robot.profile import load_profile
    from ackernav.world import load_world

    if args.scenario is None:
        raise ConfigError("navigate: name a scene (in the simulator, --map needs a robot)")
    world = load_world(args.scenario)
    profile = load_profile(args.profile)
    if args.controller not in controller_names():
        raise ConfigError(f"--controller: unknown {args.controller!r}; known: "
                          f"{', '.join(controller_names())}")
    params = parse_params(args.params)
    make_controller(args.controller, profile, args.preset, params)  # limits, before moving
    mapping: dict[str, Any] = {"controller": args.controller, "preset": args.preset,
                               "pose_source": args.pose_source, "noise": args.noise,
                               "controller_overrides": tuple(sorted(params.items()))}
    if args.stock_localization:
        mapping["pose_smoother"] = {"enabled": False}
        mapping["scan_refiner"] = {"enabled": False}
    if args.inflation_radius_m is not None:
        mapping["inflation_radius_m"] = args.inflation_radius_m
    options = from_mapping(StackOptions, mapping, source="navigate")
    if args.route is not None:
        world.route(args.route)  # unknown route: ConfigError naming the known ones
    goal = parse_pose(args.goal, "--goal") if args.goal is not None else None
    start = parse_pose(args.start, "--start") if args.start is not None else None
    from ackernav.evaluation.map_source import MapRequest, default_cache_dir

    map_req = MapRequest(args.map_source, args.map_seed, cache_dir=default_cache_dir())
    req = NavigationRequest(world, profile, options, seed=args.seed, route=args.route,
                            goal=goal, start=start, perturb_start=not args.no_perturb,
                            map=map_req, agents_yield=args.agents_yield)
    if args.max_time_s is not None:
        if not args.max_time_s > 0:
            raise ConfigError(f"--max-time-s: must be > 0, got {args.max_time_s}")
        req = dataclasses.replace(req, max_time_s=float(args.max_time_s))
    return req


def human_summary(s: dict[str, Any], out: Path) -> str:
    """A few lines: outcome, time, distance, tracking quality, files."""
    def f(key: str, fmt: str, unit: str) -> str:
        v = s.get(key)
        return "-" if v is None else f"{format(v, fmt)}{unit}"

    target = s["route"] or "goal " + ",".join(f"{v:.2f}" for v in s["goal"])
    head = f"{s['scenario']} {target}: {s['outcome']}"
    if s.get("failure_reason"):
        head += f" ({s['failure_reason']})"
    return "\n".join([
        head,
        f"  controller {s['controller']}{' preset ' + s['preset'] if s['preset'] else ''}, "
        f"pose source {s['pose_source']}, noise {s['noise']}, seed {s['seed']}",
        f"  map {s.get('map_source', 'exact')} (agreement with the truth "
        f"{f('map_agreement', '.3f', '')}), pedestrians {s.get('pedestrians', 0)} "
        f"({'waiting' if s.get('agents_yield') else 'walking on'})",
        f"  time {f('sim_time_s', '.1f', ' s')}, path {f('path_length_m', '.1f', ' m')} "
        f"(planned {f('planned_length_m', '.1f', ' m')}), final error "
        f"{f('true_final_error_m', '.3f', ' m')} (true), "
        f"{f('true_final_yaw_error_deg', '.1f', ' deg')}",
        f"  cross-track RMS {f('cross_track_rms_m', '.3f', ' m')}, steering reversals "
        f"{f('steer_reversals_per_10m', '.2f', ' per 10 m')}, min clearance "
        f"{f('min_clearance_m', '.2f', ' m')}",
        f"  collisions {s['collision_count']}, recoveries {s['recovery_count']}, replans "
        f"{s['replans']}, real-time factor {f('realtime_factor', '.1f', 'x')}",
        f"  written to {out}/",
    ])


def _run(args: argparse.Namespace) -> int:
    from ackernav.cli._robot import check_robot_spec, is_sim
    from ackernav.errors import ConfigError
    from ackernav.evaluation.navigation import run_navigation
    from ackernav.interop.foxglove.arguments import live_view_from_args

    check_robot_spec(args)
    if not is_sim(args):
        return _run_robot(args)
    if args.map_file is not None:
        raise ConfigError("--map: the simulator navigates its scene; --map is for --robot "
                          "can:CHANNEL")
    req = request_from_args(args)
    out = Path(args.output)
    live = live_view_from_args(args)
    try:
        summary = run_navigation(req, out, gif=args.gif, record=not args.no_record, live=live)
    finally:
        if live is not None:
            live.close()
    if not args.no_record:
        summary["bag"] = str(out / "run" / "run.mcap")
    emit(summary, args.json, human_summary(summary, out))
    return 0


def robot_request(args: argparse.Namespace) -> dict[str, Any]:
    """Map, goal, waypoints, start, profile and options of ``navigate --robot``, checked."""
    from ackernav.cli._robot import check_robot_run
    from ackernav.config import from_mapping
    from ackernav.control import controller_names, make_controller
    from ackernav.errors import ConfigError
    from ackernav.geometry.se2 import parse_pose
    from ackernav.missions.stack import StackOptions
    from ackernav.robot.profile import load_profile

    check_robot_run(args, "navigate", "navigation", "the map")
    if (args.scenario is None) == (args.map_file is None):
        raise ConfigError("navigate --robot: give either a scene or --map map.yaml")
    profile = load_profile(args.profile)
    if args.controller not in controller_names():
        raise ConfigError(f"--controller: unknown {args.controller!r}; known: "
                          f"{', '.join(controller_names())}")
    params = parse_params(args.params)
    make_controller(args.controller, profile, args.preset, params)
    mapping: dict[str, Any] = {"controller": args.controller, "preset": args.preset,
                               "pose_source": args.pose_source,
                               "controller_overrides": tuple(sorted(params.items()))}
    if args.inflation_radius_m is not None:
        mapping["inflation_radius_m"] = args.inflation_radius_m
    options = from_mapping(StackOptions, mapping, source="navigate")
    waypoints: tuple[Any, ...] = ()
    if args.map_file is not None:
        if args.route is not None:
            raise ConfigError("--route needs a scene; with --map give --goal")
        from ackernav.missions.common import load_static_map

        where: Any = load_static_map(args.map_file)
        goal = parse_pose(args.goal, "--goal")
    else:
        from ackernav.world import load_world

        where = load_world(args.scenario)
        if args.route is not None:
            route = where.route(args.route)
            goal, waypoints = route.goal, route.waypoints
        else:
            goal = parse_pose(args.goal, "--goal")
    if args.max_time_s is not None and not args.max_time_s > 0:
        raise ConfigError(f"--max-time-s: must be > 0, got {args.max_time_s}")
    return {"map": where, "goal": goal, "waypoints": waypoints, "profile": profile,
            "options": options, "start": parse_pose(args.start, "--start")}


def _run_robot(args: argparse.Namespace) -> int:
    """``navigate --robot can:...``: the live mission on the Hunter."""
    from ackernav.cli._robot import open_can_robot
    from ackernav.interop.foxglove.arguments import live_view_from_args
    from ackernav.interop.run_sink import RunSink
    from ackernav.io import write_json
    from ackernav.missions.goto import drive

    r = robot_request(args)
    out = Path(args.output)
    robot, bridge = open_can_robot(args, r["profile"])
    live = None
    try:
        live = live_view_from_args(args)
        sink = RunSink(out, record=not args.no_record, live=live)
        with sink:
            summary = drive(robot, r["map"], r["goal"], r["options"], initial_pose=r["start"],
                            waypoints=r["waypoints"], seed=args.seed, sink=sink,
                            max_time_s=args.max_time_s or 600.0)
    finally:
        robot.close()
        if bridge is not None:
            bridge.close()
        if live is not None:
            live.close()
    summary["robot"] = args.robot
    if not args.no_record:
        summary["bag"] = str(out / "run" / "run.mcap")
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "summary.json", summary)
    emit(summary, args.json,
         f"{args.robot}: {summary['outcome_estimate']} (the robot's own estimate)"
         + (f" ({summary['failure_reason']})" if summary["failure_reason"] else "")
         + f" after {summary['time_s']:.1f} s, odometry {summary['odometry_distance_m']:.2f} m;"
         f" written to {out}/")
    return 0
