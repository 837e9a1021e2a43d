"""The go-to-goal mission (``NavigateMission``) and ``drive`` on any Robot, here a SimRobot:
the mission sees observations only, its summary is its own estimate (no ground truth)."""

from __future__ import annotations

import uuid
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from ackernav.errors import ConfigError
from ackernav.geometry.se2 import Pose2D, compose
from ackernav.interop.can.protocol import MotionCommand
from ackernav.interop.can.sim_plant import LockstepChassis, SimulatorPlant
from ackernav.maps.mapfile import save_map
from ackernav.maps.raster import rasterize_world
from ackernav.missions.common import load_static_map, record_tick
from ackernav.missions.goto import NavigateMission, build_navigate_mission, drive, run_navigate
from ackernav.missions.runner import NoScansError
from ackernav.missions.stack import StackOptions, build_navigation
from ackernav.navigation.navigator import NavigatorOptions
from ackernav.robot import load_profile
from ackernav.robot.interface import Twist
from ackernav.sim import SimOptions, Simulator
from ackernav.sim.simulator import SimRobot
from ackernav.world import load_world

OPTS = StackOptions(pose_source="odometry", noise="none")


def _robot(world: Any, noise: str = "none", seed: int = 0,
           perturb_start: bool = False) -> SimRobot:
    robot = SimRobot(Simulator(world, load_profile("hunter2"), SimOptions(noise=noise)))
    robot.reset(seed, start=world.start_pose, perturb_start=perturb_start)
    return robot


def test_drive_reaches_the_goal_on_the_simulator() -> None:
    world = load_world("public_parking")
    robot = _robot(world)
    ticks: list[float] = []
    s = drive(robot, world, Pose2D(8.0, 4.3, 0.0), OPTS, initial_pose=world.start_pose,
              max_time_s=40.0, on_tick=lambda t, obs, pose, cmd: ticks.append(t))
    # The robot's own verdict, never an evaluator's outcome.
    assert s["ground_truth"] is False
    assert "outcome" not in s and "reached" not in s
    assert s["outcome_estimate"] == "reached_clean" and s["reached_estimate"]
    assert s["mission_status"] == "succeeded" and s["failure_reason"] == ""
    assert s["final_error_estimate_m"] <= NavigatorOptions().xy_goal_tolerance
    true = robot.true_pose()
    assert abs(true.x - 8.0) <= 0.3 and abs(true.y - 4.3) <= 0.3
    assert 3.5 <= s["odometry_distance_m"] <= 4.5
    assert ticks[:3] == [0.0, 0.05, 0.1] and s["ticks"] == len(ticks)
    assert s["time_s"] == pytest.approx(0.05 * s["ticks"])


def test_a_timed_out_drive_reports_failed_with_the_timeout() -> None:
    world = load_world("public_parking")
    s = drive(_robot(world), world, Pose2D(8.0, 4.3, 0.0), OPTS,
              initial_pose=world.start_pose, max_time_s=1.0)
    assert s["outcome_estimate"] == "failed" and not s["reached_estimate"]
    assert s["mission_status"] == "active"
    assert s["failure_reason"].startswith("timeout after")
    assert s["ticks"] == 20


def test_navigate_mission_sees_observations_only() -> None:
    # The mission's pose is its pose source's (odometry from the NOMINAL start): on a
    # perturbed true start it is off by the perturbation, which only the truth knows.
    world = load_world("public_parking")
    robot = _robot(world, noise="default", seed=2, perturb_start=True)
    poses: list[np.ndarray] = []
    mission, result = run_navigate(
        robot, world, Pose2D(8.0, 4.3, 0.0), OPTS, initial_pose=world.start_pose,
        max_time_s=0.5, on_tick=lambda t, o, p, c: poses.append(p.copy()))
    assert isinstance(mission, NavigateMission)
    assert mission.name == "navigate" and not mission.done and mission.status == "active"
    assert result.timed_out and result.ticks == 10
    assert len(mission.estimates) == len(poses) == 10
    assert np.allclose(poses[0], world.start_pose.as_array(), atol=0.02)
    true = robot.last_info
    assert true is not None and true.start_pose != world.start_pose
    assert np.array_equal(mission.pose_estimate, mission.estimates[-1][1])
    rep = mission.report()
    assert rep["mission_status"] == "active" and rep["pose_source"] == "odometry"
    assert rep["final_pose_estimate"] == pytest.approx(list(mission.pose_estimate))
    assert mission.paths and mission.planned_length_m > 3.0


