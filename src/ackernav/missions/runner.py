"""The one mission loop: a :class:`Mission` ticked over any ``Robot``.

A mission is robot-agnostic: ``start(observation)`` once, then ``tick(t_s, observation) ->
command`` at the control rate until ``done``. :func:`run_mission` is the only loop that
drives a robot: the simulator (``SimRobot``), the Hunter over CAN (``CanRobot``) and the ROS 2
node all run missions through it, so a simulated experiment runs exactly the code the robot
runs. Observers see each step after it happened (recording, live view, and in simulation the
evaluator, which alone reads the truth kept by the ``SimRobot``); an observer may end the run
(a contact, a time budget), as Gymnasium's ``terminated`` comes from the environment.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.errors import AckernavError, ConfigError
from ackernav.robot.interface import Observation, Robot, SteerCommand, Twist

__all__ = [
    "Mission",
    "NoScansError",
    "PoseTickHook",
    "RunOptions",
    "RunResult",
    "SinkObserver",
    "StepObserver",
    "TickHook",
    "pose_hook",
    "run_mission",
]

Command = Twist | SteerCommand


class NoScansError(AckernavError):
    """The robot delivered no laser scan for too long: the mission needs a laser."""


class Mission(Protocol):
    """One task for one robot: navigate, park, unpark, map. It sees only observations (scans,
    odometry, time) and its own configuration (profile, map, request), never the truth."""

    @property
    def name(self) -> str:
        """What the mission does (``navigate``, ``park``, ...), for messages."""
        ...

    @property
    def done(self) -> bool:
        """True once the mission has finished (succeeded, given up or found nothing)."""
        ...

    @property
    def status(self) -> str:
        """The mission's own verdict: ``active``, ``succeeded``, ``failed``, ``aborted``,
        ``none_found`` (the evaluator judges it against the truth)."""
        ...

    @property
    def pose_estimate(self) -> NDArray[np.float64]:
        """The mission's newest pose estimate (map frame; a ROS 2 node keeps it current)."""
        ...

    def start(self, obs: Observation) -> None:
        """Begin from the robot's first observation."""
        ...

    def tick(self, t_s: float, obs: Observation) -> Twist | SteerCommand:
        """The command for the next control period, given the newest observation."""
        ...

    def record(self, sink: Any, obs: Observation, cmd: Twist | SteerCommand) -> None:
        """Write this tick's topics to a RunSink (scans, odom, tf, plans, costmaps...)."""
        ...

    def report(self) -> dict[str, Any]:
        """The mission's own summary (JSON-ready): status, reason, estimates."""
        ...


class MissionState:
    """The status every mission keeps: ``active`` until it ends with a verdict and why."""

    def __init__(self) -> None:
        self._status = "active"
        self._reason = ""

    @property
    def done(self) -> bool:
        """True once the mission has ended."""
        return self._status != "active"

    @property
    def status(self) -> str:
        """``active``, or the verdict it ended with."""
        return self._status

    @property
    def reason(self) -> str:
        """Why it ended ("" while active)."""
        return self._reason

    def _end(self, status: str, reason: str = "") -> None:
        self._status, self._reason = status, reason


class StepObserver(Protocol):
    """Sees every step after it happened; returns True to end the run (with a reason)."""

    def observe(self, t_s: float, obs: Observation, cmd: Twist | SteerCommand) -> str | None:
        """``t_s`` is the time after the step, ``cmd`` the command that was applied; return
        a reason to stop the run (``"contact"``, ``"time budget"``) or None to go on."""
        ...


@dataclass(frozen=True)
class RunOptions:
    """Control period and limits of one run."""

    dt_s: float = opt(0.05, gt=0.0, le=1.0, doc="control period (20 Hz)")
    max_time_s: float = opt(300.0, gt=0.0, doc="the run ends after this much robot time")
    scan_timeout_s: float = opt(2.0, gt=0.0, doc="no scan for this long: NoScansError")
    needs_scans: bool = opt(True, doc="missions without a laser (a scripted drive) say False")
    brake_s: float = opt(3.0, ge=0.0, le=30.0,
                         doc="at the end, zero commands are sent for up to this long, until "
                             "the odometry reports a standstill")
    standstill_mps: float = opt(0.01, gt=0.0, le=1.0)


@dataclass(frozen=True)
class RunResult:
    """How the loop ended: robot time, ticks, odometry distance and why it stopped."""

    time_s: float
    ticks: int
    end_reason: str           # "mission done", "timeout after ...", or an observer's reason
    odometry_distance_m: float
    wall_s: float
    brake_time_s: float = 0.0  # zero commands sent after the end until the robot stood

    @property
    def timed_out(self) -> bool:
        """The run hit ``max_time_s`` before the mission finished."""
        return self.end_reason.startswith("timeout")


TickHook = Callable[[float, Observation, Command], None]
#: ``on_tick(t, obs, pose_estimate, cmd)`` of the robot-facing calls (drive, park_on_robot).
PoseTickHook = Callable[[float, Observation, NDArray[np.float64], Command], None]


def pose_hook(mission: Mission, hook: PoseTickHook | None) -> TickHook | None:
    """A runner hook passing the mission's pose estimate on to ``hook``."""
    if hook is None:
        return None

    def call(t: float, obs: Observation, cmd: Command) -> None:
        hook(t, obs, mission.pose_estimate, cmd)

    return call


def _check(options: RunOptions) -> None:
    if not (math.isfinite(options.max_time_s) and options.max_time_s > 0):
        raise ConfigError(f"max_time_s: must be a positive number, got {options.max_time_s}")
    if not (math.isfinite(options.dt_s) and options.dt_s > 0):
        raise ConfigError(f"dt_s: must be a positive number, got {options.dt_s}")


