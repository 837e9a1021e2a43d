"""Navigation missions: drive to a goal (or along a route) in the simulator and measure it.

``run_navigation`` is a pure function of (scenario, configuration, seed): it builds the
stack, runs the navigator at the controller rate, and classifies the trial with the
outcome classes of CONVENTIONS.md. With an output folder it also writes ``summary.json``,
``trace.npz``, ``run.png`` (and ``run.gif``, ``run/run.mcap`` on request).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ackernav.errors import ConfigError
from ackernav.geometry.se2 import Pose2D
from ackernav.io import write_json
from ackernav.missions.metrics import cross_track_error, min_clearance, path_length, steer_reversals
from ackernav.missions.stack import NavStack, StackOptions, build_stack
from ackernav.robot.interface import SteerCommand, Twist
from ackernav.robot.profile import RobotProfile
from ackernav.sim.trace import TraceRecorder
from ackernav.world.model import World

__all__ = ["NavigationRequest", "run_navigation"]


@dataclass(frozen=True)
class NavigationRequest:
    """One navigation trial: scenario, goal or route, stack options and seed."""

    world: World
    profile: RobotProfile
    options: StackOptions
    seed: int = 0
    route: str | None = None
    goal: Pose2D | None = None
    start: Pose2D | None = None
    time_factor: float = 3.0
    min_time_s: float = 30.0
    max_time_s: float = 1200.0


def _goal_and_start(req: NavigationRequest) -> tuple[Pose2D, Pose2D, tuple[Pose2D, ...]]:
    w = req.world
    if req.route is not None:
        r = w.route(req.route)
        return r.goal, req.start or r.start, r.waypoints
    if req.goal is None:
        raise ConfigError("navigation needs a --goal or a --route")
    return req.goal, req.start or w.start_pose, ()


def _validate_goal(stack: NavStack, goal: Pose2D) -> None:
    g = stack.static_map.geometry
    x0, x1, y0, y1 = g.extent
    if not (x0 <= goal.x <= x1 and y0 <= goal.y <= y1):
        raise ConfigError(f"goal {goal} is outside the map ({x0:.1f}..{x1:.1f}, "
                          f"{y0:.1f}..{y1:.1f})")
    poly = stack.profile.footprint.polygon_at(goal.as_array())
    if not stack.world.is_free(poly):
        raise ConfigError(f"goal {goal}: the robot's footprint there touches an obstacle")


def run_navigation(req: NavigationRequest, out_dir: Path | None = None, *, gif: bool = False,
                   record: bool = False, live: Any = None) -> dict[str, Any]:
    """Run one trial; return its summary record (JSON-ready)."""
    goal, start, waypoints = _goal_and_start(req)
    t_wall = time.perf_counter()
    stack, obs, info = build_stack(req.world, req.profile, req.options, req.seed, start)
    _validate_goal(stack, goal)
    nav = stack.navigator
    sim = stack.sim
    dt = 1.0 / req.options.navigator.controller_frequency
    rec = TraceRecorder(req.profile.footprint, stack.laser_mount)
    rec.add(obs, info)
    sink = _sink(out_dir, record, live, req.profile)
    nav.start(goal, waypoints, t_s=0.0)
    t = 0.0
    deadline = req.max_time_s
    contacts: list[Any] = []
    xte: list[float] = []
    xte_true: list[float] = []
    loc_err: list[float] = []
    nav_err: list[float] = []
    steer: list[float] = []
    est_poses: list[np.ndarray] = []
    planned_length = math.nan
    leg_length = math.nan
    leg_start_t = 0.0
    legs_done = 0
    v_meas = (0.0, 0.0)
    try:
        while t < deadline:
            pose, raw = stack.navigation_pose(obs, info, dt)
            loc_err.append(math.hypot(raw[0] - info.true_pose.x, raw[1] - info.true_pose.y))
            nav_err.append(math.hypot(pose[0] - info.true_pose.x, pose[1] - info.true_pose.y))
            est_poses.append(pose)
            cmd = nav.tick(t, pose, v_meas, obs.scans)
            reached_now = sum(1 for e in nav.events if e.kind == "goal_reached")
            if reached_now > legs_done:  # a waypoint: the next leg gets its own budget
                legs_done, leg_length, leg_start_t = reached_now, math.nan, t
            if nav.path is not None and math.isnan(leg_length):
                leg_length = nav.path.length_m
                planned_length = leg_length + (0.0 if math.isnan(planned_length)
                                               else planned_length)
                budget = max(req.min_time_s,
                             req.time_factor * leg_length / stack.nominal_speed_mps)
                deadline = min(req.max_time_s, leg_start_t + budget)
            if nav.path is not None and nav.status == "active":
                xte.append(cross_track_error(pose[:2], nav.path.poses[:, :2]))
                xte_true.append(cross_track_error(info.true_pose.as_array()[:2],
                                                  nav.path.poses[:, :2]))
            if nav.status != "active":
                break
            obs, info = sim.step(cmd, dt)
            t += dt
            v_meas = (obs.odom.v_mps, obs.odom.omega_radps)
            steer.append(info.steer_rad)
            rec.add(obs, info)
            if nav.path is not None:
                rec.plan = nav.path.poses
            if sink is not None:
                _record(sink, obs, info, pose, cmd, nav, stack)
            if info.contacts:
                contacts.extend(info.contacts)
                break
    finally:
        if sink is not None:
            sink.close()
    wall = time.perf_counter() - t_wall
    trace = rec.trace()
    true = trace.true_poses
    reached = nav.status == "succeeded" and not contacts
    if contacts:
        outcome, reason = "failed", f"contact with {contacts[0].obstacle}"
    elif nav.status == "succeeded":
        long_stop = nav.longest_monitor_stop_s > 1.0
        outcome = "reached_after_recovery" if nav.recovery_count else (
            "reached_clean" if not long_stop else "reached_after_recovery")
        reason = ""
    elif nav.status == "failed":
        outcome, reason = "failed", nav.failure_reason
    else:
        outcome, reason = "failed", f"timeout after {t:.1f} s"
    dist = path_length(true)
    final = Pose2D.from_array(true[-1])
    summary: dict[str, Any] = {
        "scenario": req.world.name,
        "route": req.route,
        "goal": [goal.x, goal.y, goal.yaw],
        "start": [start.x, start.y, start.yaw],
        "actual_start": info_start(sim),
        "seed": req.seed,
        "controller": req.options.controller,
        "preset": req.options.preset,
        "pose_source": req.options.pose_source,
        "pose_refinement": {"scan_match": stack.refiner is not None,
                            "smoothed_map_to_odom": req.options.pose_smoother.enabled},
        "noise": req.options.noise,
        "outcome": outcome,
        "reached": reached,
        "failure_reason": reason,
        "collision_count": len({c.obstacle for c in contacts}),
        "recovery_count": nav.recovery_count,
        "longest_monitor_stop_s": nav.longest_monitor_stop_s,
        "time_to_goal_s": t if reached else None,
        "sim_time_s": t,
        "planned_length_m": planned_length,
        "path_length_m": dist,
        # Tracking error of the pose the controller follows (the navigator's estimate), and
        # of the true pose (which adds the localisation error).
        "cross_track_rms_m": float(np.sqrt(np.mean(np.square(xte)))) if xte else None,
        "cross_track_rms_true_m": (float(np.sqrt(np.mean(np.square(xte_true))))
                                   if xte_true else None),
        "localization_rms_m": float(np.sqrt(np.mean(np.square(loc_err)))) if loc_err else None,
        "localization_max_m": float(np.max(loc_err)) if loc_err else None,
        "navigation_pose_rms_m": float(np.sqrt(np.mean(np.square(nav_err)))) if nav_err else None,
        "navigation_pose_max_m": float(np.max(nav_err)) if nav_err else None,
        "steer_reversals": steer_reversals(np.asarray(steer)),
        "steer_reversals_per_10m": 10.0 * steer_reversals(np.asarray(steer)) / max(dist, 1e-9),
        # Static obstacles only: pedestrians are checked exactly by the simulator's contacts.
        "min_clearance_m": min_clearance(req.world, req.profile.footprint, true[::5]),
        "final_pose": [final.x, final.y, final.yaw],
        "final_error_m": math.hypot(final.x - goal.x, final.y - goal.y),
        "replans": sum(1 for e in nav.events if e.kind == "plan"),
        "events": [{"t_s": round(e.t_s, 3), "kind": e.kind, **_plain(e.detail)}
                   for e in nav.events if e.kind != "plan"][:200],
        "wall_s": wall,
        "realtime_factor": t / wall if wall > 0 else None,
    }
    if out_dir is not None:
        _write_run(out_dir, summary, req.world, trace, gif)
    return summary


def info_start(sim: Any) -> list[float]:
    """The trial's actual (perturbed) start pose."""
    p = sim.odom_origin
    return [p.x, p.y, p.yaw]


