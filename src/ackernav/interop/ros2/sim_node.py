"""The simulator as a ROS 2 robot (``ackernav ros2 sim SCENE``): what a Hunter 2.0 with a
Hokuyo publishes, on the wall clock. It obeys ``/cmd_vel`` (geometry_msgs/Twist as
hunter_ros2 reads it: linear.x in m/s, angular.z in rad/s, clamped to the profile, zero
after ``command_timeout_s`` without a command) and publishes ``/scan`` (urg_node's frame
``laser_link``, sensor-data QoS by default), ``/odom`` (``odom -> base_link``, the
simulator's noisy wheel odometry), ``/tf`` and ``/tf_static`` (``odom -> base_link``,
``base_link -> laser_link``) where tf2_msgs is importable, ``/clock`` and, with ``map``,
the scene's map latched on ``/map``. So Nav2 or RViz can drive the simulator as they drive
the robot, and ackernav's node can be compared with Nav2 on the same scene.

The simulator's true pose goes out on ``ground_truth_topic`` (nav_msgs/Odometry in the map
frame, as Gazebo's ground-truth plugins publish it) for evaluation only: ackernav's node
never subscribes it."""

from __future__ import annotations

import contextlib
import dataclasses
import math
import threading
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ackernav.config import opt
from ackernav.interop.ros2 import messages as m
from ackernav.interop.ros2 import runtime as rt
from ackernav.robot.interface import Odometry, Twist

__all__ = ["SimNode", "SimNodeOptions"]


@dataclass(frozen=True)
class SimNodeOptions:
    """The robot node's scene, rates, topics and faults to inject."""

    scene: str = opt("public_parking")
    profile: str = opt("hunter2")
    start: tuple[float, float, float] | None = opt(None, doc="x, y, yaw (default: scene's)")
    noise: str = opt("default", choices=("none", "default", "harsh"))
    seed: int = opt(0, ge=0)
    step_s: float = opt(0.025, gt=0.0, le=0.1, doc="simulation step (one scan at 40 Hz)")
    command_timeout_s: float = opt(0.5, gt=0.0, le=5.0, doc="the Hunter's command timeout")
    scan_qos: str = opt("sensor", choices=("sensor", "reliable"),
                        doc="urg_node publishes sensor data (best effort)")
    laser_frame_id: str = opt("laser_link")
    publish_map: bool = opt(False, doc="the scene's map latched on /map")
    nan_burst_every_s: float = opt(0.0, ge=0.0, doc="every this many seconds a burst of "
                                   "NaN/inf scans (0: never)")
    nan_burst_scans: int = opt(4, ge=1, le=1000)
    scan_topic: str = opt("/scan")
    odom_topic: str = opt("/odom")
    cmd_vel_topic: str = opt("/cmd_vel")
    ground_truth_topic: str = opt("/ackernav_sim/ground_truth")
    node_name: str = opt("ackernav_sim")


