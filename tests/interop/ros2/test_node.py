"""The ROS 2 node on a fake rclpy: what it subscribes and publishes, scan/odom/tf conversion
through CDR, the laser frame and mount checks, and a goal (and a parking request) that
drives a simulator behind /cmd_vel and /odom to /plan, /cmd_vel and /amcl_pose messages."""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from ackernav.interop.ros2 import messages as m
from ackernav.interop.ros2.mission_node import MissionNode, parse_park_request
from ackernav.interop.ros2.node import LaserFrameError, Ros2Robot, RosBridge
from ackernav.interop.ros2.params import MissionNodeOptions, Ros2Options
from ackernav.robot import RobotProfile, load_profile
from ackernav.robot.interface import LaserScan, Odometry, SteerCommand, Twist
from ackernav.sim import SimOptions, Simulator
from ackernav.world import load_world

from . import fake_rclpy


class SimClock:
    """The Clock of bridge and robot: each sleep steps a simulator with the newest /cmd_vel
    the node published and pushes the simulator's /odom and /scan to the node."""

    def __init__(self, sim: Simulator, rclpy: fake_rclpy.FakeRclpy) -> None:
        self.sim = sim
        self.rclpy = rclpy
        self.t_ns = 0
        self.applied: list[Twist] = []
        self.info: Any = None

    def monotonic(self) -> float:
        return self.t_ns * 1e-9

    def time_ns(self) -> int:
        return self.t_ns

    def publish(self, obs: Any) -> None:
        node = self.rclpy.node
        node.push("/odom", m.odometry_to_msg(obs.odom))
        for scan in obs.scans:
            node.push("/scan", m.laser_scan_to_msg(scan))

    def sleep(self, duration_s: float) -> None:
        cmds = self.rclpy.node.published("/cmd_vel")
        twist = m.twist_from_msg(cmds[-1]) if cmds else Twist(0.0, 0.0)
        self.applied.append(twist)
        obs, self.info = self.sim.step(twist, duration_s)
        self.t_ns = obs.stamp_ns
        self.publish(obs)


@pytest.fixture
def rclpy(monkeypatch: pytest.MonkeyPatch) -> fake_rclpy.FakeRclpy:
    return fake_rclpy.install(monkeypatch)


@pytest.fixture
def profile() -> RobotProfile:
    return load_profile("hunter2")


@pytest.fixture
def bridge(rclpy: fake_rclpy.FakeRclpy, profile: RobotProfile) -> Iterator[RosBridge]:
    b = RosBridge(Ros2Options(), profile)
    yield b
    b.close()


def _scan(stamp_ns: int, frame: str = "laser_link") -> LaserScan:
    ranges = np.array([1.0, np.inf, 2.5, 0.5], np.float32)
    return LaserScan(stamp_ns, -0.1, 0.2, 0.1, 1e-4, 0.025, 0.1, 30.0, ranges,
                     frame_id=frame)


def test_the_node_subscribes_and_publishes_the_issue_topics(
        rclpy: fake_rclpy.FakeRclpy, bridge: RosBridge) -> None:
    node = rclpy.node
    subs = {s.topic: s.cls.__msgtype__ for s in node.subscriptions}
    assert subs == {"/scan": "sensor_msgs/msg/LaserScan", "/odom": "nav_msgs/msg/Odometry",
                    "/tf": "tf2_msgs/msg/TFMessage", "/tf_static": "tf2_msgs/msg/TFMessage",
                    "/goal_pose": "geometry_msgs/msg/PoseStamped",
                    "/park": "std_msgs/msg/String"}
    static = next(s for s in node.subscriptions if s.topic == "/tf_static")
    assert static.qos.durability == fake_rclpy.DurabilityPolicy.TRANSIENT_LOCAL
    pubs = {p.topic: p.cls.__msgtype__ for p in node.publishers}
    assert pubs == {"/cmd_vel": "geometry_msgs/msg/Twist", "/plan": "nav_msgs/msg/Path",
                    "/amcl_pose": "geometry_msgs/msg/PoseWithCovarianceStamped",
                    "/tf": "tf2_msgs/msg/TFMessage", "/ackernav/status": "std_msgs/msg/String"}
    assert rclpy.initialised and node.name == "ackernav"


