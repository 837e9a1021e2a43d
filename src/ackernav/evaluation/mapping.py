"""Simulated mapping drives, judged on the truth: the mapping mission on a ``SimRobot``
(``run_mapping`` along a route, ``TeleopMapping`` by keyboard), the SLAM estimate paired
with the true poses at each mapped scan (ATE), and the map compared with the scene's
raster (:func:`map_agreement`)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ackernav.evaluation.truth import TruthLog
from ackernav.geometry.se2 import Pose2D, relative, wrap_angle
from ackernav.maps.grid import OccupancyGrid
from ackernav.missions.mapping import MappingError, MappingMission, MappingOptions
from ackernav.missions.runner import Runner, RunOptions
from ackernav.robot.interface import Observation, SteerCommand, Twist
from ackernav.robot.profile import RobotProfile, load_profile
from ackernav.sim import SimOptions, Simulator
from ackernav.sim.simulator import SimRobot
from ackernav.slam.mapper import Mapper
from ackernav.world.model import World

__all__ = ["MappingResult", "TeleopMapping", "map_agreement", "run_mapping"]

FloatArray = NDArray[np.float64]


@dataclass
class MappingResult:
    """What a drive produced: the mapper, its map, the per-scan poses (SLAM estimate and
    odometry in the odom frame of the first pose; truth in the world frame) and timings."""

    world_name: str
    route_name: str
    seed: int
    noise: str
    mapper: Mapper
    grid: OccupancyGrid
    start: Pose2D
    stamps_ns: NDArray[np.int64]
    estimate: FloatArray
    odometry: FloatArray
    truth: FloatArray
    sim_time_s: float
    wall_s: float
    distance_m: float
    reached_goal: bool
    contacts: int
    info: dict[str, float] = field(default_factory=dict)

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall-clock second of the whole loop (sim, follower, SLAM,
        final optimisation and map)."""
        return self.sim_time_s / max(self.wall_s, 1e-9)

    @property
    def truth_in_map(self) -> FloatArray:
        """Ground-truth poses in the map (first-pose odom) frame, aligned by the start pose."""
        return relative(self.start.as_array(), self.truth)

    def ate_m(self, poses: FloatArray | None = None) -> float:
        """RMS position error of ``poses`` (default: the SLAM estimate) against the truth,
        aligned by the known start pose only."""
        est = self.estimate if poses is None else poses
        d = est[:, :2] - self.truth_in_map[:, :2]
        return float(np.sqrt(np.mean(np.sum(d * d, axis=1)))) if len(d) else math.nan


def _truth_at(stamps_ns: NDArray[np.int64], times_ns: NDArray[np.int64],
              poses: FloatArray) -> FloatArray:
    yaw = np.unwrap(poses[:, 2])
    t = stamps_ns.astype(float)
    tt = times_ns.astype(float)
    out = np.column_stack([np.interp(t, tt, poses[:, 0]), np.interp(t, tt, poses[:, 1]),
                           np.interp(t, tt, yaw)])
    out[:, 2] = wrap_angle(out[:, 2])
    return out


class _Drive:
    """A mapping mission on a SimRobot, its loop and the truth beside it."""

    def __init__(self, world: World, seed: int, noise: str, profile: RobotProfile | str,
                 o: MappingOptions, start: Pose2D | None, route_name: str | None) -> None:
        self.world, self.seed, self.noise, self.o = world, seed, noise, o
        self.profile = load_profile(profile) if isinstance(profile, str) else profile
        route = world.route(route_name) if route_name is not None else None
        nominal = start or (route.start if route is not None else world.start_pose)
        self.robot = SimRobot(Simulator(world, self.profile, SimOptions(noise=noise)))
        first = self.robot.reset(seed, start=nominal)
        self.start = nominal
        self.log = TruthLog(self.robot, world, self.profile, first, stop_on_contact=False)
        m = self.profile.laser_mount
        self.mission = MappingMission((m.x_m, m.y_m, m.yaw_rad), o, route,
                                      self.profile.wheelbase_m, nominal)
        # A keyboard session has no time limit of its own (a day of robot time).
        limit = self.mission.time_limit_s
        self.runner = Runner(self.robot, self.mission,
                             RunOptions(dt_s=o.control_dt_s,
                                        max_time_s=86400.0 if limit is None else limit),
                             initial_observation=first, observers=[self.log])
        self.t0 = time.perf_counter()
        self.runner.start()

    def result(self, route_name: str, reached: bool) -> MappingResult:
        """Optimise, build the grid and pair the estimate with the truth."""
        m = self.mission
        try:
            grid = m.finish()
        except MappingError as exc:
            raise MappingError(f"{self.world.name} {route_name}: {exc}") from None
        wall = time.perf_counter() - self.t0
        stamps_arr = np.asarray(m.stamps, dtype=np.int64)
        t = self.log.trace()
        truth = _truth_at(stamps_arr, np.round(t.t_s * 1e9).astype(np.int64), t.true_poses)
        travel = (float(np.hypot(*np.diff(truth[:, :2], axis=0).T).sum())
                  if len(truth) > 1 else 0.0)
        return MappingResult(self.world.name, route_name, self.seed, self.noise, m.mapper,
                             grid, self.start, stamps_arr, m.mapper.poses(),
                             np.asarray(m.odo), truth, self.runner.time_s, wall, travel,
                             reached, len(self.log.contacts),
                             {"scans_seen": float(m.scan_count)})


