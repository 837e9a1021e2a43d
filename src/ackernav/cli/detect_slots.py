"""``ackernav detect-slots``: drive the aisle with the navigator in the simulator (or replay
a bag: ``--bag FILE``) and list every slot the detector reports, with its pose, size and
what the scene says about it."""

from __future__ import annotations

import argparse
import math
import time
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ackernav.cli._common import Commands, add_bag_topic_arguments, emit
from ackernav.cli.park import add_trial_arguments, check_common_args, check_rows

__all__ = ["register", "run_slot_search"]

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


def run_slot_search(world: Any, profile: Any, sides: tuple[str, ...], *,
                    detector: str = "scan_gaps", pose_source: str = "amcl",
                    noise: str = "default", seed: int = 0, max_time_s: float = 180.0,
                    search_speed_mps: float = 0.4) -> dict[str, Any]:
    """Drive to the aisle end as the parking mission's search does, feeding the detector
    (scan_gaps on laser odometry, side_beams on wheel odometry); list every slot reported,
    its map-frame pose (through the pose source's estimate when it was reported) and what
    the scene says about it."""
    from ackernav.errors import ConfigError
    from ackernav.geometry.se2 import compose, inverse
    from ackernav.missions.stack import StackOptions, build_stack
    from ackernav.parking.scan_gaps import ScanGapsDetector
    from ackernav.parking.side_beams import SideBeamsDetector, SideBeamsOptions
    from ackernav.slam.laser_odometry import LaserOdometry

    if detector not in _DETECTORS:
        raise ConfigError(f"--detector: unknown {detector!r}; one of {', '.join(_DETECTORS)}")
    t_wall = time.perf_counter()
    opts = StackOptions(controller="rpp", pose_source=pose_source, noise=noise,
                        controller_overrides=(("desired_linear_vel", search_speed_mps),))
    stack, obs, info = build_stack(world, profile, opts, seed)
    sim, nav = stack.sim, stack.navigator
    origin = sim.odom_origin.as_array()            # ground truth: evaluation only
    lo = LaserOdometry(stack.laser_mount)
    ours = detector == "scan_gaps"
    det: Any = (ScanGapsDetector(sides=sides) if ours  # type: ignore[arg-type]
                else SideBeamsDetector(SideBeamsOptions(sides=sides)))
    nav.start(_aisle_goal(world), t_s=0.0)
    t, dt = 0.0, 1.0 / opts.navigator.controller_frequency
    v_meas = (0.0, 0.0)
    found: list[tuple[Any, NDArray[np.float64]]] = []
    contacts: list[Any] = []
    while t < max_time_s:
        pose_map = stack.estimate(obs, info)
        scans = [s for s in obs.scans if abs(s.stamp_ns - obs.stamp_ns) < 2_000_000]
        lo_pose = lo.update(scans[-1], obs.odom.pose) if scans else lo.predict(obs.odom.pose)
        det_pose = lo_pose if ours else obs.odom.pose
        map_from_det = compose(pose_map, inverse(np.asarray(det_pose, dtype=float)))
        for scan in scans:
            for slot in det.update(scan, det_pose):
                found.append((slot, map_from_det))
        cmd = nav.tick(t, pose_map, v_meas, obs.scans)
        if nav.status != "active":
            break
        obs, info = sim.step(cmd, dt)
        t += dt
        v_meas = (obs.odom.v_mps, obs.odom.omega_radps)
        if info.contacts:
            contacts.extend(info.contacts)
            break
    final = det.estimate() if ours else []
    rows = [_slot_row(world, s, tf, origin, final) for s, tf in found]
    passed = [s for row in world.parking_rows if row.side in sides for s in row.slots
              if _passed(s, origin, info.true_pose.as_array())]
    matched = {r["scene_slot"] for r in rows if r["matches_free_slot"]}
    return {
        "scenario": world.name, "sides": list(sides), "detector": detector,
        "pose_source": pose_source, "noise": noise, "seed": seed,
        "slots": rows, "reported": len(rows),
        "false_slots": sum(1 for r in rows if not r["matches_free_slot"]),
        "free_slots_passed": [s.name for s in passed if s.free],
        "missed_slots": [s.name for s in passed if s.free and s.name not in matched],
        "navigator_status": nav.status,
        "contacts": [{"obstacle": ct.obstacle, "kind": ct.kind} for ct in contacts],
        "sim_time_s": t, "wall_s": time.perf_counter() - t_wall,
    }


def _passed(slot: Any, origin: NDArray[np.float64], final: NDArray[np.float64]) -> bool:
    """True if the robot's laser (at 90 deg) has swept past the slot's far end."""
    from ackernav.geometry.se2 import relative

    rel = relative(final, np.array([slot.pose.x, slot.pose.y, 0.0]))
    return bool(rel[0] + slot.length_m / 2 < 0.3)


def _slot_row(world: Any, slot: Any, map_from_det: NDArray[np.float64],
              origin: NDArray[np.float64], final: list[Any]) -> dict[str, Any]:
    from ackernav.geometry.se2 import compose, wrap_angle

    best = slot
    same = [f for f in final if f.side == slot.side]
    if same:
        near = min(same, key=lambda f: math.hypot(f.pose.x - slot.pose.x, f.pose.y - slot.pose.y))
        if math.hypot(near.pose.x - slot.pose.x, near.pose.y - slot.pose.y) < 0.5:
            best = near
    est = compose(map_from_det, best.pose.as_array())
    true_c = compose(origin, best.pose.as_array())     # where it really is (evaluation)
    scene = min(world.slots, key=lambda s: math.hypot(s.pose.x - true_c[0], s.pose.y - true_c[1]))
    dist = math.hypot(scene.pose.x - true_c[0], scene.pose.y - true_c[1])
    return {
        "side": slot.side, "pose_map": [float(est[0]), float(est[1]),
                                        float(wrap_angle(est[2]))],
        "length_m": float(best.length_m), "depth_m": float(best.depth_m),
        "sigma": list(best.sigma), "stamp_ns": int(slot.stamp_ns),
        "scene_slot": scene.name, "scene_free": bool(scene.free),
        "scene_length_m": float(scene.length_m), "centre_error_m": dist,
        "map_error_m": math.hypot(est[0] - true_c[0], est[1] - true_c[1]),
        "matches_free_slot": bool(scene.free and dist <= scene.length_m / 2),
    }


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
    d.add_argument("--scan-period-s", type=float, default=0.05,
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
    final = compose(np.array([last.x, last.y, last.yaw]), drive.odometry[-1].pose)
    side_slots = [sl for row in world.parking_rows if row.side in sides for sl in row.slots
                  if _passed(sl, final, final)]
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
