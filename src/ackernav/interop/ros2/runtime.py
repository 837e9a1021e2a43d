"""The ROS 2 runtime, imported lazily: rclpy and the message packages the node needs, with
one clear error naming what is missing and how to install it; ``tf2_msgs`` is optional (a
robot's ROS 2 install has it, the ``ros2`` extra's wheels do not). Also the QoS profiles the
node uses, so the node and the simulator's robot node agree with the ecosystem's."""

from __future__ import annotations

import importlib
from typing import Any

from ackernav.errors import DependencyMissingError

__all__ = ["REQUIRED_TYPES", "has_tf2", "message_class", "qos", "rclpy"]

#: ROS type name -> (Python module, class) of every message the node and robot node use.
REQUIRED_TYPES = {
    "sensor_msgs/msg/LaserScan": ("sensor_msgs.msg", "LaserScan"),
    "nav_msgs/msg/Odometry": ("nav_msgs.msg", "Odometry"),
    "nav_msgs/msg/Path": ("nav_msgs.msg", "Path"),
    "nav_msgs/msg/OccupancyGrid": ("nav_msgs.msg", "OccupancyGrid"),
    "geometry_msgs/msg/Twist": ("geometry_msgs.msg", "Twist"),
    "geometry_msgs/msg/PoseStamped": ("geometry_msgs.msg", "PoseStamped"),
    "geometry_msgs/msg/PoseWithCovarianceStamped": ("geometry_msgs.msg",
                                                    "PoseWithCovarianceStamped"),
    "geometry_msgs/msg/TransformStamped": ("geometry_msgs.msg", "TransformStamped"),
    "std_msgs/msg/String": ("std_msgs.msg", "String"),
    "rosgraph_msgs/msg/Clock": ("rosgraph_msgs.msg", "Clock"),
}
_OPTIONAL_TYPES = {"tf2_msgs/msg/TFMessage": ("tf2_msgs.msg", "TFMessage")}

_WHAT = "the ROS 2 node (or source a ROS 2 Jazzy/Humble setup.bash)"


def rclpy() -> Any:
    """The rclpy module, or a DependencyMissingError saying how to install it."""
    try:
        import rclpy as module
        import rclpy.executors
        import rclpy.qos
        import rclpy.serialization
    except ImportError as exc:
        raise DependencyMissingError("rclpy", "ros2", _WHAT) from exc
    return module


def message_class(name: str) -> Any:
    """The rclpy message class of ROS type ``name`` (``sensor_msgs/msg/LaserScan``)."""
    mod, cls = {**REQUIRED_TYPES, **_OPTIONAL_TYPES}[name]
    try:
        return getattr(importlib.import_module(mod), cls)
    except ImportError as exc:
        package = mod.split(".")[0]
        raise DependencyMissingError(package, "ros2", f"{_WHAT}: {name}") from exc


def has_tf2() -> bool:
    """Whether ``tf2_msgs`` is importable (a ROS 2 install; not among the extra's wheels)."""
    try:
        message_class("tf2_msgs/msg/TFMessage")
    except DependencyMissingError:
        return False
    return True


def qos(kind: str) -> Any:
    """The QoS profile of a kind of topic: ``sensor`` (best effort, volatile: /scan, /odom,
    receives from reliable and best-effort publishers alike), ``command`` (reliable,
    volatile), ``latched`` (reliable, transient local: /tf_static, /map, status), ``tf``."""
    from rclpy.qos import (
        DurabilityPolicy,
        HistoryPolicy,
        QoSProfile,
        ReliabilityPolicy,
        qos_profile_sensor_data,
    )

    if kind == "sensor":
        return qos_profile_sensor_data
    depth = {"command": 10, "latched": 10, "tf": 100}[kind]
    durability = (DurabilityPolicy.TRANSIENT_LOCAL if kind == "latched"
                  else DurabilityPolicy.VOLATILE)
    return QoSProfile(depth=depth, history=HistoryPolicy.KEEP_LAST,  # type: ignore[no-untyped-call]
                      reliability=ReliabilityPolicy.RELIABLE, durability=durability)
