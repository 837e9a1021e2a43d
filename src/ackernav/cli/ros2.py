"""``ackernav ros2 node PARAMS.yaml`` (the mission node: goals on /goal_pose, /park requests,
/cmd_vel to hunter_ros2) and ``ackernav ros2 sim SCENE`` (the simulator as a ROS 2 robot:
/scan, /odom, /tf, /clock, /map; obeys /cmd_vel). Both need the ``ros2`` extra (or a sourced
ROS 2) and stop on SIGINT/SIGTERM."""

from __future__ import annotations

import argparse
import signal
import sys
from typing import Any

from ackernav.cli._common import Commands, non_negative_float, positive_float

__all__ = ["register"]


def register(commands: Commands) -> None:
    """Add ``ros2 node`` and ``ros2 sim``."""
    p = commands.command("node", "the ackernav mission node (goals, parking) on ROS 2",
                         group="ros2")
    p.add_argument("params", help="parameters YAML (see config/ros2_node.yaml)")
    p.add_argument("--no-warm-up", action="store_true",
                   help="accept requests at once (the first one then compiles the kernels "
                        "while the robot waits on zero commands)")
    p.set_defaults(func=_node)
    s = commands.command("sim", "the simulator as a ROS 2 robot (a Hunter with a Hokuyo)",
                         group="ros2")
    s.add_argument("scene", help="built-in scene or scene file")
    s.add_argument("--profile", default="hunter2", help="robot profile name or YAML")
    s.add_argument("--start", default=None, help="x,y,yaw of base_link (default: the "
                   "scene's start)")
    s.add_argument("--noise", default="default", choices=("none", "default", "harsh"))
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--map", action="store_true", help="publish the scene's map on /map "
                   "(latched), for Nav2's map server or RViz")
    s.add_argument("--scan-qos", default="sensor", choices=("sensor", "reliable"),
                   help="/scan QoS: sensor data (best effort, as urg_node) or reliable")
    s.add_argument("--laser-frame", default="laser_link", help="frame id of /scan")
    s.add_argument("--nan-burst-every", type=non_negative_float, default=0.0, metavar="S",
                   help="a burst of NaN/inf scans every S seconds (fault injection)")
    s.add_argument("--duration", type=positive_float, default=None, metavar="S",
                   help="stop after S seconds (default: until SIGINT/SIGTERM)")
    s.set_defaults(func=_sim)


def _node(args: argparse.Namespace) -> int:
    from ackernav.interop.ros2.mission_node import run_node

    rc = run_node(args.params, warm_up=False if args.no_warm_up else None)
    _exit_now(rc)
    return rc  # pragma: no cover


def _exit_now(rc: int) -> None:
    """End the process now: the node is closed and its last command flushed; Fast DDS's
    exit-time teardown would add about a second before the process is gone."""
    import os

    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(rc)


def _sim(args: argparse.Namespace) -> int:
    import math

    from ackernav.config import from_mapping
    from ackernav.interop.ros2.sim_node import SimNode, SimNodeOptions

    fields: dict[str, Any] = {
        "scene": args.scene, "profile": args.profile, "noise": args.noise, "seed": args.seed,
        "publish_map": args.map, "scan_qos": args.scan_qos, "laser_frame_id": args.laser_frame,
        "nan_burst_every_s": args.nan_burst_every}
    if args.start:
        from ackernav.geometry.se2 import parse_pose

        p = parse_pose(args.start, "--start")
        fields["start"] = (p.x, p.y, p.yaw)
    options = from_mapping(SimNodeOptions, fields, source="ros2 sim")
    node = SimNode(options)

    def stop(signum: int, frame: Any) -> None:
        node.stop.set()

    old = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
    tf = "/tf, /tf_static" if node.has_tf2 else "no /tf (tf2_msgs is not installed)"
    print(f"ackernav: {node.world.name} as a ROS 2 robot: /scan, /odom, {tf}, /clock"
          f"{', /map' if args.map else ''}; obeying /cmd_vel", file=sys.stderr)
    try:
        node.run(args.duration if args.duration is not None else math.inf)
    finally:
        node.close()
        for s, h in old.items():
            signal.signal(s, h)
    _exit_now(0)
    return 0  # pragma: no cover
