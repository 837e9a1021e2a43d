"""The parking mission on any ``Robot``: drive the aisle with the navigator, detect a free
slot with the laser, hand over to the manoeuvre and park.

A parking method is a named composition (:data:`PARKING_METHODS`): a slot detector, the pose
frame it and the manoeuvre run in, the manoeuvre, and the collision monitor that guards it.
``planned`` (ours): scan gaps on laser odometry, the closed-loop planned manoeuvre behind a
tight monitor; ``scripted`` (the thesis): side beams on wheel odometry, its open-loop script,
no monitor. The mission sees observations only; in simulation the evaluator classifies the
result on the truth (:mod:`ackernav.evaluation.parking`), on a robot the summary reports the
manoeuvre's status and the *estimated* pose in the slot.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.errors import ConfigError
from ackernav.geometry.se2 import Pose2D, compose, inverse, relative, transform_points
from ackernav.maps.grid import OccupancyGrid
from ackernav.missions.common import check_in_map, record_tick
from ackernav.missions.detect import make_detector
from ackernav.missions.runner import (
    MissionState,
    PoseTickHook,
    RunOptions,
    RunResult,
    StepObserver,
    TickHook,
    pose_hook,
    run_mission,
)
from ackernav.missions.stack import NavParts, StackOptions, build_navigation
from ackernav.navigation.collision_monitor import (
    CollisionMonitor,
    CollisionMonitorOptions,
    to_twist,
)
from ackernav.navigation.scan_refiner import ScanRefinerOptions
from ackernav.parking.detection import DetectedSlot, SlotDetector
from ackernav.parking.manoeuvre import Manoeuvre
from ackernav.parking.outcome import OutcomeBounds
from ackernav.parking.planned import PlannedManoeuvre
from ackernav.parking.scan_gaps import ScanGapsDetector
from ackernav.parking.scripted import ScriptedManoeuvre
from ackernav.robot.interface import Observation, Robot, SteerCommand, Twist
from ackernav.robot.profile import RobotProfile
from ackernav.slam.laser_odometry import LaserOdometry
from ackernav.world.model import World

__all__ = ["PARKING_METHODS", "ParkMission", "ParkMissionOptions", "ParkingMethod",
           "ParkingTask", "aisle_goal", "build_park_mission", "estimated_offsets",
           "park_on_robot", "parking_method", "run_park"]

Side = Literal["left", "right"]


@dataclass(frozen=True)
class ParkingMethod:
    """A parking method as a composition of named parts."""

    detector: str = opt("scan_gaps", choices=("scan_gaps", "side_beams"))
    pose_frame: str = opt("laser_odometry", choices=("laser_odometry", "wheel_odometry"))
    manoeuvre: str = opt("planned", choices=("planned", "scripted"))
    monitor: str = opt("tight", choices=("tight", "none"))


#: The named methods: ours and the thesis's.
PARKING_METHODS: dict[str, ParkingMethod] = {
    "planned": ParkingMethod("scan_gaps", "laser_odometry", "planned", "tight"),
    "scripted": ParkingMethod("side_beams", "wheel_odometry", "scripted", "none"),
}


def parking_method(name: str) -> ParkingMethod:
    """The method registered as ``name``."""
    if name not in PARKING_METHODS:
        raise ConfigError(f"method: {name!r} is not one of {', '.join(PARKING_METHODS)}")
    return PARKING_METHODS[name]


@dataclass(frozen=True)
class ParkMissionOptions:
    """Search drive, hand-over, memory and monitor settings of the parking mission."""

    search_speed_mps: float = opt(0.4, gt=0.0, le=2.0, doc="aisle drive speed")
    known_slot_after_m: float = opt(1.5, ge=0.0, le=50.0,
                                    doc="a given slot is taken after this much travel "
                                        "(the pose source converges first)")
    # The monitor's memory: the detector's fine hits within this radius (behind the robot,
    # where the laser cannot see).
    memory_radius_m: float = opt(2.5, gt=0.0, le=20.0)
    # Raw scan points this close to a remembered hit are that surface: the memory's mean
    # hit positions stand for it, without the raw range noise (harsh noise puts raw points
    # a few centimetres off a wall the plan passes 3 cm from, and the monitor would hold
    # the robot there); points away from the memory (something new) are kept.
    memory_merge_m: float = opt(0.08, ge=0.0, le=1.0)
    # Laser odometry matches a scan only once the robot moved this much (AMCL's update_min_d
    # and update_min_a rule): a stand-still scan adds nothing.
    match_min_d_m: float = opt(0.005, ge=0.0, le=1.0)
    match_min_a_rad: float = opt(0.005, ge=0.0, le=1.0)
    # The manoeuvre re-estimates its chosen slot from detections at least this long (the
    # slot is chosen; a known slot may be shorter than what the search reports).
    estimate_min_length_m: float = opt(0.5, gt=0.0, le=20.0)
    # The planned manoeuvre plans against what the laser saw this close to the slot centre.
    obstacle_reach_m: float = opt(7.0, gt=0.0, le=50.0)
    stopped_speed_mps: float = opt(1e-3, gt=0.0, le=0.1,
                                   doc="a finished manoeuvre ends once the robot stands")
    monitor: CollisionMonitorOptions = opt(CollisionMonitorOptions(
        stop_margin_m=0.02, side_margin_m=0.0, slowdown_margin_m=0.0,
        time_before_collision_s=0.3))


@dataclass(frozen=True)
class ParkingTask:
    """What the robot is asked: the side, the method, where the aisle search heads, and
    optionally a known slot (map frame: x, y, yaw, length, depth) instead of a search."""

    side: Side
    aisle_goal: Pose2D
    method: str = "planned"
    slot: tuple[float, float, float, float, float] | None = None
    search_only: bool = False   # report every slot along the aisle, do not park
    search_sides: tuple[Side, ...] | None = None   # a search-only drive: these sides

    @property
    def sides(self) -> tuple[Side, ...]:
        """The sides the detector watches."""
        return self.search_sides or (self.side,)


def aisle_goal(world: World) -> Pose2D:
    """Where the search drive heads: the scene's aisle (or corridor) end."""
    for name in ("aisle_end", "corridor_end", "end"):
        if name in world.goals:
            return world.goals[name]
    if world.routes:
        return next(iter(world.routes.values())).goal
    raise ConfigError(f"{world.name}: no parking row to search: the scene needs a goal "
                      "'aisle_end' (or a route) along its parking rows")


