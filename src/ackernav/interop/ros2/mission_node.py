"""The ackernav ROS 2 node: goals on /goal_pose run :func:`ackernav.missions.goto.drive`,
parking requests on /park run :func:`ackernav.missions.park.park_on_robot`, on the
robot behind /cmd_vel and /odom (hunter_ros2), with /scan from urg_node. The node only
converts and forwards: /plan, /amcl_pose and map -> odom come from the mission's ticks
(:class:`RosSink`), each mission's summary goes out as JSON on the status topic (an error
as ``{"outcome": "error", "error": ..., "pose_estimate": ...}``). The pose is kept on every
tick, so a request after a failed mission starts where the robot is.

Run it with ``ackernav ros2 node config/ros2_node.yaml`` (or ``python -m
ackernav.interop.ros2.mission_node``). /park takes ``right`` / ``left`` (search that side), a
slot name of the scene, or ``x,y,yaw,length,depth`` (a known slot, map frame, yaw along the
row). The node warms its kernels up before it accepts requests (status ``warming_up``, then
``ready``); SIGINT and SIGTERM stop it at once with a zero command last (:func:`main`), also
in the middle of a mission or a computation; ``max_time_s`` is wall-clock seconds.
"""

from __future__ import annotations

import math
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ackernav.errors import AckernavError, ConfigError
from ackernav.geometry.se2 import Pose2D, compose, relative
from ackernav.interop.ros2.params import MissionNodeOptions
from ackernav.parking.slot_spec import SlotSpec, check_slot_geometry, parse_slot

if TYPE_CHECKING:
    from ackernav.interop.ros2.node import RosBridge
    from ackernav.robot.interface import Observation, Robot

__all__ = ["MissionNode", "MissionTimeLimit", "RosSink", "StopWatch", "main",
           "parse_park_request", "run_node", "stack_options", "warm_up_node"]


class MissionTimeLimit(AckernavError):
    """A mission ran past ``max_time_s`` of wall-clock time (the robot is stopped)."""


class RosSink:
    """The RunSink interface of the missions, publishing what the ROS graph needs: /plan
    (each new plan), /amcl_pose and map -> odom (each tick); the rest is not republished.

    /amcl_pose is the pose the navigator drove on (``map -> odom`` of the tick composed with
    odometry: AMCL's pose, scan-refined and smoothed where the mission refines it) with the
    pose source's covariance: AMCL's last estimate when the mission reports its pose source
    through :meth:`navigation`, zeros before that (and for odometry, whose covariance is
    zero)."""

    def __init__(self, bridge: RosBridge) -> None:
        self.bridge = bridge
        self._path: Any = None
        self.covariance = np.zeros((3, 3))
        self.counts = {"plan": 0, "amcl_pose": 0, "tf": 0}

    def path(self, stamp_ns: int, path: Any, topic: str = "/plan") -> None:
        """A plan, once per plan."""
        if path is not self._path:
            self._path = path
            self.bridge.publish_plan(path)
            self.counts["plan"] += 1

    def tf(self, stamp_ns: int, map_to_odom: NDArray[np.float64],
           odom_pose: NDArray[np.float64]) -> None:
        """The pose estimate on /amcl_pose and map -> odom on /tf."""
        pose = compose(np.asarray(map_to_odom, dtype=float), np.asarray(odom_pose, dtype=float))
        self.bridge.publish_amcl_pose(pose, self.covariance)
        self.bridge.publish_map_to_odom(map_to_odom)
        self.counts["amcl_pose"] += 1
        self.counts["tf"] += 1

    def navigation(self, stamp_ns: int, navigator: Any, pose_source: Any = None,
                   pose: Any = None) -> None:
        """Keep the pose source's newest covariance (its ``last`` PoseEstimate) for
        /amcl_pose; the navigator's plans come through :meth:`path`."""
        est = getattr(pose_source, "last", None)
        cov = getattr(est, "covariance", None)
        if cov is not None:
            c = np.asarray(cov, dtype=float).reshape(3, 3)
            if np.all(np.isfinite(c)):
                self.covariance = c.copy()

    def static_tf(self, *args: Any, **kw: Any) -> None:
        """base_link -> laser_link is the user's static_transform_publisher."""

    def scan(self, *args: Any) -> None:
        """/scan is urg_node's."""

    def odom(self, *args: Any) -> None:
        """/odom is the driver's."""

    def cmd_vel(self, *args: Any) -> None:
        """/cmd_vel is published by the robot itself (Ros2Robot.step)."""

    def footprint(self, *args: Any) -> None:
        """Not published."""

    def grid(self, *args: Any) -> None:
        """Not published."""

    def costmap(self, *args: Any) -> None:
        """Not published."""

    def slots(self, *args: Any) -> None:
        """Not published."""

    def event(self, *args: Any) -> None:
        """Not published (the node reports on its status topic)."""


