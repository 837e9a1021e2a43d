"""The go-to-goal mission: drive to a goal (through waypoints) on any ``Robot``.

:class:`NavigateMission` holds the navigator, costmaps, planner, controller, pose source and
navigation pose (scan refinement, smoothed ``map -> odom``) built by
:func:`~ackernav.missions.stack.build_navigation`; :func:`drive` runs it with the one loop
(:func:`~ackernav.missions.runner.run_mission`) on the Hunter, a ROS 2 robot or the simulator.
The mission sees observations only: its outcome is its own status (the evaluator judges it on
the truth in simulation).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ackernav.geometry.se2 import Pose2D
from ackernav.maps.grid import OccupancyGrid
from ackernav.missions.common import check_in_map, load_static_map, record_tick
from ackernav.missions.metrics import cross_track_error
from ackernav.missions.runner import (
    PoseTickHook,
    RunOptions,
    RunResult,
    StepObserver,
    pose_hook,
    run_mission,
)
from ackernav.missions.stack import NavParts, StackOptions, build_navigation
from ackernav.navigation.navigator import Navigator
from ackernav.planning.path import Path as PlanPath
from ackernav.robot.interface import Observation, Robot, SteerCommand, Twist
from ackernav.world.model import World

__all__ = ["NavigateMission", "ObserverFactory", "build_navigate_mission", "drive",
           "mission_events", "robot_summary", "run_navigate"]

ObserverFactory = Callable[["NavigateMission"], Sequence[StepObserver]]


def mission_events(events: Sequence[Any], limit: int = 200) -> list[dict[str, Any]]:
    """The navigator's events (plans left out) as JSON-ready records."""
    return [{"t_s": round(e.t_s, 3), "kind": e.kind, **_plain(e.detail)}
            for e in events if e.kind != "plan"][:limit]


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


class NavigateMission:
    """Drive to ``goal`` through ``waypoints`` from ``initial_pose`` (map frame)."""

    name = "navigate"

    def __init__(self, parts: NavParts, options: StackOptions, goal: Pose2D,
                 initial_pose: Pose2D, waypoints: Sequence[Pose2D] = ()) -> None:
        self.parts = parts
        self.options = options
        self.goal = goal
        self.waypoints = tuple(waypoints)
        self.initial_pose = initial_pose
        self.dt_s = 1.0 / options.navigator.controller_frequency
        self.pose = initial_pose.as_array()
        #: Per tick: (raw pose-source estimate, navigator's pose), map frame.
        self.estimates: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = []
        #: (tick index, path) each time the navigator's path changed.
        self.paths: list[tuple[int, PlanPath]] = []
        self._xte: list[float] = []
        self._goals_left_planned = -1   # the navigator's goals left at the last leg's plan
        self.planned_length_m = 0.0

    @property
    def navigator(self) -> Navigator:
        """The navigator (events, costmaps, path)."""
        return self.parts.navigator

    @property
    def done(self) -> bool:
        """The navigator finished (succeeded or gave up)."""
        return bool(self.navigator.status not in ("active", "idle"))

    @property
    def status(self) -> str:
        """``active``, ``succeeded`` or ``failed``."""
        return str(self.navigator.status)

    @property
    def pose_estimate(self) -> NDArray[np.float64]:
        """The navigator's newest pose (map frame)."""
        return self.pose

    @property
    def nominal_speed_mps(self) -> float:
        """The controller's nominal speed (the time budget's reference)."""
        return self.parts.nominal_speed_mps

    def start(self, obs: Observation) -> None:
        """Reset the pose source at the initial pose and start the navigator."""
        self.parts.pose_source.reset_at(self.initial_pose, obs)
        self.navigator.start(self.goal, self.waypoints, t_s=0.0)

    def tick(self, t_s: float, obs: Observation) -> Twist | SteerCommand:
        """Localise, then one navigator cycle."""
        nav = self.navigator
        self.pose, raw = self.parts.navigation_pose(obs, self.dt_s)
        self.estimates.append((raw, self.pose))
        cmd: Twist | SteerCommand = nav.tick(t_s, self.pose,
                                             (obs.odom.v_mps, obs.odom.omega_radps), obs.scans)
        self._track_path(len(self.estimates) - 1)
        return cmd

    def _track_path(self, tick: int) -> None:
        nav = self.navigator
        if nav.path is None:
            return
        if not self.paths or self.paths[-1][1] is not nav.path:
            self.paths.append((tick, nav.path))
        left = len(nav.goals)       # one fewer each time a waypoint is reached
        # The first plan of each leg adds to the route's length (not the last leg's path
        # again once the goal is reached: the navigator keeps it).
        if nav.status == "active" and left != self._goals_left_planned:
            self._goals_left_planned = left
            self.planned_length_m += float(nav.path.length_m)
        if nav.status == "active":
            self._xte.append(cross_track_error(self.pose[:2], nav.path.poses[:, :2]))

    def record(self, sink: Any, obs: Observation, cmd: Twist | SteerCommand) -> None:
        """This tick's navigation topics."""
        record_tick(sink, obs, self.pose, cmd, self.parts, self.navigator.profile)

    def report(self) -> dict[str, Any]:
        """The mission's own summary: status, recoveries, stops, estimates."""
        nav, o = self.navigator, self.options
        final = Pose2D.from_array(self.pose)
        return {
            "controller": o.controller, "preset": o.preset, "pose_source": o.pose_source,
            "pose_refinement": {"scan_match": self.parts.nav_pose is not None
                                and self.parts.nav_pose.refiner is not None,
                                "smoothed_map_to_odom": o.pose_smoother.enabled},
            "mission_status": nav.status,
            "failure_reason": nav.failure_reason if nav.status == "failed" else "",
            "failure_kind": nav.failure_kind if nav.status == "failed" else "",
            "yield_count": nav.yield_count, "give_way_count": nav.give_way_count,
            "recovery_count": nav.recovery_count,
            "longest_monitor_stop_s": nav.longest_monitor_stop_s,
            "planned_length_m": self.planned_length_m if self.paths else math.nan,
            # Tracking error of the pose the controller follows (the navigator's estimate).
            "cross_track_rms_m": (float(np.sqrt(np.mean(np.square(self._xte))))
                                  if self._xte else None),
            "final_pose_estimate": [final.x, final.y, final.yaw],
            "final_error_estimate_m": math.hypot(final.x - self.goal.x,
                                                 final.y - self.goal.y),
            "replans": sum(1 for e in nav.events if e.kind == "plan"),
            "events": mission_events(nav.events),
        }