def make_manoeuvre(method: ParkingMethod, prof: RobotProfile, detector: SlotDetector,
                   options: ParkMissionOptions) -> Manoeuvre:
    """The manoeuvre of ``method``: the planned one re-estimates its slot from
    ``detector``; the thesis's script runs open loop."""
    if method.manoeuvre == "scripted":
        return ScriptedManoeuvre(profile=prof)

    def estimator(slot: DetectedSlot) -> DetectedSlot | None:
        cands = [s for s in detector.estimate(min_length_m=options.estimate_min_length_m)
                 if s.side == slot.side]
        if not cands:
            return None
        best: DetectedSlot = min(cands, key=lambda s: math.hypot(s.pose.x - slot.pose.x,
                                                                 s.pose.y - slot.pose.y))
        return best

    def obstacles(slot: DetectedSlot) -> NDArray[np.float64]:
        return detector.points_near(np.array([slot.pose.x, slot.pose.y]),
                                    options.obstacle_reach_m)

    def range_noise() -> float:
        return detector.range_noise_m if isinstance(detector, ScanGapsDetector) else 0.0

    return PlannedManoeuvre(prof, estimator=estimator, obstacles=obstacles,
                            range_noise=range_noise)


class _MotionGate:
    """True once the pose moved ``min_d_m`` or turned ``min_a_rad`` since the last True."""

    def __init__(self, min_d_m: float, min_a_rad: float) -> None:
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


