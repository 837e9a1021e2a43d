"""Navigator state machine with fake planner, controller and costmaps."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np
import pytest
from numpy.typing import NDArray

from ackernav.errors import AckernavError
from ackernav.geometry.se2 import Pose2D
from ackernav.maps.grid import LETHAL_OBSTACLE, NO_INFORMATION, Costmap2D, GridGeometry
from ackernav.navigation.checkers import ProgressCheckerOptions
from ackernav.navigation.navigator import Navigator, NavigatorOptions
from ackernav.navigation.recoveries import RecoveryOptions
from ackernav.planning.path import Path
from ackernav.robot.interface import LaserScan, SteerCommand, Twist
from ackernav.robot.profile import load_profile

PROFILE = load_profile("hunter2")
DT = 0.05


class PlanError(AckernavError):
    """The fake planner found no path."""


class FakePlanner:
    """Straight paths from start to goal; can be told to fail."""

    def __init__(self) -> None:
        self.calls: list[tuple[float, float, float]] = []
        self.fail = False

    def plan(self, costmap: Costmap2D, start: Pose2D, goal: Pose2D) -> Path:
        self.calls.append((start.x, start.y, start.yaw))
        if self.fail:
            raise PlanError("no path")
        n = max(2, int(math.hypot(goal.x - start.x, goal.y - start.y) / 0.05) + 1)
        yaw = math.atan2(goal.y - start.y, goal.x - start.x)
        poses = np.stack([np.linspace(start.x, goal.x, n), np.linspace(start.y, goal.y, n),
                          np.full(n, yaw)], axis=1)
        return Path.from_poses(poses)


class FakeController:
    """Constant command; can raise once or always."""

    def __init__(self, v: float = 0.5) -> None:
        self.v = v
        self.plans: list[Path] = []
        self.resets = 0
        self.raise_next = 0

    def set_plan(self, path: Path) -> None:
        self.plans.append(path)

    def compute_velocity_commands(self, pose: NDArray[np.float64], velocity: tuple[float, float],
                                  costmap: Costmap2D | None) -> Twist:
        if self.raise_next > 0:
            self.raise_next -= 1
            raise PlanError("path blocked ahead")
        return Twist(self.v, 0.0)

    def reset(self) -> None:
        self.resets += 1


class FakeCostmap:
    """A fixed free costmap that counts its updates."""

    def __init__(self) -> None:
        g = GridGeometry(400, 200, 0.05, -5.0, -5.0)
        self._cm = Costmap2D(g, np.zeros((200, 400), np.uint8))
        self.updates: list[NDArray[np.float64]] = []

    def update(self, scan: LaserScan, laser_pose: NDArray[np.float64],
               robot_pose: NDArray[np.float64]) -> None:
        self.updates.append(np.asarray(robot_pose, dtype=float).copy())

    @property
    def costmap(self) -> Costmap2D:
        return self._cm


class FootprintCost:
    """Footprint cost per pose: ``cost_fn(poses)`` (free everywhere by default)."""

    def __init__(self) -> None:
        self.cost_fn: Callable[[NDArray[np.float64]], NDArray[np.uint8]] = (
            lambda p: np.zeros(len(p), np.uint8))
        self.queries: list[NDArray[np.float64]] = []

    def __call__(self, costmap: Costmap2D, poses: NDArray[np.float64]) -> NDArray[np.uint8]:
        p = np.asarray(poses, dtype=float).reshape(-1, 3)
        self.queries.append(p)
        return self.cost_fn(p)


class Rig:
    """A navigator with fakes and a kinematic robot driven by its commands."""

    def __init__(self, options: NavigatorOptions | None = None, move: bool = True) -> None:
        self.planner = FakePlanner()
        self.controller = FakeController()
        self.local = FakeCostmap()
        self.global_ = FakeCostmap()
        self.cost = FootprintCost()
        self.nav = Navigator(PROFILE, self.planner, self.controller, self.global_, self.local,
                             self.cost, options)
        self.pose = np.zeros(3)
        self.move = move
        self.k = 0
        self.commands: list[Twist | SteerCommand] = []

    @property
    def status(self) -> str:
        return self.nav.status

    @property
    def t(self) -> float:
        return self.k / 20.0

    def tick(self, scans: tuple[LaserScan, ...] = ()) -> Twist | SteerCommand:
        cmd = self.nav.tick(self.t, self.pose, (0.0, 0.0), scans)
        self.commands.append(cmd)
        if self.move:
            v = cmd.v_mps
            if isinstance(cmd, SteerCommand):
                w = v * math.tan(cmd.steer_rad) / PROFILE.wheelbase_m
            else:
                w = cmd.omega_radps
            self.pose = self.pose + np.array([v * math.cos(self.pose[2]) * DT,
                                              v * math.sin(self.pose[2]) * DT, w * DT])
        self.k += 1
        return cmd

    def run_until(self, t_end: float, scans: tuple[LaserScan, ...] = ()) -> None:
        while self.t < t_end - 1e-9 and self.nav.status == "active":
            self.tick(scans)

    def kinds(self) -> list[str]:
        return [e.kind for e in self.nav.events]


def _opts(**kw: object) -> NavigatorOptions:
    kw.setdefault("replan_stitch_m", 0.0)  # plan from the robot itself unless a test asks
    return replace(NavigatorOptions(), **kw)  # type: ignore[arg-type]


GOAL = Pose2D(8.0, 0.0, 0.0)


def test_plans_on_start_and_follows_the_controller() -> None:
    rig = Rig()
    rig.nav.start(GOAL)
    assert rig.nav.status == "active"
    cmd = rig.tick()
    assert len(rig.planner.calls) == 1
    assert rig.planner.calls[0] == (0.0, 0.0, 0.0)
    assert len(rig.controller.plans) == 1
    assert rig.nav.path is rig.controller.plans[0]
    assert rig.nav.path.length_m == pytest.approx(8.0)
    assert cmd == Twist(0.5, 0.0)
    plan_events = [e for e in rig.nav.events if e.kind == "plan"]
    assert plan_events[0].detail["first"] is True
    assert plan_events[0].detail["length_m"] == pytest.approx(8.0)


def test_idle_navigator_commands_stop() -> None:
    rig = Rig()
    assert rig.tick() == Twist(0.0, 0.0)
    assert rig.planner.calls == []


@pytest.mark.parametrize(("freq", "expected"), [(1.0, 3), (2.0, 6), (0.0, 1)])
def test_replans_at_planner_frequency(freq: float, expected: int) -> None:
    rig = Rig(_opts(planner_frequency=freq))
    rig.nav.start(GOAL)
    rig.run_until(2.99)
    assert len(rig.planner.calls) == expected
    # Each replan starts from the robot's pose at that time.
    if expected > 1:
        assert rig.planner.calls[1][0] == pytest.approx(0.5 / freq, abs=0.03)
    assert rig.nav.status == "active"


def test_replans_when_the_path_ahead_becomes_lethal() -> None:
    rig = Rig(_opts(planner_frequency=0.0, blocked_replan_period_s=0.25))
    rig.nav.start(GOAL)
    rig.run_until(0.5)
    assert len(rig.planner.calls) == 1
    # Unknown cells (255) ahead are not a blockage.
    rig.cost.cost_fn = lambda p: np.where(p[:, 0] > 2.0, NO_INFORMATION, 0).astype(np.uint8)
    rig.run_until(1.0)
    assert len(rig.planner.calls) == 1
    # A lethal footprint cost beyond the checked distance (4 m ahead) is not either.
    rig.cost.cost_fn = lambda p: np.where(p[:, 0] > 5.2, LETHAL_OBSTACLE, 0).astype(np.uint8)
    rig.run_until(1.5)
    assert len(rig.planner.calls) == 1
    # Lethal within the checked distance: replan now, then at most every 0.25 s.
    t_block = rig.t
    rig.cost.cost_fn = lambda p: np.where((p[:, 0] > 3.0) & (p[:, 0] < 3.5), LETHAL_OBSTACLE,
                                          0).astype(np.uint8)
    starts = []
    while rig.t < t_block + 1.0 - 1e-6:
        n_before, x_before = len(rig.planner.calls), rig.pose[0]
        n_queries = len(rig.cost.queries)
        rig.tick()
        if len(rig.planner.calls) > n_before:
            starts.append((rig.t - DT - t_block, x_before))
            # The checked poses start just ahead of the robot and span about 4 m of path.
            q = rig.cost.queries[n_queries]
            assert 0.0 < q[0, 0] - x_before <= 0.1
            assert q[-1, 0] - q[0, 0] == pytest.approx(4.0, abs=0.1)
    assert [t for t, _ in starts] == pytest.approx([0.0, 0.25, 0.5, 0.75])
    # Each replan starts where the robot is.
    assert [c[0] for c in rig.planner.calls[1:]] == pytest.approx([x for _, x in starts])
    assert "path_blocked" in rig.kinds()


def test_succeeds_inside_both_tolerances() -> None:
    rig = Rig(_opts(xy_goal_tolerance=0.2, yaw_goal_tolerance=0.1), move=False)
    rig.nav.start(GOAL)
    rig.pose = np.array([7.85, 0.1, 0.0])      # 0.18 m away, aligned
    rig.pose[2] = 0.15                         # but 0.15 rad off
    assert rig.tick() == Twist(0.5, 0.0)
    assert rig.status == "active"
    rig.pose[2] = 0.09
    assert rig.tick() == Twist(0.0, 0.0)
    assert rig.status == "succeeded"
    assert rig.kinds()[-1] == "goal_reached"
    assert rig.tick() == Twist(0.0, 0.0)
    assert rig.nav.failure_reason == ""


def test_waypoints_are_passed_within_a_metre() -> None:
    rig = Rig(move=False)
    rig.nav.start(GOAL, waypoints=[Pose2D(3.0, 2.0, 1.0)])
    rig.tick()
    assert rig.planner.calls[-1] == (0.0, 0.0, 0.0)
    rig.pose = np.array([2.3, 1.4, -2.0])  # 0.92 m from the waypoint, any heading
    rig.tick()
    assert rig.nav.goals and len(rig.nav.goals) == 1
    assert [e.detail.get("remaining") for e in rig.nav.events if e.kind == "goal_reached"] == [1]
    # The next plan goes to the final goal.
    assert len(rig.planner.calls) == 2
    assert rig.nav.status == "active"


def test_stuck_robot_enters_a_recovery_and_plays_it() -> None:
    opts = _opts(progress=ProgressCheckerOptions(required_movement_radius=0.5,
                                                 movement_time_allowance=1.0))
    rig = Rig(opts, move=False)
    rig.nav.start(GOAL)
    rig.run_until(1.0)
    assert "stuck" not in rig.kinds()
    rig.run_until(1.2)
    assert rig.kinds().count("stuck") == 1
    rec = [e for e in rig.nav.events if e.kind == "recovery"]
    assert len(rec) == 1
    assert rec[0].detail == {"name": "arc_backup", "why": "stuck"}
    assert rig.nav.recovery_count == 1
    t0 = rec[0].t_s
    # The arc back-up: re-steer standing for 0.6 s, then reverse at 0.2 m/s for 3 s.
    rig.run_until(t0 + 0.5)
    assert isinstance(rig.commands[-1], SteerCommand)
    assert rig.commands[-1].v_mps == 0.0
    rig.run_until(t0 + 1.0)
    last = rig.commands[-1]
    assert isinstance(last, SteerCommand)
    assert last.v_mps == pytest.approx(-0.2)
    assert abs(last.steer_rad) == pytest.approx(PROFILE.effective_max_central_steer_rad)
    rig.run_until(t0 + 3.55)
    assert "recovery_done" not in rig.kinds()
    rig.run_until(t0 + 3.75)
    assert "recovery_done" in rig.kinds()
    assert rig.controller.resets == 1
    assert rig.nav.path is not None  # replanned after the recovery
    assert len(rig.planner.calls) >= 2


def test_fails_with_a_reason_after_max_recoveries() -> None:
    opts = _opts(max_recoveries=2,
                 progress=ProgressCheckerOptions(required_movement_radius=0.5,
                                                 movement_time_allowance=0.5),
                 recovery=RecoveryOptions(wait_s=0.5, backup_dist_m=0.1))
    rig = Rig(opts, move=False)
    rig.nav.start(GOAL)
    rig.run_until(30.0)
    assert rig.nav.status == "failed"
    assert rig.nav.recovery_count == 2
    assert [e.detail["name"] for e in rig.nav.events if e.kind == "recovery"] == [
        "arc_backup", "wait"]
    assert rig.nav.failure_reason == "stuck: gave up after 2 recoveries"
    assert rig.kinds().count("stuck") == 3
    assert rig.kinds()[-1] == "failed"
    assert rig.tick() == Twist(0.0, 0.0)


def test_fails_when_the_planner_keeps_failing() -> None:
    opts = _opts(max_planner_failures=2, max_recoveries=10,
                 recovery=RecoveryOptions(wait_s=0.2, backup_dist_m=0.1))
    rig = Rig(opts, move=False)
    rig.planner.fail = True
    rig.nav.start(GOAL)
    rig.run_until(60.0)
    assert rig.nav.status == "failed"
    assert len(rig.planner.calls) == 3
    assert rig.nav.failure_reason.startswith("planner failed 3 times")
    assert "no path" in rig.nav.failure_reason
    # Between failures the navigator tried recoveries.
    assert [e.detail["why"] for e in rig.nav.events if e.kind == "recovery"] == [
        "planner_failed", "planner_failed"]


def test_planner_failure_with_a_path_keeps_the_old_path() -> None:
    rig = Rig(_opts(planner_frequency=2.0))
    rig.nav.start(GOAL)
    rig.tick()
    first = rig.nav.path
    rig.planner.fail = True
    rig.run_until(2.0)
    assert rig.nav.status == "active"
    assert rig.nav.path is first
    assert len(rig.planner.calls) == 4  # t = 0 (ok), 0.5, 1.0, 1.5 (failed)
    assert "plan_failed" in rig.kinds()
    assert "recovery" not in rig.kinds()
    assert rig.commands[-1] == Twist(0.5, 0.0)


def test_recovery_budget_also_bounds_planner_failures() -> None:
    opts = _opts(max_recoveries=1, recovery=RecoveryOptions(wait_s=0.2, backup_dist_m=0.1))
    rig = Rig(opts, move=False)
    rig.planner.fail = True
    rig.nav.start(GOAL)
    rig.run_until(30.0)
    assert rig.nav.status == "failed"
    assert rig.nav.failure_reason == "planner_failed: gave up after 1 recoveries"


@pytest.mark.parametrize("freq", [1.0, 0.0])
def test_controller_exception_stops_and_replans(freq: float) -> None:
    rig = Rig(_opts(planner_frequency=freq))
    rig.nav.start(GOAL)
    rig.run_until(0.5)
    assert len(rig.planner.calls) == 1
    rig.controller.raise_next = 1
    assert rig.tick() == Twist(0.0, 0.0)
    ev = rig.nav.events[-1]
    assert ev.kind == "controller_blocked"
    assert ev.detail["reason"] == "PlanError"
    assert ev.detail["message"] == "path blocked ahead"
    assert rig.nav.status == "active"
    assert rig.tick() == Twist(0.5, 0.0)
    assert len(rig.planner.calls) == 2


def test_recovery_checker_treats_unknown_cells_as_free() -> None:
    # Reversing into cells the laser never saw (unknown, 255) next to free ones.
    opts = _opts(progress=ProgressCheckerOptions(required_movement_radius=0.5,
                                                 movement_time_allowance=0.5))
    rig = Rig(opts, move=False)
    rig.cost.cost_fn = lambda p: np.where(p[:, 0] < -0.2, NO_INFORMATION, 0).astype(np.uint8)
    rig.nav.start(GOAL)
    rig.run_until(1.0)
    names = [e.detail["name"] for e in rig.nav.events if e.kind == "recovery"]
    assert names == ["arc_backup"]


def test_recovery_checker_rejects_lethal_sweeps() -> None:
    opts = _opts(progress=ProgressCheckerOptions(required_movement_radius=0.5,
                                                 movement_time_allowance=0.5))
    rig = Rig(opts, move=False)
    rig.nav.start(GOAL)
    rig.run_until(0.3)
    rig.cost.cost_fn = lambda p: np.where(p[:, 0] < -0.01, LETHAL_OBSTACLE, 0).astype(np.uint8)
    rig.run_until(1.0)
    # Every reverse arc is blocked: the navigator waits instead.
    names = [e.detail["name"] for e in rig.nav.events if e.kind == "recovery"]
    assert names == ["wait"]


def _scan(stamp_ns: int) -> LaserScan:
    n = 1081
    return LaserScan(stamp_ns, -2.356194, 2.356194, 2 * 2.356194 / (n - 1), 0.0, 0.025, 0.1,
                     30.0, np.full(n, np.inf, np.float32))


def test_costmap_update_rates() -> None:
    rig = Rig(_opts(local_costmap_update_frequency=10.0, global_costmap_update_frequency=1.0))
    rig.nav.start(GOAL)
    while rig.t < 2.99:
        rig.tick((_scan(round(rig.t * 1e9)),))
    assert len(rig.local.updates) == 30
    assert len(rig.global_.updates) == 3
    # Without scans nothing is updated.
    rig.run_until(4.0)
    assert len(rig.local.updates) == 30


def test_monitor_stops_the_controller_command_near_a_lethal_cell() -> None:
    rig = Rig(move=False)
    rig.nav.start(GOAL)
    rig.tick()
    cm = rig.local.costmap
    rc = cm.geometry.world_to_cell(np.array([PROFILE.footprint.front_m + 0.02, 0.0]))
    cm.data[rc[0], rc[1]] = LETHAL_OBSTACLE
    assert rig.tick() == Twist(0.0, 0.0)
    assert "monitor_stop" in rig.kinds()
    assert rig.nav.monitor_stop_s == pytest.approx(DT)


def test_replan_keeps_the_path_ahead_and_plans_from_its_end() -> None:
    rig = Rig(_opts(replan_stitch_m=1.0, planner_frequency=1.0))
    rig.nav.start(GOAL)
    rig.run_until(1.05)
    assert len(rig.planner.calls) == 2
    robot_x = rig.planner.calls[0][0]
    second_start_x = rig.planner.calls[1][0]
    # The second search starts about 1 m ahead of where the robot stood at the replan.
    assert second_start_x > robot_x + 0.9
    path = rig.nav.path
    assert path is not None
    assert abs(path.poses[0, 0] - second_start_x) > 0.5  # the kept stretch comes first


class FakeTracker:
    """A moving obstacle as a line ``x = wall_x`` met by the robot's front (0.8 m ahead of
    base_link) after ``(wall_x - x_front) / v`` seconds, within a 3 s horizon; a stationary
    robot conflicts after ``stationary_ttc`` (so does a moving one, at the latest).
    ``update`` flags the first hit as a mover's."""

    def __init__(self, wall_x: float, stationary_ttc: float = math.inf) -> None:
        self.wall_x = wall_x
        self.stationary_ttc = stationary_ttc
        self.updates = 0

    def update(self, t_s: float, points_map: NDArray[np.float64]) -> NDArray[np.bool_]:
        self.updates += 1
        mask = np.zeros(len(points_map), dtype=bool)
        mask[:1] = True
        return mask

    def explained(self, pts: NDArray[np.float64]) -> NDArray[np.bool_]:
        return np.zeros(len(pts), dtype=bool)

    def movers(self) -> NDArray[np.float64]:
        """One walker on the line, 1 m beyond it, walking at the robot at 1 m/s."""
        return np.array([[self.wall_x + 1.0, 0.0, -1.0, 0.0]])

    def time_to_conflict(self, pose: NDArray[np.float64], v_mps: float, steer_rad: float,
                         footprint: object, wheelbase_m: float) -> float:
        if v_mps <= 0.0:
            return self.stationary_ttc
        t = (self.wall_x - (pose[0] + 0.8)) / v_mps
        return min(max(t, 0.0) if t <= 3.0 else math.inf, self.stationary_ttc)


