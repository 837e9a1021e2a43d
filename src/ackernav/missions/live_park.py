"""Park on any ``Robot`` (the Hunter over CAN, a ROS 2 robot, the simulator as a ``Robot``).

The parking mission of :func:`ackernav.missions.park.run_parking`, ticked with
``robot.step``: the navigator drives the aisle (or a known slot is taken after
``known_slot_after_m``), the detector reads the newest scan of each tick on laser odometry
(``planned``) or wheel odometry (``scripted``), and the manoeuvre parks behind the same
tight collision monitor. There is no ground truth on a robot: the result is the
manoeuvre's own status and the *estimated* final pose in the slot (pose source and
manoeuvre frame), never an outcome class.
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ackernav.errors import ConfigError
from ackernav.geometry.se2 import Pose2D, compose, inverse, relative
from ackernav.missions.detect import make_detector
from ackernav.missions.live import NoScansError, TickHook, load_static_map, record_tick
from ackernav.missions.park import (
    ParkingRequest,
    _known_slot,
    _monitored,
    _parking_memory,
    aisle_goal,
    make_manoeuvre,
    parking_monitor,
)
from ackernav.missions.stack import NavParts, StackOptions, build_navigation
from ackernav.navigation.scan_refiner import ScanRefinerOptions
from ackernav.parking.detection import DetectedSlot
from ackernav.parking.outcome import OutcomeBounds
from ackernav.robot.interface import Observation, Robot, SteerCommand, Twist

__all__ = ["estimated_offsets", "park_on_robot"]

#: Why the offsets in the summary are estimates.
ESTIMATE_NOTE = ("no ground truth on a robot: offsets and final pose are the robot's own "
                 "estimate (manoeuvre frame and pose source), not a measured outcome")


def estimated_offsets(slot_pose: NDArray[np.float64], side: str, centre_offset_m: float,
                      pose: NDArray[np.float64]) -> tuple[float, float, float]:
    """(longitudinal m, lateral m towards the aisle, heading deg mod 180) of the footprint
    centre of ``pose`` in a detected slot (heading along the driving direction), all in one
    frame; the same measures as :func:`ackernav.parking.outcome.slot_offsets`."""
    p = np.asarray(pose, dtype=float)
    centre = np.array([p[0] + centre_offset_m * math.cos(p[2]),
                       p[1] + centre_offset_m * math.sin(p[2]), p[2]])
    rel = relative(np.asarray(slot_pose, dtype=float), centre)
    sign = 1.0 if side == "right" else -1.0   # detected slots: +y is the aisle on the right
    head = (float(rel[2]) + math.pi / 2) % math.pi - math.pi / 2
    return sign * float(rel[0]), sign * float(rel[1]), math.degrees(head)


def _check(robot: Robot, req: ParkingRequest, initial_pose: Pose2D, scan_timeout_s: float,
           grid: Any) -> None:
    if req.pose_source == "ground_truth":
        raise ConfigError("pose_source: 'ground_truth' exists only in the simulator; use "
                          "odometry or amcl on a robot")
    if req.method not in ("planned", "scripted"):
        raise ConfigError(f"method: {req.method!r} is not one of planned, scripted")
    if req.side not in {row.side for row in req.world.parking_rows}:
        raise ConfigError(f"{req.world.name}: no parking row on the {req.side} side")
    if robot.profile != req.profile:
        raise ConfigError("park_on_robot: the request's profile is not the robot's")
    if not (math.isfinite(req.max_time_s) and req.max_time_s > 0):
        raise ConfigError(f"max_time_s: must be a positive number, got {req.max_time_s}")
    if not scan_timeout_s > 0:
        raise ConfigError(f"scan_timeout_s: must be > 0, got {scan_timeout_s}")
    x0, x1, y0, y1 = grid.geometry.extent
    if not (x0 <= initial_pose.x <= x1 and y0 <= initial_pose.y <= y1):
        raise ConfigError(f"initial pose {initial_pose} is outside the map")


def park_on_robot(robot: Robot, req: ParkingRequest, *, initial_pose: Pose2D,
                  initial_observation: Observation | None = None, sink: Any = None,
                  scan_timeout_s: float = 2.0, on_tick: TickHook | None = None
                  ) -> dict[str, Any]:
    """Run the parking mission of ``req`` on ``robot`` from ``initial_pose`` (map frame of
    ``req.world``); return the summary (JSON-ready). ``req.noise`` is not used. ``sink``
    (a RunSink) gets every tick, ``on_tick(t, obs, pose, cmd)`` each command before it is
    sent. The robot is stopped at the end, also on errors."""
    prof = req.profile
    opts = StackOptions(controller="rpp", pose_source=req.pose_source, perturb_start=False,
                        controller_overrides=(("desired_linear_vel", req.search_speed_mps),),
                        scan_refiner=ScanRefinerOptions(enabled=False))
    grid = load_static_map(req.world, opts.map_resolution_m)
    _check(robot, req, initial_pose, scan_timeout_s, grid)
    # As run_parking: the navigator drives the aisle on the pose source's pose as is (no
    # nav_pose), so /tf records the pose source's map -> odom.
    parts = dataclasses.replace(build_navigation(grid, prof, opts, req.seed, initial_pose),
                                nav_pose=None)
    nav, source = parts.navigator, parts.pose_source
    from ackernav.slam.laser_odometry import LaserOdometry

    lo = LaserOdometry(parts.laser_mount)
    planned = req.method == "planned"
    detector: Any = make_detector("scan_gaps" if planned else "side_beams", (req.side,),
                                  parts.laser_mount)

    manoeuvre: Any = make_manoeuvre(req.method, prof, detector)
    monitor = parking_monitor(prof)
    dt = 1.0 / opts.navigator.controller_frequency
    t_wall = time.perf_counter()
    t, ticks, travelled, last_scan_t = 0.0, 0, 0.0, 0.0
    phase, reason = "search", ""
    reported: list[DetectedSlot] = []
    chosen: DetectedSlot | None = None
    t_handover = math.nan
    monitor_stops = 0
    pose_map = initial_pose.as_array()
    det_pose = np.zeros(3)
    try:
        obs = initial_observation or robot.step(Twist(0.0, 0.0), 0.0)
        source.reset_at(initial_pose, obs)
        if sink is not None:
            sink.static_tf(prof)
        nav.start(aisle_goal(req.world), t_s=0.0)
        start_xy = np.asarray(obs.odom.pose[:2], dtype=float).copy()
        v_meas = (0.0, 0.0)
        while ticks * dt < req.max_time_s - 1e-9:
            pose_map = np.asarray(source.update(obs, None), dtype=float)
            # The newest scan of the tick (the simulator mission's scan at the tick's stamp).
            scans = list(obs.scans[-1:])
            if scans:
                last_scan_t = t
            elif t - last_scan_t > scan_timeout_s:
                raise NoScansError(
                    f"no laser scan for {scan_timeout_s} s: parking needs a laser (on the "
                    "Hunter: --laser ros2 with urg_node publishing /scan); robot stopped")
            lo_pose = lo.update(scans[-1], obs.odom.pose) if scans else lo.predict(obs.odom.pose)
            det_pose = np.asarray(lo_pose if planned else obs.odom.pose, dtype=float)
            if phase == "search":
                for scan in scans:
                    reported.extend(s for s in detector.update(scan, det_pose)
                                    if s.side == req.side)
                if req.slot is not None:
                    moved = float(np.hypot(*(obs.odom.pose[:2] - start_xy)))
                    if chosen is None and moved >= req.known_slot_after_m:
                        chosen = _known_slot(req, compose(pose_map, inverse(det_pose)))
                elif chosen is None and reported:
                    chosen = reported[0]
                if chosen is not None:
                    phase, t_handover = "park", t
                    manoeuvre.start(chosen, det_pose, t)
            if phase == "search":
                cmd: Twist | SteerCommand = nav.tick(t, pose_map, v_meas, obs.scans)
                if nav.status != "active":
                    reason = nav.failure_reason or f"navigator {nav.status} without a slot"
                    break
            else:
                if planned:
                    for scan in scans:
                        detector.update(scan, det_pose, report=False)
                cmd = manoeuvre.tick(t, det_pose, obs.odom, obs.scans)
                if planned:
                    memory = _parking_memory(detector, det_pose, obs.scans, parts.laser_mount)
                    cmd, stopped = _monitored(cmd, monitor, nav, pose_map, obs.scans, prof,
                                              parts, points_base=memory)
                    monitor_stops += stopped
                    nav.sense(t, pose_map, obs.scans)
                if manoeuvre.status != "active" and abs(obs.odom.v_mps) < 1e-3:
                    break
            if on_tick is not None:
                on_tick(t, obs, pose_map, cmd)
            prev = obs.odom.pose
            obs = robot.step(cmd, dt)
            ticks += 1
            t = ticks * dt
            travelled += float(np.hypot(*(obs.odom.pose[:2] - prev[:2])))
            v_meas = (obs.odom.v_mps, obs.odom.omega_radps)
            if sink is not None:
                _record(sink, obs, pose_map, cmd, parts, prof,
                        compose(pose_map, inverse(det_pose)),
                        reported if chosen is None else [chosen])
        else:
            reason = f"timeout after {t:.1f} s"
    finally:
        robot.stop()
    return _summary(req, parts, manoeuvre, chosen, pose_map, det_pose, reason,
                    {"mission_time_s": t, "ticks": ticks, "odometry_distance_m": travelled,
                     "time_s": (t - t_handover) if chosen is not None else None,
                     "monitor_stop_ticks": monitor_stops, "reported_slots": len(reported),
                     "wall_s": time.perf_counter() - t_wall})


def _summary(req: ParkingRequest, parts: NavParts, manoeuvre: Any,
             chosen: DetectedSlot | None, pose_map: NDArray[np.float64],
             det_pose: NDArray[np.float64], reason: str, extra: dict[str, Any]
             ) -> dict[str, Any]:
    """The run record: manoeuvre status and estimated pose in the slot (no outcome class)."""
    b = OutcomeBounds()
    slot = getattr(manoeuvre, "slot", None) or chosen   # the manoeuvre's latest estimate
    est: dict[str, Any] = {"slot_estimate_map": None, "estimated_longitudinal_offset_m": None,
                           "estimated_lateral_offset_m": None,
                           "estimated_heading_error_deg": None,
                           "estimated_within_correct_bounds": False}
    if slot is not None:
        lon, lat, head = estimated_offsets(slot.pose.as_array(), req.side,
                                           req.profile.footprint.center_offset_m, det_pose)
        in_map = compose(compose(pose_map, inverse(det_pose)), slot.pose.as_array())
        est = {"slot_estimate_map": [float(v) for v in in_map],
               "estimated_longitudinal_offset_m": lon, "estimated_lateral_offset_m": lat,
               "estimated_heading_error_deg": head,
               "estimated_within_correct_bounds": bool(
                   abs(head) <= b.correct_heading_deg and abs(lat) <= b.correct_lateral_m
                   and abs(lon) <= b.correct_longitudinal_m)}
    nav = parts.navigator
    summary: dict[str, Any] = {
        "scenario": req.world.name, "side": req.side, "method": req.method,
        "pose_source": req.pose_source, "seed": req.seed, "ground_truth": False,
        "estimate_note": ESTIMATE_NOTE,
        "slot_source": None if chosen is None else ("given" if req.slot is not None
                                                    else "detected"),
        "detected": chosen is not None,
        "detected_length_m": None if slot is None else float(slot.length_m),
        "detected_depth_m": None if slot is None else float(slot.depth_m),
        "manoeuvre_status": manoeuvre.status, "manoeuvre_reason": manoeuvre.reason,
        "gear_changes": manoeuvre.gear_changes,
        "parked_estimate": manoeuvre.status == "done" and est["estimated_within_correct_bounds"],
        "final_pose_estimate": [float(v) for v in pose_map],
        **est,
        "navigator_status": nav.status, "failure_reason": reason,
        **extra,
    }
    return summary


def _record(sink: Any, obs: Observation, pose_map: NDArray[np.float64],
            cmd: Twist | SteerCommand, parts: NavParts, profile: Any,
            map_to_det: NDArray[np.float64], slots: list[DetectedSlot]) -> None:
    """One tick to the RunSink; slots go from the manoeuvre's frame to the map."""
    record_tick(sink, obs, pose_map, cmd, parts, profile)
    sink.slots(obs.stamp_ns, [dataclasses.replace(
        s, pose=Pose2D.from_array(compose(map_to_det, s.pose.as_array()))) for s in slots])
