"""A simulated parking trial, judged on the truth.

:func:`run_parking` is a pure function of (scenario, configuration, seed): it builds the
``SimRobot`` and the parking mission (the same one :func:`ackernav.missions.park.park_on_robot`
runs on a robot), runs them with the one loop and classifies the trial from the true poses
and the exact geometry (:mod:`ackernav.evaluation.outcome`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ackernav.errors import ConfigError
from ackernav.evaluation.map_source import MapRequest, build_map
from ackernav.evaluation.outcome import SUCCESS_CLASSES, ContactRecord, classify
from ackernav.evaluation.run_folder import write_run
from ackernav.evaluation.truth import TruthLog
from ackernav.geometry.se2 import Pose2D, compose, relative
from ackernav.missions.metrics import path_length
from ackernav.missions.park import (
    ParkingTask,
    ParkMission,
    ParkMissionOptions,
    aisle_goal,
    build_park_mission,
    parking_method,
    run_park,
)
from ackernav.parking.detection import DetectedSlot
from ackernav.robot.profile import RobotProfile
from ackernav.sim import SimOptions, Simulator
from ackernav.sim.simulator import SimRobot
from ackernav.world.model import Route, Slot, World

__all__ = ["ParkingRequest", "aisle_drive", "parkable_slots", "run_parking"]


@dataclass(frozen=True)
class ParkingRequest:
    """One parking trial. ``slot`` (x, y, yaw, length, depth, map frame) parks in a known
    slot instead of searching; ``start`` overrides the scene's start (the robot is told the
    nominal start; the simulator perturbs the true one when ``perturb_start``)."""

    world: World
    profile: RobotProfile
    side: Literal["left", "right"]
    method: str = "planned"
    pose_source: str = "amcl"
    noise: str = "default"
    seed: int = 0
    slot: tuple[float, float, float, float, float] | None = None
    max_time_s: float = 180.0
    start: Pose2D | None = None
    perturb_start: bool = True
    mission: ParkMissionOptions = ParkMissionOptions()
    map: MapRequest = MapRequest()


def _check_request(req: ParkingRequest) -> None:
    if not req.world.parking_rows:
        raise ConfigError(f"{req.world.name}: scenario has no parking row")
    sides = {row.side for row in req.world.parking_rows}
    if req.side not in sides:
        raise ConfigError(f"{req.world.name}: no slots on the {req.side} side; rows on: "
                          + ", ".join(sorted(sides)))
    parking_method(req.method)


def aisle_drive(world: World, start: Pose2D) -> Route:
    """The mapping drive of a car park: along the aisle from ``start`` to its end, as a user
    maps a street before parking in it."""
    return Route("_aisle", start, aisle_goal(world))


def run_parking(req: ParkingRequest, out_dir: Path | None = None, *, gif: bool = False,
                on_tick: Any = None, sink: Any = None) -> dict[str, Any]:
    """Run one parking trial; return its record (JSON-ready). ``sink`` (a RunSink, closed by
    its owner) gets every tick; ``on_tick(t, phase)`` is called each tick."""
    _check_request(req)
    w, prof = req.world, req.profile
    sim = Simulator(w, prof, SimOptions(noise=req.noise))
    robot = SimRobot(sim)
    nominal = req.start or w.start_pose
    first = robot.reset(req.seed, start=nominal, perturb_start=req.perturb_start)
    log = TruthLog(robot, w, prof, first)
    drive = aisle_drive(w, nominal)
    goal = drive.goal
    built = build_map(w, w, req.map, prof, drive)
    grid = built.grid
    # Told as they lie on the robot's map (a SLAM map's local error moves them).
    task = ParkingTask(req.side, built.to_map(goal), req.method, req.slot)
    truth = robot.true_pose if req.pose_source == "ground_truth" else None
    mission = build_park_mission(grid, prof, task, built.to_map(nominal), req.pose_source,
                                 req.seed, req.mission, truth)
    hook = None if on_tick is None else (lambda t, obs, cmd: on_tick(t, mission.phase))
    result = run_park(robot, mission, max_time_s=req.max_time_s, initial_observation=first,
                      sink=sink, on_tick=hook, observers=[log])
    summary = judge_parking(req, mission, log, result.end_reason)
    summary.update({"scenario": w.name, "noise": req.noise, "seed": req.seed,
                    **{k: v for k, v in built.info.items() if k != "map_cache"},
                    "time_s": ((result.time_s - mission.t_handover)
                               if mission.chosen is not None else None),
                    "manoeuvre_time_s": ((result.time_s - mission.t_handover)
                                         if mission.chosen is not None else None),
                    "sim_time_s": result.time_s, "end_reason": result.end_reason,
                    "wall_s": result.wall_s,
                    "realtime_factor": (result.time_s / result.wall_s if result.wall_s > 0
                                        else None)})
    if out_dir is not None:
        write_run(out_dir, summary, w, log.trace(), gif)
    return summary


def judge_parking(req: ParkingRequest, mission: ParkMission, log: TruthLog,
                  end_reason: str) -> dict[str, Any]:
    """The trial's outcome class, true offsets, clearances and detection quality."""
    w, prof = req.world, req.profile
    origin = log.start.as_array()      # the detector's frame is odom at reset
    chosen = mission.chosen
    min_len = mission.detector.min_parkable_length_m
    parkable = parkable_slots(w, req.side, origin, min_len)
    true_slot = _world_slot(w, origin, chosen) if chosen is not None else None
    finished = mission.status == "succeeded"
    contacts = [ContactRecord(c.obstacle, c.kind) for c in log.contacts]
    outcome = classify(w, prof.footprint, log.final_pose, contacts, chosen is not None,
                       true_slot, parkable_exists=bool(parkable), finished=finished,
                       searched_to_end=mission.status == "none_found")
    cls = outcome.outcome
    missed, false = _detection_quality(w, origin, parkable, mission)
    i0 = mission.handover_tick if mission.handover_tick is not None else len(log.speeds)
    true = log.true_poses
    man_poses = true[i0:]
    rep = mission.report()
    return {
        **rep,
        "outcome": cls, "completed": outcome.completed,
        "success": cls in SUCCESS_CLASSES,
        "failure_reason": ("" if cls in SUCCESS_CLASSES else
                           mission.reason or end_reason),
        "contact_side": outcome.contact_side, "contacts": log.contact_records(),
        "slot": outcome.slot,
        "slot_free": bool(true_slot is not None and true_slot.free),
        "parkable_free_slots": [s.name for s in parkable],
        "bay_type": outcome.bay_type,
        "mouth_gap_m": None if math.isnan(outcome.mouth_gap_m) else outcome.mouth_gap_m,
        "heading_error_deg": outcome.heading_error_deg,
        "lateral_offset_m": outcome.lateral_offset_m,
        "longitudinal_offset_m": outcome.longitudinal_offset_m,
        "final_clearance_m": outcome.min_clearance_m,
        "min_clearance_m": log.min_clearance_m(true),
        "min_agent_distance_m": log.min_agent_distance_m,
        "missed_slots": missed, "false_slots": false,
        "actual_start": [log.start.x, log.start.y, log.start.yaw],
        "final_pose": [log.final_pose.x, log.final_pose.y, log.final_pose.yaw],
        "manoeuvre_path_m": path_length(man_poses) if chosen is not None else 0.0,
        "end_reason": end_reason,
    }


