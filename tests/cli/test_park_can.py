"""``ackernav park --robot can:... --laser ros2``: the parking mission on a CanRobot over
python-can's virtual bus, with the simulator behind the chassis test double in lock-step
(as the navigate equivalence test), for a known slot. The simulator's ground truth behind
the double judges the park; the double's received frames show nothing beyond the limits."""

from __future__ import annotations

import dataclasses
import json
import uuid
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("can")

from ackernav.cli import main
from ackernav.evaluation.outcome import classify
from ackernav.interop.can.chassis_double import ChassisDoubleOptions
from ackernav.interop.can.sim_plant import (
    LockstepChassis,
    SimulatorLaser,
    SimulatorPlant,
    lockstep_options,
)
from ackernav.robot import RobotProfile, load_profile
from ackernav.sim import SimOptions, Simulator
from ackernav.world import load_world

SCENE = "public_parking"
SLOT = "right_0"


@dataclass
class ParkRun:
    rc: int
    summary: dict[str, Any]
    plant: SimulatorPlant
    rig: LockstepChassis
    out: Path


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Iterator[ParkRun]:
    world = load_world(SCENE)
    profile = load_profile("hunter2")
    sim = Simulator(world, profile, SimOptions(noise="none"))
    sim.reset(0, world.start_pose, perturb_start=False)
    plant = SimulatorPlant(sim)
    channel = f"park-{uuid.uuid4().hex[:8]}"
    rig = LockstepChassis(profile, channel, plant, ChassisDoubleOptions(motion_period_s=0.01))
    # A 2 ms keep-alive: the rig waits for two keep-alive frames per tick (wall clock).
    options = dataclasses.replace(lockstep_options(channel), command_period_s=0.002)

    def open_rig(args: Any, prof: RobotProfile) -> tuple[Any, None]:
        assert args.robot == f"can:virtual:{channel}" and args.laser == "ros2"
        return rig.connect(options, laser=SimulatorLaser(plant)), None

    slot = next(s for s in world.slots if s.name == SLOT)
    out = tmp_path_factory.mktemp("park_can") / "run"
    p = world.start_pose
    argv = ["park", SCENE, "--side", "right", "--robot", f"can:virtual:{channel}",
            "--laser", "ros2", "--start", f"{p.x},{p.y},{p.yaw}",
            "--slot", f"{slot.pose.x},{slot.pose.y},{slot.pose.yaw},{slot.length_m},"
                      f"{slot.depth_m}",
            "--pose-source", "odometry", "--no-record", "--json", "-o", str(out)]
    with rig, pytest.MonkeyPatch.context() as mp:
        mp.setattr("ackernav.cli._robot.open_can_robot", open_rig)
        capture = _Capture()
        with capture:
            rc = main(argv)
        yield ParkRun(rc, json.loads(capture.text.strip().splitlines()[-1]), plant, rig, out)


class _Capture:
    """stdout of one CLI call (module-scoped fixtures cannot use capsys)."""

    def __enter__(self) -> _Capture:
        import contextlib
        import io

        self._buf = io.StringIO()
        self._cm = contextlib.redirect_stdout(self._buf)
        self._cm.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        self._cm.__exit__(None, None, None)
        self.text = self._buf.getvalue()


def test_it_parks_by_its_own_estimate(run: ParkRun) -> None:
    s = run.summary
    assert run.rc == 0 and s["robot"].startswith("can:virtual:")
    assert s["ground_truth"] is False and "outcome" not in s
    assert s["slot_source"] == "given" and s["manoeuvre_status"] == "done"
    assert s["manoeuvre_reason"] == "parked"
    assert s["estimated_within_correct_bounds"] and s["parked_estimate"]
    assert abs(s["estimated_lateral_offset_m"]) <= 0.05
    assert abs(s["estimated_longitudinal_offset_m"]) <= 0.10
    assert abs(s["estimated_heading_error_deg"]) <= 3.0
    assert 1 <= s["gear_changes"] <= 8
    assert json.loads((run.out / "summary.json").read_text())["manoeuvre_status"] == "done"


def test_the_simulator_behind_the_double_says_correct(run: ParkRun) -> None:
    world = load_world(SCENE)
    profile = load_profile("hunter2")
    info = run.plant.last_info
    assert info is not None and not run.plant.contacts
    slot = next(s for s in world.slots if s.name == SLOT)
    outcome = classify(world, profile.footprint, info.true_pose, [], True, slot)
    assert outcome.outcome == "correct", outcome
    # The estimate (odometry from the bus feedback) is within 2 cm of the truth.
    est = run.summary["final_pose_estimate"]
    true = info.true_pose
    assert abs(est[0] - true.x) < 0.02 and abs(est[1] - true.y) < 0.02
    assert abs(est[2] - true.yaw) < 0.01


def test_nothing_beyond_the_limits_was_sent(run: ParkRun) -> None:
    profile = load_profile("hunter2")
    sent = run.rig.double.commands
    assert len(sent) > 1000   # the mission ran over the bus (keep-alive repeats included)
    assert max(abs(c.speed_mps) for c in sent) <= profile.max_speed_mps
    assert max(abs(c.inner_steer_rad) for c in sent) <= profile.max_inner_steer_rad + 1e-12
    # The mission's own limits: the search drive's, the approach's and the moves' speeds.
    from ackernav.missions.park import ParkMissionOptions
    from ackernav.parking.planned import PlannedOptions
    from ackernav.parking.tracker import TrackerOptions

    cap = max(ParkMissionOptions().search_speed_mps, PlannedOptions().approach_speed_mps,
              TrackerOptions().speed_mps)
    assert max(abs(c.speed_mps) for c in sent) <= cap + 1e-9
    assert any(c.speed_mps < 0 for c in sent)   # it reversed into the slot
    applied = run.plant.applied
    assert max(abs(v) for v, _, _ in applied) <= cap + 1e-9


@pytest.mark.parametrize(("extra", "message"), [
    (["--laser", "none", "--start", "4,4.3,0"], "parking needs a laser"),
    (["--laser", "ros2"], "--start x,y,yaw"),
    (["--laser", "ros2", "--start", "4,4.3,0", "--pose-source", "ground_truth"],
     "only in the simulator"),
    (["--laser", "ros2", "--start", "4,4.3,0", "--gif"], "--gif"),
    (["--laser", "ros2", "--start", "4,4.3"], "--start"),
    (["--laser", "hokuyo", "--start", "4,4.3,0"], "--laser 'hokuyo'"),
])
def test_bad_robot_input(extra: list[str], message: str, tmp_path: Path,
                         capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["park", SCENE, "--side", "right", "--robot", "can:virtual:nobody", *extra,
               "-o", str(tmp_path / "run")])
    assert rc == 2
    err = capsys.readouterr().err
    assert err.startswith("ackernav: error:") and message in err
    assert not (tmp_path / "run").exists()


def test_start_moves_the_simulated_start(tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    # The simulator starts the trial at --start too (the robot is told it; no noise: no
    # perturbation of the true start).
    rc = main(["park", SCENE, "--side", "right", "--start", "5,4.3,0", "--noise", "none",
               "--max-time-s", "1", "--no-record", "--json", "-o", str(tmp_path / "run")])
    assert rc == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert s["actual_start"] == pytest.approx([5.0, 4.3, 0.0])
    assert s["sim_time_s"] == pytest.approx(1.0)
    rc = main(["park", SCENE, "--side", "right", "--start", "50,4.3,0", "--no-record",
               "-o", str(tmp_path / "far")])
    assert rc == 2 and "outside the map" in capsys.readouterr().err
