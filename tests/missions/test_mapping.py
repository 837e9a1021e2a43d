"""The mapping mission on any Robot: the Mapper gets scans and odometry only (every
``scan_every``-th scan, odometry interpolated at its stamp); a route follower on the SLAM
pose or the caller's command drives. Judging maps on the truth: tests/evaluation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ackernav.geometry.se2 import Pose2D, relative
from ackernav.missions.mapping import (
    MappingError,
    MappingMission,
    MappingOptions,
    odometry_at,
)
from ackernav.missions.runner import RunOptions, run_mission
from ackernav.robot import load_profile
from ackernav.robot.interface import Observation, Odometry, SteerCommand, Twist
from ackernav.sim import SimOptions, Simulator
from ackernav.sim.simulator import SimRobot
from ackernav.world import load_world
from ackernav.world.model import Route


def _mission(route: Route | None = None, start: Pose2D | None = None,
             **kw: object) -> MappingMission:
    m = load_profile("hunter2").laser_mount
    return MappingMission((m.x_m, m.y_m, m.yaw_rad), MappingOptions(**kw),  # type: ignore[arg-type]
                          route, load_profile("hunter2").wheelbase_m, start)


def test_odometry_interpolation() -> None:
    a = Odometry(0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    b = Odometry(100, 1.0, 0.0, 0.2, 0.0, 0.0, 0.0)
    mid = odometry_at(50, a, b)
    assert mid[2] == pytest.approx(0.1)
    assert 0.49 < mid[0] < 0.51
    np.testing.assert_allclose(odometry_at(200, a, b), [1.0, 0.0, 0.2], atol=1e-12)


def test_mapping_error_is_an_ackernav_error() -> None:
    from ackernav.errors import AckernavError

    assert issubclass(MappingError, AckernavError)


def test_drive_defaults_hold_drift_without_loops() -> None:
    # the benchmark routes close no loop: a long local map over the laser's full range
    m = MappingOptions().mapper
    assert m.scan_buffer_size >= 80
    assert m.max_laser_range_m >= 30.0
    assert not m.fuse_odometry




def test_keyboard_mission_maps_every_second_scan_while_the_caller_drives() -> None:
    world = load_world("public_parking")
    robot = SimRobot(Simulator(world, load_profile("hunter2"), SimOptions(noise="none")))
    first = robot.reset(0, start=world.start_pose)
    mission = _mission(start=world.start_pose)
    mission.command = Twist(0.4, 0.0)
    seen: list[np.ndarray] = []   # the truth at each observation the mission ticked on
    result = run_mission(robot, mission, RunOptions(max_time_s=2.0), initial_observation=first,
                         on_tick=lambda t, obs, cmd: seen.append(robot.true_pose().as_array()))
    # No route: the mission never ends by itself; the caller's command drove it.
    assert result.timed_out and not mission.done and mission.status == "active"
    assert mission.scan_count > 10
    assert len(mission.stamps) == math.ceil(mission.scan_count / 2)
    assert mission.stamps == sorted(mission.stamps)
    assert len(mission.est) == len(mission.odo) == len(mission.stamps)
    np.testing.assert_allclose(mission.est[0], 0.0, atol=1e-12)   # map frame = first pose
    # The SLAM pose is in the odom frame of the first pose, pose_estimate in the map frame
    # of the start it was given (the true start here: no perturbation, no noise).
    true = seen[-1]
    assert mission.here[0] > 0.5                           # driven straight ahead
    np.testing.assert_allclose(mission.here, relative(world.start_pose.as_array(), true),
                               atol=0.03)
    np.testing.assert_allclose(mission.pose_estimate, true, atol=0.03)
    rep = mission.report()
    assert rep["mission_status"] == "active"
    assert rep["scans_seen"] == mission.scan_count
    assert rep["scans_mapped"] == len(mission.stamps)
    grid = mission.finish()
    assert grid.data.size > 0 and np.any(grid.data >= 65)


def test_route_mission_stops_at_its_distance_cap() -> None:
    world = load_world("public_parking")
    route = next(iter(world.routes.values()))
    robot = SimRobot(Simulator(world, load_profile("hunter2"), SimOptions(noise="none")))
    first = robot.reset(0, start=route.start)
    mission = _mission(route, max_distance_m=1.5)
    assert mission.start_pose == route.start          # the route's nominal start
    cmds: list[object] = []
    result = run_mission(robot, mission, RunOptions(max_time_s=30.0),
                         initial_observation=first,
                         on_tick=lambda t, obs, cmd: cmds.append(cmd))
    assert result.end_reason == "mission done"
    assert mission.done and mission.status == "succeeded"
    assert mission.follower is not None and mission.follower.progress_m >= 1.5
    assert all(isinstance(c, SteerCommand) for c in cmds)
    assert mission.report()["mission_status"] == "succeeded"


def test_a_stuck_route_drive_is_a_mapping_error() -> None:
    # The robot never moves (odometry stands still): no progress along the route.
    world = load_world("public_parking")
    route = next(iter(world.routes.values()))
    mission = _mission(route, stall_timeout_s=1.0)
    odom = Odometry(0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    mission.start(Observation(0, odom))
    with pytest.raises(MappingError, match="no progress along the route for 1 s"):
        for k in range(1, 100):
            mission.tick(0.05 * k, Observation(k * 50_000_000,
                                               Odometry(k * 50_000_000, 0.0, 0.0, 0.0, 0.0,
                                                        0.0, 0.0)))
    assert not mission.done


def test_finishing_without_a_scan_is_a_mapping_error() -> None:
    mission = _mission()
    mission.start(Observation(0, Odometry(0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)))
    with pytest.raises(MappingError, match="no scans were taken"):
        mission.finish()
