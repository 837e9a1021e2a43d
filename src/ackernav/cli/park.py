"""``ackernav park`` (search the aisle, park, classify) and ``ackernav unpark`` (leave a slot
into the aisle) in the simulator (``detect-slots`` is :mod:`ackernav.cli.detect_slots`);
``park --robot can:CHANNEL --laser ros2 --start x,y,yaw`` parks the Hunter instead
(estimated result, no ground truth).

``unpark`` starts the robot centred in a free slot of the scene (or ``--slot``), aligned with
the row and facing the driving direction, with no start perturbation; the unpark mission
(:mod:`ackernav.missions.unpark`) leaves it and the evaluator (:mod:`ackernav.evaluation.unpark`)
judges it on the truth: no contact, every move done, the footprint clear of the slot on the
aisle side and the heading within ``--heading-tolerance-deg`` of the row.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from ackernav.cli._common import Commands, emit, non_negative_int, positive_float
from ackernav.parking.slot_spec import check_slot_geometry, parse_slot

__all__ = ["add_trial_arguments", "check_common_args", "check_rows", "parse_slot", "register"]


def register(commands: Commands) -> None:
    """Add ``park`` and ``unpark``."""
    p = commands.command("park", "drive the aisle, find a free slot with the laser and park "
                         "in it (or in --slot); write the run folder")
    _scene_args(p, side_choices=("left", "right"))
    p.add_argument("--method", default="planned", help="planned (ours) | scripted (thesis)")
    p.add_argument("--slot", default=None, metavar="X,Y,YAW,LENGTH,DEPTH",
                   help="park in this slot (map frame; yaw along the row in the driving "
                        "direction) without searching")
    p.add_argument("--gif", action="store_true", help="also write run.gif")
    p.add_argument("--no-record", dest="record", action="store_false",
                   help="do not write run/run.mcap (a rosbag2 of the standard topics)")
    from ackernav.cli._robot import add_robot_arguments

    add_robot_arguments(p)
    p.add_argument("--start", default=None, metavar="X,Y,YAW",
                   help="where the robot starts (the scene's map frame); in the simulator "
                        "default the scene's start, on a robot required")
    from ackernav.interop.foxglove.arguments import add_live_arguments

    add_live_arguments(p)
    p.add_argument("-o", "--output", required=True, help="run folder")
    p.set_defaults(func=_park)

    u = commands.command("unpark", "start parked in a slot and leave it into the aisle "
                         "(the planned manoeuvre's leaving path, closed loop)")
    _scene_args(u, side_choices=("left", "right"))
    u.add_argument("--slot-name", default=None, help="scene slot to start in (default: the "
                   "first free slot on the side)")
    u.add_argument("--slot", default=None, metavar="X,Y,YAW,LENGTH,DEPTH",
                   help="start in this slot instead (map frame)")
    u.add_argument("--heading-tolerance-deg", type=positive_float, default=5.0,
                   help="final heading error allowed against the row (default 5)")
    u.add_argument("-o", "--output", default=None, help="run folder (summary.json, trace.npz, "
                   "run.png)")
    u.set_defaults(func=_unpark)


def _scene_args(p: argparse.ArgumentParser, side_choices: tuple[str, ...],
                side_default: str | None = None) -> None:
    p.add_argument("scenario", help="built-in scene or scene file")
    p.add_argument("--side", required=side_default is None, default=side_default,
                   help=" | ".join(side_choices) + " side of the aisle")
    add_trial_arguments(p)
    p.set_defaults(side_choices=side_choices)


def add_trial_arguments(p: argparse.ArgumentParser, note: str = "") -> None:
    """``--pose-source --noise --profile --seed --max-time-s --json`` of a parking-row trial
    (checked by :func:`check_common_args`); ``note`` ends the first two help texts."""
    p.add_argument("--pose-source", default="amcl",
                   help=f"ground_truth | odometry | amcl (default amcl){note}")
    p.add_argument("--noise", default="default", help=f"default | none | harsh{note}")
    p.add_argument("--profile", default="hunter2", help="robot profile name or YAML")
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--max-time-s", type=positive_float, default=180.0,
                   help="cap the simulated time (default 180)")
    p.add_argument("--json", action="store_true", help="print one JSON line")


# Argument checks -----------------------------------------------------------------------------
def check_common_args(args: argparse.Namespace) -> None:
    """``--side``, ``--pose-source``, ``--noise`` and ``--max-time-s`` of the scene commands."""
    from ackernav.errors import ConfigError
    from ackernav.missions.stack import POSE_SOURCES

    if args.side not in args.side_choices:
        raise ConfigError(f"--side: {args.side!r} is not one of {', '.join(args.side_choices)}")
    if args.pose_source not in POSE_SOURCES:
        raise ConfigError(f"--pose-source: unknown {args.pose_source!r}; one of "
                          f"{', '.join(POSE_SOURCES)}")
    if args.noise not in ("default", "none", "harsh"):
        raise ConfigError(f"--noise: unknown {args.noise!r}; one of default, none, harsh")
    if not args.max_time_s > 0:
        raise ConfigError(f"--max-time-s: must be > 0, got {args.max_time_s}")


def check_rows(world: Any, sides: tuple[str, ...]) -> None:
    """The scene must have a parking row on at least one of ``sides``."""
    from ackernav.errors import ConfigError

    if not world.parking_rows:
        raise ConfigError(f"{world.name}: scenario has no parking row")
    have = {row.side for row in world.parking_rows}
    missing = [s for s in sides if s not in have]
    if missing and len(missing) == len(sides):
        raise ConfigError(f"{world.name}: no slots on the {missing[0]} side; rows on: "
                          + ", ".join(sorted(have)))


# park -----------------------------------------------------------------------------------------
def _park(args: argparse.Namespace) -> int:
    from ackernav.cli._robot import check_robot_spec, is_sim
    from ackernav.evaluation.parking import ParkingRequest
    from ackernav.geometry.se2 import parse_pose
    from ackernav.robot.profile import load_profile

    check_common_args(args)
    check_robot_spec(args)
    if not is_sim(args):
        return _park_robot(args)
    world, slot = _scene_and_slot(args)
    start = parse_pose(args.start, "--start") if args.start is not None else None
    req = ParkingRequest(world, load_profile(args.profile), args.side, method=args.method,
                         pose_source=args.pose_source, noise=args.noise, seed=args.seed,
                         slot=slot, max_time_s=args.max_time_s, start=start)
    out = Path(args.output)
    summary = run_parking_with_sink(args, req, out)
    summary["run_folder"] = str(out)
    emit(summary, args.json, _park_text(summary, out))
    return 0


def _scene_and_slot(args: argparse.Namespace) -> tuple[Any, Any]:
    """The scene with a row on ``--side`` and the checked ``--slot`` (None without one), for a
    known ``--method``."""
    from ackernav.errors import ConfigError
    from ackernav.world import load_world

    if args.method not in ("planned", "scripted"):
        raise ConfigError(f"--method: unknown {args.method!r}; one of planned, scripted")
    world = load_world(args.scenario)
    check_rows(world, (args.side,))
    slot = parse_slot(args.slot) if args.slot is not None else None
    if slot is not None:
        from ackernav.robot.profile import load_profile

        check_slot_geometry(world, slot, footprint=load_profile(args.profile).footprint)
    return world, slot


def _park_robot(args: argparse.Namespace) -> int:
    """``park --robot can:... --laser ros2 --start x,y,yaw``: the parking mission on the
    Hunter (:func:`ackernav.missions.park.park_on_robot`); the result is the
    manoeuvre's status and the estimated pose in the slot (no ground truth on a robot)."""
    from ackernav.cli._robot import check_robot_run, open_can_robot
    from ackernav.errors import ConfigError
    from ackernav.geometry.se2 import parse_pose
    from ackernav.interop.foxglove.arguments import live_view_from_args
    from ackernav.interop.run_sink import RunSink
    from ackernav.io import write_json
    from ackernav.missions.common import load_static_map
    from ackernav.missions.park import ParkingTask, aisle_goal, park_on_robot
    from ackernav.robot.profile import load_profile

    check_robot_run(args, "park", "parking", "the scene's map")
    if args.gif:
        raise ConfigError("--gif: the picture needs the simulator's trace; on a robot the run "
                          "is recorded in run/run.mcap")
    world, slot = _scene_and_slot(args)
    start = parse_pose(args.start, "--start")
    profile = load_profile(args.profile)
    task = ParkingTask(args.side, aisle_goal(world), args.method, slot)
    out = Path(args.output)
    robot, bridge = open_can_robot(args, profile)
    live = None
    try:
        live = live_view_from_args(args)
        with RunSink(out, record=bool(args.record), live=live) as sink:
            summary = park_on_robot(robot, load_static_map(world), task, initial_pose=start,
                                    pose_source=args.pose_source, seed=args.seed,
                                    max_time_s=args.max_time_s, sink=sink)
    finally:
        robot.close()
        if bridge is not None:
            bridge.close()
        if live is not None:
            live.close()
    summary["robot"] = args.robot
    summary["scenario"] = world.name
    if args.record:
        summary["bag"] = str(out / "run" / "run.mcap")
    summary["run_folder"] = str(out)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "summary.json", summary)
    emit(summary, args.json, _park_robot_text(summary, out))
    return 0


