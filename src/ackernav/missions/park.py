"""The parking mission: drive the aisle with the navigator, detect a free slot with the
laser, hand over to the manoeuvre, park, and classify the result from ground truth.

Two methods: ``planned`` (ours: :class:`ScanGapsDetector` on laser odometry, then the
closed-loop :class:`PlannedManoeuvre` behind a tight collision monitor) and ``scripted``
(the thesis: :class:`SideBeamsDetector` on wheel odometry, then its open-loop script with no
monitor). ``run_parking`` is a pure function of (scenario, configuration, seed).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ackernav.errors import ConfigError
from ackernav.geometry.se2 import Pose2D, compose, inverse, relative, transform_points
from ackernav.io import write_json
from ackernav.missions.detect import make_detector
from ackernav.missions.metrics import path_length
from ackernav.missions.stack import StackOptions, build_stack
from ackernav.navigation.collision_monitor import (
    CollisionMonitor,
    CollisionMonitorOptions,
    to_twist,
)
from ackernav.navigation.scan_refiner import ScanRefinerOptions
from ackernav.parking.detection import DetectedSlot
from ackernav.parking.outcome import ContactRecord, classify
from ackernav.parking.planned import PlannedManoeuvre
from ackernav.parking.scan_gaps import ScanGapsDetector
from ackernav.parking.scripted import ScriptedManoeuvre
from ackernav.robot.interface import SteerCommand, Twist
from ackernav.robot.profile import RobotProfile
from ackernav.sim.trace import TraceRecorder
from ackernav.slam.laser_odometry import LaserOdometry
from ackernav.world.model import Slot, World

__all__ = ["ParkingRequest", "aisle_goal", "make_manoeuvre", "parking_monitor", "run_parking"]

Method = Literal["planned", "scripted"]


@dataclass(frozen=True)
class ParkingRequest:
    """One parking trial."""

    world: World
    profile: RobotProfile
    side: Literal["left", "right"]
    method: Method = "planned"
    pose_source: str = "amcl"
    noise: str = "default"
    seed: int = 0
    slot: tuple[float, float, float, float, float] | None = None  # x, y, yaw, length, depth
    max_time_s: float = 180.0
    search_speed_mps: float = 0.4
    known_slot_after_m: float = 1.5


def aisle_goal(world: World) -> Pose2D:
    """Where the search drive heads: the scene's aisle (or corridor) end."""
    for name in ("aisle_end", "corridor_end", "end"):
        if name in world.goals:
            return world.goals[name]
    if world.routes:
        return next(iter(world.routes.values())).goal
    raise ConfigError(f"{world.name}: no parking row to search: the scene needs a goal "
                      "'aisle_end' (or a route) along its parking rows")


def _check_request(req: ParkingRequest) -> None:
    if not req.world.parking_rows:
        raise ConfigError(f"{req.world.name}: scenario has no parking row")
    sides = {row.side for row in req.world.parking_rows}
    if req.side not in sides:
        raise ConfigError(f"{req.world.name}: no slots on the {req.side} side; rows on: "
                          + ", ".join(sorted(sides)))
    if req.method not in ("planned", "scripted"):
        raise ConfigError(f"method: {req.method!r} is not one of planned, scripted")


