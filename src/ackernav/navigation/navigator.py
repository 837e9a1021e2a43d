"""The navigator: plan -> follow -> replan -> recover -> succeed, or fail with a reason.

It is ticked at the controller rate with the pose estimate (map frame), the measured
velocity and the scans that arrived since the last tick, and returns the command to send.
Everything runs in the map frame: the local costmap is a rolling window in ``map`` around
the estimate (with the odometry pose source ``map`` and ``odom`` differ by a constant).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal, Protocol

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.errors import AckernavError, ConfigError
from ackernav.geometry.se2 import Pose2D, compose, transform_points
from ackernav.maps.grid import LETHAL_OBSTACLE, NO_INFORMATION, Costmap2D
from ackernav.navigation.checkers import GoalChecker, ProgressChecker, ProgressCheckerOptions
from ackernav.navigation.collision_monitor import (
    CollisionMonitor,
    CollisionMonitorOptions,
    MonitorAction,
    to_twist,
)
from ackernav.navigation.dynamic_obstacles import DynamicObstacleTracker
from ackernav.navigation.give_way import GiveWay, GiveWayOptions
from ackernav.navigation.recoveries import (
    ArcBackUp,
    MultiPointTurn,
    Recovery,
    RecoveryOptions,
    RecoveryPlan,
    Wait,
)
from ackernav.planning.errors import NoValidPathCouldBeFound, PlannerTimedOut
from ackernav.planning.path import Path
from ackernav.robot.interface import LaserScan, SteerCommand, Twist
from ackernav.robot.kinematics import central_from_twist
from ackernav.robot.profile import RobotProfile

__all__ = ["NavEvent", "NavigationFailed", "Navigator", "NavigatorOptions"]

Status = Literal["idle", "active", "succeeded", "failed"]


class NavigationFailed(AckernavError):
    """The navigator gave up; the message says why."""


class PlannerLike(Protocol):
    """What the navigator needs of a planner."""

    def plan(self, costmap: Costmap2D, start: Pose2D, goal: Pose2D) -> Path:
        """A path from start to goal in the costmap's frame."""
        ...


class ControllerLike(Protocol):
    """What the navigator needs of a controller."""

    def set_plan(self, path: Path) -> None:
        """Follow ``path`` from now on."""
        ...

    def compute_velocity_commands(self, pose: NDArray[np.float64], velocity: tuple[float, float],
                                  costmap: Costmap2D | None) -> Twist:
        """The next command."""
        ...

    def reset(self) -> None:
        """Forget internal state."""
        ...


class CostmapLike(Protocol):
    """A costmap layer stack that takes scans."""

    def update(self, scan: LaserScan, laser_pose: NDArray[np.float64],
               robot_pose: NDArray[np.float64]) -> None:
        """Mark and clear from one scan."""
        ...

    @property
    def costmap(self) -> Costmap2D:
        """The current inflated costmap."""
        ...


FootprintCost = Callable[[Costmap2D, NDArray[np.float64]], NDArray[np.uint8]]