class ParkMission(MissionState):
    """Search the aisle for a free slot on ``task.side``, then park in it."""

    name = "park"

    def __init__(self, parts: NavParts, profile: RobotProfile, task: ParkingTask,
                 initial_pose: Pose2D, options: ParkMissionOptions | None = None) -> None:
        self.parts, self.profile, self.task = parts, profile, task
        self.options = o = options or ParkMissionOptions()
        self.method = parking_method(task.method)
        self.initial_pose = initial_pose
        self.detector: SlotDetector = make_detector(self.method.detector, task.sides,
                                                    parts.laser_mount)
        self.manoeuvre = make_manoeuvre(self.method, profile, self.detector, o)
        if (isinstance(self.manoeuvre, PlannedManoeuvre)
                and isinstance(self.detector, ScanGapsDetector)):
            # The search reports what the manoeuvre can park in: its own shortest slot.
            self.detector.accept_length(self.manoeuvre.shortest_slot_m(
                self.detector.options.nominal_depth_m))
        self.monitor = (CollisionMonitor(o.monitor, profile.footprint, profile.wheelbase_m)
                        if self.method.monitor == "tight" else None)
        self._lo = LaserOdometry(parts.laser_mount)
        self._gate = _MotionGate(o.match_min_d_m, o.match_min_a_rad)
        self.dt_s = 1.0 / parts.navigator.options.controller_frequency
        self.phase = "search"
        #: Every slot reported during the search, in the detector's frame, with the
        #: map -> detector-frame transform the robot believed when it was reported.
        self.reported: list[tuple[DetectedSlot, NDArray[np.float64]]] = []
        self.chosen: DetectedSlot | None = None
        self.handover_tick: int | None = None
        self.t_handover = math.nan
        self.pose_map = initial_pose.as_array()
        self.det_pose = np.zeros(3)
        self.monitor_stops = 0
        self._ticks = 0
        self._start_xy = np.zeros(2)
        super().__init__()
        self._announced: set[tuple[str, int]] = set()

    # Mission protocol -------------------------------------------------------------------



    @property
    def pose_estimate(self) -> NDArray[np.float64]:
        """The pose source's newest pose (map frame)."""
        return self.pose_map

    @property
    def map_to_detector(self) -> NDArray[np.float64]:
        """The map -> detector-frame transform the robot believes now."""
        return compose(self.pose_map, inverse(self.det_pose))

    def start(self, obs: Observation) -> None:
        """Reset the pose source and head for the aisle end."""
        self.parts.pose_source.reset_at(self.initial_pose, obs)
        self.parts.navigator.start(self.task.aisle_goal, t_s=0.0)
        self._start_xy = np.asarray(obs.odom.pose[:2], dtype=float).copy()

    def tick(self, t_s: float, obs: Observation) -> Twist | SteerCommand:
        """Localise, feed the detector, then search or park."""
        o, nav = self.options, self.parts.navigator
        self.pose_map = np.asarray(self.parts.pose_source.update(obs), dtype=float)
        scans = list(obs.scans[-1:])     # the newest scan of the tick
        if self.method.pose_frame == "laser_odometry":
            moved = bool(scans) and self._gate.moved(obs.odom.pose)
            lo = (self._lo.update(scans[-1], obs.odom.pose) if moved
                  else self._lo.predict(obs.odom.pose))
            self.det_pose = np.asarray(lo, dtype=float)
        else:
            self.det_pose = np.asarray(obs.odom.pose, dtype=float)
        self._ticks += 1
        if self.phase == "search":
            self._search(t_s, obs, scans)
        if self.phase == "search":
            cmd: Twist | SteerCommand = nav.tick(t_s, self.pose_map,
                                                 (obs.odom.v_mps, obs.odom.omega_radps),
                                                 obs.scans)
            if nav.status == "succeeded":
                self._end("none_found", "reached the aisle end without a free slot")
            elif nav.status == "failed":
                self._end("failed", nav.failure_reason or "navigator failed")
            return cmd
        for scan in scans:
            self.detector.update(scan, self.det_pose, report=False)
        man = self.manoeuvre
        cmd = man.tick(t_s, self.det_pose, obs.odom, obs.scans)
        cmd = self._monitored(cmd, obs)
        if man.status != "active" and abs(obs.odom.v_mps) < o.stopped_speed_mps:
            self._end("succeeded" if man.status == "done" else "aborted", man.reason)
        return cmd

    def _search(self, t_s: float, obs: Observation, scans: Sequence[Any]) -> None:
        task = self.task
        for scan in scans:
            for slot in self.detector.update(scan, self.det_pose):
                if slot.side in task.sides:
                    self.reported.append((slot, self.map_to_detector))
        if task.search_only:
            return
        if task.slot is not None:
            travelled = float(np.hypot(*(obs.odom.pose[:2] - self._start_xy)))
            if self.chosen is None and travelled >= self.options.known_slot_after_m:
                self.chosen = known_slot(task, self.map_to_detector)
        elif self.chosen is None and self.reported:
            self.chosen = self.reported[0][0]
        if self.chosen is not None:
            self.phase, self.t_handover = "park", t_s
            self.handover_tick = self._ticks - 1
            self.manoeuvre.start(self.chosen, self.det_pose, t_s)

    def _monitored(self, cmd: Twist | SteerCommand, obs: Observation) -> Twist | SteerCommand:
        """The manoeuvre's command through the tight monitor, against the newest scan and
        the detector's fine hit memory, both in the manoeuvre's own frame (the costmap's 5 cm
        cells in the map frame put remembered walls centimetres off: next to a plan with
        3 cm margins they read as contacts)."""
        if self.monitor is None:
            return cmd
        twist = to_twist(cmd, self.profile.wheelbase_m)
        if twist.v_mps == 0.0:
            return cmd
        pose = self.det_pose
        pts = transform_points(inverse(pose), self.detector.points_near(
            pose[:2], self.options.memory_radius_m))
        if obs.scans:
            raw = transform_points(self.parts.laser_mount, obs.scans[-1].points())
            pts = np.vstack([_unexplained(raw, pts, self.options.memory_merge_m), pts])
        if self.monitor.filter(twist, pts).action == "stop":
            self.monitor_stops += 1
            steer = cmd.steer_rad if isinstance(cmd, SteerCommand) else 0.0
            return SteerCommand(0.0, steer)
        return cmd

    def record(self, sink: Any, obs: Observation, cmd: Twist | SteerCommand) -> None:
        """This tick's topics, the slots in the map frame and an event per new slot."""
        if self.phase == "park":
            # The manoeuvre has the robot: keep the recorded costmaps current.
            self.parts.navigator.sense(obs.stamp_ns * 1e-9, self.pose_map, obs.scans)
        record_tick(sink, obs, self.pose_map, cmd, self.parts, self.profile)
        m2d = self.map_to_detector
        slots = [s for s, _ in self.reported] if self.chosen is None else [self.chosen]
        in_map = [dataclasses.replace(s, pose=Pose2D.from_array(compose(m2d, s.array)))
                  for s in slots]
        sink.slots(obs.stamp_ns, in_map)
        announced = self._announced
        for s in in_map:
            if (s.side, s.stamp_ns) not in announced:
                announced.add((s.side, s.stamp_ns))
                sink.event(obs.stamp_ns, f"slot {s.side} {s.length_m:.2f} x {s.depth_m:.2f} m"
                                         f" at {s.pose.x:.2f}, {s.pose.y:.2f}")

    def report(self) -> dict[str, Any]:
        """The mission's own summary: status, slot, gear changes and estimated offsets."""
        man = self.manoeuvre
        slot = man.slot or self.chosen
        est = _estimates(slot, self.task.side, self.profile, self.det_pose, self.pose_map)
        return {
            "side": self.task.side, "method": self.task.method,
            "parking_method": dataclasses.asdict(self.method),
            "pose_source": self.parts.pose_source.name,
            "mission_status": self._status, "mission_reason": self._reason,
            "slot_source": None if self.chosen is None else (
                "given" if self.task.slot is not None else "detected"),
            "detected": self.chosen is not None,
            "reported_slots": len(self.reported),
            "detected_length_m": None if slot is None else float(slot.length_m),
            "detected_depth_m": None if slot is None else float(slot.depth_m),
            "manoeuvre_status": man.status, "manoeuvre_reason": man.reason,
            "gear_changes": man.gear_changes, "monitor_stop_ticks": self.monitor_stops,
            "final_pose_estimate": [float(v) for v in self.pose_map],
            "navigator_status": self.parts.navigator.status,
            **est,
        }