def test_drive_on_a_map_file_gives_the_same_commands(tmp_path: Path) -> None:
    world = load_world("public_parking")
    save_map(rasterize_world(world, 0.05), tmp_path / "map.yaml")
    grid = load_static_map(tmp_path / "map.yaml")
    assert grid.geometry.resolution_m == pytest.approx(0.05)
    runs = []
    for where in (world, tmp_path / "map.yaml"):
        cmds: list[Any] = []
        drive(_robot(world), where, Pose2D(8.0, 4.3, 0.0), OPTS,
              initial_pose=world.start_pose, max_time_s=1.0,
              on_tick=lambda t, o, p, c, cmds=cmds: cmds.append((c.v_mps, c.omega_radps)))
        runs.append(np.array(cmds, dtype=float))
    assert runs[0].shape == (20, 2)
    assert np.allclose(runs[0], runs[1], atol=1e-6)


class _TfSink:
    """A RunSink stand-in keeping the /tf transforms; every other topic is dropped."""

    def __init__(self) -> None:
        self.tf_calls: list[tuple[int, np.ndarray]] = []

    def tf(self, stamp_ns: int, map_to_odom: np.ndarray, odom_pose: np.ndarray) -> None:
        self.tf_calls.append((stamp_ns, np.array(map_to_odom, dtype=float)))

    def __getattr__(self, name: str) -> Any:
        return lambda *args, **kw: None


def test_drive_on_amcl_drives_on_the_navigation_pose() -> None:
    # The mission drives on AMCL refined against the map and smoothed: exactly what
    # NavParts.navigation_pose gives on the same observations (the one pipeline, replayed),
    # and closer to the truth than AMCL's own estimate.
    world = load_world("public_parking")
    profile = load_profile("hunter2")
    opts = StackOptions(pose_source="amcl")
    robot = SimRobot(Simulator(world, profile, SimOptions(noise="default")))
    obs0 = robot.reset(1, start=world.start_pose, perturb_start=True)
    ticks: list[tuple[Any, np.ndarray, np.ndarray]] = []
    sink = _TfSink()
    s = drive(robot, world, Pose2D(9.0, 4.3, 0.0), opts, initial_pose=world.start_pose,
              seed=1, initial_observation=obs0, sink=sink, max_time_s=30.0,
              on_tick=lambda t, o, p, c: ticks.append((o, p.copy(),
                                                       robot.true_pose().as_array())))
    assert s["reached_estimate"] and s["pose_refinement"] == {"scan_match": True,
                                                              "smoothed_map_to_odom": True}
    assert len(ticks) > 100
    parts = build_navigation(rasterize_world(world, 0.05), profile, opts, 1, world.start_pose)
    parts.pose_source.reset_at(world.start_pose, obs0)
    nav, raw = [], []
    for o, _, _ in ticks:   # the pipeline on the robot's observations
        pose, est = parts.navigation_pose(o, 0.05)
        nav.append(pose)
        raw.append(est)
    assert np.array_equal(np.array(nav), np.array([p for _, p, _ in ticks]))
    truth = np.array([tr for _, _, tr in ticks])
    nav_rms = float(np.sqrt(np.mean(np.sum((np.array(nav)[:, :2] - truth[:, :2]) ** 2, 1))))
    amcl_rms = float(np.sqrt(np.mean(np.sum((np.array(raw)[:, :2] - truth[:, :2]) ** 2, 1))))
    assert nav_rms < 0.03 and nav_rms < amcl_rms
    # /tf carries the map -> odom the navigator drove on: with odometry it gives its pose.
    assert len(sink.tf_calls) >= len(ticks)
    for (o, p, _), (_, m2o) in zip(ticks, sink.tf_calls, strict=False):
        assert np.allclose(compose(m2o, o.odom.pose), p, atol=1e-9)
    assert not np.allclose(sink.tf_calls[-1][1], parts.pose_source.map_to_odom, atol=1e-3)