def run_parking(req: ParkingRequest, out_dir: Path | None = None, *, gif: bool = False,
                on_tick: Any = None, sink: Any = None) -> dict[str, Any]:
    """Run one parking trial; return its record (JSON-ready). ``sink`` (a RunSink, closed by
    its owner) gets scan, odom, tf, cmd_vel, footprint, plan, costmaps and slots each tick."""
    _check_request(req)
    t_wall = time.perf_counter()
    prof = req.profile
    ctrl = {"desired_linear_vel": req.search_speed_mps}
    # The aisle drive uses the pose source's pose as is: no scan refiner to build.
    opts = StackOptions(controller="rpp", pose_source=req.pose_source, noise=req.noise,
                        controller_overrides=tuple(ctrl.items()),
                        scan_refiner=ScanRefinerOptions(enabled=False))
    stack, obs, info = build_stack(req.world, prof, opts, req.seed)
    sim, nav = stack.sim, stack.navigator
    origin = sim.odom_origin.as_array()           # ground truth: evaluation only
    lo = LaserOdometry(stack.laser_mount)
    lo_gate = _MotionGate()
    planned = req.method == "planned"
    detector: Any = make_detector("scan_gaps" if planned else "side_beams", (req.side,),
                                  stack.laser_mount)
    manoeuvre: Any

    manoeuvre = make_manoeuvre(req.method, prof, detector)
    monitor = parking_monitor(prof)
    rec = TraceRecorder(prof.footprint, stack.laser_mount)
    rec.add(obs, info)
    if sink is not None:
        sink.static_tf(prof)
    nav.start(aisle_goal(req.world), t_s=0.0)
    phase = "search"
    reported: list[DetectedSlot] = []
    chosen: DetectedSlot | None = None
    start_xy = np.asarray(obs.odom.pose[:2], dtype=float).copy()
    t, dt = 0.0, 1.0 / opts.navigator.controller_frequency
    contacts: list[Any] = []
    v_meas = (0.0, 0.0)
    t_handover = math.nan
    i_handover = 0
    monitor_stops = 0
    while t < req.max_time_s:
        pose_map = stack.estimate(obs, info)
        scans = [s for s in obs.scans if abs(s.stamp_ns - obs.stamp_ns) < 2_000_000]
        # Match scans only when the robot moved (a stand-still scan adds nothing).
        lo_pose = (lo.update(scans[-1], obs.odom.pose)
                   if scans and lo_gate.moved(obs.odom.pose) else lo.predict(obs.odom.pose))
        det_pose = lo_pose if planned else obs.odom.pose
        if phase == "search":
            for scan in scans:
                for slot in detector.update(scan, det_pose):
                    if slot.side == req.side:
                        reported.append(slot)
            if req.slot is not None:
                # A known slot (map frame): hand over once the pose source has had some
                # travel to converge, expressing the slot in the laser-odometry frame.
                travelled = float(np.hypot(*(obs.odom.pose[:2] - start_xy)))
                if chosen is None and travelled >= req.known_slot_after_m:
                    map_to_lo = compose(pose_map, inverse(det_pose))
                    chosen = _known_slot(req, map_to_lo)
            elif chosen is None and reported:
                chosen = reported[0]
            if chosen is not None:
                phase, t_handover, i_handover = "park", t, len(rec)
                manoeuvre.start(chosen, det_pose, t)
        if phase == "search":
            cmd: Twist | SteerCommand = nav.tick(t, pose_map, v_meas, obs.scans)
            if nav.status != "active":
                break
        else:
            if planned:
                for scan in scans:
                    detector.update(scan, det_pose, report=False)
            cmd = manoeuvre.tick(t, det_pose, obs.odom, obs.scans)
            if planned:
                memory = _parking_memory(detector, det_pose, obs.scans, stack.laser_mount)
                cmd, stopped = _monitored(cmd, monitor, nav, pose_map, obs.scans, prof, stack,
                                          points_base=memory)
                monitor_stops += stopped
                if sink is not None:
                    # Only the recorded costmaps read the navigator now (the monitor uses
                    # the detector's memory): keep them current for the recording.
                    nav.sense(t, pose_map, obs.scans)
            if manoeuvre.status != "active" and abs(obs.odom.v_mps) < 1e-3:
                break
        obs, info = sim.step(cmd, dt)
        t += dt
        v_meas = (obs.odom.v_mps, obs.odom.omega_radps)
        rec.add(obs, info)
        if sink is not None:
            _record(sink, obs, pose_map, cmd, stack, compose(pose_map, inverse(det_pose)),
                    reported if chosen is None else [chosen])
        if on_tick is not None:
            on_tick(t, phase)
        if info.contacts:
            contacts.extend(info.contacts)
            break
    trace = rec.trace()
    detected = chosen is not None
    true_slot = _world_slot(req.world, origin, chosen, det_frame_is_odom=True) if chosen else None
    outcome = classify(req.world, prof.footprint, info.true_pose,
                       [ContactRecord(c.obstacle, c.kind) for c in contacts], detected, true_slot)
    missed, false = _detection_quality(req, origin, reported, chosen)
    man_poses = trace.true_poses[i_handover:] if detected else trace.true_poses[:0]
    summary: dict[str, Any] = {
        "scenario": req.world.name, "side": req.side, "method": req.method,
        "pose_source": req.pose_source, "noise": req.noise, "seed": req.seed,
        "outcome": outcome.outcome, "completed": outcome.completed,
        "contact_side": outcome.contact_side, "slot": outcome.slot,
        "slot_free": bool(true_slot is not None and true_slot.free),
        "heading_error_deg": outcome.heading_error_deg,
        "lateral_offset_m": outcome.lateral_offset_m,
        "longitudinal_offset_m": outcome.longitudinal_offset_m,
        "min_clearance_m": outcome.min_clearance_m,
        "detected": detected,
        "detected_length_m": chosen.length_m if chosen else None,
        "detected_depth_m": chosen.depth_m if chosen else None,
        "missed_slots": missed, "false_slots": false,
        "manoeuvre_status": manoeuvre.status, "manoeuvre_reason": manoeuvre.reason,
        "gear_changes": manoeuvre.gear_changes,
        "time_s": (t - t_handover) if detected else None,
        "manoeuvre_path_m": path_length(man_poses),
        "sim_time_s": t, "monitor_stop_ticks": monitor_stops,
        "wall_s": time.perf_counter() - t_wall,
    }
    summary["realtime_factor"] = t / summary["wall_s"] if summary["wall_s"] > 0 else None
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        write_json(out_dir / "summary.json", summary)
        trace.save(out_dir / "trace.npz")
        from ackernav.viz.run import save_run_gif, save_run_png

        save_run_png(req.world, trace, out_dir / "run.png")
        if gif:
            save_run_gif(req.world, trace, out_dir / "run.gif")
    return summary


