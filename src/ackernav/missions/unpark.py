"""The unpark mission on any ``Robot``: leave a parallel slot into the aisle.

The robot starts centred in the slot the request names (its map pose and size), aligned
with the row. The leaving path is the planned manoeuvre's own (:func:`unpark_moves`), from
the slot's size and how far the row's obstacles reach towards the aisle *on the map the robot
was given* (pillars of a corridor stand in front of the slot); it is tracked move by move
with the :class:`SegmentTracker` on laser odometry, re-steering while standing at each cusp.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.errors import ConfigError
from ackernav.geometry.se2 import Pose2D, compose, inverse, relative, transform_points
from ackernav.maps.grid import OccupancyGrid
from ackernav.missions.runner import MissionState
from ackernav.parking.moves import Move, unpark_moves
from ackernav.parking.planned import PlannedOptions
from ackernav.parking.region import ParkingRegion
from ackernav.parking.tracker import SegmentTracker
from ackernav.robot.interface import Observation, SteerCommand, Twist
from ackernav.robot.profile import RobotProfile
from ackernav.slam.laser_odometry import LaserOdometry

__all__ = ["UnparkMission", "UnparkOptions", "front_reach_on_map", "start_pose_in_slot"]


@dataclass(frozen=True)
class UnparkOptions:
    """How the row's reach is read off the map, and when the robot counts as standing."""

    end_box_depth_m: float = opt(0.3, gt=0.0, le=5.0,
                                 doc="look this far beyond each slot end for obstacles")
    end_box_inset_m: float = opt(0.02, ge=0.0, le=1.0)
    end_box_reach_m: float = opt(1.0, gt=0.0, le=10.0,
                                 doc="look this far in front of the slot (aisle side)")
    occupied_threshold: int = opt(65, ge=1, le=100, doc="map cells at least this occupied")
    stopped_speed_mps: float = opt(0.01, gt=0.0, le=0.5)
    planned: PlannedOptions = opt(PlannedOptions())


def start_pose_in_slot(slot: tuple[float, float, float, float, float], side: str,
                       profile: RobotProfile) -> tuple[Pose2D, float]:
    """(base_link pose centred in the slot facing the driving direction, driving yaw).
    Slot frames point along the row on right rows and against it on left rows."""
    x, y, yaw = slot[0], slot[1], slot[2]
    drive = yaw if side == "right" else yaw + math.pi
    c = profile.footprint.center_offset_m
    d = math.atan2(math.sin(drive), math.cos(drive))
    return Pose2D(x - c * math.cos(drive), y - c * math.sin(drive), d), drive


def front_reach_on_map(grid: OccupancyGrid, slot_pose: NDArray[np.float64], length: float,
                       depth: float, o: UnparkOptions) -> float:
    """How far (slot frame y) the map's obstacles at the slot's two ends reach towards the
    aisle: the slot front (``depth / 2``) for separators, more for pillars in front."""
    g = grid.geometry
    rows, cols = np.nonzero(grid.data >= o.occupied_threshold)
    if rows.size == 0:
        return depth / 2
    pts = g.cell_to_world(np.stack([rows, cols], axis=1))
    half = g.resolution_m / 2
    rel = transform_points(inverse(np.asarray(slot_pose, dtype=float)), pts)
    reach = depth / 2
    lo_x, hi_x = -length / 2, length / 2
    ends = ((lo_x - o.end_box_depth_m, lo_x + o.end_box_inset_m),
            (hi_x - o.end_box_inset_m, hi_x + o.end_box_depth_m))
    for x0, x1 in ends:
        m = ((rel[:, 0] + half >= x0) & (rel[:, 0] - half <= x1) & (rel[:, 1] + half >= -depth / 2)
             & (rel[:, 1] - half <= depth / 2 + o.end_box_reach_m))
        if np.any(m):
            reach = max(reach, float(np.max(rel[m, 1])) + half)
    return reach