def test_a_scan_and_odom_stream_is_converted(rclpy: fake_rclpy.FakeRclpy, bridge: RosBridge,
                                             profile: RobotProfile) -> None:
    node = rclpy.node
    scans = [_scan(25_000_000 * (i + 1)) for i in range(4)]
    for s in scans:
        assert node.push("/scan", m.laser_scan_to_msg(s)) == 1
    got = bridge.scans_since(0)
    assert [s.stamp_ns for s in got] == [s.stamp_ns for s in scans]
    for a, b in zip(got, scans, strict=True):
        np.testing.assert_array_equal(a.ranges, b.ranges)
        assert (a.frame_id, a.range_max) == ("laser_link", 30.0)
        assert a.angle_increment == pytest.approx(0.1, rel=1e-7)  # float32 on the wire
    assert bridge.scans_since(scans[1].stamp_ns) == got[2:]
    # /odom: v and omega give the central steering angle back (R = v / omega).
    v, omega = 0.4, 0.4 * math.tan(0.3) / profile.wheelbase_m
    node.push("/odom", m.odometry_to_msg(Odometry(123_000_000, 1.0, -2.0, 0.5, v, omega, 0.3)))
    odom = bridge.odom
    assert odom is not None and odom.stamp_ns == 123_000_000
    assert (odom.x, odom.y) == (1.0, -2.0) and odom.yaw == pytest.approx(0.5, abs=1e-12)
    assert odom.steer_rad == pytest.approx(0.3, abs=1e-12)
    tf = [m.Transform(5, "odom", "base_link", 1.0, 2.0, 0.25)]
    node.push("/tf", m.tf_to_msg(tf))
    assert bridge.transforms[("odom", "base_link")].yaw == pytest.approx(0.25, abs=1e-12)


def test_a_scan_in_another_frame_stops_with_the_urg_node_hint(
        rclpy: fake_rclpy.FakeRclpy, bridge: RosBridge) -> None:
    rclpy.node.push("/scan", m.laser_scan_to_msg(_scan(1, frame="laser")))
    with pytest.raises(LaserFrameError, match="laser_frame_id:=laser_link"):
        bridge.scans_since(0)
    assert rclpy.node.logger.lines[0][0] == "error"


@pytest.mark.parametrize(("x", "yaw", "ok"), [(0.541, 0.0, True), (0.55, 0.01, True),
                                              (0.216, 0.0, False), (0.541, 0.1, False)])
def test_the_static_laser_transform_must_match_the_profile(
        rclpy: fake_rclpy.FakeRclpy, bridge: RosBridge, x: float, yaw: float,
        ok: bool) -> None:
    tf = m.tf_to_msg([m.Transform(0, "base_link", "laser_link", x, 0.0, yaw, 0.305)])
    rclpy.node.push("/tf_static", tf)
    rclpy.node.push("/scan", m.laser_scan_to_msg(_scan(1)))
    if ok:
        assert len(bridge.scans_since(0)) == 1
    else:
        with pytest.raises(LaserFrameError, match=r"laser_mount is \(0.541"):
            bridge.scans_since(0)


def test_ros2_robot_publishes_clamped_cmd_vel(rclpy: fake_rclpy.FakeRclpy, bridge: RosBridge,
                                              profile: RobotProfile) -> None:
    world = load_world("public_parking")
    sim = Simulator(world, profile, SimOptions(noise="none"))
    obs, _ = sim.reset(0, world.start_pose, perturb_start=False)
    clock = SimClock(sim, rclpy)
    clock.publish(obs)
    robot = Ros2Robot(profile, bridge, clock)
    # hunter_ros2 would ask 0.886 rad of the inner wheel for v = 0.5, omega = 0.6.
    robot.step(Twist(0.5, 0.6), 0.1)
    robot.step(SteerCommand(3.0, 1.0), 0.05)
    cmds = [m.twist_from_msg(c) for c in rclpy.node.published("/cmd_vel")]
    assert len(cmds) == 3   # every 50 ms
    r_min = profile.min_turning_radius_m
    for c in cmds:
        assert abs(c.v_mps) <= profile.max_speed_mps + 1e-12
        assert abs(c.omega_radps) <= abs(c.v_mps) / r_min + 1e-9


def _mission_node(rclpy: fake_rclpy.FakeRclpy, bridge: RosBridge, profile: RobotProfile,
                  clock_type: type[SimClock] = SimClock) -> tuple[MissionNode, SimClock]:
    """A mission node on public_parking, the simulator behind a ``clock_type`` clock."""
    world = load_world("public_parking")
    sim = Simulator(world, profile, SimOptions(noise="none"))
    obs, _ = sim.reset(0, world.start_pose, perturb_start=False)
    clock = clock_type(sim, rclpy)
    bridge.clock = clock
    clock.publish(obs)
    p = world.start_pose
    opts = MissionNodeOptions(scene="public_parking", initial_pose=(p.x, p.y, p.yaw),
                              pose_source="odometry", max_time_s=90.0)
    return MissionNode(bridge, opts, Ros2Robot(profile, bridge, clock)), clock


