"""The mapping mission on any ``Robot``: the SLAM Mapper gets the scans and the odometry only
(odometry interpolated at each scan's stamp, every ``scan_every``-th scan), while a route
follower on the SLAM pose (or the keyboard) drives. The map comes out in the odom frame of
the first pose, as slam_toolbox's does.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.errors import AckernavError
from ackernav.geometry.se2 import Pose2D, compose, relative
from ackernav.maps.grid import OccupancyGrid
from ackernav.missions.route_follower import RouteFollower, RouteFollowerOptions
from ackernav.missions.runner import MissionState
from ackernav.robot.interface import LaserScan, Observation, Odometry, SteerCommand, Twist
from ackernav.slam.mapper import Mapper, MapperOptions
from ackernav.world.model import Route

__all__ = ["MappingError", "MappingMission", "MappingOptions", "odometry_at"]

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


class MappingMission(MissionState):
    """Map while driving: along ``route`` with the follower on the SLAM pose seen from the
    route's (nominal) start, or with the commands a caller sets (``command``: keyboard)."""

    name = "map"

    def __init__(self, mount: tuple[float, float, float], options: MappingOptions,
                 route: Route | None = None, wheelbase_m: float = 0.0,
                 start: Pose2D | None = None) -> None:
        self.options = o = options
        self.mapper = Mapper(o.mapper, mount)
        self.follower = (RouteFollower(route, wheelbase_m, o.follower) if route is not None
                         else None)
        self.start_pose = start or (route.start if route is not None else Pose2D(0, 0, 0))
        self.command: Twist | SteerCommand = Twist(0.0, 0.0)
        self.stamps: list[int] = []
        self.est: list[FloatArray] = []
        self.odo: list[FloatArray] = []
        self.scan_count = 0
        self._prev: Odometry | None = None
        super().__init__()
        self._best, self._best_t = 0.0, 0.0



    @property
    def time_limit_s(self) -> float | None:
        """How long a route drive may take (``max_time_factor`` x the route's time at the
        follower's speed, plus 5 s); None for a drive by the caller's commands."""
        f, o = self.follower, self.options
        if f is None:
            return None
        length = f.length_m if o.max_distance_m <= 0 else min(o.max_distance_m, f.length_m)
        return o.max_time_factor * length / o.follower.speed_mps + 5.0

    @property
    def here(self) -> FloatArray:
        """The latest SLAM pose moved on by odometry since that scan (odom frame of the first
        pose)."""
        assert self._prev is not None
        odom_pose = self._prev.pose
        if not self.est:
            return odom_pose
        return compose(self.est[-1], relative(self.odo[-1], odom_pose))

    @property
    def pose_estimate(self) -> FloatArray:
        """The SLAM pose in the map frame of the start."""
        return compose(self.start_pose.as_array(), self.here)

    def start(self, obs: Observation) -> None:
        """Map the first scans."""
        self._prev = obs.odom
        self._feed(obs.scans, obs.odom, obs.odom)

    def _feed(self, scans: tuple[LaserScan, ...], before: Odometry, after: Odometry) -> None:
        for scan in scans:
            self.scan_count += 1
            if (self.scan_count - 1) % self.options.scan_every:
                continue
            stamp = int(scan.stamp_ns)
            pose = odometry_at(stamp, before, after)
            self.est.append(self.mapper.add_scan(scan, pose))
            self.odo.append(pose)
            self.stamps.append(stamp)

    def tick(self, t_s: float, obs: Observation) -> Twist | SteerCommand:
        """Map this tick's scans, then the follower's (or the caller's) command."""
        assert self._prev is not None
        if t_s > 0.0:
            self._feed(obs.scans, self._prev, obs.odom)
        self._prev = obs.odom
        f, o = self.follower, self.options
        if f is None:
            return self.command
        if f.done or (o.max_distance_m > 0 and f.progress_m >= o.max_distance_m):
            self._end("succeeded", "route driven")
            return SteerCommand(0.0, 0.0)
        cmd = f.command(self.pose_estimate)
        if f.progress_m > self._best + 0.05:
            self._best, self._best_t = f.progress_m, t_s
        elif t_s - self._best_t > o.stall_timeout_s:
            x, y, yaw = self.pose_estimate
            raise MappingError(f"no progress along the route for {o.stall_timeout_s:.0f} s "
                               f"at (SLAM estimate) {x:.2f}, {y:.2f}, {yaw:.2f}")
        return cmd

    def record(self, sink: Any, obs: Observation, cmd: Twist | SteerCommand) -> None:
        """Scans and odometry of the tick."""
        for scan in obs.scans:
            sink.scan(scan.stamp_ns, scan)
        sink.odom(obs.stamp_ns, obs.odom)

    def report(self) -> dict[str, Any]:
        """Scans seen and mapped, keyframes, loop closures."""
        return {"mission_status": self._status, "scans_seen": self.scan_count,
                "scans_mapped": len(self.stamps), **self.mapper.stats}

    def finish(self) -> OccupancyGrid:
        """Optimise the pose graph and build the map."""
        if not self.est:
            raise MappingError("no scans were taken")
        self.mapper.optimize()
        return self.mapper.build_grid()