def run_mapping(world: World, route_name: str, seed: int = 0, noise: str = "default",
                profile: RobotProfile | str = "hunter2", options: MappingOptions | None = None,
                on_step: Callable[[float], None] | None = None) -> MappingResult:
    """Drive ``route_name`` of ``world`` with a pure-pursuit follower on the SLAM pose, map
    with scans and odometry only, optimise, and build the grid; ``on_step(progress_m)`` per
    step."""
    o = options or MappingOptions()
    d = _Drive(world, seed, noise, profile, o, None, route_name)
    f = d.mission.follower
    assert f is not None
    try:
        while d.runner.step():
            if on_step is not None:
                on_step(f.progress_m)
    except MappingError as exc:
        raise MappingError(f"{world.name} {route_name}: {exc}") from None
    finally:
        d.runner.close()
    return d.result(route_name, f.done)


class TeleopMapping:
    """A keyboard mapping session in the simulator: ``step(cmd)`` once per control period
    (``options.control_dt_s``) with the keys' command, ``finish()`` optimises and returns the
    map. The mapper sees scans and odometry only; the truth is kept for evaluation."""

    def __init__(self, world: World, seed: int = 0, noise: str = "default",
                 profile: RobotProfile | str = "hunter2", options: MappingOptions | None = None,
                 start: Pose2D | None = None) -> None:
        self._drive = _Drive(world, seed, noise, profile, options or MappingOptions(), start,
                             None)
        self.steps = 0

    @property
    def profile(self) -> RobotProfile:
        """The robot profile driven."""
        return self._drive.profile

    @property
    def time_s(self) -> float:
        """Simulated time so far."""
        return float(self._drive.runner.time_s)

    @property
    def contacts(self) -> int:
        """Contacts with obstacles so far."""
        return len(self._drive.log.contacts)

    @property
    def scans_mapped(self) -> int:
        """Scans given to the mapper so far."""
        return len(self._drive.mission.stamps)

    @property
    def pose(self) -> FloatArray:
        """The SLAM pose now, in the map (odom frame of the first pose)."""
        return self._drive.mission.here

    def step(self, cmd: Twist | SteerCommand) -> Observation | None:
        """Drive ``cmd`` for one control period through the one loop."""
        self.steps += 1
        self._drive.mission.command = cmd
        self._drive.runner.step()
        return self._drive.runner.obs

    def finish(self) -> MappingResult:
        """Stop, optimise the pose graph and build the map (``route_name`` ``"teleop"``)."""
        self._drive.runner.close()
        return self._drive.result("teleop", True)


def map_agreement(grid: OccupancyGrid, truth: OccupancyGrid, grid_pose_in_truth: Pose2D,
                  occupied_thresh: int = 65, free_thresh: int = 25) -> dict[str, float]:
    """Share of the cells both maps mark as known (occupied >= ``occupied_thresh``, free <=
    ``free_thresh``) on which they agree, sampling ``truth`` at each known cell centre of
    ``grid`` moved by ``grid_pose_in_truth``; also the share of ``grid``'s occupied cells
    that are occupied in ``truth`` (within one cell) and the counts."""
    g = grid.geometry
    rows, cols = np.nonzero((grid.data >= occupied_thresh) | ((grid.data >= 0)
                                                              & (grid.data <= free_thresh)))
    centres = np.column_stack([g.origin_x_m + (cols + 0.5) * g.resolution_m,
                               g.origin_y_m + (rows + 0.5) * g.resolution_m])
    p = grid_pose_in_truth
    c, s = math.cos(p.yaw), math.sin(p.yaw)
    world = np.column_stack([p.x + c * centres[:, 0] - s * centres[:, 1],
                             p.y + s * centres[:, 0] + c * centres[:, 1]])
    tg = truth.geometry
    tr = np.floor((world[:, 1] - tg.origin_y_m) / tg.resolution_m).astype(np.int64)
    tc = np.floor((world[:, 0] - tg.origin_x_m) / tg.resolution_m).astype(np.int64)
    inside = (tr >= 0) & (tr < tg.height) & (tc >= 0) & (tc < tg.width)
    built = grid.data[rows, cols][inside]
    tv = truth.data[tr[inside], tc[inside]]
    t_known = (tv >= occupied_thresh) | ((tv >= 0) & (tv <= free_thresh))
    b_occ = built[t_known] >= occupied_thresh
    t_occ = tv[t_known] >= occupied_thresh
    both = int(t_known.sum())
    agree = float(np.mean(b_occ == t_occ)) if both else math.nan
    # occupied cells of the built map near truth-occupied cells (one-cell tolerance)
    occ_truth = truth.data >= occupied_thresh
    dil = occ_truth.copy()
    dil[1:, :] |= occ_truth[:-1, :]
    dil[:-1, :] |= occ_truth[1:, :]
    dil[:, 1:] |= occ_truth[:, :-1]
    dil[:, :-1] |= occ_truth[:, 1:]
    rr, cc = tr[inside][t_known][b_occ], tc[inside][t_known][b_occ]
    occ_ok = float(np.mean(dil[rr, cc])) if rr.size else math.nan
    return {"map_agreement": agree, "occupied_precision_1cell": occ_ok,
            "known_cells": float(both), "occupied_cells": float(b_occ.sum())}
