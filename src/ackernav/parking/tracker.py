"""Precise low-speed tracking of one single-direction path segment (forward or reverse).

The reference point is ``base_link`` (rear axle) in both directions. Steering is the
segment's own curvature (feed-forward, previewed by the steering lag) plus a heading and a
lateral correction whose signs flip in reverse, which makes the error dynamics stable both
ways. Speed follows a profile that stops on the segment's end point: the segment is done
when the remaining along-track distance is below ``stop_tolerance_m``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.geometry.se2 import wrap_angle
from ackernav.robot.interface import SteerCommand
from ackernav.robot.profile import RobotProfile

__all__ = ["SegmentTracker", "TrackerOptions", "steer_curvature"]


@dataclass(frozen=True)
class TrackerOptions:
    """Speeds and gains of the parking tracker."""

    speed_mps: float = opt(0.7, gt=0.0, le=1.5)
    min_speed_mps: float = opt(0.04, gt=0.0, le=0.5)
    decel_mps2: float = opt(0.7, gt=0.0, le=5.0)
    k_heading: float = opt(2.5, ge=0.0, le=50.0)
    k_lateral: float = opt(3.0, ge=0.0, le=100.0)
    preview_s: float = opt(0.25, ge=0.0, le=2.0)
    stop_tolerance_m: float = opt(0.004, gt=0.0, le=0.2)
    steer_ready_rad: float = opt(0.05, gt=0.0, le=1.0)
    # ``steer_rate_cap``: where the path's steering changes, the speed is capped so that
    # the steering motor (the profile's rate limit, this share of it) keeps up over what
    # lies ahead. Off by default: the parking moves' steering steps are tracked within the
    # correct bounds without it (public_parking 2.125 m slots), and it costs ~4 s a park.
    steer_rate_share: float = opt(1.0, gt=0.0, le=1.0)
    steer_rate_cap: bool = False


def steer_curvature(poses: NDArray[np.float64], direction: int) -> NDArray[np.float64]:
    """d(yaw)/d(signed travel) per pose: tan(steer) / L along a segment driven in
    ``direction`` (+1 forward, -1 reverse)."""
    p = np.asarray(poses, dtype=float)
    k = np.zeros(len(p))
    if len(p) < 2:
        return k
    ds = np.hypot(*np.diff(p[:, :2], axis=0).T)
    dyaw = wrap_angle(np.diff(p[:, 2]))
    seg = np.where(ds > 1e-9, dyaw / np.maximum(ds, 1e-9), 0.0) * direction
    k[:-1] = seg
    k[-1] = seg[-1]
    return k


class SegmentTracker:
    """Follows one segment of poses driven in one direction, stopping at its end."""

    def __init__(self, profile: RobotProfile, options: TrackerOptions | None = None) -> None:
        self.profile = profile
        self.options = options or TrackerOptions()
        self._poses = np.zeros((0, 3))
        self._kappa = np.zeros(0)
        self._s = np.zeros(0)
        self._dsteer = np.zeros(0)
        self.direction = 1
        self._index = 0
        self._speed = self.options.speed_mps
        self.done = True

    def set_segment(self, poses: NDArray[np.float64], direction: int,
                    speed_mps: float | None = None) -> None:
        """Start following ``poses`` (N, 3) driven in ``direction``, at most ``speed_mps``
        (default: the options' speed)."""
        self._speed = self.options.speed_mps if speed_mps is None else speed_mps
        self._poses = np.asarray(poses, dtype=float)
        self.direction = 1 if direction >= 0 else -1
        self._kappa = steer_curvature(self._poses, self.direction)
        seg = np.hypot(*np.diff(self._poses[:, :2], axis=0).T)
        self._s = np.concatenate([[0.0], np.cumsum(seg)])
        # The steering angle's rate of change per metre along the path.
        steer = np.arctan(self.profile.wheelbase_m * self._kappa)
        self._dsteer = np.zeros(len(steer))
        if len(steer) > 2:
            ds = np.maximum(np.diff(self._s), 1e-3)   # repeated poses: no infinite rate
            self._dsteer[:-1] = np.abs(np.diff(steer)) / ds
            self._dsteer[-1] = self._dsteer[-2]
        self._index = 0
        self.done = len(self._poses) < 2

    def stop(self) -> None:
        """Give the segment up where the robot stands (it counts as done)."""
        self.done = True

    @property
    def length_m(self) -> float:
        """Length of the current segment."""
        return float(self._s[-1]) if self._s.size else 0.0

    def initial_steer(self) -> float:
        """The steering angle the segment starts with (to re-steer while standing)."""
        if self._kappa.size == 0:
            return 0.0
        return self._clamp_steer(math.atan(self.profile.wheelbase_m * float(self._kappa[0])))

    def _clamp_steer(self, delta: float) -> float:
        m = self.profile.effective_max_central_steer_rad
        return max(-m, min(m, delta))

    def _nearest(self, pose: NDArray[np.float64]) -> tuple[int, float, float, float]:
        """(index, along-track s, lateral error, heading error) about the nearest point."""
        p = self._poses
        lo = max(self._index - 5, 0)
        hi = min(self._index + 80, len(p))
        d = np.hypot(p[lo:hi, 0] - pose[0], p[lo:hi, 1] - pose[1])
        i = lo + int(np.argmin(d))
        self._index = max(self._index, i)
        c, s = math.cos(p[i, 2]), math.sin(p[i, 2])
        dx, dy = pose[0] - p[i, 0], pose[1] - p[i, 1]
        along = c * dx + s * dy
        lateral = -s * dx + c * dy
        heading = float(wrap_angle(pose[2] - p[i, 2]))
        return i, float(self._s[i]) + along * self.direction, lateral, heading

    def driven_back(self, pose: NDArray[np.float64], back_m: float
                    ) -> NDArray[np.float64] | None:
        """The segment's poses from the one nearest ``pose`` back ``back_m`` along what was
        driven, in the order to drive them back (None if less than two poses)."""
        if self._poses.shape[0] < 2:
            return None
        i, _, _, _ = self._nearest(np.asarray(pose, dtype=float))
        j = int(np.searchsorted(self._s, float(self._s[i]) - back_m))
        seg = self._poses[j:i + 1][::-1]
        return seg.copy() if len(seg) >= 2 else None

    def remaining_m(self, pose: NDArray[np.float64]) -> float:
        """Along-track distance left to the segment's end."""
        if self.done:
            return 0.0
        _, s, _, _ = self._nearest(np.asarray(pose, dtype=float))
        return self.length_m - s

    def command(self, pose: NDArray[np.float64], speed_mps: float) -> SteerCommand:
        """The next (speed, steering) command at base_link ``pose``."""
        o = self.options
        if self.done:
            return SteerCommand(0.0, 0.0)
        pose = np.asarray(pose, dtype=float)
        i, s, lat, head = self._nearest(pose)
        remaining = self.length_m - s
        if remaining <= o.stop_tolerance_m:
            self.done = True
            return SteerCommand(0.0, self._last_steer(i))
        v = min(self._speed, math.sqrt(2.0 * o.decel_mps2 * max(remaining, 0.0)))
        # Steering changes ahead (within a braking distance and the preview): slow enough
        # for the steering motor to follow them.
        # Each point ahead allows share * rate limit / (steer change per metre) there; brake
        # for it at ``decel_mps2`` from here (less the steering lag's preview).
        reach = s + self._speed ** 2 / (2.0 * o.decel_mps2) + self._speed * o.preview_s
        j = max(int(np.searchsorted(self._s, reach)), i + 1)
        rate = self._dsteer[i:j]
        steep = rate > 1e-9
        if o.steer_rate_cap and np.any(steep):
            allowed = (o.steer_rate_share * self.profile.actuators.max_steer_rate_radps
                       / rate[steep])
            ahead_m = np.maximum(self._s[i:j][steep] - s - self._speed * o.preview_s, 0.0)
            v = min(v, float(np.min(np.sqrt(allowed ** 2 + 2.0 * o.decel_mps2 * ahead_m))))
        v = max(v, o.min_speed_mps)
        # Preview the curvature by the steering lag.
        ahead = s + max(abs(speed_mps), o.min_speed_mps) * o.preview_s
        k_ff = float(np.interp(ahead, self._s, self._kappa))
        sgn = self.direction
        heading_ref = -sgn * math.atan(o.k_lateral * lat)
        u = -sgn * o.k_heading * float(wrap_angle(head - heading_ref))
        delta = self._clamp_steer(math.atan(self.profile.wheelbase_m * (k_ff + u)))
        return SteerCommand(sgn * v, delta)

    def _last_steer(self, i: int) -> float:
        return self._clamp_steer(math.atan(self.profile.wheelbase_m * float(self._kappa[i])))
