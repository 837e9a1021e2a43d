"""Getting out of a walker's way.

A robot that only slows and stops waits on the line of a person walking at it, and the
person walks into it. When the moving-obstacle tracker predicts that a walker reaches the
robot even if it stands still, :class:`GiveWay` picks the motion that keeps the most room:
constant (speed, steering) commands over a short horizon, forwards and backwards (stepping
aside, backing off), rolled out with the robot's acceleration and steering-rate limits, each
checked against the static obstacles (the caller's ``static_ok``) and scored by the smallest
predicted distance between the footprint and every walker (constant-velocity prediction).
Re-chosen every control period, so the motion follows the walkers as they move.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.errors import ConfigError
from ackernav.robot.profile import RobotProfile

__all__ = ["GiveWay", "GiveWayChoice", "GiveWayOptions"]

FloatArray = NDArray[np.float64]
#: ``static_ok(poses (N, 3)) -> (N,) bool``: the footprint there is clear of static obstacles.
StaticCheck = Callable[[FloatArray], NDArray[np.bool_]]


@dataclass(frozen=True)
class GiveWayOptions:
    """Candidate commands, horizon and the clearance worth having."""

    enabled: bool = opt(True)
    horizon_s: float = opt(3.0, gt=0.0, le=10.0)
    step_s: float = opt(0.1, gt=0.0, le=1.0)
    speeds_mps: tuple[float, ...] = opt((-0.5, -0.3, 0.0, 0.3, 0.5))
    steer_fractions: tuple[float, ...] = opt((-1.0, -0.5, 0.0, 0.5, 1.0))
    wanted_clearance_m: float = opt(0.6, ge=0.0, le=5.0,
                                    doc="more room than this earns nothing more")
    walker_radius_m: float = opt(0.35, gt=0.0, le=3.0)
    clear_s: float = opt(1.0, ge=0.0, le=10.0,
                         doc="give way until nobody would reach the standing robot for this long")

    def __post_init__(self) -> None:
        if not self.speeds_mps or not self.steer_fractions:
            raise ConfigError("give_way: speeds_mps and steer_fractions must not be empty")
        if not all(-1.0 <= f <= 1.0 for f in self.steer_fractions):
            raise ConfigError(f"give_way.steer_fractions: each in [-1, 1], got "
                              f"{self.steer_fractions}")


@dataclass(frozen=True)
class GiveWayChoice:
    """The chosen command and the smallest predicted distance to a walker along it."""

    v_mps: float
    steer_rad: float
    clearance_m: float


class GiveWay:
    """Chooses the command that keeps the most room from predicted walkers."""

    def __init__(self, options: GiveWayOptions, profile: RobotProfile) -> None:
        self.options = o = options
        self.profile = profile
        lim = profile.max_speed_mps
        self._max_steer = profile.effective_max_central_steer_rad
        v = np.clip(np.asarray(o.speeds_mps, dtype=float), -lim, lim)
        st = np.asarray(o.steer_fractions, dtype=float) * self._max_steer
        vv, ss = np.meshgrid(v, st, indexing="ij")
        self.candidates = np.column_stack([vv.ravel(), ss.ravel()])
        self.steps = max(1, round(o.horizon_s / o.step_s))

    def rollout(self, pose: FloatArray, v_now: float, steer_now: float) -> FloatArray:
        """Poses ``(C, steps + 1, 3)`` of every candidate, with the actuator limits."""
        o, p = self.options, self.profile
        a = p.actuators
        dt = o.step_s
        c = self.candidates
        n = len(c)
        out = np.empty((n, self.steps + 1, 3))
        out[:, 0] = pose
        v = np.full(n, v_now)
        st = np.full(n, steer_now)
        for k in range(1, self.steps + 1):
            v = v + np.clip(c[:, 0] - v, -a.max_accel_mps2 * dt, a.max_accel_mps2 * dt)
            st = st + np.clip(c[:, 1] - st, -a.max_steer_rate_radps * dt,
                              a.max_steer_rate_radps * dt)
            prev = out[:, k - 1]
            yaw = prev[:, 2]
            out[:, k, 0] = prev[:, 0] + v * dt * np.cos(yaw)
            out[:, k, 1] = prev[:, 1] + v * dt * np.sin(yaw)
            out[:, k, 2] = yaw + v * dt * np.tan(st) / p.wheelbase_m
        return out

    def clearances(self, poses: FloatArray, walkers: FloatArray) -> FloatArray:
        """Smallest footprint-to-walker distance ``(C,)`` over each rollout; ``walkers`` rows
        ``x, y, vx, vy`` (positions now, constant velocity)."""
        if len(walkers) == 0:
            return np.full(len(poses), math.inf)
        fp = self.profile.footprint
        t = np.arange(poses.shape[1]) * self.options.step_s
        wx = walkers[None, :, 0] + walkers[None, :, 2] * t[:, None]        # (T, K)
        wy = walkers[None, :, 1] + walkers[None, :, 3] * t[:, None]
        dx = wx[None] - poses[:, :, 0:1]                                   # (C, T, K)
        dy = wy[None] - poses[:, :, 1:2]
        c, s = np.cos(poses[:, :, 2:3]), np.sin(poses[:, :, 2:3])
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        ex = np.maximum(np.maximum(-fp.rear_m - lx, 0.0), lx - fp.front_m)
        ey = np.maximum(np.abs(ly) - fp.width_m / 2.0, 0.0)
        d = np.hypot(ex, ey) - self.options.walker_radius_m
        out: FloatArray = d.min(axis=(1, 2))
        return out

    def choose(self, pose: FloatArray, v_now: float, steer_now: float, walkers: FloatArray,
               static_ok: StaticCheck) -> GiveWayChoice | None:
        """The best command, or None when every candidate meets a static obstacle."""
        poses = self.rollout(np.asarray(pose, dtype=float), v_now, steer_now)
        n, m = poses.shape[:2]
        ok = np.asarray(static_ok(poses.reshape(-1, 3)), dtype=bool).reshape(n, m).all(axis=1)
        if not ok.any():
            return None
        room = self.clearances(poses, walkers)
        c = self.candidates
        o = self.options
        score = (np.minimum(room, o.wanted_clearance_m)
                 + 0.02 * (c[:, 0] > 0)                       # forwards, all else equal
                 - 0.01 * np.abs(c[:, 1]) / max(self._max_steer, 1e-9))
        score[~ok] = -math.inf
        k = int(np.argmax(score))
        return GiveWayChoice(float(c[k, 0]), float(c[k, 1]), float(room[k]))
