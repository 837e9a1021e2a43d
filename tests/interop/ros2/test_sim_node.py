"""``ackernav ros2 sim`` over real DDS: it publishes /scan (best effort, laser_link), /odom,
/clock and the ground truth, obeys /cmd_vel and stops when commands stop (the Hunter's
timeout)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pytest

from . import dds

pytestmark = pytest.mark.slow


def test_the_simulator_drives_on_cmd_vel_and_publishes_a_hunters_topics(
        tmp_path: Path) -> None:
    from geometry_msgs.msg import Twist
    from nav_msgs.msg import Odometry
    from rclpy.qos import qos_profile_sensor_data
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import LaserScan

    sim = dds.start(["ros2", "sim", "public_parking", "--noise", "none"], tmp_path, "sim")
    seen: dict[str, list[Any]] = {"scan": [], "odom": [], "clock": []}
    try:
        with dds.monitor() as mon:
            n = mon.node
            n.create_subscription(LaserScan, "/scan", seen["scan"].append,
                                  qos_profile_sensor_data)
            n.create_subscription(Odometry, "/odom", seen["odom"].append, 10)
            n.create_subscription(Clock, "/clock", seen["clock"].append, 10)
            cmd = n.create_publisher(Twist, "/cmd_vel", 10)
            mon.wait_for(lambda: len(seen["scan"]) > 5 and len(mon.truth) > 5, 60,
                         "scans and ground truth", (sim,))
            x0 = mon.truth[-1][0]
            msg = Twist()
            msg.linear.x = 0.5
            for _ in range(20):                     # 1 s of commands at 20 Hz
                cmd.publish(msg)
                time.sleep(0.05)
            time.sleep(1.5)                         # the 0.5 s timeout stops it
            x1 = mon.truth[-1][0]
            time.sleep(0.5)
            x2 = mon.truth[-1][0]
    finally:
        sim.stop()
    assert x1 - x0 > 0.2                            # it drove forward (+x in the aisle)
    assert abs(x2 - x1) < 1e-3                      # and stopped without commands
    scan = seen["scan"][-1]
    assert scan.header.frame_id == "laser_link" and len(scan.ranges) > 1000
    assert seen["odom"][-1].header.frame_id == "odom"
    assert seen["odom"][-1].child_frame_id == "base_link"
    assert seen["clock"]