def _unexplained(points: NDArray[np.float64], memory: NDArray[np.float64],
                 radius_m: float) -> NDArray[np.float64]:
    """``points`` farther than ``radius_m`` from every ``memory`` point."""
    if radius_m <= 0.0 or len(memory) == 0 or len(points) == 0:
        return points
    from scipy.spatial import cKDTree

    d, _ = cKDTree(memory).query(points, k=1, distance_upper_bound=radius_m)
    return np.asarray(points[~np.isfinite(d)], dtype=float)


def known_slot(task: ParkingTask, map_to_frame: NDArray[np.float64]) -> DetectedSlot:
    """A slot given in the map frame, in the manoeuvre's frame, given the current map ->
    that frame transform."""
    assert task.slot is not None
    x, y, yaw, length, depth = task.slot
    if length <= 0 or depth <= 0:
        raise ConfigError(f"--slot: length and depth must be positive, got {length}, {depth}")
    p = compose(inverse(map_to_frame), np.array([x, y, yaw]))
    return DetectedSlot(Pose2D.from_array(p), length, depth, task.side, 0, detector="given")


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


def _estimates(slot: DetectedSlot | None, side: str, profile: RobotProfile,
               det_pose: NDArray[np.float64], pose_map: NDArray[np.float64]
               ) -> dict[str, Any]:
    """The robot's own estimate of where it stands in its slot (no truth)."""
    b = OutcomeBounds()
    if slot is None:
        return {"slot_estimate_map": None, "estimated_longitudinal_offset_m": None,
                "estimated_lateral_offset_m": None, "estimated_heading_error_deg": None,
                "estimated_within_correct_bounds": False}
    lon, lat, head = estimated_offsets(slot.array, side, profile.footprint.center_offset_m,
                                       det_pose)
    in_map = compose(compose(pose_map, inverse(det_pose)), slot.array)
    return {"slot_estimate_map": [float(v) for v in in_map],
            "estimated_longitudinal_offset_m": lon, "estimated_lateral_offset_m": lat,
            "estimated_heading_error_deg": head,
            "estimated_within_correct_bounds": bool(
                abs(head) <= b.correct_heading_deg and abs(lat) <= b.correct_lateral_m
                and abs(lon) <= b.correct_longitudinal_m)}


