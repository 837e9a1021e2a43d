"""``ackernav park`` (search the aisle, park, classify) and ``ackernav unpark`` (leave a slot
into the aisle) in the simulator (``detect-slots`` is :mod:`ackernav.cli.detect_slots`);
``park --robot can:CHANNEL --laser ros2 --start x,y,yaw`` parks the Hunter instead
(estimated result, no ground truth).

``unpark`` starts the robot centred in a free slot of the scene (or ``--slot``), aligned with
the row and facing the driving direction, with no start perturbation. Its path is the
planned manoeuvre's own leaving path (:func:`ackernav.parking.moves.unpark_moves`, computed
from the slot's geometry as the scene gives it, not measured), tracked move by move with
:class:`ackernav.parking.tracker.SegmentTracker` on laser odometry, re-steering while
standing at each cusp. Success: no contact, every move done, the footprint clear of the
slot on the aisle side and the heading within ``--heading-tolerance-deg`` of the row.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ackernav.cli._common import Commands, emit
from ackernav.parking.slot_spec import check_slot_geometry, parse_slot

__all__ = ["add_trial_arguments", "check_common_args", "check_rows", "parse_slot", "register",
           "run_unpark"]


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
                   help="with --robot can:...: where the robot stands in the scene's map")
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
    u.add_argument("--heading-tolerance-deg", type=float, default=5.0,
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
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--max-time-s", type=float, default=180.0,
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
    from ackernav.errors import ConfigError
    from ackernav.missions.park import ParkingRequest
    from ackernav.robot.profile import load_profile

    check_common_args(args)
    check_robot_spec(args)
    if not is_sim(args):
        return _park_robot(args)
    if args.start is not None:
        raise ConfigError("--start: the simulator starts at the scene's start; --start is for "
                          "--robot can:CHANNEL")
    world, slot = _scene_and_slot(args)
    req = ParkingRequest(world, load_profile(args.profile), args.side, method=args.method,
                         pose_source=args.pose_source, noise=args.noise, seed=args.seed,
                         slot=slot, max_time_s=args.max_time_s)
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
        check_slot_geometry(world, slot)
    return world, slot


def _park_robot(args: argparse.Namespace) -> int:
    """``park --robot can:... --laser ros2 --start x,y,yaw``: the parking mission on the
    Hunter (:func:`ackernav.missions.live_park.park_on_robot`); the result is the
    manoeuvre's status and the estimated pose in the slot (no ground truth on a robot)."""
    from ackernav.cli._robot import check_robot_run, open_can_robot
    from ackernav.errors import ConfigError
    from ackernav.geometry.se2 import parse_pose
    from ackernav.interop.foxglove.arguments import live_view_from_args
    from ackernav.interop.run_sink import RunSink
    from ackernav.io import write_json
    from ackernav.missions.live_park import park_on_robot
    from ackernav.missions.park import ParkingRequest
    from ackernav.robot.profile import load_profile

    check_robot_run(args, "park", "parking", "the scene's map")
    if args.gif:
        raise ConfigError("--gif: the picture needs the simulator's trace; on a robot the run "
                          "is recorded in run/run.mcap")
    world, slot = _scene_and_slot(args)
    start = parse_pose(args.start, "--start")
    profile = load_profile(args.profile)
    req = ParkingRequest(world, profile, args.side, method=args.method,
                         pose_source=args.pose_source, seed=args.seed, slot=slot,
                         max_time_s=args.max_time_s)
    out = Path(args.output)
    robot, bridge = open_can_robot(args, profile)
    live = None
    try:
        live = live_view_from_args(args)
        with RunSink(out, record=bool(args.record), live=live) as sink:
            summary = park_on_robot(robot, req, initial_pose=start, sink=sink)
    finally:
        robot.close()
        if bridge is not None:
            bridge.close()
        if live is not None:
            live.close()
    summary["robot"] = args.robot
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
    from ackernav.interop.foxglove.arguments import live_view_from_args
    from ackernav.missions.park import run_parking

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
def _start_slot(world: Any, side: str, slot_name: str | None,
                slot: tuple[float, ...] | None) -> tuple[str, tuple[float, ...], float]:
    """(name, (x, y, slot_yaw, length, depth), driving yaw) of the slot to leave."""
    from ackernav.errors import ConfigError

    if slot is not None:
        return "given", slot, slot[2]
    side_slots = [s for row in world.parking_rows if row.side == side for s in row.slots]
    if slot_name is not None:
        named = [s for s in side_slots if s.name == slot_name]
        if not named:
            raise ConfigError(f"--slot-name: no slot {slot_name!r} on the {side} side; known: "
                              + ", ".join(s.name for s in side_slots))
        chosen = named[0]
        if not chosen.free:
            raise ConfigError(f"--slot-name: slot {slot_name!r} is occupied ({chosen.occupant})")
    else:
        free = sorted((s for s in side_slots if s.free), key=lambda s: (s.row, s.index))
        clear = [s for s in free if _blocking(world, s) is None]
        if not clear:
            raise ConfigError(f"{world.name}: no free slot on the {side} side to start in"
                              + (" (objects stand in " + ", ".join(s.name for s in free) + ")"
                                 if free else ""))
        chosen = clear[0]
    if slot_name is not None and _blocking(world, chosen) is not None:
        raise ConfigError(f"--slot-name: an object ({_blocking(world, chosen)}) stands in "
                          f"slot {slot_name!r}: the robot cannot start there")
    p = chosen.pose
    # Slot frames point along the row on right rows and against it on left rows.
    drive = p.yaw if side == "right" else p.yaw + math.pi
    return chosen.name, (p.x, p.y, p.yaw, chosen.length_m, chosen.depth_m), drive


