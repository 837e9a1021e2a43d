"""Smooth ``map -> odom`` corrections for the controller (what a real stack does about AMCL).

AMCL moves ``map -> odom`` in steps at every filter update (every 0.25 m); a controller fed
``map -> odom * odom`` sees each step as a jump of the robot and steers after it. The
smoother keeps its own ``map -> odom`` that follows the localiser's with a first-order lag
(``time_constant_s``) and at most ``max_linear_rate_mps`` / ``max_angular_rate_radps``, so
the pose the navigator gets is smooth (odometry-like over seconds) and still anchored to the
map over tens of seconds. A correction larger than ``snap_distance_m`` / ``snap_angle_rad``
(a relocalisation) is taken at once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ackernav.config import opt
from ackernav.geometry.se2 import compose, inverse

__all__ = ["MapOdomSmoother", "PoseSmootherOptions"]

F = NDArray[np.float64]


@dataclass(frozen=True)
class PoseSmootherOptions:
    """Lag and rate limits of the ``map -> odom`` correction; ``enabled: false`` passes the
    localiser's transform through unchanged (stock Nav2)."""

    enabled: bool = opt(True)
    time_constant_s: float = opt(1.0, gt=0.0, le=60.0)
    max_linear_rate_mps: float = opt(0.05, gt=0.0, le=10.0)
    max_angular_rate_radps: float = opt(0.03, gt=0.0, le=10.0)
    snap_distance_m: float = opt(0.5, gt=0.0, le=100.0)
    snap_angle_rad: float = opt(0.35, gt=0.0, le=math.pi)


class MapOdomSmoother:
    """Filters ``map -> odom`` at the robot's pose; ``pose(raw_map_to_odom, odom_pose, dt)``."""

    def __init__(self, options: PoseSmootherOptions | None = None) -> None:
        self.options = options or PoseSmootherOptions()
        self._m2o: F | None = None

    @property
    def map_to_odom(self) -> F:
        """The smoothed transform (zeros before the first call)."""
        return np.zeros(3) if self._m2o is None else self._m2o.copy()

    def reset(self, map_to_odom: ArrayLike | None = None) -> None:
        """Start again at ``map_to_odom`` (or at the next raw transform)."""
        self._m2o = None if map_to_odom is None else np.asarray(map_to_odom, dtype=float).copy()

    def pose(self, raw_map_to_odom: ArrayLike, odom_pose: ArrayLike, dt_s: float) -> F:
        """The robot's pose in the map under the smoothed transform after ``dt_s`` seconds."""
        raw = np.asarray(raw_map_to_odom, dtype=float)
        odom = np.asarray(odom_pose, dtype=float)
        o = self.options
        dt_s = max(dt_s, 0.0)
        if self._m2o is None or not o.enabled:
            self._m2o = raw.copy()
            return compose(raw, odom)
        target = compose(raw, odom)
        current = compose(self._m2o, odom)
        dx, dy = target[0] - current[0], target[1] - current[1]
        dyaw = (target[2] - current[2] + math.pi) % (2.0 * math.pi) - math.pi
        dist = math.hypot(dx, dy)
        if dist > o.snap_distance_m or abs(dyaw) > o.snap_angle_rad:
            self._m2o = raw.copy()
            return target
        gain = min(1.0, max(dt_s, 0.0) / o.time_constant_s)
        step_xy = dist * gain
        step_xy = min(step_xy, o.max_linear_rate_mps * dt_s)
        step_yaw = max(-o.max_angular_rate_radps * dt_s, min(o.max_angular_rate_radps * dt_s,
                                                               dyaw * gain))
        if dist > 1e-12:
            current[0] += dx / dist * step_xy
            current[1] += dy / dist * step_xy
        current[2] = current[2] + step_yaw
        self._m2o = compose(current, inverse(odom))
        return current