def parse_park_request(text: str, world: Any, default_side: str
                       ) -> tuple[str, SlotSpec | None]:
    """(side, known slot or None) of a /park string; a given slot is checked as ``park
    --slot`` checks it (:mod:`ackernav.parking.slot_spec`)."""
    t = text.strip()
    if t in ("left", "right"):
        return t, None
    if "," in t:
        slot = parse_slot(t, "/park")
        check_slot_geometry(world, slot, "/park")
        return default_side, slot
    for row in world.parking_rows:
        for s in row.slots:
            if s.name == t:
                yaw = s.pose.yaw if row.side == "right" else s.pose.yaw + math.pi
                return row.side, (s.pose.x, s.pose.y, yaw, s.length_m, s.depth_m)
    raise ConfigError(f"/park {text!r}: expected left, right, x,y,yaw,length,depth or a slot "
                      f"name of {world.name}")


class _TimedRobot:
    """``robot`` with a wall-clock limit: a step after ``max_time_s`` of ``clock`` time since
    the first raises :class:`MissionTimeLimit` (the mission stops the robot)."""

    def __init__(self, robot: Robot, clock: Any, max_time_s: float, request: str) -> None:
        self.robot, self.clock, self.max_time_s, self.request = robot, clock, max_time_s, request
        self.t0: float | None = None

    @property
    def profile(self) -> Any:
        """The robot's profile."""
        return self.robot.profile

    def step(self, command: Any, duration_s: float) -> Observation:
        """The robot's step, refused past the limit."""
        now = self.clock.monotonic()
        if self.t0 is None:
            self.t0 = now
        elif now - self.t0 > self.max_time_s:
            raise MissionTimeLimit(f"{self.request}: ran past max_time_s = {self.max_time_s:g} "
                                   "s of wall-clock time; robot stopped")
        return self.robot.step(command, duration_s)

    def stop(self) -> None:
        """The robot's stop."""
        self.robot.stop()


