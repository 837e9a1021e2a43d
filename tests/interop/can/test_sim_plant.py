"""A mission on the simulator and the same mission over python-can's virtual bus (CanRobot ->
driver -> bus -> chassis double -> the simulator as its plant) give the same commands.

The rig is in lock-step: the double is ticked on a virtual clock by CanRobot.step, so the
comparison is deterministic; only the number of repeated 50 Hz keep-alive frames varies."""

from __future__ import annotations

import dataclasses
import uuid
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pytest

from ackernav.geometry.se2 import Pose2D
from ackernav.interop.can.chassis_double import ChassisDoubleOptions
from ackernav.interop.can.driver import motion_command_for
from ackernav.interop.can.protocol import MotionCommand
from ackernav.interop.can.sim_plant import (
    CanQuantisedRobot,
    LockstepChassis,
    SimulatorLaser,
    SimulatorPlant,
)
from ackernav.missions.goto import drive
from ackernav.missions.stack import StackOptions
from ackernav.robot import RobotProfile, load_profile
from ackernav.robot.interface import Robot, SteerCommand, Twist
from ackernav.sim import SimOptions, Simulator
from ackernav.sim.simulator import SimRobot
from ackernav.world import load_world

GOAL = Pose2D(10.0, 5.0, 0.0)   # an S-bend to the left from public_parking's start
MISSION_S = 2.0
OPTIONS = StackOptions(pose_source="odometry", noise="none")   # no start perturbation
# One plan, no 1 Hz replanning: Hybrid A* is a discrete search, so a start pose 0.3 mm away
# may give another path, and the unquantised simulator drifts that much from the bus.
ONE_PLAN = dataclasses.replace(OPTIONS, navigator=dataclasses.replace(
    OPTIONS.navigator, planner_frequency=0.0))


@dataclass
class Run:
    commands: list[Twist | SteerCommand] = field(default_factory=list)
    poses: list[np.ndarray] = field(default_factory=list)
    summary: dict[str, Any] = field(default_factory=dict)
    plant: SimulatorPlant | None = None
    rig: LockstepChassis | None = None

    def tick(self, t: float, obs: Any, pose: np.ndarray, cmd: Twist | SteerCommand) -> None:
        self.commands.append(cmd)
        self.poses.append(pose.copy())

    def frames(self, profile: RobotProfile) -> list[MotionCommand]:
        return [motion_command_for(c, profile) for c in self.commands]


def _sim(world: Any, profile: RobotProfile) -> Simulator:
    sim = Simulator(world, profile, SimOptions(noise="none"))
    sim.reset(0, world.start_pose)
    return sim


def _mission(robot: Robot, world: Any, run: Run, options: StackOptions = OPTIONS) -> Run:
    run.summary = drive(robot, world, GOAL, options, initial_pose=world.start_pose,
                        max_time_s=MISSION_S, on_tick=run.tick)
    return run


def _over_can(world: Any, profile: RobotProfile, period_s: float,
              options: StackOptions = OPTIONS) -> Run:
    plant = SimulatorPlant(_sim(world, profile))
    run = Run(plant=plant)
    rig = LockstepChassis(profile, f"eq-{uuid.uuid4().hex[:8]}", plant,
                          ChassisDoubleOptions(motion_period_s=period_s))
    run.rig = rig
    with rig:
        robot = rig.connect(laser=SimulatorLaser(plant))
        try:
            _mission(robot, world, run, options)
        finally:
            robot.close()
    return run


@pytest.fixture(scope="module")
def runs() -> dict[str, Run]:
    world = load_world("public_parking")
    profile = load_profile("hunter2")
    # The double at the simulator's physics rate (10 ms; the sheet's 0x221 is 20 ms): the
    # driver's odometry then integrates the very samples the simulator's odometry does.
    return {
        "sim_quantised": _mission(CanQuantisedRobot(SimRobot(_sim(world, profile))), world,
                                  Run()),
        "can": _over_can(world, profile, 0.01),
        "sim_one_plan": _mission(SimRobot(_sim(world, profile)), world, Run(), ONE_PLAN),
        "can_one_plan": _over_can(world, profile, 0.01, ONE_PLAN),
    }


@pytest.fixture(scope="module")
def profile() -> RobotProfile:
    return load_profile("hunter2")


