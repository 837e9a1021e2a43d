"""A thin rclpy node (rclpy comes with the user's ROS 2, imported lazily): subscribes /scan,
/odom, /tf, /tf_static; publishes /cmd_vel (for hunter_ros2), /plan, /amcl_pose, /tf
(map -> odom) and a JSON status; takes goals on /goal_pose (RViz's 2D Goal Pose) and parking
requests on /park. Messages cross as CDR bytes and are converted by
``ackernav.interop.ros2.messages``, so every conversion is tested without ROS.

The laser frame is checked, not guessed: scans must come in ``laser_frame_id`` (urg_node's
``laser_frame_id:=laser_link``), and a ``base_link -> laser_link`` transform on tf must match
the profile's ``laser_mount`` (ackernav places the scan with the profile's mount); a mismatch
is a :class:`LaserFrameError` raised by every ``scans_since``, so the robot stops, until a
scan in the right frame (frame error) or a matching transform (mount error) arrives: fixing
urg_node's parameter or republishing the static transform clears it, no node restart.
"""

from __future__ import annotations

import math
import threading
from collections import deque
from typing import TYPE_CHECKING, Any

import numpy as np

from ackernav.errors import AckernavError
from ackernav.geometry.se2 import wrap_angle
from ackernav.interop.ros2 import messages as m
from ackernav.interop.ros2.params import Ros2Options
from ackernav.robot.interface import LaserScan, Observation, Odometry, SteerCommand, Twist
from ackernav.robot.kinematics import twist_from_central

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ackernav.interop.can.robot import Clock
    from ackernav.planning.path import Path
    from ackernav.robot.profile import RobotProfile

__all__ = ["LaserFrameError", "Ros2Options", "Ros2Robot", "RosBridge"]

_TYPES = {
    "scan": ("sensor_msgs/msg/LaserScan", "sensor_msgs.msg", "LaserScan"),
    "odom": ("nav_msgs/msg/Odometry", "nav_msgs.msg", "Odometry"),
    "tf": ("tf2_msgs/msg/TFMessage", "tf2_msgs.msg", "TFMessage"),
    "cmd_vel": ("geometry_msgs/msg/Twist", "geometry_msgs.msg", "Twist"),
    "plan": ("nav_msgs/msg/Path", "nav_msgs.msg", "Path"),
    "amcl_pose": ("geometry_msgs/msg/PoseWithCovarianceStamped", "geometry_msgs.msg",
                  "PoseWithCovarianceStamped"),
    "goal": ("geometry_msgs/msg/PoseStamped", "geometry_msgs.msg", "PoseStamped"),
    "park": ("std_msgs/msg/String", "std_msgs.msg", "String"),
    "status": ("std_msgs/msg/String", "std_msgs.msg", "String"),
}


class LaserFrameError(AckernavError):
    """Scans in another frame than the laser's, or a tf mount that disagrees with the
    profile's ``laser_mount``."""


def _rclpy() -> Any:
    try:
        import rclpy
    except ImportError as exc:
        from ackernav.errors import DependencyMissingError

        raise DependencyMissingError(
            "rclpy", "ros", "the ROS 2 node (source your ROS 2 Humble setup.bash first)"
        ) from exc
    return rclpy


