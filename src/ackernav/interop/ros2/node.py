"""A thin rclpy node (rclpy from the ``ros2`` extra or the user's ROS 2, imported lazily):
subscribes /scan, /odom, /tf, /tf_static; publishes /cmd_vel (for hunter_ros2), /plan,
/amcl_pose, /tf (map -> odom) and a JSON status; takes goals on /goal_pose (RViz's 2D Goal
Pose) and parking requests on /park. Messages cross as CDR bytes and are converted by
``ackernav.interop.ros2.messages``, so every conversion is tested without ROS.

``tf2_msgs`` is optional: without it (the ``ros2`` extra's wheels have none) the node reads
odometry from /odom only, publishes map -> odom as a ``geometry_msgs/TransformStamped`` on
``map_to_odom_topic`` and skips the tf mount check, and says so in one log line.

QoS follows the ecosystem: /scan and /odom are read best effort (sensor data: receives from
best-effort and reliable publishers alike), the status is latched; an incompatible QoS or a
topic of another type is an error on the status topic and stops the robot.

The laser frame is checked, not guessed: scans must come in ``laser_frame_id`` (urg_node's
``laser_frame_id:=laser_link``), and a ``base_link -> laser_link`` transform on tf must match
the profile's ``laser_mount`` (ackernav places the scan with the profile's mount); a mismatch
is a :class:`LaserFrameError` raised by every ``scans_since``, so the robot stops, until a
scan in the right frame (frame error) or a matching transform (mount error) arrives: fixing
urg_node's parameter or republishing the static transform clears it, no node restart.
"""

from __future__ import annotations

import contextlib
import math
import threading
import time
from collections import deque
from typing import TYPE_CHECKING, Any

import numpy as np

from ackernav.errors import AckernavError
from ackernav.geometry.se2 import wrap_angle
from ackernav.interop.ros2 import messages as m
from ackernav.interop.ros2 import runtime as rt
from ackernav.interop.ros2.commands import CommandKeeper
from ackernav.interop.ros2.params import Ros2Options
from ackernav.robot.interface import LaserScan, Observation, Odometry, SteerCommand, Twist
from ackernav.robot.kinematics import twist_from_central

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ackernav.interop.can.robot import Clock
    from ackernav.planning.path import Path
    from ackernav.robot.profile import RobotProfile

__all__ = ["LaserFrameError", "NodeStopped", "Ros2Options", "Ros2Robot", "RosBridge",
           "TopicError"]

#: key -> ROS type of each topic the node uses ("tf" only where tf2_msgs is importable).
_TYPES = {
    "scan": "sensor_msgs/msg/LaserScan",
    "odom": "nav_msgs/msg/Odometry",
    "tf": "tf2_msgs/msg/TFMessage",
    "map_to_odom": "geometry_msgs/msg/TransformStamped",
    "cmd_vel": "geometry_msgs/msg/Twist",
    "plan": "nav_msgs/msg/Path",
    "amcl_pose": "geometry_msgs/msg/PoseWithCovarianceStamped",
    "goal": "geometry_msgs/msg/PoseStamped",
    "park": "std_msgs/msg/String",
    "status": "std_msgs/msg/String",
}


class LaserFrameError(AckernavError):
    """Scans in another frame than the laser's, or a tf mount that disagrees with the
    profile's ``laser_mount``."""


class TopicError(AckernavError):
    """A topic whose QoS or type does not match its publisher's or subscriber's."""


class NodeStopped(KeyboardInterrupt):
    """SIGINT or SIGTERM asked the node to stop (raised in the mission thread: the robot
    is stopped on the way out, as for Ctrl-C)."""


def _policy_name(kind: Any) -> str:
    """A QoS policy kind as a word (``RELIABILITY``)."""
    name = getattr(kind, "name", str(kind))
    return str(name).removeprefix("RMW_QOS_POLICY_").removesuffix("_QOS_POLICY")