def build_navigate_mission(grid: OccupancyGrid, robot: Robot, options: StackOptions,
                           goal: Pose2D, initial_pose: Pose2D,
                           waypoints: Sequence[Pose2D] = (), seed: int = 0,
                           truth: Any = None) -> NavigateMission:
    """The go-to-goal mission on ``grid`` for ``robot``, goal and start checked against the
    map. ``truth`` (a callable) only for the simulator's ``ground_truth`` pose source."""
    for what, where in (("initial pose", initial_pose), ("goal", goal)):
        check_in_map(grid, where, what)
    for k, w in enumerate(waypoints):
        check_in_map(grid, w, f"waypoint {k + 1}")
    parts = build_navigation(grid, robot.profile, options, seed, initial_pose, truth)
    return NavigateMission(parts, options, goal, initial_pose, waypoints)


def drive(robot: Robot, world_or_map: World | OccupancyGrid | str | Path, goal: Pose2D,
          options: StackOptions, *, initial_pose: Pose2D, waypoints: Sequence[Pose2D] = (),
          seed: int = 0, initial_observation: Observation | None = None, sink: Any = None,
          max_time_s: float = 300.0, scan_timeout_s: float = 2.0,
          on_tick: PoseTickHook | None = None,
          observers: Sequence[StepObserver] = ()) -> dict[str, Any]:
    """Navigate ``robot`` from ``initial_pose`` (map frame) to ``goal``; return the mission's
    summary. ``sink`` (a RunSink) gets every tick, ``on_tick(t, obs, pose, cmd)`` each
    command before it is sent. The robot is stopped at the end, also on errors."""
    mission, result = run_navigate(robot, world_or_map, goal, options,
                                   initial_pose=initial_pose, waypoints=waypoints, seed=seed,
                                   initial_observation=initial_observation, sink=sink,
                                   max_time_s=max_time_s, scan_timeout_s=scan_timeout_s,
                                   on_tick=on_tick, observers=observers)
    return robot_summary(mission, result, seed)


def run_navigate(robot: Robot, world_or_map: World | OccupancyGrid | str | Path, goal: Pose2D,
                 options: StackOptions, *, initial_pose: Pose2D,
                 waypoints: Sequence[Pose2D] = (), seed: int = 0,
                 initial_observation: Observation | None = None, sink: Any = None,
                 max_time_s: float = 300.0, scan_timeout_s: float = 2.0,
                 on_tick: PoseTickHook | None = None, observers: Sequence[StepObserver] = (),
                 observer_factory: ObserverFactory | None = None,
                 truth: Any = None) -> tuple[NavigateMission, RunResult]:
    """Build the go-to-goal mission and run it with the one loop; returns both.
    ``observer_factory(mission)`` adds observers that need the mission (an evaluator's time
    budget)."""
    grid = load_static_map(world_or_map, options.map_resolution_m)
    mission = build_navigate_mission(grid, robot, options, goal, initial_pose, waypoints,
                                     seed, truth)
    obs_list: list[StepObserver] = list(observers)
    if observer_factory is not None:
        obs_list.extend(observer_factory(mission))
    run = RunOptions(dt_s=mission.dt_s, max_time_s=max_time_s, scan_timeout_s=scan_timeout_s)
    result = run_mission(robot, mission, run, initial_observation=initial_observation,
                         observers=obs_list, on_tick=pose_hook(mission, on_tick), sink=sink)
    return mission, result


def robot_summary(mission: NavigateMission, result: RunResult, seed: int) -> dict[str, Any]:
    """The summary of a run with no ground truth: the mission's own status and estimates."""
    rep = mission.report()
    nav = mission.navigator
    if nav.status == "succeeded":
        outcome = "reached_after_recovery" if nav.recovery_count else (
            "reached_after_stop" if nav.longest_monitor_stop_s > 1.0 else "reached_clean")
        reason = ""
    else:
        outcome = "blocked" if nav.failure_kind == "blocked" else "failed"
        reason = rep["failure_reason"] or (result.end_reason if result.timed_out else
                                           f"stopped with navigator status {nav.status!r}")
    g, s = mission.goal, mission.initial_pose
    return {
        "goal": [g.x, g.y, g.yaw], "start": [s.x, s.y, s.yaw], "seed": seed,
        "ground_truth": False,
        # The robot's own verdict (no truth on a robot): not an evaluator's outcome.
        "outcome_estimate": outcome, "reached_estimate": nav.status == "succeeded",
        **rep, "failure_reason": reason,
        "time_s": result.time_s, "ticks": result.ticks,
        "odometry_distance_m": result.odometry_distance_m, "wall_s": result.wall_s,
    }
