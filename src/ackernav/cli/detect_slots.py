"""``ackernav detect-slots``: drive the aisle with the navigator in the simulator (or replay
a bag: ``--bag FILE``) and list every slot the detector reports, with its pose, size and
what the scene says about it."""

from __future__ import annotations

import argparse
import math
from typing import Any

import numpy as np

from ackernav.cli._common import Commands, add_bag_topic_arguments, emit, positive_float
from ackernav.cli.park import add_trial_arguments, check_common_args, check_rows

__all__ = ["register"]

_DETECTORS = ("scan_gaps", "side_beams")


def register(commands: Commands) -> None:
    """Add ``detect-slots``."""
    d = commands.command("detect-slots", "drive the aisle with the navigator (or replay a "
                         "bag: --bag FILE) and list every slot the detector reports (pose, "
                         "size, free?)")
    _detect_args(d)


def _aisle_goal(world: Any) -> Any:
    from ackernav.missions.park import aisle_goal

    return aisle_goal(world)


def _detect_args(d: argparse.ArgumentParser) -> None:
    """``detect-slots`` arguments: the scene ones (the scene optional with --bag) and the bag's."""
    d.add_argument("scenario", nargs="?", default=None,
                   help="built-in scene or scene file (with --bag: optional, to compare the "
                        "slots with the scene's)")
    d.add_argument("--side", default="both", help="left | right | both sides of the aisle")
    add_trial_arguments(d, " (simulator only)")
    d.add_argument("--detector", default="scan_gaps",
                   help="scan_gaps (ours, on laser odometry) | side_beams (thesis, on wheel "
                        "odometry)")
    d.add_argument("--bag", default=None, help="replay a rosbag2 folder / .mcap / .db3 or a "
                   "ROS 1 .bag instead of driving the simulator")
    add_bag_topic_arguments(d, "with --bag: ")
    d.add_argument("--scan-period-s", type=positive_float, default=0.05,
                   help="with --bag: feed at most one scan per period, as the live search "
                        "does at 20 Hz (0: every scan)")
    d.set_defaults(func=_detect, side_choices=("left", "right", "both"))


def _detect_bag(args: argparse.Namespace, sides: tuple[str, ...]) -> int:
    """``detect-slots --bag FILE``: replay the bag's scans and odometry through the detector
    (:func:`ackernav.missions.detect.detect_in_records`); slots in odom (and map) frames."""
    from ackernav.errors import ConfigError
    from ackernav.interop.bag import read_drive
    from ackernav.missions.detect import DETECTORS, detect_in_records
    from ackernav.progress import Progress

    if args.detector not in DETECTORS:
        raise ConfigError(f"--detector: unknown {args.detector!r}; one of {', '.join(DETECTORS)}")
    if args.side not in args.side_choices:
        raise ConfigError(f"--side: {args.side!r} is not one of {', '.join(args.side_choices)}")
    if not (math.isfinite(args.scan_period_s) and args.scan_period_s >= 0):
        raise ConfigError(f"--scan-period-s: must be >= 0, got {args.scan_period_s}")
    world = None
    if args.scenario is not None:
        from ackernav.world import load_world

        world = load_world(args.scenario)
        check_rows(world, sides)
    drive = read_drive(args.bag, args.scan, args.odom, args.tf, args.odom_frame,
                       args.base_frame)
    m2o = [(t.stamp_ns, (t.x, t.y, t.yaw)) for t in drive.map_to_odom]
    with Progress(len(drive.scans), "detect-slots") as bar:
        rep = detect_in_records(drive.scans, drive.odometry, drive.laser_mount, args.detector,
                                sides, m2o, args.scan_period_s,  # type: ignore[arg-type]
                                on_scan=lambda _k: bar.update())
    rows = [r.to_dict() for r in rep.slots]
    s: dict[str, Any] = {
        "bag": args.bag, "scan_topic": drive.scan_topic, "odometry": drive.odometry_source,
        "laser_mount": list(drive.laser_mount), "map_to_odom": bool(m2o),
        "detector": args.detector, "sides": list(sides), "scans_used": rep.scans_used,
        "scans_outside_odometry": rep.scans_skipped, "duration_s": rep.duration_s,
        "distance_m": rep.distance_m, "reported": len(rows), "slots": rows}
    if world is not None:
        s.update(_bag_vs_scene(world, sides, rows, drive))
    lines = [f"{args.bag} ({args.detector}, {drive.scan_topic}, odometry "
             f"{drive.odometry_source}): {len(rows)} slots in {rep.scans_used} scans, "
             f"{rep.distance_m:.1f} m, {rep.duration_s:.1f} s",
             "  side   x_odom  y_odom  yaw_deg  length_m depth_m  sigma_xy_m   x_map   y_map"]
    for r in rows:
        x, y, yaw = r["pose_odom"]
        sig = r["sigma_xy_yaw"]
        pm = r["pose_map"]
        lines.append(f"  {r['side']:<5} {x:7.2f} {y:7.2f} {math.degrees(yaw):8.1f} "
                     f"{r['length_m']:8.2f} {r['depth_m']:7.2f}  "
                     + (f"{math.hypot(sig[0], sig[1]):9.3f}" if sig else f"{'-':>9}")
                     + (f"  {pm[0]:7.2f} {pm[1]:7.2f}" if pm else "       -       -"))
    if world is not None:
        lines.append(f"  vs {world.name}: {s['matched_free_slots']} free slots matched, "
                     f"{s['false_slots']} false, missed: {', '.join(s['missed_slots']) or '-'}")
    emit(s, args.json, "\n".join(lines))
    return 0


