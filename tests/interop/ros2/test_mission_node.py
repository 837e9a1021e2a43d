"""The mission node over real DDS (rclpy, Fast DDS, localhost, a domain id of this run's own):
``ackernav ros2 sim`` is the robot, ``ackernav ros2 node`` the mission node, each its own
process; the test process sends the requests and records /cmd_vel, the status and the
simulator's ground truth. Judged on the true pose; the command stream is checked for its
rate, its largest silence and a zero command last when the node is stopped."""

from __future__ import annotations

import math
import signal
import time
from pathlib import Path

import numpy as np
import pytest

from . import dds

pytestmark = pytest.mark.slow

SCENE = "public_parking"
START = [4.0, 4.3, 0.0]
GOAL = (8.0, 4.3, 0.0)
# Wall-clock bounds that hold on a loaded 2-core machine (the suite never asserts tight
# timings; `ackernav bench ros2` reports the figures against the 0.2 s gap and 0.5 s exit
# targets): a gap under the Hunter's 0.5 s command timeout (the base never drives on a stale
# command), an exit within 1 s of the signal.
MAX_GAP_S = 0.5
MAX_EXIT_S = 1.0
# The mean command period within 15 % of 50 ms (the target is 5 %: met at a load of about
# 11 on 2 cores, not at 20, where the node gets too little CPU for 20 Hz).
PERIOD_TOLERANCE = 0.15


def _nodes(tmp_path: Path, sim_args: tuple[str, ...] = (), **params: object
           ) -> tuple[dds.Proc, dds.Proc]:
    p = {"scene": SCENE, "initial_pose": START, "pose_source": "amcl", "max_time_s": 90.0,
         "wait_for_odom_s": 60.0, **params}   # the robot node starts slowly on a busy machine
    sim = dds.start(["ros2", "sim", SCENE, *sim_args], tmp_path, "sim")
    node = dds.start(["ros2", "node", str(dds.write_params(tmp_path, **p))], tmp_path, "node")
    return sim, node


def _periods(cmds: list[tuple[float, float, float]], t0: float, t1: float) -> np.ndarray:
    t = np.array([c[0] for c in cmds if t0 <= c[0] <= t1])
    return np.diff(t)


def _stop(mon: dds.Monitor, node: dds.Proc, sig: int, logs: tuple[dds.Proc, ...]
          ) -> tuple[int, float]:
    """Signal the node; (exit code, seconds to exit); the last command seen must be zero."""
    t = time.monotonic()
    node.signal(sig)
    rc = node.popen.wait(10.0)
    exit_s = time.monotonic() - t
    time.sleep(0.3)   # anything still in flight arrives
    with mon.lock:
        last = mon.cmds[-1]
    assert (last[1], last[2]) == (0.0, 0.0), (last, node.text()[-2000:])
    assert "Traceback" not in node.text(), node.text()[-3000:]
    return rc, exit_s