def test_tf_is_the_map_to_odom_the_navigator_drove_on() -> None:
    # drive records nav_pose's transform; the parking mission (nav_pose None, as
    # build_park_mission) drives on the pose source's pose and records the source's transform.
    world = load_world("public_parking")
    profile = load_profile("hunter2")
    robot = _robot(world)
    opts = StackOptions(pose_source="amcl", noise="none")
    parts = build_navigation(rasterize_world(world, 0.05), profile, opts, 0, world.start_pose)
    obs = robot.step(Twist(0.0, 0.0), 0.0)
    parts.pose_source.reset_at(world.start_pose, obs)
    assert parts.nav_pose is not None
    for _ in range(10):
        obs = robot.step(Twist(0.4, 0.0), 0.05)
        raw = parts.pose_source.update(obs)
        pose = parts.nav_pose.update(raw, parts.pose_source.map_to_odom, obs, 0.05)
    for nav_pose, want in ((parts.nav_pose, parts.nav_pose.map_to_odom),
                           (None, parts.pose_source.map_to_odom)):
        sink = _TfSink()
        record_tick(sink, obs, pose, Twist(0.4, 0.0), replace(parts, nav_pose=nav_pose),
                    profile)
        assert np.array_equal(sink.tf_calls[0][1], want)
    assert np.allclose(compose(parts.nav_pose.map_to_odom, obs.odom.pose), pose, atol=1e-9)


@pytest.mark.parametrize(("kw", "message"), [
    ({"goal": Pose2D(80.0, 4.3, 0.0)}, "goal .* is outside the map"),
    ({"initial_pose": Pose2D(-50.0, 4.3, 0.0)}, "initial pose .* is outside the map"),
    ({"options": StackOptions(pose_source="ground_truth")}, "only in the simulator"),
    ({"max_time_s": 0.0}, "max_time_s"),
])
def test_bad_input(kw: dict[str, Any], message: str) -> None:
    world = load_world("public_parking")
    args: dict[str, Any] = {"goal": Pose2D(8.0, 4.3, 0.0), "options": OPTS, "max_time_s": 5.0,
                            "initial_pose": world.start_pose}
    args.update(kw)
    with pytest.raises(ConfigError, match=message):
        drive(_robot(world), world, args["goal"], args["options"],
              initial_pose=args["initial_pose"], max_time_s=args["max_time_s"])
    with pytest.raises(ConfigError, match="Nav2 map file"):
        load_static_map("map.pgm")


def test_a_waypoint_outside_the_map_is_refused() -> None:
    world = load_world("public_parking")
    with pytest.raises(ConfigError, match=r"waypoint 1 .* is outside the map"):
        build_navigate_mission(rasterize_world(world, 0.05), _robot(world), OPTS,
                               Pose2D(8.0, 4.3, 0.0), world.start_pose,
                               waypoints=[Pose2D(0.0, 99.0, 0.0)])


def test_no_laser_over_can_is_a_clear_error_and_the_robot_stops() -> None:
    world = load_world("public_parking")
    profile = load_profile("hunter2")
    sim = Simulator(world, profile, SimOptions(noise="none"))
    sim.reset(0, world.start_pose)
    with LockstepChassis(profile, f"nolaser-{uuid.uuid4().hex[:8]}",
                         SimulatorPlant(sim)) as rig:
        robot = rig.connect(laser=None)
        try:
            with pytest.raises(NoScansError, match="--laser ros2"):
                drive(robot, world, Pose2D(8.0, 4.3, 0.0), OPTS,
                      initial_pose=world.start_pose, max_time_s=10.0, scan_timeout_s=0.5)
            rig.advance(1.0)   # it brakes at its deceleration limit
            assert rig.double.commands[-1] == MotionCommand(0.0, 0.0)
            assert rig.double.brake_locked
            assert rig.double.speed_mps == 0.0
        finally:
            robot.close()