@pytest.fixture
def mission(rclpy: fake_rclpy.FakeRclpy, bridge: RosBridge, profile: RobotProfile
            ) -> tuple[MissionNode, SimClock]:
    return _mission_node(rclpy, bridge, profile)


def test_a_goal_gives_a_plan_and_cmd_vel(rclpy: fake_rclpy.FakeRclpy,
                                         mission: tuple[MissionNode, SimClock],
                                         profile: RobotProfile) -> None:
    node_, clock = mission
    node = rclpy.node
    assert node_.poll() is None
    goal = m.pose_stamped_to_msg(0, [8.0, 4.3, 0.0], "map")
    node.push("/goal_pose", goal)
    s = node_.poll()
    assert s is not None and s["request"] == "goal" and s["reached_estimate"], s
    assert s["ground_truth"] is False and "outcome" not in s
    plans = [m.path_from_msg(p) for p in node.published("/plan")]
    assert plans and np.hypot(*(plans[0].poses[-1, :2] - [8.0, 4.3])) < 0.05
    assert plans[0].frame_id == "map"
    cmds = [m.twist_from_msg(c) for c in node.published("/cmd_vel")]
    assert len(cmds) > 100 and max(c.v_mps for c in cmds) == pytest.approx(0.3, abs=1e-6)
    assert all(abs(c.omega_radps) <= abs(c.v_mps) / profile.min_turning_radius_m + 1e-9
               for c in cmds)
    # /amcl_pose is the pose the navigator drove on (map -> odom of the scan-refined,
    # smoothed pose, as in the simulator: a few cm off the truth on the 5 cm map even with
    # exact odometry); the simulator's truth ends at the goal.
    _stamp, pose, _ = m.pose_with_covariance_from_msg(node.published("/amcl_pose")[-1])
    true = clock.info.true_pose
    est = s["final_pose_estimate"]
    assert np.hypot(pose[0] - est[0], pose[1] - est[1]) < 0.01
    assert np.hypot(pose[0] - true.x, pose[1] - true.y) < 0.05
    assert math.hypot(true.x - 8.0, true.y - 4.3) < 0.3
    tf = m.tf_from_msg(node.published("/tf")[-1])[0]
    assert (tf.frame_id, tf.child_frame_id) == ("map", "odom")
    status = json.loads(node.published("/ackernav/status")[-1].data)
    assert status["outcome_estimate"].startswith("reached")


def test_a_goal_in_another_frame_is_refused(rclpy: fake_rclpy.FakeRclpy,
                                            mission: tuple[MissionNode, SimClock]) -> None:
    node_, _ = mission
    rclpy.node.push("/goal_pose", m.pose_stamped_to_msg(0, [8.0, 4.3, 0.0], "odom"))
    s = node_.poll()
    assert s is not None and "send goals in 'map'" in s["error"]
    assert rclpy.node.published("/cmd_vel") == []
    assert "error" in json.loads(rclpy.node.published("/ackernav/status")[-1].data)


def test_a_park_request_parks(rclpy: fake_rclpy.FakeRclpy,
                              mission: tuple[MissionNode, SimClock],
                              profile: RobotProfile) -> None:
    from ackernav.evaluation.outcome import classify

    node_, clock = mission
    rclpy.node.push("/park", m.msg_type("std_msgs/msg/String")(data="right_0"))
    s = node_.poll()
    assert s is not None and s["request"] == "park right_0", s
    assert s["ground_truth"] is False and s["slot_source"] == "given"
    world = load_world("public_parking")
    slot = next(x for x in world.slots if x.name == "right_0")
    outcome = classify(world, profile.footprint, clock.info.true_pose, [], True, slot)
    assert s["manoeuvre_status"] == "done", s
    assert outcome.outcome in ("correct", "slightly_deviated"), outcome
    assert any(c.v_mps < 0 for c in clock.applied)