def _blocking(world: Any, slot: Any) -> str | None:
    """The obstacle a robot centred in ``slot`` would stand on (None if clear)."""
    from ackernav.geometry.footprint import Footprint
    from ackernav.robot.profile import load_profile

    fp: Footprint = load_profile("hunter2").footprint
    p = slot.pose
    c = fp.center_offset_m
    poly = fp.polygon_at(np.array([p.x - c * math.cos(p.yaw), p.y - c * math.sin(p.yaw),
                                   p.yaw]))
    for ob in world.obstacles:
        if ob.distance(poly) <= 0.0:
            return str(ob.name)
    return None


def _front_reach(world: Any, slot_pose: NDArray[np.float64], length: float,
                 depth: float) -> float:
    """How far (slot frame y) the obstacles at the slot's two ends reach towards the aisle:
    the slot front (``depth / 2``) for separators, more for pillars standing in front."""
    from shapely.affinity import affine_transform
    from shapely.geometry import box

    c, s = math.cos(slot_pose[2]), math.sin(slot_pose[2])
    x0, y0 = float(slot_pose[0]), float(slot_pose[1])
    # World -> slot frame: rotate by -yaw about the slot centre.
    to_slot = [c, s, -s, c, -c * x0 - s * y0, s * x0 - c * y0]
    ends = [box(-length / 2 - 0.3, -depth / 2, -length / 2 + 0.02, depth / 2 + 1.0),
            box(length / 2 - 0.02, -depth / 2, length / 2 + 0.3, depth / 2 + 1.0)]
    reach = depth / 2
    for ob in world.obstacles:
        g = affine_transform(ob.shape(32), to_slot)
        for e in ends:
            part = g.intersection(e)
            if not part.is_empty:
                reach = max(reach, float(part.bounds[3]))
    return reach


