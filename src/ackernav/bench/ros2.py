"""``ackernav bench ros2``: the mission node over real DDS. ``ackernav ros2 sim`` is the
robot and ``ackernav ros2 node`` the mission node, each its own process in a ROS domain of
this run's own; this process sends one goal (and optionally a parking request), records
/cmd_vel as it arrives and reports: time from start to ready and to the first command after
the goal, the command period (mean, p95) and the largest gap, ``scan_to_cmd_ms`` (the node's
own count: from a scan's arrival to the first command computed after it), the outcome on
the simulator's true pose and how long SIGTERM takes to end the node (with the last
command seen)."""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np

from ackernav.bench._calib import calib_ms
from ackernav.cli._common import positive_float

__all__ = ["HELP", "NAME", "add_arguments", "run"]

NAME = "ros2"
HELP = "the ROS 2 node over real DDS: command rate and gaps, scan-to-command latency, SIGTERM"

_MAIN = "import sys; from ackernav.cli import main; sys.exit(main(sys.argv[1:]))"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of the benchmark."""
    parser.add_argument("--scene", default="public_parking")
    parser.add_argument("--start", default="4.0,4.3,0.0", help="x,y,yaw (the node's too)")
    parser.add_argument("--goal", default="8.0,4.3,0.0", help="x,y,yaw")
    parser.add_argument("--park", default="", help="a /park request after the goal "
                        "(right, left, a slot name); default none")
    parser.add_argument("--pose-source", default="amcl", choices=("amcl", "odometry"))
    parser.add_argument("--noise", default="default", choices=("none", "default", "harsh"))
    parser.add_argument("--domain-id", type=int, default=None,
                        help="ROS domain id (default: from the process id)")
    parser.add_argument("--timeout-s", type=positive_float, default=300.0)


def _env(domain: int) -> dict[str, str]:
    e = dict(os.environ)
    e.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
             PYTHONUNBUFFERED="1")
    src = str(Path(__file__).resolve().parents[2])
    e["PYTHONPATH"] = os.pathsep.join(p for p in (src, e.get("PYTHONPATH", "")) if p)
    return e


class _Monitor:
    """Records /cmd_vel and the status, sends requests (rclpy in this process)."""

    def __init__(self, domain: int) -> None:
        import importlib

        from ackernav.interop.ros2 import runtime as rt

        rclpy: Any = rt.rclpy()
        context: Any = importlib.import_module("rclpy.context")

        PoseStamped = rt.message_class("geometry_msgs/msg/PoseStamped")
        Twist = rt.message_class("geometry_msgs/msg/Twist")
        Odometry = rt.message_class("nav_msgs/msg/Odometry")
        String = rt.message_class("std_msgs/msg/String")

        self.lock = threading.Lock()
        self.cmds: list[tuple[float, float, float]] = []
        self.status: list[dict[str, Any]] = []
        self.truth: tuple[float, float, float] | None = None
        self._rclpy = rclpy
        self.ctx: Any = context.Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.node: Any = rclpy.create_node("ackernav_bench", context=self.ctx)
        rel, latched = rt.qos("command"), rt.qos("latched")
        n = self.node
        n.create_subscription(Twist, "/cmd_vel", self._cmd, rel)
        n.create_subscription(String, "/ackernav/status", self._status, latched)
        n.create_subscription(Odometry, "/ackernav_sim/ground_truth", self._truth, rel)
        self.goal_pub = n.create_publisher(PoseStamped, "/goal_pose", rel)
        self.park_pub = n.create_publisher(String, "/park", rel)
        self._pose_cls, self._string = PoseStamped, String
        self.ex: Any = rclpy.executors.SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(n)
        self.thread = threading.Thread(target=self.ex.spin, daemon=True)
        self.thread.start()

    def _cmd(self, msg: Any) -> None:
        with self.lock:
            self.cmds.append((time.monotonic(), float(msg.linear.x), float(msg.angular.z)))

    def _status(self, msg: Any) -> None:
        with self.lock:
            self.status.append(json.loads(msg.data))

    def _truth(self, msg: Any) -> None:
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        with self.lock:
            self.truth = (float(p.x), float(p.y), 2.0 * math.atan2(float(q.z), float(q.w)))

    def goal(self, x: float, y: float, yaw: float) -> None:
        msg = self._pose_cls()
        msg.header.frame_id = "map"
        msg.pose.position.x, msg.pose.position.y = x, y
        msg.pose.orientation.z, msg.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        self.goal_pub.publish(msg)

    def park(self, text: str) -> None:
        self.park_pub.publish(self._string(data=text))

    def wait(self, pred: Any, timeout_s: float, procs: list[subprocess.Popen[bytes]]
             ) -> Any:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end and all(p.poll() is None for p in procs):
            with self.lock:
                got = pred()
            if got is not None:
                return got
            time.sleep(0.02)
        from ackernav.errors import AckernavError

        raise AckernavError(f"bench ros2: timed out after {timeout_s} s (or a node exited)")

    def close(self) -> None:
        self.ex.shutdown(timeout_sec=1.0)
        self.thread.join(timeout=2.0)
        self.node.destroy_node()
        self._rclpy.try_shutdown(context=self.ctx)


def _gaps(cmds: list[tuple[float, float, float]], t0: float, t1: float) -> dict[str, float]:
    t = np.array([c[0] for c in cmds if t0 <= c[0] <= t1])
    d = np.diff(t) * 1e3 if t.size > 1 else np.zeros(1)
    return {"period_mean_ms": round(float(d.mean()), 2),
            "period_p95_ms": round(float(np.percentile(d, 95)), 2),
            "max_gap_ms": round(float(d.max()), 2), "rate_hz": round(1e3 / float(d.mean()), 3),
            "commands": int(t.size)}


def _mission(mon: _Monitor, send: Any, timeout_s: float,
             procs: list[subprocess.Popen[bytes]]) -> tuple[dict[str, Any], dict[str, Any]]:
    n = len(mon.status)
    t0 = time.monotonic()
    send()
    s = mon.wait(lambda: next((x for x in mon.status[n:] if "request" in x), None),
                 timeout_s, procs)
    t1 = time.monotonic()
    first = next((c[0] for c in mon.cmds if c[0] >= t0), t1)
    return s, {"first_cmd_ms": round((first - t0) * 1e3, 1), **_gaps(mon.cmds, first, t1)}


def _park_outcome(scene: str, slot_name: str, truth: Any) -> str | None:
    """The evaluator's class of the true final pose in the named slot (None for a search)."""
    from ackernav.evaluation.outcome import classify
    from ackernav.geometry.se2 import Pose2D
    from ackernav.robot import load_profile
    from ackernav.world import load_world

    world = load_world(scene)
    slot = next((s for s in world.slots if s.name == slot_name), None)
    if slot is None or truth is None:
        return None
    return str(classify(world, load_profile("hunter2").footprint, Pose2D(*truth), [], True,
                        slot).outcome)


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Start both nodes, run the goal (and the parking request), stop the node."""
    import yaml

    from ackernav.geometry.se2 import parse_pose

    start, goal = parse_pose(args.start, "--start"), parse_pose(args.goal, "--goal")
    domain = args.domain_id if args.domain_id is not None else 1 + os.getpid() % 200
    folder = Path(tempfile.mkdtemp(prefix="ackernav-bench-ros2-"))
    params = folder / "params.yaml"
    params.write_text(yaml.safe_dump({"ackernav": {"ros__parameters": {
        "scene": args.scene, "initial_pose": [start.x, start.y, start.yaw],
        "pose_source": args.pose_source, "max_time_s": args.timeout_s}}}))
    env = _env(domain)
    mon = _Monitor(domain)
    logs = [(folder / f"{k}.log").open("wb") for k in ("sim", "node")]
    t_start = time.monotonic()
    sim = subprocess.Popen([sys.executable, "-c", _MAIN, "ros2", "sim", args.scene,
                            "--start", args.start, "--noise", args.noise], env=env,
                           stdout=logs[0], stderr=subprocess.STDOUT)
    node = subprocess.Popen([sys.executable, "-c", _MAIN, "ros2", "node", str(params)],
                            env=env, stdout=logs[1], stderr=subprocess.STDOUT)
    procs = [sim, node]
    out: dict[str, Any] = {}
    try:
        ready = mon.wait(lambda: next((x for x in mon.status if x.get("state") == "ready"),
                                      None), args.timeout_s, procs)
        out["ready_s"] = round(time.monotonic() - t_start, 2)
        out["warm_up_s"] = ready.get("warm_up_s")
        s, cmd = _mission(mon, lambda: mon.goal(goal.x, goal.y, goal.yaw), args.timeout_s,
                          procs)
        truth = mon.truth or (math.nan, math.nan, math.nan)
        out["goal"] = {"reached_estimate": s.get("reached_estimate"),
                       "true_error_m": round(math.hypot(truth[0] - goal.x,
                                                        truth[1] - goal.y), 4),
                       "estimate_error_m": round(math.hypot(
                           s["final_pose_estimate"][0] - truth[0],
                           s["final_pose_estimate"][1] - truth[1]), 4)
                       if "final_pose_estimate" in s else None,
                       "scan_to_cmd_ms": s.get("scan_to_cmd_ms"),
                       "command_overruns": s.get("command_overruns"), **cmd}
        out["scan_to_cmd_ms"] = s.get("scan_to_cmd_ms")
        out["max_cmd_gap_ms"] = cmd["max_gap_ms"]
        if args.park:
            s, cmd = _mission(mon, lambda: mon.park(args.park), args.timeout_s, procs)
            out["park"] = {"manoeuvre_status": s.get("manoeuvre_status"),
                           "true_pose": mon.truth, "true_outcome": _park_outcome(
                               args.scene, args.park, mon.truth), "command_overruns":
                           s.get("command_overruns"), **cmd}
            out["max_cmd_gap_ms"] = max(out["max_cmd_gap_ms"], cmd["max_gap_ms"])
        t = time.monotonic()
        node.send_signal(signal.SIGTERM)
        node.wait(10.0)
        out["sigterm_exit_s"] = round(time.monotonic() - t, 3)
        out["exit_code"] = node.returncode
        time.sleep(0.3)
        with mon.lock:
            out["last_cmd"] = list(mon.cmds[-1][1:]) if mon.cmds else None
    finally:
        for p in procs:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(5.0)
                except subprocess.TimeoutExpired:
                    p.kill()
        for f in logs:
            f.close()
        mon.close()
    return {"benchmark": NAME, "inputs": {
        "scene": args.scene, "start": args.start, "goal": args.goal, "park": args.park,
        "pose_source": args.pose_source, "noise": args.noise, "rmw": "rmw_fastrtps_cpp",
        "cpus": os.cpu_count(), "load_avg_1m": round(os.getloadavg()[0], 2)},
        **out, "calib_ms": round(calib_ms(), 2)}