class Runner:
    """The loop body, one control period per :meth:`step`: for a caller that paces the loop
    itself (a keyboard at real time). :func:`run_mission` is ``start``, ``step`` until False,
    ``close``."""

    def __init__(self, robot: Robot, mission: Mission, options: RunOptions | None = None, *,
                 initial_observation: Observation | None = None,
                 observers: Sequence[StepObserver] = (),
                 on_tick: TickHook | None = None, sink: Any = None) -> None:
        self.robot, self.mission = robot, mission
        self.options = options or RunOptions()
        _check(self.options)
        self.observers = list(observers)
        if sink is not None:      # a RunSink records every step through the mission
            sink.static_tf(robot.profile)
            self.observers.append(SinkObserver(sink, mission))
        self.on_tick = on_tick
        self.obs = initial_observation
        self.ticks = 0
        self.time_s = 0.0
        self.odometry_distance_m = 0.0
        self.end_reason = ""
        self._last_scan_t = 0.0
        self._t_wall = time.perf_counter()
        self._started = False
        self.brake_time_s = 0.0
        self.brake_error = ""

    def start(self) -> None:
        """Take the first observation (unless given) and start the mission."""
        self._t_wall = time.perf_counter()
        if self.obs is None:
            self.obs = self.robot.step(Twist(0.0, 0.0), 0.0)
        self.mission.start(self.obs)
        self._started = True

    def step(self) -> bool:
        """One control period: tick the mission, send its command, show the observers.
        False once the run has ended (``end_reason`` says why)."""
        o, m = self.options, self.mission
        if not self._started:
            self.start()
        obs = self.obs
        assert obs is not None
        if self.end_reason:
            return False
        if self.ticks * o.dt_s >= o.max_time_s - 1e-9:
            self.end_reason = f"timeout after {self.time_s:.1f} s"
            return False
        if obs.scans:
            self._last_scan_t = self.time_s
        elif o.needs_scans and self.time_s - self._last_scan_t > o.scan_timeout_s:
            raise NoScansError(
                f"{m.name}: no laser scan for {o.scan_timeout_s} s: the mission needs a "
                "laser (on the Hunter: --laser ros2 with urg_node publishing /scan); robot "
                "stopped")
        cmd = m.tick(self.time_s, obs)
        if m.done:
            self.end_reason = "mission done"
            return False
        if self.on_tick is not None:
            self.on_tick(self.time_s, obs, cmd)
        prev = obs.odom.pose
        self.obs = obs = self.robot.step(cmd, o.dt_s)
        self.ticks += 1
        self.time_s = self.ticks * o.dt_s
        self.odometry_distance_m += float(np.hypot(*(obs.odom.pose[:2] - prev[:2])))
        stops = [r for r in (ob.observe(self.time_s, obs, cmd) for ob in self.observers) if r]
        if stops:
            self.end_reason = stops[0]
            return False
        return True

    def close(self) -> None:
        """Brake to a standstill, however the run ended: zero commands, one control period
        each, until the odometry stands or ``brake_s`` passed (the observers see these steps,
        so a contact while braking still counts; ``time_s`` stays the mission's and
        ``brake_time_s`` says how long braking took), then the robot's own stop."""
        o = self.options
        try:
            if self._started and self.obs is not None:
                braked = 0.0
                zero = Twist(0.0, 0.0)
                while (abs(self.obs.odom.v_mps) > o.standstill_mps
                       and braked < o.brake_s - 1e-9):
                    try:
                        self.obs = self.robot.step(zero, o.dt_s)
                    except Exception as exc:  # the robot's own stop below still runs
                        self.brake_error = f"{type(exc).__name__}: {exc}"
                        break
                    braked += o.dt_s
                    for ob in self.observers:
                        ob.observe(self.time_s + braked, self.obs, zero)
                self.brake_time_s = braked
        finally:
            self.robot.stop()

    def result(self) -> RunResult:
        """How the run went so far."""
        return RunResult(self.time_s, self.ticks, self.end_reason, self.odometry_distance_m,
                         time.perf_counter() - self._t_wall, self.brake_time_s)


def run_mission(robot: Robot, mission: Mission, options: RunOptions | None = None, *,
                initial_observation: Observation | None = None,
                observers: Sequence[StepObserver] = (),
                on_tick: TickHook | None = None, sink: Any = None) -> RunResult:
    """Tick ``mission`` on ``robot`` until it is done, an observer ends the run, or
    ``max_time_s`` of robot time passed. ``initial_observation`` is the robot's newest one
    (default: a zero-length step with a zero command); ``on_tick(t, obs, cmd)`` sees each
    command before it is sent; ``sink`` (a RunSink) records every step through
    ``mission.record``. The robot is stopped at the end, also on errors."""
    runner = Runner(robot, mission, options, initial_observation=initial_observation,
                    observers=observers, on_tick=on_tick, sink=sink)
    try:
        runner.start()
        while runner.step():
            pass
    finally:
        runner.close()
    return runner.result()


class SinkObserver:
    """Records each step through the mission's ``record`` into a RunSink."""

    def __init__(self, sink: Any, mission: Mission) -> None:
        self.sink, self.mission = sink, mission

    def observe(self, t_s: float, obs: Observation, cmd: Twist | SteerCommand) -> str | None:
        """Write the step; never ends the run."""
        self.mission.record(self.sink, obs, cmd)
        return None