def run_unpark(world: Any, profile: Any, side: str, *, slot_name: str | None = None,
               slot: tuple[float, float, float, float, float] | None = None,
               noise: str = "default", seed: int = 0, max_time_s: float = 120.0,
               heading_tolerance_deg: float = 5.0, out_dir: Path | None = None
               ) -> dict[str, Any]:
    """Leave a slot into the aisle in the simulator; return the run record (JSON-ready)."""
    from ackernav.errors import ConfigError
    from ackernav.geometry.se2 import Pose2D, compose, relative, wrap_angle
    from ackernav.io import write_json
    from ackernav.missions.metrics import path_length
    from ackernav.parking.moves import unpark_moves
    from ackernav.parking.planned import PlannedOptions
    from ackernav.parking.region import ParkingRegion
    from ackernav.parking.tracker import SegmentTracker
    from ackernav.robot.interface import SteerCommand
    from ackernav.sim import SimOptions, Simulator
    from ackernav.sim.trace import TraceRecorder
    from ackernav.slam.laser_odometry import LaserOdometry

    t_wall = time.perf_counter()
    name, geom, drive = _start_slot(world, side, slot_name, slot)
    x, y, _, length, depth = geom
    fp = profile.footprint
    po = PlannedOptions()
    c = fp.center_offset_m
    start = Pose2D(x - c * math.cos(drive), y - c * math.sin(drive), float(wrap_angle(drive)))
    slot_pose = np.array([x, y, geom[2]])
    # The slot-frame front of the row: the pillars of a corridor stand in front of the slot.
    front = _front_reach(world, slot_pose, length, depth)
    base = ParkingRegion.for_slot(length, depth, c, po.aisle_m, po.wall_margin_m)
    region = ParkingRegion(base.sx0, base.sx1, base.sy0, front, base.ax0, base.ax1,
                           front + po.aisle_m - po.wall_margin_m, base.margin_m)
    kappa = po.steer_fraction * math.tan(profile.effective_max_central_steer_rad) \
        / profile.wheelbase_m
    lane_y = front + po.aisle_m / 2
    moves = unpark_moves(region, fp, kappa, lane_y=lane_y) or unpark_moves(region, fp, kappa)
    if moves is None:
        raise ConfigError(f"unpark: no leaving path out of a {length:.2f} x {depth:.2f} m slot "
                          f"within the aisle ({po.aisle_m} m assumed)")
    mirror = 1.0 if side == "right" else -1.0
    sim = Simulator(world, profile, SimOptions(noise=noise))
    obs, info = sim.reset(seed, start=start, perturb_start=False)
    m = profile.laser_mount
    lo = LaserOdometry(np.array([m.x_m, m.y_m, m.yaw_rad]))
    target = np.asarray(obs.odom.pose, dtype=float).copy()  # the robot starts on the target

    def to_odom(q: NDArray[np.float64]) -> NDArray[np.float64]:
        q = np.array(q, dtype=float, copy=True)
        q[..., 1] *= mirror
        q[..., 2] *= mirror
        return compose(target, q)

    tracker = SegmentTracker(profile, po.tracker)
    rec = TraceRecorder(fp, np.array([m.x_m, m.y_m, m.yaw_rad]))
    rec.add(obs, info)
    dt, t, gears, last_dir = 0.05, 0.0, 0, 1
    queue = list(moves)
    contacts: list[Any] = []
    settle_until, status = -1.0, "active"
    pose = lo.update(obs.scans[-1], obs.odom.pose) if obs.scans else lo.predict(obs.odom.pose)
    while t < max_time_s:
        if t < settle_until:
            cmd = SteerCommand(0.0, tracker.initial_steer())
        elif not tracker.done:
            cmd = tracker.command(pose, obs.odom.v_mps)
        elif abs(obs.odom.v_mps) > 0.01:
            cmd = SteerCommand(0.0, 0.0)
        elif queue:
            mv = queue.pop(0)
            if mv.direction != last_dir:
                gears += 1
                last_dir = mv.direction
            tracker.set_segment(to_odom(mv.poses), mv.direction)
            settle_until = t + po.steer_settle_s
            cmd = SteerCommand(0.0, tracker.initial_steer())
        else:
            status = "done"
            break
        obs, info = sim.step(cmd, dt)
        t += dt
        rec.add(obs, info)
        scans = [s for s in obs.scans if abs(s.stamp_ns - obs.stamp_ns) < 2_000_000]
        pose = lo.update(scans[-1], obs.odom.pose) if scans else lo.predict(obs.odom.pose)
        if info.contacts:
            contacts.extend(info.contacts)
            status = "contact"
            break
    else:
        status = "timeout"
    final = info.true_pose.as_array()
    corners = fp.corners_at(final)
    rel = np.array([relative(slot_pose, np.array([px, py, 0.0]))[:2] for px, py in corners])
    clear_m = float(rel[:, 1].min() - front)      # footprint's nearest corner past the front
    head = math.degrees(float(wrap_angle(final[2] - drive)))
    ok = status == "done" and not contacts and clear_m > 0 and abs(head) <= heading_tolerance_deg
    trace = rec.trace()
    summary: dict[str, Any] = {
        "scenario": world.name, "side": side, "slot": name, "noise": noise, "seed": seed,
        "pose_source": "laser_odometry", "success": ok, "status": status,
        "contact": [{"obstacle": ct.obstacle, "kind": ct.kind} for ct in contacts],
        "start": start.as_array().tolist(), "final": final.tolist(),
        "heading_error_deg": head, "front_clearance_m": clear_m,
        "lateral_from_row_m": float(relative(slot_pose, final)[1] - front),
        "row_front_m": front - depth / 2,
        "moves": len(moves), "gear_changes": gears, "time_s": t,
        "path_m": path_length(trace.true_poses),
        "wall_s": time.perf_counter() - t_wall,
    }
    summary["realtime_factor"] = t / summary["wall_s"] if summary["wall_s"] > 0 else None
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        write_json(out_dir / "summary.json", summary)
        trace.save(out_dir / "trace.npz")
        from ackernav.viz.run import save_run_png

        save_run_png(world, trace, out_dir / "run.png")
    return summary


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
        check_slot_geometry(world, slot)
    out = Path(args.output) if args.output else None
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
