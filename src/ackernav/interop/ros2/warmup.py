"""Warm-up of the mission node: before it accepts a request the node runs a short goal and a
short parking manoeuvre in the simulator, in-process and as fast as it computes, with the
node's own controller, pose source and parking method, so every numba kernel the missions
use is compiled (or loaded from numba's cache) before the robot moves. Without it the first
goal or parking request computes for seconds between two commands (numba compiling on first
use)."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

__all__ = ["WarmUpOptions", "warm_up"]


@dataclass(frozen=True)
class WarmUpOptions:
    """The warm-up's scene and limits (simulated seconds, not wall seconds)."""

    scene: str = "public_parking"
    goal: tuple[float, float, float] = (8.0, 4.3, 0.0)
    slot: str = "right_0"
    goal_time_s: float = 4.0
    park_time_s: float = 12.0


def warm_up(options: Any, stack_options: Any, warm: WarmUpOptions | None = None
            ) -> dict[str, Any]:
    """Run the warm-up for a node with ``options`` (MissionNodeOptions) and
    ``stack_options``; returns how long it took and what ran."""
    from ackernav.geometry.se2 import Pose2D
    from ackernav.missions.common import load_static_map
    from ackernav.missions.goto import drive
    from ackernav.missions.park import ParkingTask, ParkMissionOptions, aisle_goal, park_on_robot
    from ackernav.robot.profile import load_profile
    from ackernav.sim import SimOptions, Simulator
    from ackernav.sim.simulator import SimRobot
    from ackernav.world import load_world

    w = warm or WarmUpOptions()
    t0 = time.perf_counter()
    profile = load_profile(options.profile)
    world = load_world(w.scene)
    robot = SimRobot(Simulator(world, profile, SimOptions(noise="default")))
    robot.reset(options.seed, world.start_pose)
    start = world.start_pose
    drive(robot, world, Pose2D(*w.goal), stack_options, initial_pose=start, seed=options.seed,
          max_time_s=w.goal_time_s)
    row = next(r for r in world.parking_rows for s in r.slots if s.name == w.slot)
    slot = next(s for s in row.slots if s.name == w.slot)
    yaw = slot.pose.yaw if row.side == "right" else slot.pose.yaw + 3.141592653589793
    task = ParkingTask(row.side, aisle_goal(world), options.park_method,
                       (slot.pose.x, slot.pose.y, yaw, slot.length_m, slot.depth_m))
    robot.reset(options.seed, start)
    park_on_robot(robot, load_static_map(world), task, initial_pose=start,
                  pose_source=options.pose_source, seed=options.seed,
                  max_time_s=w.park_time_s,
                  options=ParkMissionOptions(search_speed_mps=min(
                      0.4, options.desired_linear_vel)))
    return {"warm_up_s": round(time.perf_counter() - t0, 3), "warm_up_scene": w.scene}