def _record(sink: Any, obs: Any, pose_map: NDArray[np.float64], cmd: Twist | SteerCommand,
            stack: Any, map_to_det: NDArray[np.float64], slots: list[DetectedSlot]) -> None:
    """One tick to the RunSink; slots go from the detector's frame to the map."""
    from ackernav.missions.live import record_tick
    from ackernav.missions.stack import NavParts

    parts = NavParts(stack.static_map, stack.navigator, stack.pose_source, stack.laser_mount,
                     stack.nominal_speed_mps)
    record_tick(sink, obs, pose_map, cmd, parts, stack.profile)
    in_map = [dataclasses.replace(s, pose=Pose2D.from_array(compose(map_to_det,
                                                                    s.pose.as_array())))
              for s in slots]
    sink.slots(obs.stamp_ns, in_map)
    announced = stack.extras.setdefault("recorded_slot_stamps", set())
    for s in in_map:  # one /events marker per newly reported slot
        if (s.side, s.stamp_ns) not in announced:
            announced.add((s.side, s.stamp_ns))
            sink.event(obs.stamp_ns, f"slot {s.side} {s.length_m:.2f} x {s.depth_m:.2f} m at "
                                     f"{s.pose.x:.2f}, {s.pose.y:.2f}")


def make_manoeuvre(method: str, prof: RobotProfile, detector: Any) -> Any:
    """The ``planned`` manoeuvre re-estimating its slot from ``detector`` (any length: the
    slot is chosen, only its estimate is refined; a known slot may be shorter than what the
    search reports), or the thesis's ``scripted`` one."""
    if method != "planned":
        return ScriptedManoeuvre()

    def estimator(slot: DetectedSlot) -> DetectedSlot | None:
        cands = [s for s in detector.estimate(min_length_m=0.5) if s.side == slot.side]
        if not cands:
            return None
        best: DetectedSlot = min(cands, key=lambda s: math.hypot(s.pose.x - slot.pose.x,
                                                                 s.pose.y - slot.pose.y))
        return best

    return PlannedManoeuvre(prof, estimator=estimator, obstacles=detector.obstacle_points)


def parking_monitor(prof: RobotProfile) -> CollisionMonitor:
    """The tight collision monitor of the planned manoeuvre (also used on a real robot by
    :mod:`ackernav.missions.live_park`)."""
    return CollisionMonitor(CollisionMonitorOptions(stop_margin_m=0.02, side_margin_m=0.0,
                                                    slowdown_margin_m=0.0,
                                                    time_before_collision_s=0.3),
                            prof.footprint, prof.wheelbase_m)


def _monitored(cmd: Twist | SteerCommand, monitor: CollisionMonitor, nav: Any,
               pose_map: NDArray[np.float64], scans: Any, prof: RobotProfile,
               stack: Any, points_base: NDArray[np.float64] | None = None
               ) -> tuple[Twist | SteerCommand, int]:
    """The manoeuvre's command through the tight parking monitor: against ``points_base``
    (base_link) if given, else the scan plus the navigator's costmap memory."""
    twist = to_twist(cmd, prof.wheelbase_m)
    if twist.v_mps == 0.0:
        return cmd, 0
    pts = nav.obstacle_points_base(pose_map) if points_base is None else points_base
    act = monitor.filter(twist, pts)
    if act.action == "stop":
        steer = cmd.steer_rad if isinstance(cmd, SteerCommand) else 0.0
        return SteerCommand(0.0, steer), 1
    return cmd, 0