@dataclass(frozen=True)
class NavigatorOptions:
    """Rates, tolerances and recovery budget (Nav2 names where they exist)."""

    controller_frequency: float = opt(20.0, gt=0.0, le=200.0)
    planner_frequency: float = opt(1.0, ge=0.0, le=50.0)
    local_costmap_update_frequency: float = opt(10.0, gt=0.0, le=100.0)
    global_costmap_update_frequency: float = opt(1.0, ge=0.0, le=50.0)
    # Tighter than Nav2's 0.25 m: the checker sees the estimate, so stopping at its edge puts
    # the true pose outside 0.25 m whenever localisation is a few centimetres off.
    xy_goal_tolerance: float = opt(0.10, gt=0.0, le=10.0)
    yaw_goal_tolerance: float = opt(0.25, gt=0.0, le=math.pi)
    blocked_check_dist_m: float = opt(4.0, gt=0.0, le=50.0)
    blocked_replan_period_s: float = opt(0.25, ge=0.0, le=10.0)
    max_recoveries: int = opt(6, ge=0, le=100)
    max_planner_failures: int = opt(5, ge=1, le=100)
    # No path at all (the search exhausted, not a blocked start): stand, replan every
    # no_path_replan_period_s, and report the route blocked after blocked_timeout_s.
    blocked_timeout_s: float = opt(6.0, gt=0.0, le=600.0)
    no_path_replan_period_s: float = opt(1.0, gt=0.0, le=60.0)
    monitor_memory_radius_m: float = opt(2.5, gt=0.0, le=20.0)
    yield_time_s: float = opt(2.0, ge=0.0, le=20.0)
    # Slower speeds tried (fractions of the command) before a yield stops the robot; () stops.
    yield_speed_scales: tuple[float, ...] = opt((0.6, 0.4, 0.25, 0.15))
    yield_min_speed_mps: float = opt(0.05, ge=0.0, le=1.0)
    replan_stitch_m: float = opt(0.0, ge=0.0, le=20.0)
    replan_stitch_max_offset_m: float = opt(0.3, gt=0.0, le=5.0)
    progress: ProgressCheckerOptions = opt(ProgressCheckerOptions())
    collision_monitor: CollisionMonitorOptions = opt(CollisionMonitorOptions())
    recovery: RecoveryOptions = opt(RecoveryOptions())
    give_way: GiveWayOptions = opt(GiveWayOptions())

    def __post_init__(self) -> None:
        if not all(0.0 < k <= 1.0 for k in self.yield_speed_scales):
            raise ConfigError(f"yield_speed_scales: each must be in (0, 1], got "
                              f"{self.yield_speed_scales}")


@dataclass
class NavEvent:
    """Something that happened: a (re)plan, a recovery, a monitor action, the end."""

    t_s: float
    kind: str
    detail: dict[str, Any] = field(default_factory=dict)