def test_parse_park_request() -> None:
    world = load_world("public_parking")
    assert parse_park_request("left", world, "right") == ("left", None)
    side, slot = parse_park_request("right_0", world, "left")
    assert side == "right" and slot is not None and slot[0] == pytest.approx(8.1125)
    assert parse_park_request(" 8,4.3,0,2,1 ", world, "left") == ("left",
                                                                 (8.0, 4.3, 0.0, 2.0, 1.0))
    from ackernav.errors import ConfigError

    with pytest.raises(ConfigError, match="slot name of public_parking"):
        parse_park_request("spot_7", world, "right")


@pytest.mark.parametrize(("text", "message"), [
    ("8,4.3,0,0,1", "/park: length and depth must be positive"),
    ("8,4.3,0,2,-1", "/park: length and depth must be positive"),
    ("8,4.3,0,inf,1", "/park: expected five finite numbers"),
    ("8,nan,0,2,1", "/park: expected five finite numbers"),
    ("inf,4.3,0,2,1", "/park: expected five finite numbers"),
    ("8,4.3,0,2", "/park: expected five finite numbers"),
    ("8,4.3,x,2,1", "/park: expected five numbers"),
    ("1,2,0,2,1", "/park: the slot 2.00 x 1.00 m at (1.00, 2.00) overlaps wall"),
])
def test_bad_park_requests_are_refused(text: str, message: str) -> None:
    from ackernav.errors import ConfigError

    with pytest.raises(ConfigError) as info:
        parse_park_request(text, load_world("public_parking"), "right")
    assert message in str(info.value)


class FailingClock(SimClock):
    """A SimClock that, at its ``fail_at``-th sleep, pushes one scan in the wrong frame."""

    fail_at = 100

    def sleep(self, duration_s: float) -> None:
        super().sleep(duration_s)
        if len(self.applied) == self.fail_at:
            self.rclpy.node.push("/scan", m.laser_scan_to_msg(_scan(self.t_ns, "laser")))


def test_after_a_failed_mission_the_next_goal_starts_where_the_robot_is(
        rclpy: fake_rclpy.FakeRclpy, bridge: RosBridge, profile: RobotProfile) -> None:
    node_, clock = _mission_node(rclpy, bridge, profile, FailingClock)
    p = load_world("public_parking").start_pose
    rclpy.node.push("/goal_pose", m.pose_stamped_to_msg(0, [8.0, 4.3, 0.0], "map"))
    s = node_.poll()
    assert s is not None and s["outcome"] == "error" and s["error_type"] == "LaserFrameError"
    status = json.loads(rclpy.node.published("/ackernav/status")[-1].data)
    assert status["outcome"] == "error" and "laser_frame_id:=laser_link" in status["error"]
    assert "the next request starts from" in status["message"]
    assert rclpy.node.logger.lines[-1][0] == "error"
    assert m.twist_from_msg(rclpy.node.published("/cmd_vel")[-1]) == Twist(0.0, 0.0)
    true = clock.info.true_pose
    assert math.hypot(true.x - p.x, true.y - p.y) > 0.5   # it failed midway, not at the start
    assert math.hypot(status["pose_estimate"][0] - true.x,
                      status["pose_estimate"][1] - true.y) < 0.1
    # The robot rolls on while stopping; a good scan clears the frame error (no restart).
    clock.sleep(0.5)
    assert bridge.error is None
    true = clock.info.true_pose
    rclpy.node.push("/goal_pose", m.pose_stamped_to_msg(0, [8.0, 4.3, 0.0], "map"))
    s2 = node_.poll()
    assert s2 is not None and s2.get("reached_estimate"), s2
    start = s2["start"]
    assert math.hypot(start[0] - true.x, start[1] - true.y) < 0.1
    assert abs(start[2] - true.yaw) < 0.05
    assert math.hypot(clock.info.true_pose.x - 8.0, clock.info.true_pose.y - 4.3) < 0.3


def test_a_good_static_transform_clears_a_mount_error(rclpy: fake_rclpy.FakeRclpy,
                                                      bridge: RosBridge) -> None:
    node = rclpy.node
    bad = m.tf_to_msg([m.Transform(0, "base_link", "laser_link", 0.216, 0.0, 0.0, 0.305)])
    good = m.tf_to_msg([m.Transform(1, "base_link", "/laser_link", 0.541, 0.0, 0.0, 0.305)])
    node.push("/tf_static", bad)
    node.push("/scan", m.laser_scan_to_msg(_scan(1)))
    with pytest.raises(LaserFrameError):
        bridge.scans_since(0)
    node.push("/tf_static", good)
    assert bridge.error is None and len(bridge.scans_since(0)) == 1
    # A scan frame with a leading '/' is the same frame, as for goals.
    node.push("/scan", m.laser_scan_to_msg(_scan(2, frame="/laser_link")))
    assert len(bridge.scans_since(0)) == 2


