"""Drive to a goal on any ``Robot`` (the simulator, the Hunter over CAN, a ROS 2 robot).

The same navigator, costmaps, planner, controller, pose source and navigation pose (scan
refinement, smoothed ``map -> odom``) as :func:`build_stack` (through
:func:`build_navigation`), ticked at the controller rate with ``robot.step``. No ground
truth: the outcome is the navigator's status. The map is a scene (rasterised) or a Nav2 map
file; scans come from the robot's observations.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ackernav.errors import AckernavError, ConfigError
from ackernav.geometry.se2 import Pose2D
from ackernav.maps.grid import OccupancyGrid
from ackernav.missions.stack import NavParts, StackOptions, build_navigation
from ackernav.robot.interface import Observation, Robot, SteerCommand, Twist
from ackernav.robot.kinematics import twist_from_central
from ackernav.world.model import World

__all__ = ["NoScansError", "TickHook", "drive", "load_static_map", "record_tick"]

TickHook = Callable[[float, Observation, NDArray[np.float64], "Twist | SteerCommand"], None]


class NoScansError(AckernavError):
    """The robot delivered no laser scan for too long: navigation needs a laser."""


def load_static_map(world_or_map: World | OccupancyGrid | str | Path,
                    resolution_m: float = 0.05) -> OccupancyGrid:
    """The static map: a World rasterised, an OccupancyGrid as is, or a Nav2 map YAML."""
    if isinstance(world_or_map, OccupancyGrid):
        return world_or_map
    if isinstance(world_or_map, World):
        from ackernav.maps.raster import rasterize_world

        return rasterize_world(world_or_map, resolution_m)
    path = Path(world_or_map)
    if path.suffix.lower() not in (".yaml", ".yml"):
        raise ConfigError(f"map {str(path)!r}: expected a Nav2 map file (.yaml)")
    from ackernav.maps.mapfile import load_map

    return load_map(path)


def _check_goal(grid: OccupancyGrid, goal: Pose2D, what: str) -> None:
    x0, x1, y0, y1 = grid.geometry.extent
    if not (x0 <= goal.x <= x1 and y0 <= goal.y <= y1):
        raise ConfigError(f"{what} {goal} is outside the map ({x0:.1f}..{x1:.1f}, "
                          f"{y0:.1f}..{y1:.1f})")


def record_tick(sink: Any, obs: Observation, pose: NDArray[np.float64],
                cmd: Twist | SteerCommand, parts: NavParts, profile: Any) -> None:
    """One tick to a RunSink: scans, odom, tf, cmd_vel, footprint, map, costmaps, plan,
    local plan, AMCL pose and events. The
    ``map -> odom`` on /tf is the one the navigator drove on: ``parts.nav_pose``'s, or the
    pose source's where ``nav_pose`` is None."""
    ns = obs.stamp_ns
    nav = parts.navigator
    for scan in obs.scans:
        sink.scan(scan.stamp_ns, scan)
    sink.odom(ns, obs.odom)
    m2o = parts.pose_source.map_to_odom if parts.nav_pose is None else parts.nav_pose.map_to_odom
    sink.tf(ns, np.asarray(m2o, dtype=float), obs.odom.pose)
    if isinstance(cmd, Twist):
        sink.cmd_vel(ns, cmd.v_mps, cmd.omega_radps)
    else:
        sink.cmd_vel(ns, cmd.v_mps, float(twist_from_central(cmd.v_mps, cmd.steer_rad,
                                                               profile.wheelbase_m)))
    sink.footprint(ns, pose, profile.footprint)
    sink.grid(ns, parts.static_map, "/map")
    sink.costmap(ns, nav.local_costmap.costmap, "/local_costmap/costmap")
    sink.costmap(ns, nav.global_costmap.costmap, "/global_costmap/costmap")
    if nav.path is not None:
        sink.path(ns, nav.path, "/plan")
    sink.navigation(ns, nav, parts.pose_source, pose)  # /local_plan, /amcl_pose, /events