def _yield_rig(tracker: FakeTracker, give_way: bool = False) -> Rig:
    from ackernav.navigation.give_way import GiveWayOptions

    rig = Rig(_opts(), move=False)
    opts = replace(_opts(), give_way=GiveWayOptions(enabled=give_way))
    rig.nav = Navigator(PROFILE, rig.planner, rig.controller, rig.global_, rig.local, rig.cost,
                        opts, tracker)  # type: ignore[arg-type]
    rig.nav.start(GOAL)
    return rig


@pytest.mark.parametrize(("gap_m", "expected_v"), [
    (1.0, 0.3),    # 2.0 s at 0.5 m/s: 0.6 x (3.3 s) keeps the 3 s horizon clear
    (0.6, 0.125),  # 0.6 x and 0.4 x meet it within 3 s; 0.25 x does not
    (0.35, 0.075),  # only 0.15 x clears the horizon
    (0.2, 0.0),    # no scale clears it and standing still does: stop
])
def test_yields_to_a_mover_by_slowing_before_stopping(gap_m: float, expected_v: float) -> None:
    rig = _yield_rig(FakeTracker(0.8 + gap_m))
    cmd = rig.tick()
    assert cmd.v_mps == pytest.approx(expected_v)
    assert rig.kinds().count("yield") == 1
    assert rig.nav.monitor_stop_s == (DT if expected_v == 0.0 else 0.0)