def test_the_mission_turns(runs: dict[str, Run], profile: RobotProfile) -> None:
    frames = runs["sim_quantised"].frames(profile)
    assert len(frames) == round(MISSION_S * 20)
    assert runs["can"].summary["replans"] == 2   # t = 0 and the 1 Hz replan at t = 1 s
    assert max(abs(f.inner_steer_rad) for f in frames) > 0.3   # a real bend, not a line
    assert max(f.speed_mps for f in frames) == pytest.approx(0.5)


def test_over_can_equals_the_quantised_simulation_exactly(runs: dict[str, Run],
                                                          profile: RobotProfile) -> None:
    """Same commands on every tick; the bus adds nothing beyond the CAN quantisation."""
    q, c = runs["sim_quantised"], runs["can"]
    assert c.frames(profile) == q.frames(profile)
    assert np.abs(np.array(c.poses) - np.array(q.poses)).max() < 1e-9


def test_over_can_matches_the_plain_simulation_within_one_quantum(
        runs: dict[str, Run], profile: RobotProfile) -> None:
    """Against the unquantised simulator the commands differ by at most 1 mm/s and 1 mrad
    (it moves at 0.2979 m/s where the bus carries 0.297, so odometry drifts by 0.3 mm)."""
    a, c = runs["sim_one_plan"].frames(profile), runs["can_one_plan"].frames(profile)
    assert len(a) == len(c)
    dv = max(abs(x.speed_mps - y.speed_mps) for x, y in zip(a, c, strict=True))
    ds = max(abs(x.inner_steer_rad - y.inner_steer_rad) for x, y in zip(a, c, strict=True))
    assert dv <= 0.001 + 1e-9
    assert ds <= 0.001 + 1e-9


def test_the_chassis_applied_each_command_for_its_tick(runs: dict[str, Run],
                                                       profile: RobotProfile) -> None:
    """Every plant step got the frame of its mission tick (5 ticks of 10 ms per 50 ms)."""
    run = runs["can"]
    assert run.plant is not None and run.rig is not None
    frames = run.frames(profile)
    applied = run.plant.applied
    # The mission's ticks, then the braking ticks (zero commands until the robot stands).
    extra, rest = divmod(len(applied) - 5 * len(frames), 5)
    assert rest == 0 and 0 <= extra <= 60
    assert all(v == 0.0 for v, _, _ in applied[5 * len(frames):])
    for i, frame in enumerate(frames):
        for speed, inner, dt in applied[5 * i:5 * i + 5]:
            assert (speed, inner) == (frame.speed_mps, frame.inner_steer_rad)
            assert dt == pytest.approx(0.01)
    # The keep-alive repeats each command a varying number of times (wall-clock 50 Hz);
    # its distinct values, in order, are the mission's commands.
    sent = [f for f in run.rig.double.commands]
    distinct = [f for i, f in enumerate(sent) if i == 0 or f != sent[i - 1]]
    expected = [f for i, f in enumerate(frames) if i == 0 or f != frames[i - 1]]
    assert [f for f in distinct if f != MotionCommand(0.0, 0.0)] == [
        f for f in expected if f != MotionCommand(0.0, 0.0)]


def test_the_plant_feeds_the_simulators_scans() -> None:
    world = load_world("public_parking")
    profile = load_profile("hunter2")
    plant = SimulatorPlant(_sim(world, profile))
    laser = SimulatorLaser(plant)
    speed, inner = plant.step(0.3, 0.1, 0.05)
    assert 0.0 < speed <= 0.05 and 0.0 < inner <= 0.1
    scans = laser.scans_since(0)
    assert [s.stamp_ns for s in scans] == [25_000_000, 50_000_000]
    assert laser.scans_since(scans[-1].stamp_ns) == ()


def test_a_long_computation_between_ticks_is_not_a_silent_bus() -> None:
    """Virtual time stands still while the mission computes: the rig's watchdog runs on it,
    so a wall-clock pause three times the feedback timeout does not stop the robot."""
    import time

    from ackernav.interop.can.sim_plant import lockstep_options

    world = load_world("public_parking")
    profile = load_profile("hunter2")
    plant = SimulatorPlant(_sim(world, profile))
    channel = f"stall-{uuid.uuid4().hex[:8]}"
    options = dataclasses.replace(lockstep_options(channel), feedback_timeout_s=0.1)
    with LockstepChassis(profile, channel, plant) as rig:
        robot = rig.connect(options, laser=SimulatorLaser(plant))
        try:
            robot.step(SteerCommand(0.3, 0.0), 0.1)
            time.sleep(0.3)  # a replan on a loaded machine
            obs = robot.step(SteerCommand(0.3, 0.0), 0.1)
        finally:
            robot.close()
    assert obs.odom.v_mps > 0.0
