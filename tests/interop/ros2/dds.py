"""Real ROS 2 over DDS on localhost for the integration tests: a domain id of this test run's
own (so parallel runs do not cross), the robot node (``ackernav ros2 sim``) and the mission
node (``ackernav ros2 node``) as subprocesses, and a :class:`Monitor` node in the test process
that sends goals and parking requests and records /cmd_vel (with arrival times), the status
topic and the simulator's ground truth."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

rclpy = pytest.importorskip("rclpy", reason="the ros2 extra (ros-jazzy-rclpy) is missing")

SRC = Path(__file__).resolve().parents[3] / "src"
_MAIN = "import sys; from ackernav.cli import main; sys.exit(main(sys.argv[1:]))"


def domain_id() -> int:
    """This run's ROS domain id (1..200 from the process id)."""
    return 1 + os.getpid() % 200


def env() -> dict[str, str]:
    """The subprocesses' environment: this run's domain, localhost only, our sources."""
    e = dict(os.environ)
    e["ROS_DOMAIN_ID"] = str(domain_id())
    e["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    e["RMW_IMPLEMENTATION"] = "rmw_fastrtps_cpp"
    e["PYTHONPATH"] = os.pathsep.join([str(SRC), e.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    e["PYTHONUNBUFFERED"] = "1"
    return e


def write_params(folder: Path, **params: Any) -> Path:
    """A node parameters file (``ackernav: ros__parameters: ...``)."""
    import yaml

    path = folder / "params.yaml"
    path.write_text(yaml.safe_dump({"ackernav": {"ros__parameters": params}}))
    return path


@dataclass
class Proc:
    """A node subprocess and its log file."""

    popen: subprocess.Popen[bytes]
    log: Path

    def text(self) -> str:
        return self.log.read_text(errors="replace")

    def signal(self, sig: int) -> None:
        self.popen.send_signal(sig)

    def stop(self) -> int:
        if self.popen.poll() is None:
            self.popen.send_signal(signal.SIGTERM)
            try:
                self.popen.wait(5.0)
            except subprocess.TimeoutExpired:
                self.popen.kill()
                self.popen.wait()
        return int(self.popen.returncode)


def start(args: list[str], folder: Path, name: str) -> Proc:
    """``ackernav ARGS`` in this run's domain, output to ``folder/name.log``."""
    log = folder / f"{name}.log"
    out = log.open("wb")
    p = subprocess.Popen([sys.executable, "-c", _MAIN, *args], env=env(), stdout=out,
                         stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    out.close()
    return Proc(p, log)


@dataclass
class Monitor:
    """A node in the test process: sends requests, records what the nodes publish."""

    node: Any
    cmds: list[tuple[float, float, float]] = field(default_factory=list)  # (t, v, omega)
    status: list[dict[str, Any]] = field(default_factory=list)
    truth: list[tuple[float, float, float]] = field(default_factory=list)
    lock: threading.Lock = field(default_factory=threading.Lock)
    pubs: dict[str, Any] = field(default_factory=dict)

    def send_goal(self, x: float, y: float, yaw: float, frame: str = "map") -> None:
        import math

        from geometry_msgs.msg import PoseStamped

        msg = PoseStamped()
        msg.header.frame_id = frame
        msg.pose.position.x, msg.pose.position.y = x, y
        msg.pose.orientation.z, msg.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        self.pubs["goal"].publish(msg)

    def send_park(self, text: str) -> None:
        from std_msgs.msg import String

        self.pubs["park"].publish(String(data=text))

    def wait_for(self, pred: Callable[[], bool], timeout_s: float, what: str,
                 logs: tuple[Proc, ...] = ()) -> None:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            with self.lock:
                if pred():
                    return
            if any(p.popen.poll() is not None for p in logs):
                break
            time.sleep(0.05)
        tails = "\n".join(f"--- {p.log.name}\n{p.text()[-3000:]}" for p in logs)
        raise AssertionError(f"no {what} within {timeout_s} s (or a node exited)\n{tails}")

    def wait_status(self, key: str, value: Any, timeout_s: float, logs: tuple[Proc, ...] = (),
                    after: int = 0) -> dict[str, Any]:
        self.wait_for(lambda: any(s.get(key) == value for s in self.status[after:]),
                      timeout_s, f"status {key}={value}", logs)
        with self.lock:
            return next(s for s in self.status[after:] if s.get(key) == value)

    def wait_summary(self, after: int, timeout_s: float, logs: tuple[Proc, ...] = ()
                     ) -> dict[str, Any]:
        """The first status after index ``after`` that is a request's summary."""
        self.wait_for(lambda: any("request" in s for s in self.status[after:]), timeout_s,
                      "a request's summary", logs)
        with self.lock:
            return next(s for s in self.status[after:] if "request" in s)


@contextmanager
def monitor() -> Iterator[Monitor]:
    """The monitor node, spinning in a thread, in this run's domain."""
    from geometry_msgs.msg import PoseStamped, Twist
    from nav_msgs.msg import Odometry
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String

    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain_id())
    node = rclpy.create_node("ackernav_test_monitor", context=ctx)
    mon = Monitor(node)
    reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    latched = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)

    def on_cmd(msg: Any) -> None:
        with mon.lock:
            mon.cmds.append((time.monotonic(), float(msg.linear.x), float(msg.angular.z)))

    def on_status(msg: Any) -> None:
        with mon.lock:
            mon.status.append(json.loads(msg.data))

    def on_truth(msg: Any) -> None:
        import math

        q = msg.pose.pose.orientation
        with mon.lock:
            mon.truth.append((float(msg.pose.pose.position.x), float(msg.pose.pose.position.y),
                              2.0 * math.atan2(float(q.z), float(q.w))))

    node.create_subscription(Twist, "/cmd_vel", on_cmd, reliable)
    node.create_subscription(String, "/ackernav/status", on_status, latched)
    node.create_subscription(Odometry, "/ackernav_sim/ground_truth", on_truth, reliable)
    mon.pubs["goal"] = node.create_publisher(PoseStamped, "/goal_pose", reliable)
    mon.pubs["park"] = node.create_publisher(String, "/park", reliable)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    thread = threading.Thread(target=ex.spin, daemon=True)
    thread.start()
    try:
        yield mon
    finally:
        ex.shutdown(timeout_sec=1.0)
        thread.join(timeout=2.0)
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)


def tmp_folder() -> Path:
    return Path(tempfile.mkdtemp(prefix="ackernav-ros2-"))