class RosBridge:
    """The node and its topic buffers; rclpy spins it in a background thread. ``profile``
    (optional) enables the mount check and the steering angle of /odom."""

    def __init__(self, options: Ros2Options | None = None,
                 profile: RobotProfile | None = None, clock: Clock | None = None) -> None:
        import importlib

        rclpy = _rclpy()
        from rclpy.qos import DurabilityPolicy, QoSProfile
        from rclpy.serialization import deserialize_message, serialize_message

        from ackernav.interop.can.robot import WallClock

        self.options = o = options or Ros2Options()
        self.profile = profile
        self.clock: Clock = clock if clock is not None else WallClock()
        if not rclpy.ok():
            rclpy.init()
        self._node = rclpy.create_node(o.node_name)
        self._ser, self._deser = serialize_message, deserialize_message
        self._cls = {k: getattr(importlib.import_module(mod), name)
                     for k, (_, mod, name) in _TYPES.items()}
        self._lock = threading.Lock()
        self.scans: deque[LaserScan] = deque(maxlen=o.scan_queue)
        self.odom: Odometry | None = None
        self.transforms: dict[tuple[str, str], m.Transform] = {}
        self.goals: deque[tuple[int, str, Any]] = deque(maxlen=10)
        self.park_requests: deque[str] = deque(maxlen=10)
        self.error: AckernavError | None = None
        self._error_kind = ""
        sub = self._node.create_subscription
        latched = QoSProfile(depth=10, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        sub(self._cls["scan"], o.scan_topic, self._on("scan", self._scan), 10)
        sub(self._cls["odom"], o.odom_topic, self._on("odom", self._odom), 10)
        sub(self._cls["tf"], o.tf_topic, self._on("tf", self._tf), 50)
        sub(self._cls["tf"], o.tf_static_topic, self._on("tf", self._tf), latched)
        sub(self._cls["goal"], o.goal_topic, self._on("goal", self._goal), 10)
        sub(self._cls["park"], o.park_topic, self._on("park", self._park), 10)
        pub = self._node.create_publisher
        self._pubs = {"cmd_vel": pub(self._cls["cmd_vel"], o.cmd_vel_topic, 10),
                      "plan": pub(self._cls["plan"], o.plan_topic, 1),
                      "amcl_pose": pub(self._cls["amcl_pose"], o.amcl_pose_topic, 10),
                      "tf": pub(self._cls["tf"], o.tf_topic, 10),
                      "status": pub(self._cls["status"], o.status_topic, 10)}
        self._executor = rclpy.executors.SingleThreadedExecutor()
        self._executor.add_node(self._node)
        self._thread = threading.Thread(target=self._executor.spin, daemon=True)
        self._thread.start()

    # ROS message <-> typestore message, through CDR bytes
    def _on(self, key: str, handler: Any) -> Any:
        name = _TYPES[key][0]

        def callback(msg: Any) -> None:
            handler(m.typestore().deserialize_cdr(self._ser(msg), name))
        return callback

    def _publish(self, key: str, msg: Any) -> None:
        raw = m.typestore().serialize_cdr(msg, _TYPES[key][0])
        self._pubs[key].publish(self._deser(bytes(raw), self._cls[key]))

    def _fail(self, error: AckernavError, kind: str) -> None:
        if self.error is None:
            self.error, self._error_kind = error, kind
            self._node.get_logger().error(str(error))

    def _clear(self, kind: str) -> None:
        """A good scan frame (``kind`` "frame") or mount ("mount") clears that error."""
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

    def _odom(self, msg: Any) -> None:
        wheelbase = self.profile.wheelbase_m if self.profile is not None else None
        with self._lock:
            self.odom = m.odometry_from_msg(msg, wheelbase)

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
        """map -> odom on /tf (what AMCL publishes)."""
        x, y, yaw = (float(v) for v in np.asarray(map_to_odom, dtype=float))
        o = self.options
        self._publish("tf", m.tf_to_msg([m.Transform(self.clock.time_ns(), o.map_frame_id,
                                                     o.odom_frame_id, x, y, yaw)]))

    def publish_status(self, record: dict[str, Any]) -> None:
        """A mission's summary as JSON on the status topic (std_msgs/String)."""
        from ackernav.io import dumps

        self._publish("status", m.msg_type("std_msgs/msg/String")(data=dumps(record)))

    def log(self, text: str, error: bool = False) -> None:
        """The node's logger."""
        logger = self._node.get_logger()
        (logger.error if error else logger.info)(text)

    def scans_since(self, stamp_ns: int) -> tuple[LaserScan, ...]:
        """Scans newer than ``stamp_ns`` (the ``LaserSource`` of ``CanRobot``); raises the
        frame or mount error if one was seen."""
        with self._lock:
            if self.error is not None:
                raise self.error
            return tuple(s for s in self.scans if s.stamp_ns > stamp_ns)

    def close(self) -> None:
        """Stop spinning and destroy the node."""
        self._executor.shutdown()
        self._node.destroy_node()


class Ros2Robot:
    """A ROS 2 robot (hunter_ros2 on /cmd_vel) as a ``Robot``; ``step`` runs in real time
    (or on ``clock``). Standing re-steers are lost: cmd_vel has no angle at zero speed."""

    def __init__(self, profile: RobotProfile, bridge: RosBridge,
                 clock: Clock | None = None) -> None:
        from ackernav.interop.can.errors import SilentBusError

        self._profile = profile
        self.bridge = bridge
        self.clock: Clock = clock if clock is not None else bridge.clock
        self._last_scan_ns = 0
        wait = bridge.options.wait_for_odom_s
        end = self.clock.monotonic() + wait
        while bridge.odom is None:
            if self.clock.monotonic() > end:
                raise SilentBusError(f"no odometry on '{bridge.options.odom_topic}' within "
                                     f"{wait} s: is hunter_ros2 up?")
            self.clock.sleep(0.05)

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
        """Publish the clamped command every ``command_period_s`` for ``duration_s``, then
        report."""
        twist = self.command_twist(command)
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
        scans = self.bridge.scans_since(self._last_scan_ns)
        if scans:
            self._last_scan_ns = scans[-1].stamp_ns
        odom = self.bridge.odom
        assert odom is not None
        return Observation(self.clock.time_ns(), odom, scans)

    def stop(self) -> None:
        """Zero twist."""
        self.bridge.publish_cmd_vel(Twist(0.0, 0.0))