class UnparkMission(MissionState):
    """Leave the slot ``slot`` (map frame x, y, yaw, length, depth) on ``side``."""

    name = "unpark"

    def __init__(self, profile: RobotProfile, grid: OccupancyGrid,
                 slot: tuple[float, float, float, float, float], side: Literal["left", "right"],
                 options: UnparkOptions | None = None) -> None:
        self.profile, self.side = profile, side
        self.options = o = options or UnparkOptions()
        x, y, yaw, length, depth = slot
        if length <= 0 or depth <= 0:
            raise ConfigError(f"unpark: slot length and depth must be positive, got {length}, "
                              f"{depth}")
        po = o.planned
        fp = profile.footprint
        c = fp.center_offset_m
        self.slot_pose = np.array([x, y, yaw])
        self.start_pose, self.drive_yaw = start_pose_in_slot(slot, side, profile)
        self.front_m = front = front_reach_on_map(grid, self.slot_pose, length, depth, o)
        base = ParkingRegion.for_slot(length, depth, c, po.aisle_m, po.wall_margin_m)
        region = ParkingRegion(base.sx0, base.sx1, base.sy0, front, base.ax0, base.ax1,
                               front + po.aisle_m - po.wall_margin_m, base.margin_m)
        kappa = po.steer_fraction * math.tan(profile.effective_max_central_steer_rad) \
            / profile.wheelbase_m
        moves = (unpark_moves(region, fp, kappa, lane_y=front + po.aisle_m / 2)
                 or unpark_moves(region, fp, kappa))
        if moves is None:
            raise ConfigError(f"unpark: no leaving path out of a {length:.2f} x {depth:.2f} m "
                              f"slot within the aisle ({po.aisle_m} m assumed)")
        self.moves: list[Move] = list(moves)
        m = profile.laser_mount
        self._lo = LaserOdometry(np.array([m.x_m, m.y_m, m.yaw_rad]))
        self._tracker = SegmentTracker(profile, po.tracker)
        self._queue: list[Move] = []
        self._target = np.zeros(3)
        self._pose = np.zeros(3)
        self._settle_until = -1.0
        self._last_dir = 1
        self.gear_changes = 0
        super().__init__()



    @property
    def pose_estimate(self) -> NDArray[np.float64]:
        """The laser-odometry pose moved into the map frame of the start."""
        return compose(compose(self.start_pose.as_array(), inverse(self._target)), self._pose)

    def start(self, obs: Observation) -> None:
        """The robot stands on its start: odometry now is the slot target."""
        self._target = np.asarray(obs.odom.pose, dtype=float).copy()
        self._queue = list(self.moves)
        self._pose = self._localise(obs)

    def _localise(self, obs: Observation) -> NDArray[np.float64]:
        scans = obs.scans[-1:]
        p = self._lo.update(scans[-1], obs.odom.pose) if scans else self._lo.predict(
            obs.odom.pose)
        return np.asarray(p, dtype=float)

    def _to_odom(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        q = np.array(q, dtype=float, copy=True)
        mirror = 1.0 if self.side == "right" else -1.0
        q[..., 1] *= mirror
        q[..., 2] *= mirror
        return compose(self._target, q)

    def tick(self, t_s: float, obs: Observation) -> Twist | SteerCommand:
        """Settle the steering, track the current move, or start the next one."""
        if t_s > 0.0:
            self._pose = self._localise(obs)
        tr = self._tracker
        if t_s < self._settle_until:
            return SteerCommand(0.0, tr.initial_steer())
        if not tr.done:
            return tr.command(self._pose, obs.odom.v_mps)
        if abs(obs.odom.v_mps) > self.options.stopped_speed_mps:
            return SteerCommand(0.0, 0.0)
        if self._queue:
            mv = self._queue.pop(0)
            if mv.direction != self._last_dir:
                self.gear_changes += 1
                self._last_dir = mv.direction
            tr.set_segment(self._to_odom(mv.poses), mv.direction)
            self._settle_until = t_s + self.options.planned.steer_settle_s
            return SteerCommand(0.0, tr.initial_steer())
        self._end("succeeded", "every move driven")
        return SteerCommand(0.0, 0.0)

    def record(self, sink: Any, obs: Observation, cmd: Twist | SteerCommand) -> None:
        """Scans and odometry of the tick."""
        for scan in obs.scans:
            sink.scan(scan.stamp_ns, scan)
        sink.odom(obs.stamp_ns, obs.odom)

    def report(self) -> dict[str, Any]:
        """The mission's own summary."""
        est = self.pose_estimate
        head = math.degrees(math.remainder(float(est[2]) - self.drive_yaw, 2 * math.pi))
        return {"mission_status": self._status, "moves": len(self.moves),
                "moves_left": len(self._queue), "gear_changes": self.gear_changes,
                "pose_source": "laser_odometry", "row_front_map_m": self.front_m,
                "final_pose_estimate": [float(v) for v in est],
                "estimated_heading_error_deg": head,
                "estimated_lateral_from_row_m": float(relative(self.slot_pose, est)[1])}