class Navigator:
    """Drives to a goal (through waypoints) with a planner, a controller, costmaps and a
    collision monitor."""

    def __init__(self, profile: RobotProfile, planner: PlannerLike, controller: ControllerLike,
                 global_costmap: CostmapLike, local_costmap: CostmapLike,
                 footprint_cost: FootprintCost, options: NavigatorOptions | None = None,
                 dynamic: DynamicObstacleTracker | None = None) -> None:
        self.profile = profile
        self.options = options or NavigatorOptions()
        self.planner = planner
        self.controller = controller
        self.global_costmap = global_costmap
        self.local_costmap = local_costmap
        self.footprint_cost = footprint_cost
        self.dynamic = dynamic
        self.yield_count = 0
        self._yielding = False
        self.give_way = GiveWay(self.options.give_way, profile)
        self.give_way_count = 0
        self._giving_way = False
        self._static_points_base = np.zeros((0, 2))
        self._steer_cmd = 0.0
        self._v_now = 0.0
        self._t_conflict = -math.inf
        o = self.options
        self.monitor = CollisionMonitor(o.collision_monitor, profile.footprint, profile.wheelbase_m)
        self.goal_checker = GoalChecker(o.xy_goal_tolerance, o.yaw_goal_tolerance)
        self.progress = ProgressChecker(o.progress)
        self.recoveries: list[Recovery] = [
            ArcBackUp(o.recovery, profile), Wait(o.recovery), MultiPointTurn(o.recovery, profile)]
        self.status: Status = "idle"
        self.failure_reason = ""
        self.failure_kind = ""
        self._no_path_since: float | None = None
        self.events: list[NavEvent] = []
        self.path: Path | None = None
        self.goals: list[NDArray[np.float64]] = []
        self.recovery_count = 0
        self.monitor_stop_s = 0.0
        self.longest_monitor_stop_s = 0.0
        self._planner_failures = 0
        self._t_plan = -math.inf
        self._t_blocked_plan = -math.inf
        self._t_local = -math.inf
        self._t_global = -math.inf
        self._recovery: RecoveryPlan | None = None
        self._t_recovery = 0.0
        self._next_recovery = 0
        self._scan_points_base = np.zeros((0, 2))
        self._replan_now = False
        self._stitch_failures = 0

    # Public API -------------------------------------------------------------------------
    def start(self, goal: Pose2D, waypoints: Sequence[Pose2D] = (), t_s: float = 0.0) -> None:
        """Begin navigating to ``goal`` through ``waypoints`` (in order)."""
        self.goals = [w.as_array() for w in waypoints] + [goal.as_array()]
        self.status = "active"
        self.failure_reason = ""
        self.failure_kind = ""
        self._no_path_since = None
        self.path = None
        self._t_plan = -math.inf
        self.recovery_count = 0
        self._next_recovery = 0
        self._recovery = None
        self._event(t_s, "start", goal=goal.as_array().tolist(), waypoints=len(waypoints))

    def tick(self, t_s: float, pose: NDArray[np.float64], velocity: tuple[float, float],
             scans: Sequence[LaserScan]) -> Twist | SteerCommand:
        """One control cycle: returns the command to send."""
        pose = np.asarray(pose, dtype=float)
        self._v_now = float(velocity[0])
        if abs(velocity[0]) > 0.05:
            self._steer_cmd = float(central_from_twist(velocity[0], velocity[1],
                                                       self.profile.wheelbase_m))
        self._sense(t_s, pose, scans)
        if self.status != "active":
            return Twist(0.0, 0.0)
        goal = self.goals[0]
        if self._at_goal(pose, goal):
            self.goals.pop(0)
            self._event(t_s, "goal_reached", pose=pose.tolist(), remaining=len(self.goals))
            if not self.goals:
                self.status = "succeeded"
                return Twist(0.0, 0.0)
            self.path = None
            self.progress.reset(pose, t_s)
            goal = self.goals[0]
        if self._recovery is not None:
            return self._recovery_command(t_s, pose)
        if self._no_path_since is not None:
            # The way is closed (for now): stand, replan now and then, until blocked_timeout_s.
            self.progress.reset(pose, t_s)
            if t_s - self._t_plan < self.options.no_path_replan_period_s:
                return Twist(0.0, 0.0)
            if not self._plan(t_s, pose, goal):
                return Twist(0.0, 0.0)
        if self.progress.stuck(pose, t_s):
            self._event(t_s, "stuck", pose=pose.tolist())
            return self._begin_recovery(t_s, pose, "stuck")
        if self._need_plan(t_s, pose):
            ok = self._plan(t_s, pose, goal)
            if not ok:
                if self.status != "active" or self._no_path_since is not None:
                    return Twist(0.0, 0.0)
                return self._begin_recovery(t_s, pose, "planner_failed")
        assert self.path is not None
        try:
            cmd = self.controller.compute_velocity_commands(pose, velocity,
                                                            self.local_costmap.costmap)
        except AckernavError as exc:
            # The controller sees the path blocked ahead: stop, replan on the next tick.
            self._event(t_s, "controller_blocked", reason=type(exc).__name__,
                        message=str(exc)[:200])
            self._replan_now = True
            return Twist(0.0, 0.0)
        return self._monitor(t_s, pose, cmd)

    # Sensing ---------------------------------------------------------------------------
    def sense(self, t_s: float, pose: NDArray[np.float64], scans: Sequence[LaserScan]) -> None:
        """Feed scans to the costmaps (and the moving-obstacle tracker) without driving, e.g.
        while another behaviour (a parking manoeuvre) has the robot."""
        self._sense(t_s, pose, scans)

    def _sense(self, t_s: float, pose: NDArray[np.float64], scans: Sequence[LaserScan]) -> None:
        if not scans:
            return
        scan = scans[-1]
        m = self.profile.laser_mount
        mount = np.array([m.x_m, m.y_m, m.yaw_rad])
        self._scan_points_base = transform_points(mount, scan.points())
        laser_pose = compose(pose, mount)
        self._static_points_base = self._scan_points_base
        if self.dynamic is not None:
            movers = self.dynamic.update(t_s, transform_points(pose, self._scan_points_base))
            scan = _without_beams(scan, movers)
            self._static_points_base = self._scan_points_base[~movers]
        if t_s - self._t_local >= 1.0 / self.options.local_costmap_update_frequency - 1e-9:
            self._t_local = t_s
            self.local_costmap.update(scan, laser_pose, pose)
        gf = self.options.global_costmap_update_frequency
        if gf > 0 and t_s - self._t_global >= 1.0 / gf - 1e-9:
            self._t_global = t_s
            self.global_costmap.update(self._unmapped_only(scan, laser_pose), laser_pose, pose)

    def _unmapped_only(self, scan: LaserScan, laser_pose: NDArray[np.float64]) -> LaserScan:
        """The scan with the beams the static map already explains turned into no-returns,
        so a small localisation error does not paint a second, shifted copy of the map's
        walls into the global costmap (which closes doors 0.1 m wider than the robot)."""
        if self.dynamic is None:
            return scan
        r = scan.ranges.astype(float)
        a = scan.angles
        ok = np.isfinite(r)
        r0 = np.where(ok, r, 0.0)
        world = transform_points(laser_pose, np.stack([r0 * np.cos(a), r0 * np.sin(a)], axis=1))
        static = ok & self.dynamic.explained(world)
        if not np.any(static):
            return scan
        ranges = scan.ranges.copy()
        ranges[static] = np.inf
        return replace(scan, ranges=ranges)

    def obstacle_points_base(self, pose: NDArray[np.float64]) -> NDArray[np.float64]:
        """Scan points plus remembered lethal cells near the robot, in ``base_link``."""
        return self._with_memory(pose, self._scan_points_base)

    def _static_obstacle_points_base(self, pose: NDArray[np.float64]) -> NDArray[np.float64]:
        """As :meth:`obstacle_points_base` without the points of moving tracks."""
        return self._with_memory(pose, self._static_points_base)

    def _with_memory(self, pose: NDArray[np.float64], pts: NDArray[np.float64]
                     ) -> NDArray[np.float64]:
        cm = self.local_costmap.costmap
        g = cm.geometry
        r = self.options.monitor_memory_radius_m
        rc0 = g.world_to_cell(np.array([pose[0] - r, pose[1] - r]))
        rc1 = g.world_to_cell(np.array([pose[0] + r, pose[1] + r]))
        r0, c0 = max(int(rc0[0]), 0), max(int(rc0[1]), 0)
        r1, c1 = min(int(rc1[0]) + 1, g.height), min(int(rc1[1]) + 1, g.width)
        if r1 > r0 and c1 > c0:
            cells = np.argwhere(cm.data[r0:r1, c0:c1] == LETHAL_OBSTACLE)
            if cells.size:
                world = g.cell_to_world(cells + np.array([r0, c0]))
                c, s = math.cos(pose[2]), math.sin(pose[2])
                dx, dy = world[:, 0] - pose[0], world[:, 1] - pose[1]
                mem = np.stack([c * dx + s * dy, -s * dx + c * dy], axis=1)
                pts = np.vstack([pts, mem])
        return pts

    # Goal and planning -----------------------------------------------------------------
    def _at_goal(self, pose: NDArray[np.float64], goal: NDArray[np.float64]) -> bool:
        if len(self.goals) > 1:  # waypoints: position only, generous
            return math.hypot(goal[0] - pose[0], goal[1] - pose[1]) < 1.0
        return self.goal_checker.reached(pose, goal)

    def _need_plan(self, t_s: float, pose: NDArray[np.float64]) -> bool:
        if self.path is None or self._replan_now:
            self._replan_now = False
            return True
        pf = self.options.planner_frequency
        if pf > 0 and t_s - self._t_plan >= 1.0 / pf:
            return True
        if (t_s - self._t_blocked_plan >= self.options.blocked_replan_period_s
                and self._path_blocked(pose)):
            self._t_blocked_plan = t_s
            self._event(t_s, "path_blocked")
            return True
        return False

    def _path_blocked(self, pose: NDArray[np.float64]) -> bool:
        path = self.path
        if path is None:
            return False
        xy = path.poses[:, :2]
        i0 = int(np.argmin(np.hypot(xy[:, 0] - pose[0], xy[:, 1] - pose[1])))
        seg = np.hypot(*np.diff(xy[i0:], axis=0).T)
        n = int(np.searchsorted(np.cumsum(seg), self.options.blocked_check_dist_m)) + 1
        ahead = path.poses[i0 + 1:i0 + 1 + n]
        if ahead.size == 0:
            return False
        cost = self.footprint_cost(self.local_costmap.costmap, ahead)
        return bool(np.any((cost >= LETHAL_OBSTACLE) & (cost != 255)))

    def _plan(self, t_s: float, pose: NDArray[np.float64], goal: NDArray[np.float64]) -> bool:
        self._t_plan = t_s
        keep = self._kept_prefix(pose)
        start = keep.poses[-1] if keep is not None else pose
        try:
            path = self.planner.plan(self.global_costmap.costmap, Pose2D.from_array(start),
                                     Pose2D.from_array(goal))
            if keep is not None:
                path = _join(keep, path)
        except AckernavError as exc:
            if keep is not None:
                # The stitch point may be the problem: try again from the robot itself.
                self._stitch_failures += 1
                try:
                    path = self.planner.plan(self.global_costmap.costmap,
                                             Pose2D.from_array(pose), Pose2D.from_array(goal))
                except AckernavError as exc2:
                    return self._plan_failed(t_s, exc2)
            else:
                return self._plan_failed(t_s, exc)
        self._planner_failures = 0
        if self._no_path_since is not None:
            self._event(t_s, "way_open", waited_s=t_s - self._no_path_since)
            self._no_path_since = None
        first = self.path is None
        self.path = path
        self.controller.set_plan(path)
        self._event(t_s, "plan", length_m=path.length_m, cusps=path.cusps, first=first)
        return True

    def _plan_failed(self, t_s: float, exc: AckernavError) -> bool:
        self._planner_failures += 1
        self._event(t_s, "plan_failed", reason=type(exc).__name__, message=str(exc))
        if isinstance(exc, NoValidPathCouldBeFound | PlannerTimedOut):
            # No way from a free start: stop here (the old path runs into what closed it).
            if self._no_path_since is None:
                self._no_path_since = t_s
                self._event(t_s, "no_path", message=str(exc)[:200])
            self.path = None
            waited = t_s - self._no_path_since
            if waited >= self.options.blocked_timeout_s:
                self.failure_kind = "blocked"
                self._fail(t_s, f"blocked: no path to the goal for {waited:.1f} s ({exc})")
            return False
        if self._planner_failures > self.options.max_planner_failures and self.path is None:
            self._fail(t_s, f"planner failed {self._planner_failures} times: {exc}")
            return False
        return self.path is not None

    def _kept_prefix(self, pose: NDArray[np.float64]) -> Path | None:
        """The stretch of the current path from the robot to ``replan_stitch_m`` ahead, kept
        on a replan so the commands stay continuous (a fresh search starts with lattice
        primitives that would jerk the steering); None to plan from the robot itself."""
        path, d = self.path, self.options.replan_stitch_m
        if path is None or d <= 0.0 or len(path) < 3:
            return None
        xy = path.poses[:, :2]
        i0 = int(np.argmin(np.hypot(xy[:, 0] - pose[0], xy[:, 1] - pose[1])))
        if math.hypot(*(xy[i0] - pose[:2])) > self.options.replan_stitch_max_offset_m:
            return None
        seg = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy[i0:], axis=0).T))])
        i1 = i0 + int(np.searchsorted(seg, d))
        if i1 >= len(path) - 1 or np.any(np.diff(path.direction[i0:i1 + 1]) != 0):
            return None  # too close to the goal, or a cusp inside: plan from the robot
        cost = self.footprint_cost(self.local_costmap.costmap, path.poses[i0:i1 + 1])
        if np.any((cost >= LETHAL_OBSTACLE) & (cost != NO_INFORMATION)):
            return None
        return Path(path.poses[i0:i1 + 1].copy(), path.direction[i0:i1 + 1].copy(),
                    path.curvature[i0:i1 + 1].copy(), path.frame_id)

    # Recoveries ------------------------------------------------------------------------
    def _checker(self) -> Callable[[NDArray[np.float64]], bool]:
        cm = self.local_costmap.costmap

        def check(poses: NDArray[np.float64]) -> bool:
            cost = self.footprint_cost(cm, poses)
            return bool(np.all((cost < LETHAL_OBSTACLE) | (cost == NO_INFORMATION)))

        return check

    def _begin_recovery(self, t_s: float, pose: NDArray[np.float64], why: str) -> Twist:
        if self.recovery_count >= self.options.max_recoveries:
            self._fail(t_s, f"{why}: gave up after {self.recovery_count} recoveries")
            return Twist(0.0, 0.0)
        pts = self.obstacle_points_base(pose)
        nearest = pts[int(np.argmin(np.hypot(pts[:, 0], pts[:, 1])))] if pts.size else None
        check = self._checker()
        n = len(self.recoveries)
        for k in range(n):
            rec = self.recoveries[(self._next_recovery + k) % n]
            plan = rec.plan(pose, check, nearest)
            if plan is not None:
                self._next_recovery = (self._next_recovery + k + 1) % n
                self._recovery = plan
                self._t_recovery = t_s
                self.recovery_count += 1
                self._event(t_s, "recovery", name=plan.name, why=why)
                return Twist(0.0, 0.0)
        self._fail(t_s, f"{why}: no recovery manoeuvre is collision-free")
        return Twist(0.0, 0.0)

    def _recovery_command(self, t_s: float, pose: NDArray[np.float64]) -> Twist | SteerCommand:
        assert self._recovery is not None
        cmd = self._recovery.command_at(t_s - self._t_recovery)
        if cmd is None:
            self._event(t_s, "recovery_done", name=self._recovery.name)
            self._recovery = None
            self.path = None
            self.progress.reset(pose, t_s)
            self.controller.reset()
            return Twist(0.0, 0.0)
        v, steer = cmd
        out = self._monitor(t_s, pose, SteerCommand(v, steer))
        return out

    # Monitor ---------------------------------------------------------------------------
    def _monitor(self, t_s: float, pose: NDArray[np.float64],
                 cmd: Twist | SteerCommand) -> Twist | SteerCommand:
        out = self._give_way(t_s, pose, cmd)
        if out is not None:
            return out
        return self._monitored(t_s, pose, cmd)

    def _give_way(self, t_s: float, pose: NDArray[np.float64],
                  cmd: Twist | SteerCommand) -> Twist | SteerCommand | None:
        """Out of the way of a walker who would reach the robot even if it stood still
        (:mod:`ackernav.navigation.give_way`); None when nobody does."""
        gw = self.options.give_way
        if self.dynamic is None or not gw.enabled:
            return None
        fp, wb = self.profile.footprint, self.profile.wheelbase_m
        if math.isinf(self.dynamic.time_to_conflict(pose, 0.0, self._steer_cmd, fp, wb)):
            if not self._giving_way:
                return None
            if t_s - self._t_conflict >= gw.clear_s:
                self._giving_way = False
                self._replan_now = True          # back on a path from where it stands now
                self._event(t_s, "give_way_done")
                return None
        else:
            self._t_conflict = t_s
        walkers = self.dynamic.movers()
        cm = self.local_costmap.costmap

        def static_ok(poses: NDArray[np.float64]) -> NDArray[np.bool_]:
            cost = self.footprint_cost(cm, poses)
            return np.asarray((cost < LETHAL_OBSTACLE) | (cost == NO_INFORMATION), dtype=bool)

        v_now = float(self._v_now)
        choice = self.give_way.choose(pose, v_now, self._steer_cmd, walkers, static_ok)
        if not self._giving_way:
            self.give_way_count += 1
            self._event(t_s, "give_way", walkers=len(walkers),
                        clearance_m=None if choice is None else choice.clearance_m)
        self._giving_way = True
        self.progress.reset(pose, t_s)   # giving way is not being stuck
        if choice is None:
            return Twist(0.0, 0.0)
        move = SteerCommand(choice.v_mps, choice.steer_rad)
        twist = to_twist(move, wb)
        act = self.monitor.filter(twist, self._static_obstacle_points_base(pose))
        if act.action == "stop":
            return Twist(0.0, 0.0)
        if act.action == "slowdown" and twist.v_mps:
            scale = act.command.v_mps / twist.v_mps
            return SteerCommand(move.v_mps * scale, move.steer_rad)
        return move

    def _monitored(self, t_s: float, pose: NDArray[np.float64],
                   cmd: Twist | SteerCommand) -> Twist | SteerCommand:
        twist = to_twist(cmd, self.profile.wheelbase_m)
        act = self.monitor.filter(twist, self.obstacle_points_base(pose))
        dt = 1.0 / self.options.controller_frequency
        if act.action != "stop" and self.dynamic is not None and twist.v_mps != 0.0:
            steer = float(central_from_twist(twist.v_mps, twist.omega_radps,
                                             self.profile.wheelbase_m))
            act = self._yield(t_s, pose, twist, steer, act)
        if act.action == "stop":
            self.monitor_stop_s += dt
            self.longest_monitor_stop_s = max(self.longest_monitor_stop_s, self.monitor_stop_s)
            if self.monitor_stop_s - dt <= 0:
                self._event(t_s, "monitor_stop", nearest_m=act.nearest_m)
        else:
            self.monitor_stop_s = 0.0
        if act.action == "none":
            return cmd
        if isinstance(cmd, SteerCommand):
            scale = act.command.v_mps / twist.v_mps if twist.v_mps else 0.0
            return SteerCommand(cmd.v_mps * scale, cmd.steer_rad)
        return act.command

    def _yield(self, t_s: float, pose: NDArray[np.float64], twist: Twist, steer: float,
               act: MonitorAction) -> MonitorAction:
        """Give way to moving tracks whose predicted path meets the robot's sweep within the
        tracker's horizon: drive at the largest of ``yield_speed_scales`` whose sweep meets
        nobody in the horizon (a driver slowing for a crossing walker); else stop, if standing
        still keeps clear of them or the conflict is within ``yield_time_s`` (a stationary
        robot inside a walker's predicted path only stops when it must: it may still clear
        the path, and the walker may be the one to wait)."""
        assert self.dynamic is not None
        fp, wb = self.profile.footprint, self.profile.wheelbase_m
        v = twist.v_mps
        ttc = self.dynamic.time_to_conflict(pose, v, steer, fp, wb)
        if math.isinf(ttc):
            self._yielding = False
            return act
        cap = act.command.v_mps / v if act.action == "slowdown" else 1.0
        scale = 0.0
        for k in sorted(self.options.yield_speed_scales, reverse=True):
            k = min(k, cap)
            if abs(v * k) >= self.options.yield_min_speed_mps and math.isinf(
                    self.dynamic.time_to_conflict(pose, v * k, steer, fp, wb)):
                scale = k
                break
        if scale == 0.0 and ttc >= self.options.yield_time_s and not math.isinf(
                self.dynamic.time_to_conflict(pose, 0.0, steer, fp, wb)):
            self._yielding = False
            return act
        if not self._yielding:
            self.yield_count += 1
            self._event(t_s, "yield", time_to_conflict_s=ttc, speed_scale=scale)
        self._yielding = True
        self.progress.reset(pose, t_s)  # waiting for a walker is not being stuck
        return MonitorAction("slowdown" if scale > 0.0 else "stop",
                             Twist(v * scale, twist.omega_radps * scale), act.nearest_m)

    def _fail(self, t_s: float, reason: str) -> None:
        self.status = "failed"
        self.failure_reason = reason
        self._event(t_s, "failed", reason=reason)

    def _event(self, t_s: float, kind: str, **detail: Any) -> None:
        last = self.events[-1] if self.events else None
        if last is not None and last.kind == kind and kind in _REPEATING and t_s - last.t_s < 1.0:
            last.detail["repeats"] = int(last.detail.get("repeats", 1)) + 1
            return
        self.events.append(NavEvent(t_s, kind, detail))


#: Events that may fire every tick; repeats within a second are counted, not listed.
_REPEATING = frozenset({"controller_blocked", "path_blocked", "plan_failed", "monitor_stop",
                        "no_path"})


def _without_beams(scan: LaserScan, hit_mask: NDArray[np.bool_]) -> LaserScan:
    """``scan`` with the hits (in ``points()`` order) that ``hit_mask`` selects turned into
    NaN (neither marks nor clears); the scan itself where nothing is selected."""
    if not np.any(hit_mask):
        return scan
    hits = np.flatnonzero(scan.hits())
    ranges = scan.ranges.copy()
    ranges[hits[hit_mask]] = np.nan
    return replace(scan, ranges=ranges)


def _join(head: Path, tail: Path) -> Path:
    """``head`` followed by ``tail`` (whose first pose repeats head's last)."""
    return Path(np.concatenate([head.poses, tail.poses[1:]]),
                np.concatenate([head.direction, tail.direction[1:]]).astype(np.int8),
                np.concatenate([head.curvature, tail.curvature[1:]]), tail.frame_id)
