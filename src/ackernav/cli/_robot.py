"""``--robot sim|can:CHANNEL|can:INTERFACE:CHANNEL`` and ``--laser none|ros2`` for commands
that drive a robot, and opening the robot they name."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ackernav.robot.profile import RobotProfile

__all__ = ["add_robot_arguments", "check_robot_run", "check_robot_spec", "is_sim",
           "open_can_robot"]

LASERS = ("none", "ros2")


def add_robot_arguments(parser: argparse.ArgumentParser, laser: bool = True) -> None:
    """Add ``--robot`` (and ``--laser``)."""
    parser.add_argument("--robot", default="sim",
                        help="sim (default) | can:CHANNEL (the Hunter on SocketCAN, e.g. "
                             "can:can0) | can:INTERFACE:CHANNEL (e.g. can:virtual:hunter)")
    if laser:
        parser.add_argument("--laser", default="none",
                            help="scans on the real robot: none | ros2 (sensor_msgs/LaserScan "
                                 "on /scan, e.g. from urg_node; needs rclpy)")


def is_sim(args: argparse.Namespace) -> bool:
    """True for ``--robot sim``."""
    return str(getattr(args, "robot", "sim")) == "sim"


def check_robot_spec(args: argparse.Namespace) -> None:
    """``--robot`` and ``--laser`` are well formed (ConfigError otherwise), before anything
    moves."""
    from ackernav.errors import ConfigError
    from ackernav.interop.can.robot import parse_robot_spec

    if not is_sim(args):
        if not str(args.robot).startswith("can:"):
            raise ConfigError(f"--robot {args.robot!r}: expected sim, can:CHANNEL or "
                              "can:INTERFACE:CHANNEL")
        parse_robot_spec(args.robot)
    laser = getattr(args, "laser", "none")
    if laser not in LASERS:
        raise ConfigError(f"--laser {laser!r}: one of {', '.join(LASERS)}")


def check_robot_run(args: argparse.Namespace, command: str, job: str, where: str) -> None:
    """A mission on a robot has a laser, a ``--start`` pose in ``where`` and a pose source that
    exists off the simulator (ConfigError otherwise, before anything moves)."""
    from ackernav.errors import ConfigError

    if args.laser == "none":
        raise ConfigError(f"{command} --robot {args.robot}: {job} needs a laser; add "
                          "--laser ros2 (urg_node publishing sensor_msgs/LaserScan on /scan, "
                          "see docs/real_robot.md)")
    if args.start is None:
        raise ConfigError(f"{command} --robot: give --start x,y,yaw, where the robot stands in "
                          f"{where}")
    if args.pose_source == "ground_truth":
        raise ConfigError("--pose-source ground_truth exists only in the simulator; use "
                          "odometry or amcl")


def open_can_robot(args: argparse.Namespace, profile: RobotProfile) -> tuple[Any, Any]:
    """(CanRobot, laser bridge or None) for ``--robot can:...``; the robot is started."""
    from ackernav.interop.can.robot import CanRobot, parse_robot_spec

    options = parse_robot_spec(args.robot)
    bridge = None
    if getattr(args, "laser", "none") == "ros2":
        from ackernav.interop.ros2.node import RosBridge

        bridge = RosBridge(profile=profile)   # checks laser_link against the laser_mount
    try:
        return CanRobot(profile, options, laser=bridge), bridge
    except BaseException:
        if bridge is not None:
            bridge.close()
        raise
