"""A simulated unpark trial, judged on the truth.

The robot starts centred in a free slot of the scene (or a given slot), aligned with the row
and facing the driving direction, with no start perturbation; the unpark mission
(:mod:`ackernav.missions.unpark`) leaves it. Success: no contact, every move done, the
footprint clear of the slot on the aisle side (the row's true front, from the scene) and the
heading within ``heading_tolerance_deg`` of the row.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ackernav.evaluation.run_folder import write_run
from ackernav.evaluation.truth import TruthLog
from ackernav.geometry.se2 import relative
from ackernav.missions.common import load_static_map
from ackernav.missions.metrics import path_length
from ackernav.missions.runner import RunOptions, run_mission
from ackernav.missions.unpark import UnparkMission
from ackernav.robot.profile import RobotProfile
from ackernav.sim import SimOptions, Simulator
from ackernav.sim.simulator import SimRobot

__all__ = ["run_unpark"]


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


def run_unpark(world: Any, profile: RobotProfile, side: str, *, slot_name: str | None = None,
               slot: tuple[float, float, float, float, float] | None = None,
               noise: str = "default", seed: int = 0, max_time_s: float = 120.0,
               heading_tolerance_deg: float = 5.0, out_dir: Path | None = None,
               sink: Any = None) -> dict[str, Any]:
    """Leave a slot into the aisle in the simulator; return the run record (JSON-ready)."""
    name, geom, drive = _start_slot(world, side, slot_name, slot)
    x, y, yaw, length, depth = geom
    grid = load_static_map(world)        # the exact map source
    mission = UnparkMission(profile, grid, (x, y, yaw, length, depth),
                            "right" if side == "right" else "left")
    robot = SimRobot(Simulator(world, profile, SimOptions(noise=noise)))
    first = robot.reset(seed, start=mission.start_pose, perturb_start=False)
    log = TruthLog(robot, world, profile, first)
    result = run_mission(robot, mission, RunOptions(max_time_s=max_time_s),
                         initial_observation=first, observers=[log], sink=sink)
    status = ("contact" if log.contacts else "done" if mission.status == "succeeded"
              else "timeout")
    final = log.final_pose.as_array()
    true = log.true_poses
    slot_pose = np.array([x, y, yaw])
    front = _front_reach(world, slot_pose, length, depth)   # the truth
    corners = profile.footprint.corners_at(final)
    rel = np.array([relative(slot_pose, np.array([px, py, 0.0]))[:2] for px, py in corners])
    clear_m = float(rel[:, 1].min() - front)      # footprint's nearest corner past the front
    head = math.degrees(math.remainder(float(final[2]) - drive, 2 * math.pi))
    ok = status == "done" and clear_m > 0 and abs(head) <= heading_tolerance_deg
    summary: dict[str, Any] = {
        **mission.report(),
        "scenario": world.name, "side": side, "slot": name, "noise": noise, "seed": seed,
        "success": ok, "status": status, "contact": log.contact_records(),
        "start": mission.start_pose.as_array().tolist(), "final": final.tolist(),
        "heading_error_deg": head, "front_clearance_m": clear_m,
        "lateral_from_row_m": float(relative(slot_pose, final)[1] - front),
        "row_front_m": front - depth / 2,
        "min_clearance_m": log.min_clearance_m(true),
        "min_agent_distance_m": log.min_agent_distance_m,
        "time_s": result.time_s, "path_m": path_length(true),
        "wall_s": result.wall_s,
        "realtime_factor": result.time_s / result.wall_s if result.wall_s > 0 else None,
    }
    if out_dir is not None:
        write_run(out_dir, summary, world, log.trace())
    return summary