def _bag_vs_scene(world: Any, sides: tuple[str, ...], rows: list[dict[str, Any]],
                  drive: Any) -> dict[str, Any]:
    """Each slot's nearest scene slot by map pose, and the free slots driven past without a
    report (needs map -> odom in the bag)."""
    from ackernav.errors import ConfigError
    from ackernav.geometry.se2 import compose

    if not drive.map_to_odom:
        raise ConfigError("the bag has no map -> odom transform: its slots cannot be compared "
                          "with the scene; run without the scenario")
    last = drive.map_to_odom[-1]
    from ackernav.evaluation.detection import passed_slot

    final = compose(np.array([last.x, last.y, last.yaw]), drive.odometry[-1].pose)
    side_slots = [sl for row in world.parking_rows if row.side in sides for sl in row.slots
                  if passed_slot(sl, final)]
    matched: set[str] = set()
    false = 0
    for r in rows:
        x, y, _ = r["pose_map"]
        near = min(world.slots, key=lambda sl: math.hypot(sl.pose.x - x, sl.pose.y - y))
        err = math.hypot(near.pose.x - x, near.pose.y - y)
        ok = bool(near.free and err <= near.length_m / 2)
        r.update({"scene_slot": near.name, "scene_free": bool(near.free),
                  "centre_error_m": err, "matches_free_slot": ok})
        if ok:
            matched.add(near.name)
        else:
            false += 1
    return {"scenario": world.name, "matched_free_slots": len(matched), "false_slots": false,
            "missed_slots": [sl.name for sl in side_slots if sl.free and sl.name not in matched]}


def _detect(args: argparse.Namespace) -> int:
    from ackernav.errors import ConfigError
    from ackernav.robot.profile import load_profile
    from ackernav.world import load_world

    sides_of = {"both": ("left", "right"), "left": ("left",), "right": ("right",)}
    if args.bag is not None:
        return _detect_bag(args, sides_of.get(args.side, (args.side,)))
    if args.scenario is None:
        raise ConfigError("detect-slots: name a scenario to drive in the simulator, or replay "
                          "a bag with --bag FILE")
    check_common_args(args)
    world = load_world(args.scenario)
    sides: tuple[str, ...] = ("left", "right") if args.side == "both" else (args.side,)
    check_rows(world, sides)
    from ackernav.evaluation.detection import run_slot_search

    s = run_slot_search(world, load_profile(args.profile), sides, detector=args.detector,
                        pose_source=args.pose_source, noise=args.noise, seed=args.seed,
                        max_time_s=args.max_time_s)
    lines = [f"{s['scenario']} ({s['detector']}, {s['pose_source']}): {s['reported']} slots "
             f"reported, {s['false_slots']} false, missed: {', '.join(s['missed_slots']) or '-'}",
             "  side   x_m     y_m    yaw_deg  length_m depth_m  scene slot  free  err_m"]
    for r in s["slots"]:
        x, y, yaw = r["pose_map"]
        lines.append(f"  {r['side']:<5} {x:7.2f} {y:7.2f} {math.degrees(yaw):8.1f} "
                     f"{r['length_m']:8.2f} {r['depth_m']:7.2f}  {r['scene_slot']:<10} "
                     f"{'yes' if r['scene_free'] else 'no':<5} {r['map_error_m']:.3f}")
    emit(s, args.json, "\n".join(lines))
    return 0