def _park_robot_text(s: dict[str, Any], out: Path) -> str:
    def f(key: str, fmt: str) -> str:
        v = s.get(key)
        return "-" if v is None else format(v, fmt)

    return "\n".join([
        f"{s['robot']} {s['scenario']} {s['side']} ({s['method']}, {s['pose_source']}): "
        f"manoeuvre {s['manoeuvre_status']}"
        + (f" ({s['manoeuvre_reason']})" if s["manoeuvre_reason"] else "")
        + (f"; {s['failure_reason']}" if s["failure_reason"] else ""),
        f"  ESTIMATED in the slot (no ground truth on the robot): heading "
        f"{f('estimated_heading_error_deg', '.2f')} deg, lateral "
        f"{f('estimated_lateral_offset_m', '.3f')} m, longitudinal "
        f"{f('estimated_longitudinal_offset_m', '.3f')} m"
        + (" (within the 'correct' bounds)" if s["estimated_within_correct_bounds"] else ""),
        f"  slot {s['slot_source'] or 'not found'}, gear changes {s['gear_changes']}, "
        f"{f('mission_time_s', '.1f')} s; written to {out}/",
    ])


def run_parking_with_sink(args: argparse.Namespace, req: Any, out: Path,
                          **kw: Any) -> dict[str, Any]:
    """``run_parking`` recording run/run.mcap (unless ``--no-record``) and serving
    ``--foxglove``."""
    from ackernav.evaluation.parking import run_parking
    from ackernav.interop.foxglove.arguments import live_view_from_args

    record = bool(getattr(args, "record", True))
    live = live_view_from_args(args)
    if live is None and not record:
        return run_parking(req, out_dir=out, gif=bool(getattr(args, "gif", False)), **kw)
    from ackernav.interop.run_sink import RunSink

    try:
        with RunSink(out, record=record, live=live) as sink:
            summary = run_parking(req, out_dir=out, gif=bool(getattr(args, "gif", False)),
                                  sink=sink, **kw)
    finally:
        if live is not None:
            live.close()
    if record:
        summary["bag"] = str(out / "run" / "run.mcap")
    return summary