def _world_slot(world: World, origin: NDArray[np.float64], slot: DetectedSlot) -> Slot | None:
    """The scene's slot nearest a detection (detector frame = odom at reset)."""
    if not world.slots:
        return None
    c = compose(origin, slot.array)
    return min(world.slots, key=lambda s: math.hypot(s.pose.x - c[0], s.pose.y - c[1]))


def _really_free(world: World, slot: Slot) -> bool:
    """A slot nothing stands in (a scene may mark a slot free with a box 1 m into it: not a
    slot a robot can park in centred)."""
    if not slot.free:
        return False
    inner = slot.polygon().buffer(-0.05)
    return all(world.obstacles[k].distance(inner) > 0.0
               for k in world.obstacles_near(inner))


def parkable_slots(world: World, side: str, origin: NDArray[np.float64],
                   min_length_m: float) -> list[Slot]:
    """Free slots on ``side`` at least ``min_length_m`` long (inclusive, 1 mm slack for the
    scene's rounding) that the search drives along (not wholly behind the start)."""
    return [s for row in world.parking_rows if row.side == side for s in row.slots
            if _really_free(world, s) and s.length_m >= min_length_m - 1e-3
            and relative(origin, s.pose.as_array())[0] > -s.length_m / 2]


def _detection_quality(world: World, origin: NDArray[np.float64], parkable: list[Slot],
                       mission: ParkMission) -> tuple[int, int]:
    """(missed, false): parkable free slots passed before the chosen one (all of them when
    none was chosen) without a report, and reports where no free slot is."""
    along = {s.name: float(relative(origin, s.pose.as_array())[0]) for s in parkable}
    matched: set[str] = set()
    false = 0
    for r, _ in mission.reported:
        s = _world_slot(world, origin, r)
        if s is None:
            continue
        c = compose(origin, r.array)
        if not s.free or math.hypot(s.pose.x - c[0], s.pose.y - c[1]) > s.length_m / 2:
            false += 1
        else:
            matched.add(s.name)
    chosen = mission.chosen
    if chosen is not None and mission.task.slot is not None:
        return 0, false      # a known slot: no search to judge
    limit = math.inf
    if chosen is not None:
        # Along the row up to the scene slot the robot chose, parkable or not (a slot with a
        # box in it, a false report): the slots beyond it were never passed.
        cs = _world_slot(world, origin, chosen)
        if cs is not None:
            limit = float(relative(origin, cs.pose.as_array())[0])
    missed = sum(1 for s in parkable if along[s.name] < limit and s.name not in matched)
    return missed, false
