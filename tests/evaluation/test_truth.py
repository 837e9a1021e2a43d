"""The evaluator's truth log: contacts end a run, stops and pedestrian distances come from
the true state, and nothing the robot runs can reach the truth."""

from __future__ import annotations

import ast
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from ackernav.evaluation.truth import TruthLog, agent_distance
from ackernav.geometry.se2 import Pose2D
from ackernav.missions.runner import RunOptions, run_mission
from ackernav.robot import load_profile
from ackernav.robot.interface import Observation, SteerCommand, Twist
from ackernav.sim import SimOptions, Simulator
from ackernav.sim.simulator import SimRobot
from ackernav.world import World, scene_from_mapping

SRC = Path(__file__).resolve().parents[2] / "src" / "ackernav"


def _lane(agent: bool = False) -> World:
    data: dict[str, Any] = {
        "name": "lane", "bounds": [-2, -4, 20, 4],
        "obstacles": [{"type": "box", "name": "end_wall", "center": [10.0, 0.0],
                       "size_m": [0.2, 6.0]}],
        "start": [0.0, 0.0, 0.0]}
    if agent:
        data["agents"] = [{"name": "walker", "path": [[5.0, 3.0], [5.0, -3.0]],
                           "speed_mps": 0.5, "radius_m": 0.3}]
    return scene_from_mapping(data)


class Script:
    """Drives ``v(t)`` straight ahead; done after ``until_s``."""

    name = "script"

    def __init__(self, v: Any, until_s: float) -> None:
        self.v, self.until_s, self.t = v, until_s, 0.0

    @property
    def done(self) -> bool:
        return self.t >= self.until_s

    @property
    def status(self) -> str:
        return "succeeded" if self.done else "active"

    @property
    def pose_estimate(self) -> Any:
        return np.zeros(3)

    def start(self, obs: Observation) -> None:
        pass

    def tick(self, t_s: float, obs: Observation) -> Twist | SteerCommand:
        self.t = t_s
        return SteerCommand(float(self.v(t_s)), 0.0)

    def record(self, sink: Any, obs: Observation, cmd: Any) -> None:
        pass

    def report(self) -> dict[str, Any]:
        return {}


def _run(world: World, v: Any, until_s: float, **opts: Any) -> tuple[TruthLog, Any]:
    prof = load_profile("hunter2")
    robot = SimRobot(Simulator(world, prof, SimOptions(noise="none", **opts)))
    first = robot.reset(0, start=Pose2D(0.0, 0.0, 0.0))
    log = TruthLog(robot, world, prof, first)
    r = run_mission(robot, Script(v, until_s), RunOptions(max_time_s=60.0),
                    initial_observation=first, observers=[log])
    return log, r


def test_a_contact_ends_the_run_and_names_the_obstacle() -> None:
    log, r = _run(_lane(), lambda t: 1.0, 50.0)
    assert r.end_reason == "contact with end_wall"
    assert [c.obstacle for c in log.contacts] == ["end_wall"]
    # The robot stopped at the wall: its front is at the wall's face (x = 9.9).
    front = log.final_pose.x + load_profile("hunter2").footprint.front_m
    assert front == pytest.approx(9.9, abs=0.02)
    assert log.min_clearance_m() == pytest.approx(0.0, abs=1e-3)


def test_longest_stop_is_measured_on_the_true_speed_between_first_and_last_motion() -> None:
    # Stand 3 s, drive, stand 2 s, drive, stand 3 s at the end: the stop is the middle one.
    def v(t: float) -> float:
        return 0.0 if t < 3.0 or 5.0 <= t < 7.0 or t >= 9.0 else 0.5

    log, r = _run(_lane(), v, 12.0)
    assert r.end_reason == "mission done"
    stop = log.longest_stop_s(0.05)
    assert 1.3 < stop < 2.0          # 2 s of command minus the braking and the re-start lag
    assert log.longest_stop_s(0.05, speed_eps_mps=10.0) == 0.0    # never "moving"


def test_pedestrian_distance_is_the_footprint_to_circle_distance() -> None:
    fp = load_profile("hunter2").footprint
    pose = np.array([0.0, 0.0, 0.0])
    far = agent_distance(fp, pose, np.array([[fp.front_m + 1.0, 0.0, 0.3]]))
    assert far == pytest.approx(0.7)
    assert agent_distance(fp, pose, None) == math.inf
    log, _ = _run(_lane(agent=True), lambda t: 0.0, 5.0, agents_yield=False)
    # The walker crosses x = 5 from y = 3 towards y = -3; the robot stands at the origin.
    assert log.min_agent_distance_m == pytest.approx(5.0 - 0.3 - fp.front_m, abs=0.02)


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
        elif isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
    return names


@pytest.mark.parametrize("layer", ["missions", "navigation", "parking", "planning", "control",
                                   "localization", "slam", "maps", "robot", "geometry"])
def test_nothing_the_robot_runs_imports_the_simulator_or_the_evaluator(layer: str) -> None:
    for path in sorted((SRC / layer).rglob("*.py")):
        bad = {m for m in _imports(path) if m.startswith(("ackernav.sim", "ackernav.evaluation",
                                                          "ackernav.experiments"))}
        assert not bad, f"{path.relative_to(SRC)} imports {sorted(bad)}"
        text = path.read_text()
        for word in ("last_info", "true_pose", "SimInfo"):
            assert word not in text, f"{path.relative_to(SRC)} mentions {word}"