class MissionNode:
    """Pending goals and parking requests of a RosBridge, run one at a time on ``robot``."""

    def __init__(self, bridge: RosBridge, options: MissionNodeOptions,
                 robot: Robot | None = None) -> None:
        from ackernav.interop.ros2.node import Ros2Robot
        from ackernav.robot.profile import load_profile

        self.bridge = bridge
        self.options = options
        self.profile = load_profile(options.profile)
        self.world: Any = None
        if options.scene:
            from ackernav.world import load_world

            self.world = load_world(options.scene)
            self.map: Any = self.world
        else:
            from ackernav.missions.common import load_static_map

            self.map = load_static_map(options.map_file)
        self.robot = robot if robot is not None else Ros2Robot(self.profile, bridge)
        self.pose = Pose2D(*options.initial_pose)
        # (map pose, odometry pose) of the newest estimate: each tick's, or a summary's.
        self._anchor: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None
        self.sink = RosSink(bridge)
        self.summaries: list[dict[str, Any]] = []

    def _odom_pose(self) -> NDArray[np.float64] | None:
        odom = self.bridge.odom
        return None if odom is None else np.asarray(odom.pose, dtype=float).copy()

    def _on_tick(self, t: float, obs: Observation, pose: NDArray[np.float64],
                 cmd: Any) -> None:
        """The missions' ``on_tick``: the pose is current on every tick."""
        p = np.asarray(pose, dtype=float).copy()
        self._anchor = (p, np.asarray(obs.odom.pose, dtype=float).copy())
        self.pose = Pose2D.from_array(p)

    def current_pose(self) -> Pose2D:
        """The newest estimate moved on by the odometry since (the robot's start pose for
        the next request)."""
        now = self._odom_pose()
        if self._anchor is None or now is None:
            return self.pose
        pose, odom = self._anchor
        return Pose2D.from_array(compose(pose, relative(odom, now)))

    @contextmanager
    def _engaged(self) -> Iterator[None]:
        """On the wall clock the keeper publishes every period during the mission."""
        realtime = getattr(self.robot, "realtime", False)
        if realtime:
            self.bridge.keeper.engage()
        try:
            yield
        finally:
            if realtime:
                self.bridge.keeper.release()

    def _timed(self, request: str) -> _TimedRobot:
        clock = getattr(self.robot, "clock", self.bridge.clock)
        return _TimedRobot(self.robot, clock, self.options.max_time_s, request)

    def _run(self, mission: Callable[[Pose2D], dict[str, Any]]) -> dict[str, Any]:
        """``mission(start)`` from the current pose; the pose stays current if it raises."""
        start = self.current_pose()
        self.pose = start
        now = self._odom_pose()
        self._anchor = None if now is None else (start.as_array(), now)
        overruns = getattr(self.robot, "overruns", 0)
        latencies = getattr(self.robot, "scan_to_cmd_s", None)
        if latencies is not None:
            latencies.clear()
        keeper0 = self.bridge.keeper.stats() if getattr(self.robot, "realtime", False) else None
        try:
            with self._engaged():
                s = mission(start)
        finally:
            self.pose = self.current_pose()
        if hasattr(self.robot, "overruns"):
            s["command_overruns"] = int(getattr(self.robot, "overruns", 0)) - int(overruns)
        if latencies:
            ms = np.asarray(latencies, dtype=float) * 1e3
            s["scan_to_cmd_ms"] = {"median": round(float(np.median(ms)), 2),
                                   "p99": round(float(np.percentile(ms, 99)), 2),
                                   "n": int(ms.size)}
        if keeper0 is not None:
            k = self.bridge.keeper.stats()
            s["cmd_vel"] = {"published": k.published - keeper0.published,
                            "keeper_repeats": k.held - keeper0.held,
                            "keeper_zero": k.safe - keeper0.safe}
        self.pose = Pose2D(*s["final_pose_estimate"])
        now = self._odom_pose()
        self._anchor = None if now is None else (self.pose.as_array(), now)
        return s

    def _stack_options(self) -> Any:
        return stack_options(self.options)

    def navigate(self, goal: Pose2D) -> dict[str, Any]:
        """Drive to ``goal`` (map frame) from the current estimate."""
        from ackernav.missions.goto import drive

        return self._run(lambda start: drive(
            self._timed("goal"), self.map, goal, self._stack_options(), initial_pose=start,
            seed=self.options.seed, sink=self.sink, max_time_s=self.options.max_time_s,
            on_tick=self._on_tick))

    def park(self, text: str) -> dict[str, Any]:
        """Run the parking mission of a /park request from the current estimate."""
        from ackernav.missions.common import load_static_map
        from ackernav.missions.park import (
            ParkingTask,
            ParkMissionOptions,
            aisle_goal,
            park_on_robot,
        )

        if self.world is None:
            raise ConfigError("/park: parking needs a scene (its parking rows and aisle); the "
                              "node runs on map_file only")
        side, slot = parse_park_request(text, self.world, self.options.park_side)
        task = ParkingTask(side, aisle_goal(self.world),  # type: ignore[arg-type]
                           self.options.park_method, slot)
        opts = ParkMissionOptions(search_speed_mps=min(0.4, self.options.desired_linear_vel))
        grid = load_static_map(self.world)

        def run(start: Pose2D) -> dict[str, Any]:
            s = park_on_robot(self._timed(f"park {text}"), grid, task, initial_pose=start,
                              pose_source=self.options.pose_source, seed=self.options.seed,
                              max_time_s=self.options.max_time_s, sink=self.sink,
                              on_tick=self._on_tick, options=opts)
            s["scenario"] = self.world.name
            return s

        return self._run(run)

    def poll(self) -> dict[str, Any] | None:
        """Run the oldest pending request, if any; publish and return its summary. Errors
        stop the robot (the missions do) and are reported on the status topic; ackernav's
        errors are not raised, others are after the report."""
        goal = self.bridge.pop_goal()
        text = None if goal is not None else self.bridge.pop_park_request()
        if goal is None and text is None:
            return None
        request = "goal" if goal is not None else f"park {text}"
        try:
            if goal is not None:
                _, frame, xyz = goal
                want = self.bridge.options.map_frame_id
                if frame not in (want, ""):
                    raise ConfigError(f"goal in frame '{frame}': send goals in '{want}'")
                s = {"request": "goal", **self.navigate(Pose2D(*(float(v) for v in xyz)))}
            else:
                s = {"request": f"park {text}", **self.park(str(text))}
        except Exception as exc:
            s = self._error_status(request, exc)
            self.bridge.log(s["message"], error=True)
            self.bridge.publish_status(s)
            self.summaries.append(s)
            if not isinstance(exc, AckernavError):
                raise
            return s
        self.bridge.publish_status(s)
        self.summaries.append(s)
        return s

    def _error_status(self, request: str, exc: Exception) -> dict[str, Any]:
        """The status of a request that raised: what failed, and where the next starts."""
        p = self.current_pose()
        return {"request": request, "outcome": "error", "error": str(exc),
                "error_type": type(exc).__name__, "robot_stopped": True,
                "pose_estimate": [p.x, p.y, p.yaw],
                "message": f"ackernav: {request} failed ({type(exc).__name__}): {exc}; robot "
                           f"stopped; the next request starts from ({p.x:.2f}, {p.y:.2f}, "
                           f"{math.degrees(p.yaw):.0f} deg)"}

    def ready(self, record: dict[str, Any] | None = None) -> None:
        """Say on the status topic that requests are accepted."""
        status = {"state": "ready", **(record or {})}
        self.bridge.publish_status(status)
        self.bridge.log(f"ackernav: ready for goals on {self.bridge.options.goal_topic} and "
                        f"parking requests on {self.bridge.options.park_topic}")

    def spin(self, idle_s: float = 0.05) -> None:
        """Serve requests until the bridge is stopped."""
        while not self.bridge.stopping.is_set():
            if self.poll() is None:
                self.bridge.stopping.wait(idle_s)