def _plain(detail: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in detail.items():
        if isinstance(v, float):
            out[k] = round(v, 4)
        elif isinstance(v, (int, str, bool)) or v is None:
            out[k] = v
        elif isinstance(v, list):
            out[k] = [round(x, 4) if isinstance(x, float) else x for x in v]
    return out


def _sink(out_dir: Path | None, record: bool, live: Any, profile: RobotProfile) -> Any:
    if out_dir is None and live is None:
        return None
    if not record and live is None:
        return None
    from ackernav.interop.run_sink import RunSink

    sink = RunSink(out_dir if record else None, record=record, live=live)
    sink.static_tf(profile)
    return sink


def _record(sink: Any, obs: Any, info: Any, pose: np.ndarray, cmd: Twist | SteerCommand,
            nav: Any, stack: NavStack) -> None:
    ns = obs.stamp_ns
    for scan in obs.scans:
        sink.scan(scan.stamp_ns, scan)
    sink.odom(ns, obs.odom)
    sink.tf(ns, stack.navigation_map_to_odom, obs.odom.pose)  # what the navigator drove on
    if isinstance(cmd, Twist):
        sink.cmd_vel(ns, cmd.v_mps, cmd.omega_radps)
    else:
        sink.cmd_vel(ns, info.commanded.v, info.commanded.omega)
    sink.footprint(ns, pose, stack.profile.footprint)
    sink.grid(ns, stack.static_map, "/map")
    sink.costmap(ns, nav.local_costmap.costmap, "/local_costmap/costmap")
    sink.costmap(ns, nav.global_costmap.costmap, "/global_costmap/costmap")
    if nav.path is not None:
        sink.path(ns, nav.path, "/plan")
    sink.navigation(ns, nav, stack.pose_source, pose)  # /local_plan, /amcl_pose, /events


def _write_run(out_dir: Path, summary: dict[str, Any], world: World, trace: Any,
               gif: bool) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    write_json(out_dir / "summary.json", summary)
    trace.save(out_dir / "trace.npz")
    from ackernav.viz.run import save_run_gif, save_run_png

    save_run_png(world, trace, out_dir / "run.png")
    if gif:
        save_run_gif(world, trace, out_dir / "run.gif")



