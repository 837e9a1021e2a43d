"""The one mission loop: ends when the mission is done, on an observer's reason or the time
limit; stops the robot whatever happens; guards against a silent laser."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from ackernav.errors import ConfigError
from ackernav.missions.runner import NoScansError, Runner, RunOptions, run_mission
from ackernav.robot.interface import LaserScan, Observation, Odometry, SteerCommand, Twist

SCAN = LaserScan(0, -1.0, 1.0, 1.0, 0.0, 0.025, 0.1, 30.0, np.ones(3, np.float32))


class FakeRobot:
    """Integrates v along x; a scan every step unless ``scans`` is False."""

    profile: Any = None

    def __init__(self, scans: bool = True) -> None:
        self.x, self.t, self.scans = 0.0, 0.0, scans
        self.sent: list[float] = []
        self.stops = 0

    def step(self, command: Twist | SteerCommand, duration_s: float) -> Observation:
        self.sent.append(command.v_mps)
        self.x += command.v_mps * duration_s
        self.t += duration_s
        ns = round(self.t * 1e9)
        return Observation(ns, Odometry(ns, self.x, 0.0, 0.0, command.v_mps, 0.0, 0.0),
                           (SCAN,) if self.scans else ())

    def stop(self) -> None:
        self.stops += 1


class CountMission:
    """Drives at 1 m/s until ``stop_at`` ticks; can raise on a tick."""

    name = "count"

    def __init__(self, stop_at: int = 10, fail_at: int = -1) -> None:
        self.stop_at, self.fail_at = stop_at, fail_at
        self.ticks: list[float] = []
        self.started = False

    @property
    def done(self) -> bool:
        return len(self.ticks) > self.stop_at

    @property
    def status(self) -> str:
        return "succeeded" if self.done else "active"

    @property
    def pose_estimate(self) -> Any:
        return np.zeros(3)

    def start(self, obs: Observation) -> None:
        self.started = True

    def tick(self, t_s: float, obs: Observation) -> Twist:
        if len(self.ticks) == self.fail_at:
            raise RuntimeError("boom")
        self.ticks.append(t_s)
        return Twist(1.0, 0.0)

    def record(self, sink: Any, obs: Observation, cmd: Any) -> None:
        pass

    def report(self) -> dict[str, Any]:
        return {}


def test_runs_until_the_mission_is_done_and_stops_the_robot() -> None:
    robot, mission = FakeRobot(), CountMission(stop_at=10)
    r = run_mission(robot, mission, RunOptions(dt_s=0.1, max_time_s=100.0))
    assert mission.started and r.end_reason == "mission done" and not r.timed_out
    assert r.ticks == 10 and r.time_s == pytest.approx(1.0)
    assert mission.ticks == pytest.approx([0.1 * k for k in range(11)])
    assert r.odometry_distance_m == pytest.approx(1.0)
    assert robot.stops == 1


def test_time_limit_counts_robot_time() -> None:
    robot = FakeRobot()
    r = run_mission(robot, CountMission(stop_at=10_000), RunOptions(dt_s=0.05, max_time_s=2.0))
    assert r.timed_out and r.ticks == 40 and r.time_s == pytest.approx(2.0)


def test_an_observer_ends_the_run_after_the_step() -> None:
    class Halt:
        def __init__(self) -> None:
            self.seen: list[float] = []

        def observe(self, t_s: float, obs: Observation, cmd: Any) -> str | None:
            self.seen.append(t_s)
            return "contact with wall" if len(self.seen) == 3 else None

    halt = Halt()
    robot = FakeRobot()
    r = run_mission(robot, CountMission(stop_at=100), RunOptions(dt_s=0.1),
                    observers=[halt])
    assert r.end_reason == "contact with wall" and r.ticks == 3
    # Three mission steps, then one braking step (the fake stops at once) the observer sees.
    assert halt.seen == pytest.approx([0.1, 0.2, 0.3, 0.4])
    assert robot.sent[-1] == 0.0 and robot.stops == 1


class CoastingRobot(FakeRobot):
    """Speed follows the command by at most ``decel`` m/s per step."""

    def __init__(self, decel: float) -> None:
        super().__init__()
        self.v, self.decel = 0.0, decel

    def step(self, command: Twist | SteerCommand, duration_s: float) -> Observation:
        dv = command.v_mps - self.v
        self.v += max(-self.decel, min(self.decel, dv))
        return super().step(Twist(self.v, 0.0), duration_s)


def test_every_ending_brakes_to_a_standstill_within_the_brake_time() -> None:
    robot = CoastingRobot(decel=0.25)
    runner = Runner(robot, CountMission(stop_at=8), RunOptions(dt_s=0.1))
    runner.start()
    while runner.step():
        pass
    runner.close()
    # 1.0 m/s at the end, 0.25 m/s less per zero command: four braking steps.
    assert robot.sent[-4:] == pytest.approx([0.75, 0.5, 0.25, 0.0])
    assert runner.brake_time_s == pytest.approx(0.4) and runner.ticks == 8
    capped = CoastingRobot(decel=0.01)
    r = Runner(capped, CountMission(stop_at=8), RunOptions(dt_s=0.1, brake_s=0.5))
    r.start()
    while r.step():
        pass
    r.close()
    assert r.brake_time_s == pytest.approx(0.5) and capped.stops == 1


def test_on_tick_sees_each_command_before_it_is_sent() -> None:
    robot = FakeRobot()
    seen: list[tuple[float, float, int]] = []
    run_mission(robot, CountMission(stop_at=3), RunOptions(dt_s=0.1),
                on_tick=lambda t, obs, cmd: seen.append((t, cmd.v_mps, len(robot.sent))))
    # The first robot.step is the zero-length first observation; each command follows.
    assert [s[2] for s in seen] == [1, 2, 3]
    assert robot.sent == [0.0, 1.0, 1.0, 1.0, 0.0]  # then one braking step


def test_the_robot_is_stopped_when_the_mission_raises() -> None:
    robot = FakeRobot()
    with pytest.raises(RuntimeError, match="boom"):
        run_mission(robot, CountMission(stop_at=10, fail_at=4), RunOptions(dt_s=0.1))
    assert robot.stops == 1 and robot.sent[-1] == 0.0   # braked, then stopped


def test_a_silent_laser_is_an_error_unless_the_mission_needs_none() -> None:
    robot = FakeRobot(scans=False)
    with pytest.raises(NoScansError, match=r"no laser scan for 0\.5 s"):
        run_mission(robot, CountMission(stop_at=100), RunOptions(dt_s=0.1, scan_timeout_s=0.5))
    # first observation + 6 ticks, then one braking step
    assert robot.stops == 1 and len(robot.sent) == 8 and robot.sent[-1] == 0.0
    r = run_mission(FakeRobot(scans=False), CountMission(stop_at=20),
                    RunOptions(dt_s=0.1, needs_scans=False))
    assert r.end_reason == "mission done"


def test_the_runner_steps_when_the_caller_paces_it() -> None:
    robot = FakeRobot()
    runner = Runner(robot, CountMission(stop_at=2), RunOptions(dt_s=0.1))
    assert runner.step() and runner.step()
    assert not runner.step() and runner.end_reason == "mission done"
    assert not runner.step()          # ended stays ended
    runner.close()
    assert runner.result().ticks == 2 and robot.stops == 1


@pytest.mark.parametrize("field", ["dt_s", "max_time_s"])
@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_limits_are_refused(field: str, bad: float) -> None:
    with pytest.raises(ConfigError, match=field):
        run_mission(FakeRobot(), CountMission(), RunOptions(**{field: bad}))