def build_park_mission(grid: OccupancyGrid, profile: RobotProfile, task: ParkingTask,
                       initial_pose: Pose2D, pose_source: str, seed: int,
                       options: ParkMissionOptions | None = None,
                       truth: Any = None) -> ParkMission:
    """The parking mission on ``grid``: the aisle drive uses the pose source's pose as is
    (no scan refinement, no smoothing: the manoeuvre runs in its own frame)."""
    o = options or ParkMissionOptions()
    parking_method(task.method)
    check_in_map(grid, initial_pose, "initial pose")
    check_in_map(grid, task.aisle_goal, "aisle goal")
    stack = StackOptions(controller="rpp", pose_source=pose_source,
                         controller_overrides=(("desired_linear_vel", o.search_speed_mps),),
                         scan_refiner=ScanRefinerOptions(enabled=False))
    parts = dataclasses.replace(build_navigation(grid, profile, stack, seed, initial_pose,
                                                 truth), nav_pose=None)
    return ParkMission(parts, profile, task, initial_pose, o)


def run_park(robot: Robot, mission: ParkMission, *, max_time_s: float,
             initial_observation: Observation | None = None, sink: Any = None,
             scan_timeout_s: float = 2.0, on_tick: TickHook | None = None,
             observers: Sequence[StepObserver] = ()) -> RunResult:
    """Run the parking mission with the one loop (recording into ``sink`` if given)."""
    run = RunOptions(dt_s=mission.dt_s, max_time_s=max_time_s, scan_timeout_s=scan_timeout_s)
    return run_mission(robot, mission, run, initial_observation=initial_observation,
                       observers=observers, on_tick=on_tick, sink=sink)


def park_on_robot(robot: Robot, grid: OccupancyGrid, task: ParkingTask, *,
                  initial_pose: Pose2D, pose_source: str = "amcl", seed: int = 0,
                  max_time_s: float = 180.0, initial_observation: Observation | None = None,
                  sink: Any = None, scan_timeout_s: float = 2.0,
                  on_tick: PoseTickHook | None = None,
                  options: ParkMissionOptions | None = None) -> dict[str, Any]:
    """Park ``robot`` from ``initial_pose`` (map frame of ``grid``); return the summary. With
    no ground truth it reports the manoeuvre's status and the *estimated* pose in the slot,
    never an outcome class. The robot is stopped at the end, also on errors."""
    if pose_source == "ground_truth":
        raise ConfigError("pose_source: 'ground_truth' exists only in the simulator; use "
                          "odometry or amcl on a robot")
    mission = build_park_mission(grid, robot.profile, task, initial_pose, pose_source, seed,
                                 options)
    result = run_park(robot, mission, max_time_s=max_time_s,
                      initial_observation=initial_observation, sink=sink,
                      scan_timeout_s=scan_timeout_s, on_tick=pose_hook(mission, on_tick))
    rep = mission.report()
    reason = mission.reason or (result.end_reason if result.timed_out else "")
    return {
        "seed": seed, "ground_truth": False,
        "estimate_note": ("no ground truth on a robot: offsets and final pose are the robot's "
                          "own estimate (manoeuvre frame and pose source), not a measured "
                          "outcome"),
        **rep,
        "parked_estimate": (rep["manoeuvre_status"] == "done"
                            and rep["estimated_within_correct_bounds"]),
        "failure_reason": reason,
        "time_s": (result.time_s - mission.t_handover) if mission.chosen is not None else None,
        "manoeuvre_time_s": ((result.time_s - mission.t_handover)
                             if mission.chosen is not None else None),
        "mission_time_s": result.time_s, "ticks": result.ticks,
        "odometry_distance_m": result.odometry_distance_m, "wall_s": result.wall_s,
    }