def _parking_memory(detector: ScanGapsDetector, det_pose: NDArray[np.float64], scans: Any,
                    mount: NDArray[np.float64], radius_m: float = 2.5) -> NDArray[np.float64]:
    """The parking monitor's points in base_link: the newest scan plus the detector's fine
    hit memory (behind the robot, where the laser cannot see), both in the manoeuvre's own
    laser-odometry frame. The navigator's costmap memory lives in the map (or wheel
    odometry) frame, whose drift and 5 cm cells put remembered walls centimetres off: next
    to a plan with 3 cm margins they read as contacts and the monitor held the robot."""
    mem = transform_points(inverse(det_pose), detector.points_near(det_pose[:2], radius_m))
    if not scans:
        return mem
    return np.vstack([transform_points(mount, scans[-1].points()), mem])


class _MotionGate:
    """True once the pose moved ``min_d_m`` or turned ``min_a_rad`` since the last True (AMCL's
    update_min_d / update_min_a rule, applied to laser odometry)."""

    def __init__(self, min_d_m: float = 0.005, min_a_rad: float = 0.005) -> None:
        self.min_d_m, self.min_a_rad = min_d_m, min_a_rad
        self._last: NDArray[np.float64] | None = None

    def moved(self, pose: NDArray[np.float64]) -> bool:
        p = np.asarray(pose, dtype=float)
        last = self._last
        if last is not None and math.hypot(p[0] - last[0], p[1] - last[1]) < self.min_d_m \
                and abs(math.remainder(p[2] - last[2], 2 * math.pi)) < self.min_a_rad:
            return False
        self._last = p.copy()
        return True


def _known_slot(req: ParkingRequest, map_to_odom: NDArray[np.float64]) -> DetectedSlot:
    """A slot given in the map frame, expressed in the (laser-)odometry frame of the
    manoeuvre, given the current map -> that frame transform."""
    assert req.slot is not None
    x, y, yaw, length, depth = req.slot
    if length <= 0 or depth <= 0:
        raise ConfigError(f"--slot: length and depth must be positive, got {length}, {depth}")
    p = compose(inverse(map_to_odom), np.array([x, y, yaw]))
    return DetectedSlot(Pose2D.from_array(p), length, depth, req.side, 0, detector="given")


def _world_slot(world: World, origin: NDArray[np.float64], slot: DetectedSlot | None,
                det_frame_is_odom: bool) -> Slot | None:
    """The scene's slot nearest a detection (detector frame = odom at reset)."""
    if slot is None or not world.slots:
        return None
    c = compose(origin, slot.pose.as_array()) if det_frame_is_odom else slot.pose.as_array()
    return min(world.slots, key=lambda s: math.hypot(s.pose.x - c[0], s.pose.y - c[1]))


def _really_free(world: World, slot: Slot) -> bool:
    """A slot nothing stands in (the scene marks ``etsi_corridor_object``'s first slot free
    although a box stands 1 m into it; it is not a slot a robot can park in centred)."""
    if not slot.free:
        return False
    inner = slot.polygon().buffer(-0.05)
    return all(world.obstacles[k].distance(inner) > 0.0
               for k in world.obstacles_near(inner))


def _detection_quality(req: ParkingRequest, origin: NDArray[np.float64],
                       reported: list[DetectedSlot], chosen: DetectedSlot | None
                       ) -> tuple[int, int]:
    """(missed, false): free slots on the side passed before the chosen one without a
    report, and reports that match an occupied or too-short slot. A slot wholly behind the
    start, which the search never drove along, is not missed."""
    w = req.world
    start = compose(origin, np.zeros(3))
    side_slots = [s for row in w.parking_rows if row.side == req.side
                  for s in row.slots if _really_free(w, s)
                  and relative(start, s.pose.as_array())[0] > -s.length_m / 2]
    if not side_slots:
        return 0, 0
    along = {s.name: float(relative(start, s.pose.as_array())[0]) for s in side_slots}
    matched = {}
    false = 0
    for r in reported:
        s = _world_slot(w, origin, r, True)
        if s is None:
            continue
        c = compose(origin, r.pose.as_array())
        if not s.free or math.hypot(s.pose.x - c[0], s.pose.y - c[1]) > s.length_m / 2:
            false += 1
        else:
            matched[s.name] = r
    if chosen is None:
        return sum(1 for s in side_slots if s.free), false
    cs = _world_slot(w, origin, chosen, True)
    limit = along[cs.name] if cs is not None and cs.name in along else math.inf
    missed = sum(1 for s in side_slots if s.free and along[s.name] < limit
                 and s.name not in matched)
    return missed, false