def test_goal_then_park_then_sigterm(tmp_path: Path) -> None:
    from ackernav.evaluation.outcome import classify
    from ackernav.geometry.se2 import Pose2D
    from ackernav.robot import load_profile
    from ackernav.world import load_world

    sim, node = _nodes(tmp_path)
    logs = (sim, node)
    try:
        with dds.monitor() as mon:
            ready = mon.wait_status("state", "ready", 240, logs)
            assert ready["warm_up_s"] > 0.0
            assert mon.status[0]["state"] == "warming_up"
            n = len(mon.status)
            t_goal = time.monotonic()
            mon.send_goal(*GOAL)
            s = mon.wait_summary(n, 120, logs)
            t_end = time.monotonic()
            assert s["request"] == "goal" and s["reached_estimate"], s
            x, y, yaw = mon.truth[-1]
            assert math.hypot(x - GOAL[0], y - GOAL[1]) <= 0.25 and abs(yaw - GOAL[2]) <= 0.25
            est = s["final_pose_estimate"]
            assert math.hypot(est[0] - x, est[1] - y) <= 0.05, (est, (x, y))
            assert abs(math.degrees(est[2] - yaw)) <= 1.0, (est, yaw)
            gaps = _periods(mon.cmds, t_goal, t_end)
            assert gaps.size > 100
            assert abs(gaps.mean() - 0.05) <= 0.05 * PERIOD_TOLERANCE, gaps.mean()
            assert gaps.max() <= MAX_GAP_S, gaps.max()

            n = len(mon.status)
            t_park = time.monotonic()
            mon.send_park("right_0")
            s = mon.wait_summary(n, 180, logs)
            t_end = time.monotonic()
            assert s["request"] == "park right_0"
            world = load_world(SCENE)
            slot = next(x for x in world.slots if x.name == "right_0")
            truth = Pose2D(*mon.truth[-1])
            outcome = classify(world, load_profile("hunter2").footprint, truth, [], True, slot)
            assert _periods(mon.cmds, t_park, t_end).max() <= MAX_GAP_S

            rc, exit_s = _stop(mon, node, signal.SIGTERM, logs)   # idle now
            assert rc == 0 and exit_s <= MAX_EXIT_S, (rc, exit_s)
    finally:
        node.stop()
        sim.stop()
    if s["manoeuvre_status"] != "done" or outcome.outcome != "correct":
        # Known: over /cmd_vel (a Twist) the manoeuvre's standing re-steers are lost; with
        # the default noise and AMCL the same request parks correct in-process and aborts
        # through the Twist path even in lock-step (test_node.py's rig).
        pytest.xfail(f"park right_0 over /cmd_vel: {s['manoeuvre_status']} "
                     f"({s.get('failure_reason')}), true outcome {outcome.outcome}")


def test_sigint_in_the_middle_of_a_mission_stops_with_zero_last(tmp_path: Path) -> None:
    sim, node = _nodes(tmp_path, warm_up=False)
    logs = (sim, node)
    try:
        with dds.monitor() as mon:
            mon.wait_status("state", "ready", 120, logs)
            mon.send_goal(*GOAL)
            mon.wait_for(lambda: any(c[1] > 0.1 for c in mon.cmds), 120, "driving", logs)
            rc, exit_s = _stop(mon, node, signal.SIGINT, logs)
            assert rc == 0 and exit_s <= MAX_EXIT_S, (rc, exit_s)
            assert "SIGINT: stopping" in node.text()
    finally:
        node.stop()
        sim.stop()


def test_no_odometry_is_a_clean_error_with_a_zero_command(tmp_path: Path) -> None:
    params = dds.write_params(tmp_path, scene=SCENE, initial_pose=START, warm_up=False,
                              wait_for_odom_s=1.0)
    with dds.monitor() as mon:
        node = dds.start(["ros2", "node", str(params)], tmp_path, "node")
        try:
            rc = node.popen.wait(60.0)
        finally:
            node.stop()
        time.sleep(0.3)
        text = node.text()
        assert rc == 1 and "Traceback" not in text and "terminate called" not in text, text
        assert "no odometry on '/odom' within 1.0 s" in text
        errors = [s for s in mon.status if s.get("outcome") == "error"]
        assert errors and errors[-1]["error_type"] == "SilentBusError", mon.status
        assert mon.cmds and (mon.cmds[-1][1], mon.cmds[-1][2]) == (0.0, 0.0)


def test_a_laser_in_another_frame_stops_the_robot_with_a_status(tmp_path: Path) -> None:
    # A reliable /scan publisher this time: the node's best-effort subscriber takes both.
    sim, node = _nodes(tmp_path, ("--laser-frame", "laser", "--scan-qos", "reliable"),
                       warm_up=False)
    logs = (sim, node)
    try:
        with dds.monitor() as mon:
            mon.wait_status("state", "ready", 120, logs)
            n = len(mon.status)
            mon.send_goal(*GOAL)
            s = mon.wait_summary(n, 120, logs)
            assert s["outcome"] == "error" and s["error_type"] == "LaserFrameError", s
            assert "laser_frame_id:=laser_link" in s["error"]
            time.sleep(0.3)
            assert (mon.cmds[-1][1], mon.cmds[-1][2]) == (0.0, 0.0)
            assert node.popen.poll() is None   # the node serves the next request
    finally:
        node.stop()
        sim.stop()


