"""A simulated slot search (``ackernav detect-slots``), judged on the truth: the parking
mission's search drive (search only, every side asked for), then every reported slot set
against the scene's slots."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ackernav.errors import ConfigError
from ackernav.evaluation.truth import TruthLog
from ackernav.missions.common import load_static_map
from ackernav.missions.park import (
    ParkingTask,
    ParkMissionOptions,
    aisle_goal,
    build_park_mission,
    run_park,
)
from ackernav.sim import SimOptions, Simulator
from ackernav.sim.simulator import SimRobot

__all__ = ["passed_slot", "run_slot_search"]

_DETECTOR_METHOD = {"scan_gaps": "planned", "side_beams": "scripted"}


def run_slot_search(world: Any, profile: Any, sides: tuple[str, ...], *,
                    detector: str = "scan_gaps", pose_source: str = "amcl",
                    noise: str = "default", seed: int = 0, max_time_s: float = 180.0,
                    search_speed_mps: float = 0.4) -> dict[str, Any]:
    """Drive to the aisle end as the parking mission's search does, feeding the detector
    of ``detector``'s method (scan_gaps on laser odometry, side_beams on wheel odometry);
    list every slot reported, its map-frame pose (through the robot's estimate when it was
    reported) and what the scene says about it."""
    if detector not in _DETECTOR_METHOD:
        raise ConfigError(f"--detector: unknown {detector!r}; one of "
                          f"{', '.join(_DETECTOR_METHOD)}")
    robot = SimRobot(Simulator(world, profile, SimOptions(noise=noise)))
    first = robot.reset(seed, start=world.start_pose, perturb_start=True)
    log = TruthLog(robot, world, profile, first)
    task = ParkingTask(sides[0], aisle_goal(world), _DETECTOR_METHOD[detector],  # type: ignore[arg-type]
                       search_only=True, search_sides=sides)  # type: ignore[arg-type]
    truth = robot.true_pose if pose_source == "ground_truth" else None
    mission = build_park_mission(load_static_map(world), profile, task, world.start_pose,
                                 pose_source, seed,
                                 ParkMissionOptions(search_speed_mps=search_speed_mps), truth)
    result = run_park(robot, mission, max_time_s=max_time_s, initial_observation=first,
                      observers=[log])
    origin = log.start.as_array()            # the truth: evaluation only
    final = mission.detector.estimate()
    rows = [_slot_row(world, s, tf, origin, final) for s, tf in mission.reported]
    passed = [s for row in world.parking_rows if row.side in sides for s in row.slots
              if passed_slot(s, log.final_pose.as_array())]
    matched = {r["scene_slot"] for r in rows if r["matches_free_slot"]}
    return {
        "scenario": world.name, "sides": list(sides), "detector": detector,
        "pose_source": pose_source, "noise": noise, "seed": seed,
        "slots": rows, "reported": len(rows),
        "false_slots": sum(1 for r in rows if not r["matches_free_slot"]),
        "free_slots_passed": [s.name for s in passed if s.free],
        "missed_slots": [s.name for s in passed if s.free and s.name not in matched],
        "navigator_status": mission.parts.navigator.status,
        "contacts": log.contact_records(),
        "sim_time_s": result.time_s, "wall_s": result.wall_s,
    }


def passed_slot(slot: Any, final: NDArray[np.float64]) -> bool:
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