def stack_options(o: MissionNodeOptions) -> Any:
    """The navigation stack's options of the node's parameters."""
    from ackernav.config import from_mapping
    from ackernav.missions.stack import StackOptions

    return from_mapping(StackOptions, {
        "controller": o.controller, "pose_source": o.pose_source,
        "inflation_radius_m": o.inflation_radius_m,
        "controller_overrides": (("desired_linear_vel", o.desired_linear_vel),)
        if o.controller == "rpp" else ()}, source="ros2 node")


def warm_up_node(bridge: RosBridge, options: MissionNodeOptions) -> dict[str, Any]:
    """Compile the kernels before accepting requests (:mod:`.warmup`), before waiting for
    the robot's odometry; the status topic says ``warming_up`` (then ``ready``)."""
    from ackernav.interop.ros2.warmup import warm_up as run

    bridge.publish_status({"state": "warming_up"})
    if not options.warm_up:
        return {"warm_up_s": 0.0}
    bridge.log("ackernav: warming up the kernels (a simulated goal and parking) before "
               "accepting requests")
    return run(options, stack_options(options))


class StopWatch:
    """SIGINT/SIGTERM for the node: the signal is written to a pipe by the interpreter's C
    handler (``signal.set_wakeup_fd``), so a thread sees it at once even while the main
    thread computes; the thread stops the bridge (zero on /cmd_vel now, the mission's next
    step raises) and, if the main thread has not closed the node within
    ``stop_timeout_s`` (a long computation), flushes the zero command and ends the
    process."""

    def __init__(self, bridge: RosBridge, stop_timeout_s: float = 0.35) -> None:
        self.bridge = bridge
        self.stop_timeout_s = stop_timeout_s
        self.signal = 0
        self.closed = threading.Event()
        self._closing = threading.Event()
        self._r, self._w = os.pipe()
        os.set_blocking(self._w, False)
        self._old = {s: signal.signal(s, self._handler) for s in (signal.SIGINT, signal.SIGTERM)}
        self._old_fd = signal.set_wakeup_fd(self._w)
        self._thread = threading.Thread(target=self._watch, name="stop watch", daemon=True)
        self._thread.start()

    def _handler(self, signum: int, frame: Any) -> None:
        """The Python-level handler: nothing to do (the pipe carries the signal)."""

    def _watch(self) -> None:
        data = os.read(self._r, 1)
        if not data or self.closed.is_set():
            return
        self.signal = data[0]
        name = signal.Signals(self.signal).name
        self.bridge.log(f"ackernav: {name}: stopping (zero on "
                        f"{self.bridge.options.cmd_vel_topic})")
        self.bridge.request_stop()
        if self._closing.wait(self.stop_timeout_s):
            return
        self.bridge.flush_zero()
        self.bridge.log(f"ackernav: {name}: the mission thread is still computing after "
                        f"{self.stop_timeout_s} s; robot stopped, exiting now", error=True)
        sys.stderr.flush()
        os._exit(0)

    def closing(self) -> None:
        """The main thread is closing the node: no forced exit from now on."""
        self._closing.set()

    def close(self) -> None:
        """Restore the handlers and end the watch thread."""
        self.closed.set()
        signal.set_wakeup_fd(self._old_fd)
        for s, h in self._old.items():
            signal.signal(s, h)
        os.write(self._w, b"\0")
        self._thread.join(timeout=1.0)
        os.close(self._r)
        os.close(self._w)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m ackernav.interop.ros2.mission_node PARAMS.yaml``: 0 when stopped by
    SIGINT/SIGTERM, 1 after an ackernav error at run time (no odometry), 2 for bad
    parameters or a missing ROS 2."""
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 1:
        print("usage: python -m ackernav.interop.ros2.mission_node PARAMS.yaml",
              file=sys.stderr)
        return 2
    try:
        return run_node(args[0])
    except AckernavError as exc:
        print(f"ackernav: error: {exc}", file=sys.stderr)
        return 2


def run_node(params: str, warm_up: bool | None = None) -> int:
    """Load ``params``, start the node, warm up, serve until SIGINT/SIGTERM."""
    import dataclasses

    from ackernav.interop.ros2.node import NodeStopped, RosBridge
    from ackernav.interop.ros2.params import load_node_params
    from ackernav.robot.profile import load_profile

    ros, mission = load_node_params(params)
    if warm_up is not None:
        mission = dataclasses.replace(mission, warm_up=warm_up)
    bridge = RosBridge(ros, load_profile(mission.profile))
    watch = StopWatch(bridge)
    t0 = time.monotonic()
    rc = 0
    try:
        record = warm_up_node(bridge, mission)
        node = MissionNode(bridge, mission)   # waits for odometry
        if not bridge.stopping.is_set():
            node.ready({**record, "startup_s": round(time.monotonic() - t0, 3)})
            node.spin()
    except NodeStopped:
        pass
    except AckernavError as exc:
        message = f"ackernav: error: {exc}; robot stopped"
        bridge.log(message, error=True)
        bridge.publish_status({"outcome": "error", "error": str(exc),
                               "error_type": type(exc).__name__, "robot_stopped": True})
        print(message, file=sys.stderr)
        rc = 1
    finally:
        watch.closing()
        bridge.close()
        watch.close()
    return rc


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