def _park_text(s: dict[str, Any], out: Path) -> str:
    def f(key: str, fmt: str) -> str:
        v = s.get(key)
        return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else \
            format(v, fmt)

    head = (f"{s['scenario']} {s['side']} ({s['method']}, {s['pose_source']}): {s['outcome']}"
            + (f" ({s['contact_side']})" if s.get("contact_side") else "")
            + (f" in {s['slot']}" if s.get("slot") else ""))
    return "\n".join([
        head,
        f"  heading {f('heading_error_deg', '.2f')} deg, lateral "
        f"{f('lateral_offset_m', '.3f')} m, longitudinal {f('longitudinal_offset_m', '.3f')} m, "
        f"clearance {f('min_clearance_m', '.3f')} m",
        f"  detected {s['detected']} (length {f('detected_length_m', '.2f')} m, depth "
        f"{f('detected_depth_m', '.2f')} m), missed {s['missed_slots']}, false "
        f"{s['false_slots']}",
        f"  manoeuvre {s['manoeuvre_status']}: {s['manoeuvre_reason']}; gear changes "
        f"{s['gear_changes']}, time {f('time_s', '.1f')} s, path {f('manoeuvre_path_m', '.2f')} m",
        f"  simulated {f('sim_time_s', '.1f')} s in {f('wall_s', '.1f')} s (x"
        f"{f('realtime_factor', '.1f')}); run folder {out}",
    ])


# unpark ---------------------------------------------------------------------------------------
def _unpark(args: argparse.Namespace) -> int:
    from ackernav.errors import ConfigError
    from ackernav.robot.profile import load_profile
    from ackernav.world import load_world

    check_common_args(args)
    if not 0 < args.heading_tolerance_deg <= 90:
        raise ConfigError(f"--heading-tolerance-deg: must be in (0, 90], got "
                          f"{args.heading_tolerance_deg}")
    world = load_world(args.scenario)
    check_rows(world, (args.side,))
    slot = parse_slot(args.slot) if args.slot is not None else None
    if slot is not None:
        check_slot_geometry(world, slot, footprint=load_profile(args.profile).footprint)
    out = Path(args.output) if args.output else None
    from ackernav.evaluation.unpark import run_unpark

    s = run_unpark(world, load_profile(args.profile), args.side, slot_name=args.slot_name,
                   slot=slot, noise=args.noise, seed=args.seed, max_time_s=args.max_time_s,
                   heading_tolerance_deg=args.heading_tolerance_deg, out_dir=out)
    text = (f"{s['scenario']} {s['side']} unpark from {s['slot']}: "
            f"{'success' if s['success'] else 'FAILED'} ({s['status']})\n"
            f"  heading {s['heading_error_deg']:.2f} deg, footprint {s['front_clearance_m']:.2f}"
            f" m past the row front, {s['moves']} moves, {s['gear_changes']} gear changes, "
            f"{s['time_s']:.1f} s, path {s['path_m']:.2f} m")
    emit(s, args.json, text)
    return 0 if s["success"] else 1