def test_a_mover_far_beyond_the_horizon_changes_nothing() -> None:
    rig = _yield_rig(FakeTracker(10.0))
    assert rig.tick().v_mps == pytest.approx(0.5)
    assert "yield" not in rig.kinds()


def test_a_robot_in_the_movers_path_keeps_going_until_the_conflict_is_near() -> None:
    # Standing still would not help (the walker comes at the robot in 2.5 s), no slower
    # speed clears the horizon, and at full speed the sweep meets it in 2.4 s (> the 2 s
    # yield time): keep going.
    rig = _yield_rig(FakeTracker(2.0, stationary_ttc=2.5))
    assert rig.tick().v_mps == pytest.approx(0.5)
    # Nearer than the yield time: stop.
    rig2 = _yield_rig(FakeTracker(1.5, stationary_ttc=2.5))
    assert rig2.tick().v_mps == 0.0


def test_a_walker_who_would_reach_the_standing_robot_is_given_way() -> None:
    # With giving way on (the default), standing on the walker's line is not an answer: the
    # robot backs off or steers aside, and says so.
    rig = _yield_rig(FakeTracker(1.5, stationary_ttc=2.5), give_way=True)
    cmd = rig.tick()
    assert "give_way" in rig.kinds() and rig.nav.give_way_count == 1
    steer = getattr(cmd, "steer_rad", 0.0)
    assert cmd.v_mps < 0.0 or steer != 0.0


def test_yielding_resets_the_progress_checker() -> None:
    rig = _yield_rig(FakeTracker(1.0))
    for _ in range(int(15.0 / DT)):  # 15 s standing for a walker (allowance 10 s)
        rig.tick()
    assert "stuck" not in rig.kinds() and rig.nav.recovery_count == 0


def test_movers_beams_are_kept_out_of_the_costmaps() -> None:
    seen: list[LaserScan] = []
    rig = _yield_rig(FakeTracker(10.0))
    rig.local.update = lambda scan, lp, rp: seen.append(scan)  # type: ignore[method-assign]
    scan = _scan(0)
    ranges = scan.ranges.copy()
    ranges[100:103] = 5.0  # three hits; the tracker calls the first a mover's
    rig.tick((replace(scan, ranges=ranges),))
    assert len(seen) == 1
    got = seen[0].ranges
    assert np.isnan(got[100]) and got[101] == 5.0 and got[102] == 5.0
    assert np.isinf(got[0])