def test_amcl_pose_carries_the_pose_source_covariance(rclpy: fake_rclpy.FakeRclpy,
                                                      bridge: RosBridge) -> None:
    from types import SimpleNamespace

    from ackernav.geometry.se2 import Pose2D
    from ackernav.interop.ros2.mission_node import RosSink
    from ackernav.localization.records import PoseEstimate

    sink = RosSink(bridge)
    cov = np.diag([0.04, 0.09, 0.01])
    est = PoseEstimate(Pose2D(1.0, 2.0, 0.1), cov, 500, True, 7)
    sink.navigation(7, None, SimpleNamespace(name="amcl", last=est), None)
    sink.tf(7, np.array([1.0, 0.0, 0.0]), np.array([0.0, 2.0, 0.1]))
    _stamp, pose, got = m.pose_with_covariance_from_msg(rclpy.node.published("/amcl_pose")[-1])
    np.testing.assert_allclose(pose, [1.0, 2.0, 0.1], atol=1e-12)
    np.testing.assert_allclose(got, cov, atol=1e-12)


def test_lock_step_over_the_node_gives_the_in_process_commands(
        rclpy: fake_rclpy.FakeRclpy, bridge: RosBridge, profile: RobotProfile) -> None:
    """The same goal, seed and noise-free simulator: in-process (SimRobot) and through the
    node's topics (CDR messages both ways, the simulator's clock) give the same commands."""
    from ackernav.geometry.se2 import Pose2D
    from ackernav.missions.goto import drive
    from ackernav.sim.simulator import SimRobot

    node_, _ = _mission_node(rclpy, bridge, profile)
    rclpy.node.push("/goal_pose", m.pose_stamped_to_msg(0, [8.0, 4.3, 0.0], "map"))
    s = node_.poll()
    assert s is not None and s["reached_estimate"], s
    over_ros = [m.twist_from_msg(c) for c in rclpy.node.published("/cmd_vel")]

    world = load_world("public_parking")
    sim = Simulator(world, profile, SimOptions(noise="none"))
    robot = SimRobot(sim)
    robot.reset(0, world.start_pose)
    sent: list[Twist] = []
    p = world.start_pose
    drive(robot, world, Pose2D(8.0, 4.3, 0.0), node_._stack_options(), initial_pose=p,
          seed=0, max_time_s=90.0,
          on_tick=lambda t, obs, pose, cmd: sent.append(node_.robot.command_twist(cmd)))
    # Over ROS the first command is the runner's zero-length start step and the last the
    # stop; in-process on_tick sees the driving ones.
    assert over_ros[0] == Twist(0.0, 0.0) and len(over_ros) >= len(sent) + 1 > 100
    got = np.array([(c.v_mps, c.omega_radps) for c in over_ros[1:len(sent) + 1]])
    want = np.array([(c.v_mps, c.omega_radps) for c in sent])
    # LaserScan carries its angles as float32: the beams land a few 1e-8 rad apart, which
    # moves the commands by about 1e-6 (the in-process scans keep float64 angles).
    np.testing.assert_allclose(got, want, rtol=0.0, atol=1e-5)


def test_the_time_limit_is_in_seconds_of_the_clock_not_ticks() -> None:
    from types import SimpleNamespace

    from ackernav.interop.ros2.mission_node import MissionTimeLimit, _TimedRobot

    class Clock:
        t = 0.0

        def monotonic(self) -> float:
            return self.t

    class Robot:
        profile = None
        steps = 0

        def step(self, command: Any, duration_s: float) -> Any:
            self.steps += 1
            return SimpleNamespace()

        def stop(self) -> None:
            pass

    clock, robot = Clock(), Robot()
    timed = _TimedRobot(robot, clock, 1.0, "goal")  # type: ignore[arg-type]
    timed.step(Twist(0.1, 0.0), 0.05)
    clock.t = 0.9                       # two ticks, but 0.9 s: still allowed
    timed.step(Twist(0.1, 0.0), 0.05)
    clock.t = 1.2                       # three ticks (0.15 s of ticks), 1.2 s of clock
    with pytest.raises(MissionTimeLimit, match="max_time_s = 1 s of wall-clock time"):
        timed.step(Twist(0.1, 0.0), 0.05)
    assert robot.steps == 2
