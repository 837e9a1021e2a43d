"""The truth of one simulated run, logged step by step beside the mission."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray
from shapely.geometry import Point

from ackernav.geometry.footprint import Footprint
from ackernav.geometry.se2 import Pose2D
from ackernav.missions.metrics import min_clearance
from ackernav.robot.interface import Observation, SteerCommand, Twist
from ackernav.robot.profile import RobotProfile
from ackernav.sim.collision import Contact
from ackernav.sim.simulator import SimInfo, SimRobot
from ackernav.sim.trace import Trace, TraceRecorder
from ackernav.world.model import World

__all__ = ["TruthLog", "agent_distance"]


def agent_distance(footprint: Footprint, pose: NDArray[np.float64],
                   agents: NDArray[np.float64] | None) -> float:
    """Smallest distance between the footprint at ``pose`` and the pedestrians (x, y, r)."""
    if agents is None or len(agents) == 0:
        return math.inf
    poly = footprint.polygon_at(pose)
    return float(min(Point(x, y).distance(poly) - r for x, y, r in agents))


class TruthLog:
    """A step observer: records the true pose, speed, steering, contacts and pedestrian
    distances after every step, and ends the run on a contact."""

    def __init__(self, robot: SimRobot, world: World, profile: RobotProfile,
                 first_obs: Observation, stop_on_contact: bool = True) -> None:
        info = robot.last_info
        if info is None:
            raise ValueError("TruthLog: reset the SimRobot first")
        self.robot, self.world, self.profile = robot, world, profile
        m = profile.laser_mount
        self.recorder = TraceRecorder(profile.footprint, np.array([m.x_m, m.y_m, m.yaw_rad]))
        self.stop_on_contact = stop_on_contact
        self.start = info.start_pose
        self.contacts: list[Contact] = []
        self.speeds: list[float] = [info.v_mps]
        self.steers: list[float] = []
        self.agent_distances: list[float] = []
        self._add(first_obs, info)

    @property
    def info(self) -> SimInfo:
        """The newest truth record."""
        info = self.robot.last_info
        assert info is not None
        return info

    @property
    def final_pose(self) -> Pose2D:
        """The true base_link pose at the end (so far)."""
        return self.info.true_pose

    def _add(self, obs: Observation, info: SimInfo) -> None:
        self.recorder.add(obs, info)
        self.agent_distances.append(agent_distance(self.profile.footprint,
                                                   info.true_pose.as_array(), info.agents))

    def observe(self, t_s: float, obs: Observation, cmd: Twist | SteerCommand) -> str | None:
        """Log the step; a contact ends the run."""
        info = self.info
        self._add(obs, info)
        self.speeds.append(info.v_mps)
        self.steers.append(info.steer_rad)
        if info.contacts:
            self.contacts.extend(info.contacts)
            if self.stop_on_contact:
                return f"contact with {info.contacts[0].obstacle}"
        return None

    def trace(self, plan: NDArray[np.float64] | None = None) -> Trace:
        """The run's Trace (true and odometry poses, commands, contacts)."""
        self.recorder.plan = plan
        return self.recorder.trace()

    @property
    def true_poses(self) -> NDArray[np.float64]:
        """(N, 3) true poses, the reset first, then one per step."""
        return self.recorder.trace().true_poses

    def min_clearance_m(self, poses: NDArray[np.float64] | None = None) -> float:
        """Exact smallest distance of the footprint to a static obstacle over every logged
        pose (or over ``poses``)."""
        p = self.true_poses if poses is None else poses
        return min_clearance(self.world, self.profile.footprint, p)

    @property
    def min_agent_distance_m(self) -> float:
        """Smallest footprint-to-pedestrian distance over the run (inf: no pedestrians)."""
        return float(min(self.agent_distances, default=math.inf))

    def longest_stop_s(self, dt_s: float, speed_eps_mps: float = 0.02) -> float:
        """The longest time the robot stood (true |v| below ``speed_eps_mps``) between its
        first motion and its last, i.e. stops on the way, not before the start or at the
        end."""
        v = np.abs(np.asarray(self.speeds[1:], dtype=float))
        moving = np.flatnonzero(v >= speed_eps_mps)
        if moving.size < 2:
            return 0.0
        still = v[moving[0]:moving[-1] + 1] < speed_eps_mps
        best = run = 0
        for s in still:
            run = run + 1 if s else 0
            best = max(best, run)
        return best * dt_s

    def contact_records(self) -> list[dict[str, Any]]:
        """The contacts as JSON-ready records."""
        return [{"obstacle": c.obstacle, "kind": c.kind, "robot_side": c.robot_side,
                 "time_s": c.time_s} for c in self.contacts]