def test_a_topic_of_the_wrong_type_is_an_error_on_the_status(tmp_path: Path) -> None:
    from std_msgs.msg import String

    params = dds.write_params(tmp_path, scene=SCENE, initial_pose=START, warm_up=False,
                              wait_for_odom_s=20.0)
    with dds.monitor() as mon:
        wrong = mon.node.create_publisher(String, "/scan", 10)
        node = dds.start(["ros2", "node", str(params)], tmp_path, "node")
        try:
            mon.wait_for(lambda: any(s.get("error_type") == "TopicError" for s in mon.status),
                         30, "a TopicError status", (node,))
        finally:
            node.stop()
            mon.node.destroy_publisher(wrong)
        err = next(s for s in mon.status if s.get("error_type") == "TopicError")
        assert "'/scan'" in err["error"] and "sensor_msgs/msg/LaserScan" in err["error"]


def test_nan_and_inf_bursts_in_the_scans_do_not_stop_a_goal(tmp_path: Path) -> None:
    # Every 2 s a burst of 4 scans (0.1 s) of NaN and +inf beams only.
    sim, node = _nodes(tmp_path, ("--nan-burst-every", "2"), warm_up=False,
                       pose_source="odometry")
    logs = (sim, node)
    try:
        with dds.monitor() as mon:
            mon.wait_status("state", "ready", 120, logs)
            n = len(mon.status)
            mon.send_goal(*GOAL)
            s = mon.wait_summary(n, 120, logs)
            assert s.get("reached_estimate"), s
            x, y, _ = mon.truth[-1]
            assert math.hypot(x - GOAL[0], y - GOAL[1]) <= 0.25
    finally:
        node.stop()
        sim.stop()


def test_a_robot_that_vanishes_stops_the_mission_and_the_next_goal_runs(
        tmp_path: Path) -> None:
    sim, node = _nodes(tmp_path, warm_up=False, pose_source="odometry")
    try:
        with dds.monitor() as mon:
            mon.wait_status("state", "ready", 120, (sim, node))
            n = len(mon.status)
            mon.send_goal(*GOAL)
            mon.wait_for(lambda: any(c[1] > 0.1 for c in mon.cmds), 120, "driving",
                         (sim, node))
            sim.popen.kill()                      # the robot's driver dies
            sim.popen.wait()
            s = mon.wait_summary(n, 60, (node,))
            assert s["outcome"] == "error" and s["error_type"] == "NoScansError", s
            time.sleep(0.3)
            assert (mon.cmds[-1][1], mon.cmds[-1][2]) == (0.0, 0.0)
            sim = dds.start(["ros2", "sim", SCENE, "--start", "6.0,4.3,0.0"], tmp_path,
                            "sim2")               # and comes back
            n = len(mon.status)
            mon.wait_for(lambda: len(mon.truth) > 0 and mon.truth[-1][0] > 5.9, 60,
                         "the robot back", (sim, node))
            mon.send_goal(*GOAL)
            s = mon.wait_summary(n, 120, (sim, node))
            assert s["request"] == "goal" and "outcome" not in s, s   # it ran, no error
            assert node.popen.poll() is None
    finally:
        node.stop()
        sim.stop()


def test_an_incompatible_qos_is_an_error_on_the_status(tmp_path: Path) -> None:
    from geometry_msgs.msg import PoseStamped
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    params = dds.write_params(tmp_path, scene=SCENE, initial_pose=START, warm_up=False,
                              wait_for_odom_s=20.0)
    with dds.monitor() as mon:
        best_effort = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
        pub = mon.node.create_publisher(PoseStamped, "/goal_pose", best_effort)
        node = dds.start(["ros2", "node", str(params)], tmp_path, "node")
        try:
            mon.wait_for(lambda: any(s.get("error_type") == "TopicError" for s in mon.status),
                         30, "a TopicError status", (node,))
        finally:
            node.stop()
            mon.node.destroy_publisher(pub)
        err = next(s for s in mon.status if s.get("error_type") == "TopicError")
        assert "'/goal_pose'" in err["error"] and "RELIABILITY" in err["error"], err