class SimNode:
    """The simulator behind ROS 2 topics; :meth:`run` steps it on the wall clock until
    ``stop`` is set."""

    def __init__(self, options: SimNodeOptions) -> None:
        rclpy = rt.rclpy()
        from rclpy.serialization import deserialize_message, serialize_message
        from rclpy.signals import SignalHandlerOptions

        from ackernav.geometry.se2 import Pose2D
        from ackernav.robot.profile import load_profile
        from ackernav.sim import SimOptions, Simulator
        from ackernav.world import load_world

        self.options = o = options
        self.world = load_world(o.scene)
        self.profile = load_profile(o.profile)
        self.sim = Simulator(self.world, self.profile, SimOptions(noise=o.noise))
        start = Pose2D(*o.start) if o.start is not None else self.world.start_pose
        self._obs, self.info = self.sim.reset(o.seed, start)
        self._rclpy = rclpy
        self._owns = not rclpy.ok()
        if self._owns:
            rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(o.node_name)
        self._ser, self._deser = serialize_message, deserialize_message
        self.has_tf2 = rt.has_tf2()
        self.stop = threading.Event()
        self._lock = threading.Lock()
        self._cmd = Twist(0.0, 0.0)
        self._cmd_t = -math.inf
        self.commands = 0
        self._t0_ns = time.time_ns()
        cls = rt.message_class
        self.node.create_subscription(cls("geometry_msgs/msg/Twist"), o.cmd_vel_topic,
                                      self._on_cmd, rt.qos("command"))
        scan_qos = rt.qos("sensor" if o.scan_qos == "sensor" else "command")
        self._pubs: dict[str, tuple[str, Any]] = {
            "scan": ("sensor_msgs/msg/LaserScan", self.node.create_publisher(
                cls("sensor_msgs/msg/LaserScan"), o.scan_topic, scan_qos)),
            "odom": ("nav_msgs/msg/Odometry", self.node.create_publisher(
                cls("nav_msgs/msg/Odometry"), o.odom_topic, rt.qos("command"))),
            "truth": ("nav_msgs/msg/Odometry", self.node.create_publisher(
                cls("nav_msgs/msg/Odometry"), o.ground_truth_topic, rt.qos("command"))),
            "clock": ("rosgraph_msgs/msg/Clock", self.node.create_publisher(
                cls("rosgraph_msgs/msg/Clock"), "/clock", rt.qos("command"))),
        }
        if self.has_tf2:
            tf = cls("tf2_msgs/msg/TFMessage")
            self._pubs["tf"] = ("tf2_msgs/msg/TFMessage",
                                self.node.create_publisher(tf, "/tf", rt.qos("tf")))
            self._pubs["tf_static"] = ("tf2_msgs/msg/TFMessage", self.node.create_publisher(
                tf, "/tf_static", rt.qos("latched")))
            mount = self.profile.laser_mount
            self._publish("tf_static", m.tf_to_msg([m.Transform(
                self._t0_ns, "base_link", o.laser_frame_id, mount.x_m, mount.y_m,
                mount.yaw_rad, mount.z_m)]))
        if o.publish_map:
            from ackernav.missions.common import load_static_map

            self._pubs["map"] = ("nav_msgs/msg/OccupancyGrid", self.node.create_publisher(
                cls("nav_msgs/msg/OccupancyGrid"), "/map", rt.qos("latched")))
            self._publish("map", m.occupancy_grid_to_msg(load_static_map(self.world),
                                                         self._t0_ns))
        self._executor = rclpy.executors.SingleThreadedExecutor(context=self.node.context)
        self._executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        from rclpy.executors import ExternalShutdownException

        with contextlib.suppress(ExternalShutdownException):
            self._executor.spin()

    def _publish(self, key: str, msg: Any) -> None:
        name, pub = self._pubs[key]
        pub.publish(self._deser(bytes(m.typestore().serialize_cdr(msg, name)), pub.msg_type))

    def _on_cmd(self, msg: Any) -> None:
        with self._lock:
            self._cmd = Twist(float(msg.linear.x), float(msg.angular.z))
            self._cmd_t = time.monotonic()
            self.commands += 1

    def _command(self) -> Twist:
        with self._lock:
            if time.monotonic() - self._cmd_t > self.options.command_timeout_s:
                return Twist(0.0, 0.0)
            return self._cmd

    def _stamp(self, sim_ns: int) -> int:
        return self._t0_ns + sim_ns

    def _publish_observation(self, obs: Any, k: int) -> None:
        o = self.options
        for scan in obs.scans:
            ranges = scan.ranges
            every = o.nan_burst_every_s
            t = scan.stamp_ns * 1e-9
            if every > 0 and t > every and (t % every) < o.nan_burst_scans * o.step_s:
                ranges = np.full_like(ranges, np.nan)
                ranges[::2] = np.inf
            self._publish("scan", m.laser_scan_to_msg(dataclasses.replace(
                scan, stamp_ns=self._stamp(scan.stamp_ns), ranges=ranges,
                frame_id=o.laser_frame_id)))
        odom = dataclasses.replace(obs.odom, stamp_ns=self._stamp(obs.odom.stamp_ns))
        self._publish("odom", m.odometry_to_msg(odom))
        truth = self.info.true_pose
        self._publish("truth", m.odometry_to_msg(
            Odometry(odom.stamp_ns, truth.x, truth.y, truth.yaw, self.info.v_mps, 0.0,
                     self.info.steer_rad), frame_id="map"))
        self._publish("clock", m.msg_type("rosgraph_msgs/msg/Clock")(
            clock=m.time_msg(odom.stamp_ns)))
        if self.has_tf2:
            self._publish("tf", m.tf_to_msg([m.Transform(odom.stamp_ns, "odom", "base_link",
                                                         odom.x, odom.y, odom.yaw)]))

    def run(self, duration_s: float = math.inf) -> None:
        """Step the simulator every ``step_s`` of wall time (deadline-paced) until ``stop``
        is set or ``duration_s`` passed."""
        dt = self.options.step_s
        t0 = time.monotonic()
        k = 0
        self._publish_observation(self._obs, k)
        while not self.stop.is_set() and k * dt < duration_s:
            k += 1
            self._obs, self.info = self.sim.step(self._command(), dt)
            self._publish_observation(self._obs, k)
            left = t0 + k * dt - time.monotonic()
            if left > 0:   # time.sleep: a signal handler may set ``stop`` (never blocks)
                time.sleep(left)
            elif left < -1.0:   # far behind (a stalled machine): restart the schedule
                t0, k0 = time.monotonic(), k
                t0 -= k0 * dt

    def close(self) -> None:
        """Destroy the node and shut rclpy down (if it started it)."""
        self.stop.set()
        self._executor.shutdown(timeout_sec=1.0)
        self._thread.join(timeout=1.0)
        self.node.destroy_node()
        if self._owns:
            self._rclpy.try_shutdown()