def drive(robot: Robot, world_or_map: World | OccupancyGrid | str | Path, goal: Pose2D,
          options: StackOptions, *, initial_pose: Pose2D, waypoints: Sequence[Pose2D] = (),
          seed: int = 0, initial_observation: Observation | None = None, sink: Any = None,
          max_time_s: float = 300.0, scan_timeout_s: float = 2.0,
          on_tick: TickHook | None = None) -> dict[str, Any]:
    """Navigate ``robot`` from ``initial_pose`` (map frame) to ``goal``; return the summary.

    ``initial_observation`` is the robot's latest observation (default: a zero-length step
    with a zero command). ``sink`` (a RunSink) gets every tick, ``on_tick(t, obs, pose, cmd)``
    each command before it is sent. The robot is stopped at the end, also on errors."""
    if options.pose_source == "ground_truth":
        raise ConfigError("pose_source: 'ground_truth' exists only in the simulator; use "
                          "odometry or amcl on a robot")
    if not (math.isfinite(max_time_s) and max_time_s > 0):
        raise ConfigError(f"max_time_s: must be a positive number, got {max_time_s}")
    grid = load_static_map(world_or_map, options.map_resolution_m)
    for what, where in (("initial pose", initial_pose), ("goal", goal)):
        _check_goal(grid, where, what)
    profile = robot.profile
    parts = build_navigation(grid, profile, options, seed, initial_pose)
    nav, source, nav_pose = parts.navigator, parts.pose_source, parts.nav_pose
    dt = 1.0 / options.navigator.controller_frequency
    t_wall = time.perf_counter()
    t = 0.0
    ticks = 0
    travelled = 0.0
    last_scan_t = 0.0
    reason = ""
    try:
        obs = initial_observation or robot.step(Twist(0.0, 0.0), 0.0)
        source.reset_at(initial_pose, obs)
        if sink is not None:
            sink.static_tf(profile)
        nav.start(goal, tuple(waypoints), t_s=0.0)
        v_meas = (0.0, 0.0)
        pose = initial_pose.as_array()
        while ticks * dt < max_time_s - 1e-9:
            # The navigator's pose as in the simulator (NavStack.navigation_pose).
            raw = np.asarray(source.update(obs, None), dtype=float)
            pose = raw if nav_pose is None else nav_pose.update(raw, source.map_to_odom, obs, dt)
            if obs.scans:
                last_scan_t = t
            elif t - last_scan_t > scan_timeout_s:
                raise NoScansError(
                    f"no laser scan for {scan_timeout_s} s: navigation needs a laser (on the "
                    "Hunter: --laser ros2 with urg_node publishing /scan); robot stopped")
            cmd = nav.tick(t, pose, v_meas, obs.scans)
            if nav.status != "active":
                break
            if on_tick is not None:
                on_tick(t, obs, pose, cmd)
            prev = obs.odom.pose
            obs = robot.step(cmd, dt)
            ticks += 1
            t = ticks * dt
            travelled += float(np.hypot(*(obs.odom.pose[:2] - prev[:2])))
            v_meas = (obs.odom.v_mps, obs.odom.omega_radps)
            if sink is not None:
                record_tick(sink, obs, pose, cmd, parts, profile)
        else:
            reason = f"timeout after {t:.1f} s"
    finally:
        robot.stop()
    if nav.status == "succeeded":
        outcome = "reached_after_recovery" if (nav.recovery_count or
                                               nav.longest_monitor_stop_s > 1.0) \
            else "reached_clean"
    else:
        outcome = "failed"
        reason = nav.failure_reason if nav.status == "failed" else (
            reason or f"stopped with navigator status {nav.status!r}")
    wall = time.perf_counter() - t_wall
    final = Pose2D.from_array(pose)
    return {
        "goal": [goal.x, goal.y, goal.yaw],
        "start": [initial_pose.x, initial_pose.y, initial_pose.yaw],
        "seed": seed,
        "controller": options.controller,
        "preset": options.preset,
        "pose_source": options.pose_source,
        "pose_refinement": {"scan_match": nav_pose is not None and nav_pose.refiner is not None,
                            "smoothed_map_to_odom": options.pose_smoother.enabled},
        "outcome": outcome,
        "reached": nav.status == "succeeded",
        "failure_reason": reason,
        "recovery_count": nav.recovery_count,
        "longest_monitor_stop_s": nav.longest_monitor_stop_s,
        "time_s": t,
        "ticks": ticks,
        "odometry_distance_m": travelled,
        "final_pose_estimate": [final.x, final.y, final.yaw],
        "final_error_estimate_m": math.hypot(final.x - goal.x, final.y - goal.y),
        "replans": sum(1 for e in nav.events if e.kind == "plan"),
        "events": [{"t_s": round(e.t_s, 3), "kind": e.kind} for e in nav.events
                   if e.kind != "plan"][:200],
        "wall_s": wall,
    }
