"""The records that cross the Robot boundary and the ``Robot`` protocol.

The simulator, the Hunter CAN driver and the ROS 2 adapter all present this interface, so
a mission written against it runs unchanged on each. Records are plain frozen dataclasses
holding numpy arrays; timestamps are integer nanoseconds.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from ackernav.robot.profile import RobotProfile

__all__ = ["LaserScan", "Observation", "Odometry", "Robot", "SteerCommand", "Twist"]


@dataclass(frozen=True)
class LaserScan:
    """One laser scan with the fields of sensor_msgs/LaserScan (REP 117: +inf beyond range,
    NaN invalid). ``ranges[i]`` is at angle ``angle_min + i * angle_increment`` in
    ``frame_id``; ``stamp_ns`` is the time of the first beam."""

    stamp_ns: int
    angle_min: float
    angle_max: float
    angle_increment: float
    time_increment: float
    scan_time: float
    range_min: float
    range_max: float
    ranges: NDArray[np.float32]
    intensities: NDArray[np.float32] = field(default_factory=lambda: np.zeros(0, np.float32))
    frame_id: str = "laser_link"

    @property
    def angles(self) -> NDArray[np.float64]:
        """Beam angles in the laser frame."""
        return np.asarray(self.angle_min + np.arange(self.ranges.size) * self.angle_increment,
                          dtype=np.float64)

    def hits(self, max_range: float | None = None) -> NDArray[np.bool_]:
        """Per beam: a finite return within [range_min, range_max] (and ``max_range``)."""
        r = self.ranges.astype(float)
        limit = self.range_max if max_range is None else min(max_range, self.range_max)
        return np.asarray(np.isfinite(r) & (r >= self.range_min) & (r <= limit), dtype=bool)

    def points(self, max_range: float | None = None) -> NDArray[np.float64]:
        """Finite hits (:meth:`hits`) as ``(N, 2)`` points in the laser frame."""
        ok = self.hits(max_range)
        r = self.ranges.astype(float)[ok]
        a = self.angles[ok]
        return np.stack([r * np.cos(a), r * np.sin(a)], axis=1)


@dataclass(frozen=True)
class Odometry:
    """Wheel odometry in the ``odom`` frame (of ``base_link``), with the speed and steering
    feedback it was integrated from."""

    stamp_ns: int
    x: float
    y: float
    yaw: float
    v_mps: float
    omega_radps: float
    steer_rad: float  # central (bicycle) angle from the feedback
    inner_steer_rad: float = 0.0

    @property
    def pose(self) -> NDArray[np.float64]:
        """``(x, y, yaw)`` in odom."""
        return np.array([self.x, self.y, self.yaw])


@dataclass(frozen=True)
class Twist:
    """A cmd_vel command: forward speed of base_link and yaw rate (the Hunter's cmd_vel)."""

    v_mps: float
    omega_radps: float


@dataclass(frozen=True)
class SteerCommand:
    """A command as speed and central steering angle."""

    v_mps: float
    steer_rad: float


Command = Twist | SteerCommand


@dataclass(frozen=True)
class Observation:
    """What the robot reports after a step: odometry, the scans that arrived during the step
    (oldest first; may be empty), and the robot's clock."""

    stamp_ns: int
    odom: Odometry
    scans: tuple[LaserScan, ...] = ()

    @property
    def scan(self) -> LaserScan | None:
        """The newest scan of this step, if any."""
        return self.scans[-1] if self.scans else None


@runtime_checkable
class Robot(Protocol):
    """A robot a mission drives: the simulator, the Hunter over CAN, or a ROS 2 robot."""

    @property
    def profile(self) -> RobotProfile:
        """The robot's geometry and limits."""
        ...

    def step(self, command: Twist | SteerCommand, duration_s: float) -> Observation:
        """Apply ``command`` for ``duration_s`` (simulated or real time) and report."""
        ...

    def stop(self) -> None:
        """Stop now (zero speed, brakes where the robot has them)."""
        ...
