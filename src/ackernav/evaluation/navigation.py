"""A simulated navigation trial, judged on the truth.

:func:`run_navigation` is a pure function of (scenario, configuration, seed): it builds the
``SimRobot`` and the go-to-goal mission (the same mission :func:`ackernav.missions.goto.drive`
runs on a robot), runs them with the one loop, and classifies the trial with the outcome
classes of CONVENTIONS (docs/outcomes.md) on the TRUE final pose: ``reached_clean``,
``reached_after_stop``, ``reached_after_recovery``, ``blocked`` (the robot stopped with no
contact and reported the route blocked, and the evaluator confirms that no way is left on the
exact world), ``failed``. The mission's own status is reported beside it
(``mission_status``).

The world the robot drives in is the scene plus ``objects`` placed after mapping and
``extra_agents`` (pedestrians); the static map comes from ``map`` (exact, slam, stale) of the
scene as mapped, never from the objects placed after it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ackernav.config import opt
from ackernav.errors import ConfigError
from ackernav.evaluation.map_source import BuiltMap, MapRequest, build_map
from ackernav.evaluation.run_folder import write_run
from ackernav.evaluation.truth import TruthLog
from ackernav.geometry.se2 import Pose2D
from ackernav.missions.common import load_static_map
from ackernav.missions.goto import NavigateMission, run_navigate
from ackernav.missions.metrics import cross_track_error, path_length, steer_reversals
from ackernav.missions.stack import StackOptions
from ackernav.robot.interface import Observation, SteerCommand, Twist
from ackernav.robot.profile import RobotProfile
from ackernav.sim import SimOptions, Simulator
from ackernav.sim.simulator import SimRobot
from ackernav.world.model import Agent, Obstacle, World

__all__ = ["NavigationJudge", "NavigationRequest", "TimeBudget", "judge_navigation",
           "run_navigation", "trial_world", "way_exists"]


@dataclass(frozen=True)
class NavigationJudge:
    """The evaluator's thresholds (CONVENTIONS: Nav2's default goal tolerances)."""

    xy_tolerance_m: float = opt(0.25, gt=0.0, le=10.0)
    yaw_tolerance_rad: float = opt(0.25, gt=0.0, le=math.pi)
    long_stop_s: float = opt(1.0, gt=0.0, doc="a stop longer than this is not 'clean'")
    stop_speed_mps: float = opt(0.02, gt=0.0, doc="true |v| below this is standing")


@dataclass(frozen=True)
class NavigationRequest:
    """One navigation trial: scenario, goal or route, stack options and seed.

    The trial ends ``failed`` when not reached within ``time_factor`` times the time of the
    planned route at the controller's nominal speed (at least ``min_time_s``, at most
    ``max_time_s``). ``perturb_start`` draws the true start around the nominal one (the
    noise profile's start ranges); the robot is told the nominal start."""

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
    perturb_start: bool = True
    judge: NavigationJudge = NavigationJudge()
    map: MapRequest = MapRequest()
    built_map: BuiltMap | None = None
    objects: tuple[Obstacle, ...] = ()
    extra_agents: tuple[Agent, ...] = ()
    agents_yield: bool = False
    way_exists: bool | None = None
    notes: tuple[str, ...] = ()   # how the world was made (e.g. a variant's placements)


def trial_world(req: NavigationRequest) -> World:
    """The world the simulator has: the scene with the objects and pedestrians added after
    mapping."""
    if not req.objects and not req.extra_agents:
        return req.world
    return dataclasses.replace(req.world, obstacles=(*req.world.obstacles, *req.objects),
                               agents=(*req.world.agents, *req.extra_agents))


def way_exists(world: World, profile: RobotProfile, options: StackOptions, start: Pose2D,
               goal: Pose2D) -> bool:
    """The evaluator's truth: does the robot's own global planner find a way from ``start``
    to ``goal`` on the exact raster of ``world`` (its static obstacles, no pedestrians)?"""
    from ackernav.errors import AckernavError
    from ackernav.missions.stack import build_navigation

    still = dataclasses.replace(world, agents=())
    grid = load_static_map(still, options.map_resolution_m)
    parts = build_navigation(grid, profile, options, 0, start)
    nav = parts.navigator
    try:
        nav.planner.plan(nav.global_costmap.costmap, start, goal)
    except AckernavError:
        return False
    return True


class TimeBudget:
    """A step observer ending the run once ``factor`` x the planned route's time at the
    nominal speed has passed (the whole route, all legs; the mission's plan lengths are not
    truth)."""

    def __init__(self, mission: NavigateMission, factor: float, min_s: float) -> None:
        self.mission, self.factor, self.min_s = mission, factor, min_s

    def deadline_s(self) -> float:
        """The budget so far (grows as later legs are planned)."""
        m = self.mission
        if m.planned_length_m <= 0.0:
            return math.inf
        return max(self.min_s, self.factor * m.planned_length_m / m.nominal_speed_mps)

    def observe(self, t_s: float, obs: Observation, cmd: Twist | SteerCommand) -> str | None:
        """Stop when over budget."""
        if t_s > self.deadline_s():
            return f"timeout after {t_s:.1f} s (budget {self.deadline_s():.1f} s)"
        return None


def _goal_and_start(req: NavigationRequest) -> tuple[Pose2D, Pose2D, tuple[Pose2D, ...]]:
    w = req.world
    if req.route is not None:
        r = w.route(req.route)
        return r.goal, req.start or r.start, r.waypoints
    if req.goal is None:
        raise ConfigError("navigation needs a --goal or a --route")
    return req.goal, req.start or w.start_pose, ()


def _validate_goal(world: World, profile: RobotProfile, goal: Pose2D) -> None:
    poly = profile.footprint.polygon_at(goal.as_array())
    if not world.is_free(poly):
        raise ConfigError(f"goal {goal}: the robot's footprint there touches an obstacle")


def run_navigation(req: NavigationRequest, out_dir: Path | None = None, *, gif: bool = False,
                   record: bool = False, live: Any = None) -> dict[str, Any]:
    """Run one trial; return its summary record (JSON-ready)."""
    goal, start, waypoints = _goal_and_start(req)
    _validate_goal(req.world, req.profile, goal)
    o = req.options
    world = trial_world(req)
    sim = Simulator(world, req.profile, SimOptions(noise=o.noise, agents_yield=req.agents_yield))
    robot = SimRobot(sim)
    first = robot.reset(req.seed, start=start, perturb_start=req.perturb_start)
    log = TruthLog(robot, world, req.profile, first)
    built = req.built_map or build_map(
        world, req.world, dataclasses.replace(req.map, resolution_m=o.map_resolution_m),
        req.profile, req.world.route(req.route) if req.route is not None else None)
    grid = built.grid
    sink = _sink(out_dir, record, live, req.profile)
    truth = robot.true_pose if o.pose_source == "ground_truth" else None
    budget: list[TimeBudget] = []

    def observers(mission: NavigateMission) -> list[Any]:
        budget.append(TimeBudget(mission, req.time_factor, req.min_time_s))
        return [log, budget[0]]

    try:
        # The robot is told places as they lie on its map (a SLAM map's local error moves
        # them, as a user picking them on that map would); it is judged on the world's.
        mission, result = run_navigate(
            robot, grid, built.to_map(goal), o, initial_pose=built.to_map(start),
            waypoints=tuple(built.to_map(w) for w in waypoints), seed=req.seed,
            initial_observation=first, sink=sink, max_time_s=req.max_time_s,
            observer_factory=observers, truth=truth)
    finally:
        if sink is not None:
            sink.close()
    summary = judge_navigation(req, mission, log, result.end_reason, result.time_s, goal)
    if summary["outcome"] == "failed" and mission.navigator.failure_kind == "blocked":
        _judge_blocked(req, world, summary, log, start, goal)
    summary.update({"scenario": req.world.name, "route": req.route,
                    "goal": [goal.x, goal.y, goal.yaw], "start": [start.x, start.y, start.yaw],
                    "seed": req.seed, "noise": o.noise, **built.info,
                    "unmapped_objects": [ob.name for ob in req.objects],
                    "pedestrians": len(world.agents), "agents_yield": req.agents_yield,
                    "brake_time_s": result.brake_time_s,
                    "sim_time_s": result.time_s, "wall_s": result.wall_s,
                    "realtime_factor": (result.time_s / result.wall_s if result.wall_s > 0
                                        else None)})
    if out_dir is not None:
        plan = mission.paths[-1][1].poses if mission.paths else None
        write_run(out_dir, summary, world, log.trace(plan), gif)
    return summary


def _at_rest(world: World, t_s: float) -> World:
    """``world`` with the pedestrians who have walked their way once and stand for good
    (``repeat`` false) as static obstacles where they stand; walking ones left out."""
    from shapely.geometry import Point

    still = tuple(Obstacle(a.name, "circle", Point(*a.position(t_s)), a.radius_m)
                  for a in world.agents
                  if not a.repeat and a.position(t_s) == a.position(t_s + 1e3))
    return dataclasses.replace(world, obstacles=(*world.obstacles, *still), agents=())


def _judge_blocked(req: NavigationRequest, world: World, summary: dict[str, Any],
                   log: TruthLog, start: Pose2D, goal: Pose2D) -> None:
    """A reported blocked route: ``blocked`` when it stopped with no contact, stands, and no
    way is left on the exact world; otherwise a failure saying which part was wrong."""
    if log.contacts:
        return
    exists = req.way_exists
    if exists is None:
        exists = way_exists(_at_rest(world, log.info.time_s), req.profile, req.options,
                            log.final_pose, goal)
    standing = abs(log.speeds[-1]) < req.judge.stop_speed_mps
    summary["way_exists"] = exists
    if exists:
        summary["failure_reason"] = "reported the route blocked, but a way is left"
    elif not standing:
        summary["failure_reason"] = "reported the route blocked, but did not stop"
    else:
        summary["outcome"], summary["failure_reason"] = "blocked", ""


def judge_navigation(req: NavigationRequest, mission: NavigateMission, log: TruthLog,
                     end_reason: str, t_s: float, goal: Pose2D | None = None
                     ) -> dict[str, Any]:
    """The trial's outcome and true errors (CONVENTIONS' navigation classes), against the
    world's ``goal`` (default: the mission's, on an exact map the same)."""
    j = req.judge
    goal = goal if goal is not None else mission.goal
    final = log.final_pose
    err = math.hypot(final.x - goal.x, final.y - goal.y)
    yaw_err = abs(math.remainder(final.yaw - goal.yaw, 2 * math.pi))
    rep = mission.report()
    dt = mission.dt_s
    stop = log.longest_stop_s(dt, j.stop_speed_mps)
    within = err <= j.xy_tolerance_m and yaw_err <= j.yaw_tolerance_rad
    if log.contacts:
        outcome, reason = "failed", f"contact with {log.contacts[0].obstacle}"
    elif mission.status == "succeeded" and within:
        reason = ""
        outcome = ("reached_after_recovery" if rep["recovery_count"] else
                   "reached_after_stop" if stop > j.long_stop_s else "reached_clean")
    elif mission.status == "succeeded":
        outcome, reason = "failed", (f"claims the goal but stands {err:.2f} m / "
                                     f"{math.degrees(yaw_err):.1f} deg off it")
    elif mission.status == "failed":
        outcome, reason = "failed", rep["failure_reason"]
    else:
        outcome, reason = "failed", end_reason
    true = log.true_poses
    dist = path_length(true)
    truth_err, nav_err, xte_true = _estimate_errors(mission, true)
    steer = np.asarray(log.steers)
    rev = steer_reversals(steer)
    return {
        **rep,
        "outcome": outcome, "reached": outcome.startswith("reached"),
        "failure_reason": reason, "end_reason": end_reason,
        "actual_start": [log.start.x, log.start.y, log.start.yaw],
        "final_pose": [final.x, final.y, final.yaw],
        "true_final_error_m": err, "true_final_yaw_error_deg": math.degrees(yaw_err),
        "collision_count": len({c.obstacle for c in log.contacts}),
        "contacts": log.contact_records(),
        "longest_stop_s": stop,
        "time_to_goal_s": t_s if outcome.startswith("reached") else None,
        "path_length_m": dist,
        "cross_track_rms_true_m": _rms(xte_true),
        "localization_rms_m": _rms(truth_err), "localization_max_m": _max(truth_err),
        "navigation_pose_rms_m": _rms(nav_err), "navigation_pose_max_m": _max(nav_err),
        "steer_reversals": rev, "steer_reversals_per_10m": 10.0 * rev / max(dist, 1e-9),
        "min_clearance_m": log.min_clearance_m(true),
        "min_agent_distance_m": log.min_agent_distance_m,
    }


def _rms(v: list[float]) -> float | None:
    return float(np.sqrt(np.mean(np.square(v)))) if v else None


def _max(v: list[float]) -> float | None:
    return float(np.max(v)) if v else None


def _estimate_errors(mission: NavigateMission, true: np.ndarray
                     ) -> tuple[list[float], list[float], list[float]]:
    """Per tick: raw estimate vs truth, navigator's pose vs truth, and the true pose's
    distance from the path the navigator followed at that tick."""
    raw_err, nav_err, xte = [], [], []
    paths = mission.paths
    k_path = -1
    for k, (raw, pose) in enumerate(mission.estimates):
        if k >= len(true):
            break
        tx, ty = true[k, 0], true[k, 1]
        raw_err.append(math.hypot(raw[0] - tx, raw[1] - ty))
        nav_err.append(math.hypot(pose[0] - tx, pose[1] - ty))
        while k_path + 1 < len(paths) and paths[k_path + 1][0] <= k:
            k_path += 1
        if k_path >= 0:
            xte.append(cross_track_error(true[k, :2], paths[k_path][1].poses[:, :2]))
    return raw_err, nav_err, xte


def _sink(out_dir: Path | None, record: bool, live: Any, profile: RobotProfile) -> Any:
    if out_dir is None and live is None:
        return None
    if not record and live is None:
        return None
    from ackernav.interop.run_sink import RunSink

    return RunSink(out_dir if record else None, record=record, live=live)
