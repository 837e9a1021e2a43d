"""A mapping drive in the simulator: a route follower (``run_mapping``) or the keyboard
(``TeleopMapping``) drives the robot, the SLAM Mapper gets the scans and the odometry only
(never the ground truth), and the map comes out in the odom frame of the first pose, as
slam_toolbox's does. Ground truth is kept beside it for evaluation only.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.errors import AckernavError
from ackernav.geometry.se2 import Pose2D, compose, relative, wrap_angle
from ackernav.maps.grid import OccupancyGrid
from ackernav.missions.route_follower import RouteFollower, RouteFollowerOptions
from ackernav.robot.interface import LaserScan, Odometry, SteerCommand, Twist
from ackernav.robot.profile import RobotProfile, load_profile
from ackernav.slam.mapper import Mapper, MapperOptions
from ackernav.world.model import World

__all__ = ["MappingError", "MappingOptions", "MappingResult", "TeleopMapping", "map_agreement",
           "odometry_at", "run_mapping"]

FloatArray = NDArray[np.float64]


class MappingError(AckernavError):
    """A mapping drive cannot run (no such route, robot stuck, nothing scanned)."""


@dataclass(frozen=True)
class MappingOptions:
    """Control period, scan throttling, limits of one drive, follower and mapper settings."""

    control_dt_s: float = opt(0.05, gt=0.0, le=1.0)
    scan_every: int = opt(2, ge=1, le=100, doc="feed every Nth scan (slam_toolbox throttle)")
    max_distance_m: float = opt(0.0, ge=0.0, doc="stop after this much travel (0: whole route)")
    max_time_factor: float = opt(3.0, gt=1.0, le=100.0,
                                 doc="give up after this times the route's nominal time")
    stall_timeout_s: float = opt(20.0, gt=0.0, doc="fail after this long without progress")
    follower: RouteFollowerOptions = opt(RouteFollowerOptions())
    # the simulator's odometry errors are systematic (per-trial speed scale and steering
    # bias): per-scan fusion, which assumes white increments, pulls the estimate along with
    # the bias (route4 ATE 0.24 m fused vs 0.04 m unfused), so drives match scans alone.
    # The routes close no loop, so drift is held down by a long, rigid local map: 80
    # keyframes (about 40 m) and the laser's full 30 m (route1 ATE 0.069 m with 20
    # keyframes at 20 m, 0.063 m at 30 m, 0.020 m with 80 keyframes at 30 m)
    mapper: MapperOptions = opt(MapperOptions(fuse_odometry=False, scan_buffer_size=80,
                                              max_laser_range_m=30.0))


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


def _interp_pose(t: float, t0: float, p0: FloatArray, t1: float, p1: FloatArray) -> FloatArray:
    if t1 <= t0:
        return p1.copy()
    a = min(max((t - t0) / (t1 - t0), 0.0), 1.0)
    d = relative(p0, p1)
    return compose(p0, d * a)


def odometry_at(stamp_ns: int, before: Odometry, after: Odometry) -> FloatArray:
    """The odometry pose at ``stamp_ns`` interpolated between two records (clamped)."""
    p0 = np.array([before.x, before.y, before.yaw])
    p1 = np.array([after.x, after.y, after.yaw])
    return _interp_pose(float(stamp_ns), float(before.stamp_ns), p0, float(after.stamp_ns), p1)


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
    """What both drives share: the simulator, the mapper fed scans with odometry interpolated
    at their stamps (every ``scan_every``-th), and the ground truth kept for evaluation."""

    def __init__(self, world: World, seed: int, noise: str, profile: RobotProfile | str,
                 o: MappingOptions, start: Pose2D | None) -> None:
        from ackernav.sim import SimOptions, Simulator

        self.world, self.seed, self.noise, self.o = world, seed, noise, o
        self.profile = load_profile(profile) if isinstance(profile, str) else profile
        self.sim = Simulator(world, self.profile, SimOptions(noise=noise))
        self.obs, info = self.sim.reset(seed, start=start)
        self.start = self.sim.odom_origin
        m = self.profile.laser_mount
        self.mapper = Mapper(o.mapper, (m.x_m, m.y_m, m.yaw_rad))
        self.stamps: list[int] = []
        self.est: list[FloatArray] = []
        self.odo: list[FloatArray] = []
        self.true_t: list[int] = [0]
        self.true_p: list[FloatArray] = [info.true_pose.as_array()]
        self.scan_count = 0
        self.contacts = 0
        self.last_contact = ""
        self.t0 = time.perf_counter()
        self._feed(tuple(self.obs.scans), self.obs.odom, self.obs.odom)

    def _feed(self, scans: tuple[LaserScan, ...], before: Odometry, after: Odometry) -> None:
        for scan in scans:
            self.scan_count += 1
            if (self.scan_count - 1) % self.o.scan_every:
                continue
            stamp = int(scan.stamp_ns)
            pose = odometry_at(stamp, before, after)
            self.est.append(self.mapper.add_scan(scan, pose))
            self.odo.append(pose)
            self.stamps.append(stamp)

    def here(self) -> FloatArray:
        """The latest SLAM pose moved on by odometry since that scan (odom frame of the
        first pose)."""
        odom_pose = np.array([self.obs.odom.x, self.obs.odom.y, self.obs.odom.yaw])
        if not self.est:
            return odom_pose
        return compose(self.est[-1], relative(self.odo[-1], odom_pose))

    def step(self, cmd: Twist | SteerCommand) -> Any:
        """Send ``cmd`` for one control period, feed the new scans; returns the SimInfo."""
        prev = self.obs.odom
        self.obs, info = self.sim.step(cmd, self.o.control_dt_s)
        self.contacts += len(info.contacts)
        if info.contacts:
            self.last_contact = str(info.contacts[0])
        self.true_t.append(int(round(info.time_s * 1e9)))
        self.true_p.append(info.true_pose.as_array())
        self._feed(tuple(self.obs.scans), prev, self.obs.odom)
        return info

    def result(self, route_name: str, reached: bool) -> MappingResult:
        """Optimise, build the grid and pair the estimate with the truth."""
        if not self.est:
            raise MappingError(f"{self.world.name} {route_name}: no scans were taken")
        self.mapper.optimize()
        grid = self.mapper.build_grid()
        wall = time.perf_counter() - self.t0
        stamps_arr = np.asarray(self.stamps, dtype=np.int64)
        truth = _truth_at(stamps_arr, np.asarray(self.true_t, dtype=np.int64),
                          np.asarray(self.true_p))
        travel = (float(np.hypot(*np.diff(truth[:, :2], axis=0).T).sum())
                  if len(truth) > 1 else 0.0)
        return MappingResult(self.world.name, route_name, self.seed, self.noise, self.mapper,
                             grid, self.start, stamps_arr, self.mapper.poses(),
                             np.asarray(self.odo), truth, self.sim.time_s, wall, travel,
                             reached, self.contacts, {"scans_seen": float(self.scan_count)})


def run_mapping(world: World, route_name: str, seed: int = 0, noise: str = "default",
                profile: RobotProfile | str = "hunter2", options: MappingOptions | None = None,
                on_step: Callable[[float], None] | None = None) -> MappingResult:
    """Drive ``route_name`` of ``world`` with a pure-pursuit follower (on odometry), map with
    scans and odometry only, optimise, and build the grid; ``on_step(progress_m)`` per step."""
    o = options or MappingOptions()
    route = world.route(route_name)
    d = _Drive(world, seed, noise, profile, o, route.start)
    follower = RouteFollower(route, d.profile.wheelbase_m, o.follower)
    goal_len = follower.length_m if o.max_distance_m <= 0 else min(o.max_distance_m,
                                                                  follower.length_m)
    t_limit = o.max_time_factor * goal_len / o.follower.speed_mps + 5.0
    best_progress, progress_t = 0.0, 0.0
    start_arr = d.start.as_array()
    while not follower.done and d.sim.time_s < t_limit:
        # the follower steers on the SLAM pose seen from the known start (wheel odometry
        # alone drifts off the route)
        cmd = follower.command(compose(start_arr, d.here()))
        if o.max_distance_m > 0 and follower.progress_m >= o.max_distance_m:
            break
        info = d.step(cmd)
        if on_step is not None:
            on_step(follower.progress_m)
        if follower.progress_m > best_progress + 0.05:
            best_progress, progress_t = follower.progress_m, d.sim.time_s
        elif d.sim.time_s - progress_t > o.stall_timeout_s:
            why = f" (last contact: {info.contacts[0]})" if info.contacts else ""
            raise MappingError(f"{world.name} {route_name}: no progress along the route for "
                               f"{o.stall_timeout_s:.0f} s at {info.true_pose}{why}")
    return d.result(route_name, follower.done)


class TeleopMapping:
    """A keyboard mapping session in the simulator: ``step(cmd)`` once per control period
    (``options.control_dt_s``) with the keys' command, ``finish()`` optimises and returns the
    map. The mapper sees scans and odometry only; the truth is kept for evaluation."""

    def __init__(self, world: World, seed: int = 0, noise: str = "default",
                 profile: RobotProfile | str = "hunter2", options: MappingOptions | None = None,
                 start: Pose2D | None = None) -> None:
        self._drive = _Drive(world, seed, noise, profile, options or MappingOptions(), start)
        self.steps = 0

    @property
    def profile(self) -> RobotProfile:
        """The robot profile driven."""
        return self._drive.profile

    @property
    def time_s(self) -> float:
        """Simulated time so far."""
        return float(self._drive.sim.time_s)

    @property
    def contacts(self) -> int:
        """Contacts with obstacles so far."""
        return self._drive.contacts

    @property
    def scans_mapped(self) -> int:
        """Scans given to the mapper so far."""
        return len(self._drive.stamps)

    @property
    def pose(self) -> FloatArray:
        """The SLAM pose now, in the map (odom frame of the first pose)."""
        return self._drive.here()

    def step(self, cmd: Twist | SteerCommand) -> Any:
        """Drive ``cmd`` for one control period; returns the simulator's info."""
        self.steps += 1
        return self._drive.step(cmd)

    def finish(self) -> MappingResult:
        """Optimise the pose graph and build the map (``route_name`` is ``"teleop"``)."""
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