class RosBridge:
    """The node and its topic buffers; rclpy spins it in a background thread. ``profile``
    (optional) enables the mount check and the steering angle of /odom. ``stopping`` is set
    by :meth:`request_stop` (the mission node's SIGINT/SIGTERM handler)."""

    def __init__(self, options: Ros2Options | None = None,
                 profile: RobotProfile | None = None, clock: Clock | None = None) -> None:
        rclpy = rt.rclpy()
        from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
        from rclpy.serialization import deserialize_message, serialize_message
        from rclpy.signals import SignalHandlerOptions

        from ackernav.interop.can.robot import WallClock

        self.options = o = options or Ros2Options()
        self.profile = profile
        self.clock: Clock = clock if clock is not None else WallClock()
        self.has_tf2 = rt.has_tf2()
        keys = [k for k in _TYPES if k != ("map_to_odom" if self.has_tf2 else "tf")]
        self._cls = {k: rt.message_class(_TYPES[k]) for k in keys}
        self._rclpy = rclpy
        self._owns_context = not rclpy.ok()
        if self._owns_context:
            # rclpy's own handlers would shut the context down under a running mission
            # (the last zero command then fails to publish): the mission node handles them.
            rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
        self._node = rclpy.create_node(o.node_name)
        self._ser, self._deser = serialize_message, deserialize_message
        self._lock = threading.Lock()
        self.stopping = threading.Event()
        self.scans: deque[LaserScan] = deque(maxlen=o.scan_queue)
        self._arrivals: deque[tuple[int, float]] = deque(maxlen=o.scan_queue)
        self.odom: Odometry | None = None
        self.odom_count = 0
        self.transforms: dict[tuple[str, str], m.Transform] = {}
        self.goals: deque[tuple[int, str, Any]] = deque(maxlen=10)
        self.park_requests: deque[str] = deque(maxlen=10)
        self.error: AckernavError | None = None
        self._error_kind = ""
        self._keeper: CommandKeeper | None = None
        self._keeper_lock = threading.Lock()
        self._close_lock = threading.Lock()
        self._closed = False

        def sub(key: str, topic: str, handler: Any, qos_kind: str) -> None:
            events = SubscriptionEventCallbacks(
                incompatible_qos=lambda e: self._qos_error(topic, "publisher", e),
                incompatible_type=lambda _e: self._type_error(topic, key))
            self._node.create_subscription(self._cls[key], topic,
                                           self._on(key, handler, topic),
                                           rt.qos(qos_kind), event_callbacks=events)

        def pub(key: str, topic: str, qos_kind: str) -> Any:
            events = PublisherEventCallbacks(
                incompatible_qos=lambda e: self._qos_error(topic, "subscriber", e),
                incompatible_type=lambda _e: self._type_error(topic, key))
            return self._node.create_publisher(self._cls[key], topic, rt.qos(qos_kind),
                                               event_callbacks=events)

        sub("scan", o.scan_topic, self._scan, "sensor")
        sub("odom", o.odom_topic, self._odom, "sensor")
        sub("goal", o.goal_topic, self._goal, "command")
        sub("park", o.park_topic, self._park, "command")
        self._pubs = {"cmd_vel": pub("cmd_vel", o.cmd_vel_topic, "command"),
                      "plan": pub("plan", o.plan_topic, "latched"),
                      "amcl_pose": pub("amcl_pose", o.amcl_pose_topic, "command"),
                      "status": pub("status", o.status_topic, "latched")}
        if self.has_tf2:
            sub("tf", o.tf_topic, self._tf, "tf")
            sub("tf", o.tf_static_topic, self._tf, "latched")
            self._pubs["tf"] = pub("tf", o.tf_topic, "tf")
        else:
            self._pubs["map_to_odom"] = pub("map_to_odom", o.map_to_odom_topic, "command")
            self.log(f"ackernav: tf2_msgs is not installed: odometry from {o.odom_topic} only, "
                     f"map -> odom published as geometry_msgs/TransformStamped on "
                     f"{o.map_to_odom_topic}, no tf check of the laser mount (source a ROS 2 "
                     "install with tf2_msgs for /tf)")
        self._topics = {t: _TYPES[k] for k, t in (
            ("scan", o.scan_topic), ("odom", o.odom_topic), ("goal", o.goal_topic),
            ("park", o.park_topic), ("cmd_vel", o.cmd_vel_topic), ("plan", o.plan_topic),
            ("amcl_pose", o.amcl_pose_topic), ("status", o.status_topic))}
        # rmw_fastrtps reports no incompatible-type event: the graph is checked instead.
        self._node.create_timer(o.graph_check_period_s, self._check_graph)
        self._executor = rclpy.executors.SingleThreadedExecutor(context=self._node.context)
        self._executor.add_node(self._node)
        self._thread = threading.Thread(target=self._spin, name="rclpy spin", daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        """The executor thread: callbacks until :meth:`close` (or the context ends)."""
        from rclpy.executors import ExternalShutdownException

        with contextlib.suppress(ExternalShutdownException):
            self._executor.spin()

    @property
    def node(self) -> Any:
        """The rclpy node."""
        return self._node

    @property
    def keeper(self) -> CommandKeeper:
        """The /cmd_vel keeper (started on first use)."""
        with self._keeper_lock:
            if self._keeper is None:
                o = self.options
                self._keeper = CommandKeeper(self.publish_cmd_vel, o.command_period_s,
                                             o.zero_tail_s)
            return self._keeper

    def request_stop(self) -> None:
        """Stop now: zero on /cmd_vel at once (and every period until closed); the mission
        thread's next robot step raises :class:`NodeStopped`."""
        with self._close_lock:
            if not self._closed:
                self.keeper.halt()
            self.stopping.set()

    def _qos_error(self, topic: str, other: str, event: Any) -> None:
        policy = _policy_name(getattr(event, "last_policy_kind", "?"))
        self._fail(TopicError(
            f"'{topic}': a {other}'s QoS is incompatible with ours ({policy}): ackernav reads "
            "/scan and /odom best effort (sensor data), publishes /cmd_vel reliable and its "
            "status latched; change the other side's QoS"), f"topic:{topic}", publish=True)

    def _check_graph(self) -> None:
        """A topic of ours that another node uses with another type is an error."""
        for name, types in self._node.get_topic_names_and_types():
            want = self._topics.get(name)
            other = [t for t in types if t != want]
            if want is not None and other:
                self._fail(TopicError(
                    f"'{name}': another node uses this topic as {other[0]}; ackernav expects "
                    f"{want}"), f"topic:{name}", publish=True)

    def _type_error(self, topic: str, key: str) -> None:
        self._fail(TopicError(
            f"'{topic}': another node uses this topic with a different type; ackernav "
            f"expects {_TYPES[key]}"), f"topic:{topic}", publish=True)

    # ROS message <-> typestore message, through CDR bytes
    def _on(self, key: str, handler: Any, topic: str) -> Any:
        name = _TYPES[key]

        def callback(msg: Any) -> None:
            if self.error is not None and self._error_kind == f"topic:{topic}":
                with self._lock:
                    self._clear(f"topic:{topic}")
            handler(m.typestore().deserialize_cdr(self._ser(msg), name))
        return callback

    def _publish(self, key: str, msg: Any) -> None:
        raw = m.typestore().serialize_cdr(msg, _TYPES[key])
        self._pubs[key].publish(self._deser(bytes(raw), self._cls[key]))

    def _fail(self, error: AckernavError, kind: str, publish: bool = False) -> None:
        """Keep the first error (every ``scans_since`` raises it: the mission stops); log it
        and, for graph errors seen outside a mission, put it on the status topic."""
        if self.error is None:
            self.error, self._error_kind = error, kind
            self._node.get_logger().error(str(error))
            if publish and not self._closed:
                self.publish_status({"outcome": "error", "error": str(error),
                                     "error_type": type(error).__name__,
                                     "robot_stopped": True})

    def _clear(self, kind: str) -> None:
        """A good scan frame (``kind`` "frame"), mount ("mount") or a message on a topic
        whose QoS or type was wrong (``topic:/scan``) clears that error."""
        if self.error is not None and self._error_kind == kind:
            self._node.get_logger().info(f"ackernav: cleared: {self.error}")
            self.error, self._error_kind = None, ""

    def _scan(self, msg: Any) -> None:
        scan = m.laser_scan_from_msg(msg)
        want = self.options.laser_frame_id.lstrip("/")
        with self._lock:
            if scan.frame_id.lstrip("/") != want:
                self._fail(LaserFrameError(
                    f"scan on '{self.options.scan_topic}' is in frame '{scan.frame_id}', not "
                    f"'{want}': start urg_node with -p laser_frame_id:={want} (or set "
                    "laser_frame_id in the parameters)"), "frame")
                return
            self._clear("frame")
            self.scans.append(scan)
            self._arrivals.append((scan.stamp_ns, time.monotonic()))

    def _odom(self, msg: Any) -> None:
        wheelbase = self.profile.wheelbase_m if self.profile is not None else None
        with self._lock:
            self.odom = m.odometry_from_msg(msg, wheelbase)
            self.odom_count += 1

    def _tf(self, msg: Any) -> None:
        o = self.options
        mount_key = (o.base_frame_id.lstrip("/"), o.laser_frame_id.lstrip("/"))
        with self._lock:
            for t in m.tf_from_msg(msg):
                self.transforms[(t.frame_id, t.child_frame_id)] = t
                if (t.frame_id.lstrip("/"), t.child_frame_id.lstrip("/")) == mount_key:
                    self._check_mount(t)

    def _check_mount(self, t: m.Transform) -> None:
        if self.profile is None:
            return
        mount = self.profile.laser_mount
        o = self.options
        off = math.hypot(t.x - mount.x_m, t.y - mount.y_m)
        dyaw = abs(float(wrap_angle(t.yaw - mount.yaw_rad)))
        if off <= o.mount_tolerance_m and dyaw <= o.mount_tolerance_rad:
            self._clear("mount")
        else:
            self._fail(LaserFrameError(
                f"tf {t.frame_id} -> {t.child_frame_id} is ({t.x:.3f}, {t.y:.3f}, yaw "
                f"{t.yaw:.3f}) but the profile's laser_mount is ({mount.x_m:.3f}, "
                f"{mount.y_m:.3f}, yaw {mount.yaw_rad:.3f}): fix the static transform or the "
                "profile (ackernav places scans with the profile's mount)"), "mount")

    def _goal(self, msg: Any) -> None:
        with self._lock:
            self.goals.append((m.stamp_from_msg(msg.header.stamp),
                               str(msg.header.frame_id).lstrip("/"), m.pose_from_msg(msg.pose)))

    def _park(self, msg: Any) -> None:
        with self._lock:
            self.park_requests.append(str(msg.data))

    # Requests
    def pop_goal(self) -> tuple[int, str, Any] | None:
        """The oldest pending goal (stamp_ns, frame_id, (x, y, yaw)) or None."""
        with self._lock:
            return self.goals.popleft() if self.goals else None

    def pop_park_request(self) -> str | None:
        """The oldest pending parking request (the /park string) or None."""
        with self._lock:
            return self.park_requests.popleft() if self.park_requests else None

    # Publishing
    def publish_cmd_vel(self, twist: Twist) -> None:
        """/cmd_vel for hunter_ros2 (clamp first: that driver does not)."""
        self._publish("cmd_vel", m.twist_to_msg(twist))

    def publish_plan(self, path: Path) -> None:
        """/plan."""
        self._publish("plan", m.path_to_msg(path, self.clock.time_ns()))

    def publish_amcl_pose(self, pose: ArrayLike, covariance: ArrayLike) -> None:
        """/amcl_pose (map frame)."""
        self._publish("amcl_pose", m.pose_with_covariance_to_msg(self.clock.time_ns(), pose,
                                                                 covariance))

    def publish_map_to_odom(self, map_to_odom: ArrayLike) -> None:
        """map -> odom on /tf (what AMCL publishes), or as a TransformStamped on
        ``map_to_odom_topic`` without tf2_msgs."""
        x, y, yaw = (float(v) for v in np.asarray(map_to_odom, dtype=float))
        o = self.options
        msg = m.tf_to_msg([m.Transform(self.clock.time_ns(), o.map_frame_id, o.odom_frame_id,
                                       x, y, yaw)])
        if self.has_tf2:
            self._publish("tf", msg)
        else:
            self._publish("map_to_odom", msg.transforms[0])

    def publish_status(self, record: dict[str, Any]) -> None:
        """A mission's summary as JSON on the status topic (std_msgs/String)."""
        from ackernav.io import dumps

        self._publish("status", m.msg_type("std_msgs/msg/String")(data=dumps(record)))

    def log(self, text: str, error: bool = False) -> None:
        """The node's logger (one call site per severity: rclpy refuses a call site that
        changes its severity)."""
        logger = self._node.get_logger()
        if error:
            logger.error(text)
        else:
            logger.info(text)

    def arrival_s(self, stamp_ns: int) -> float | None:
        """When (``time.monotonic``) the scan stamped ``stamp_ns`` arrived, if still kept."""
        with self._lock:
            return next((t for s, t in reversed(self._arrivals) if s == stamp_ns), None)

    def scans_since(self, stamp_ns: int) -> tuple[LaserScan, ...]:
        """Scans newer than ``stamp_ns`` (the ``LaserSource`` of ``CanRobot``); raises the
        frame or mount error if one was seen."""
        with self._lock:
            if self.error is not None:
                raise self.error
            return tuple(s for s in self.scans if s.stamp_ns > stamp_ns)

    def flush_zero(self) -> None:
        """Publish zero on /cmd_vel (and only zero from now on) and wait up to
        ``flush_timeout_s`` until every reliable subscriber has acknowledged it (and the
        last status)."""
        from rclpy.duration import Duration

        self.keeper.halt()
        timeout = Duration(nanoseconds=int(self.options.flush_timeout_s * 1e9))
        for key in ("cmd_vel", "status"):
            self._pubs[key].wait_for_all_acked(timeout)

    def close(self) -> None:
        """End on a zero command (flushed to the subscribers), stop the keeper and the spin
        thread, destroy the node and shut rclpy down (if this bridge started it)."""
        with self._close_lock:
            if self._closed:
                return
            self.flush_zero()
            self.keeper.close()
            self._closed = True
        self._executor.shutdown(timeout_sec=1.0)
        self._thread.join(timeout=1.0)
        self._node.destroy_node()
        if self._owns_context:
            self._rclpy.try_shutdown()


class Ros2Robot:
    """A ROS 2 robot (hunter_ros2 on /cmd_vel) as a ``Robot``. On the wall clock (no
    ``clock`` given) ``step`` hands its command to the bridge's :class:`CommandKeeper` (sent
    at once, repeated every period while it holds, zero after) and sleeps until the step's
    deadline, so the loop keeps its rate whatever the mission computes (a step a period late
    is counted; the next ones catch up, up to ``max_catch_up_s``); on an injected ``clock``
    (a lock-step rig) it publishes every ``command_period_s`` itself. Standing re-steers are
    lost: cmd_vel has no angle at zero speed. The bridge's ``stopping`` makes ``step``
    raise :class:`NodeStopped`."""

    def __init__(self, profile: RobotProfile, bridge: RosBridge,
                 clock: Clock | None = None) -> None:
        from ackernav.interop.can.errors import SilentBusError
        from ackernav.interop.can.robot import WallClock

        self._profile = profile
        self.bridge = bridge
        self.clock: Clock = clock if clock is not None else bridge.clock
        self.realtime = clock is None and isinstance(bridge.clock, WallClock)
        self._last_scan_ns = 0
        self._deadline: float | None = None
        self.overruns = 0
        self._scan_arrival: float | None = None
        #: seconds from a scan's arrival to the first command computed after it
        self.scan_to_cmd_s: deque[float] = deque(maxlen=100_000)
        wait = bridge.options.wait_for_odom_s
        end = self.clock.monotonic() + wait
        while bridge.odom is None:
            if bridge.stopping.is_set():
                raise NodeStopped
            if self.clock.monotonic() > end:
                raise SilentBusError(f"no odometry on '{bridge.options.odom_topic}' within "
                                     f"{wait} s: is the robot's driver (hunter_ros2, or "
                                     "`ackernav ros2 sim`) up?")
            self._sleep(0.05)

    def _sleep(self, duration_s: float) -> None:
        """Sleep on the clock; on the wall clock wake at once when the node is stopped."""
        if self.realtime:
            self.bridge.stopping.wait(duration_s)
        else:
            self.clock.sleep(duration_s)

    @property
    def profile(self) -> RobotProfile:
        """The robot's geometry and limits."""
        return self._profile

    def command_twist(self, command: Twist | SteerCommand) -> Twist:
        """The clamped /cmd_vel of a command."""
        from ackernav.robot.kinematics import clamp_twist

        if isinstance(command, SteerCommand):
            command = Twist(command.v_mps, float(twist_from_central(
                command.v_mps, command.steer_rad, self._profile.wheelbase_m)))
        c = clamp_twist(command.v_mps, command.omega_radps, self._profile)
        return Twist(float(c.v), float(c.omega))

    def step(self, command: Twist | SteerCommand, duration_s: float) -> Observation:
        """Send the clamped command for ``duration_s`` (see the class), then report."""
        if self.bridge.stopping.is_set():
            raise NodeStopped
        twist = self.command_twist(command)
        if self.realtime:
            self._paced(twist, duration_s)
        else:
            self._lock_step(twist, duration_s)
        if self.bridge.stopping.is_set():
            raise NodeStopped
        scans = self.bridge.scans_since(self._last_scan_ns)
        if scans:
            self._last_scan_ns = scans[-1].stamp_ns
            if self.realtime:
                self._scan_arrival = self.bridge.arrival_s(self._last_scan_ns)
        odom = self.bridge.odom
        assert odom is not None
        return Observation(self.clock.time_ns(), odom, scans)

    def _paced(self, twist: Twist, duration_s: float) -> None:
        """Hand ``twist`` to the keeper and sleep until this step's deadline."""
        o = self.bridge.options
        self.bridge.keeper.set(twist, duration_s + o.command_hold_s)
        now = self.clock.monotonic()
        if self._scan_arrival is not None:
            self.scan_to_cmd_s.append(now - self._scan_arrival)
            self._scan_arrival = None
        if self._deadline is None or duration_s <= 0.0:
            self._deadline = now
        self._deadline += duration_s
        left = self._deadline - now
        if left < -o.command_period_s:   # a whole period late: an overrun
            self.overruns += 1
        if left < -o.max_catch_up_s:     # far behind: restart the schedule from now
            self._deadline = now
        elif left > 0.0:                 # else the next steps catch up (the rate holds)
            self._sleep(left)

    def _lock_step(self, twist: Twist, duration_s: float) -> None:
        """Publish every ``command_period_s`` of the injected clock for ``duration_s``."""
        period = self.bridge.options.command_period_s
        end = self.clock.monotonic() + duration_s
        while True:
            self.bridge.publish_cmd_vel(twist)
            left = end - self.clock.monotonic()
            if left <= 1e-6:
                break
            self.clock.sleep(min(left, period))
            if end - self.clock.monotonic() <= 1e-6:
                break

    def stop(self) -> None:
        """Zero twist (through the keeper on the wall clock)."""
        if self.realtime:
            self.bridge.keeper.set(Twist(0.0, 0.0), 0.0)
        else:
            self.bridge.publish_cmd_vel(Twist(0.0, 0.0))
