"""The parking mission's own pieces: the parking monitor's obstacle memory."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ackernav.missions.park import _parking_memory
from ackernav.robot.interface import LaserScan


class _Memory:
    """A detector stand-in whose hit memory is a fixed set of points."""

    def __init__(self, points: NDArray[np.float64]) -> None:
        self.points = points
        self.asked: list[tuple[float, float, float]] = []

    def points_near(self, xy: NDArray[np.float64], radius_m: float) -> NDArray[np.float64]:
        self.asked.append((float(xy[0]), float(xy[1]), radius_m))
        return self.points[np.hypot(*(self.points - xy).T) < radius_m]


def test_memory_is_the_scan_plus_the_detector_hits_in_base_link() -> None:
    pose = np.array([2.0, 1.0, math.pi / 2])
    mem = _Memory(np.array([[2.0, 0.0], [2.5, 1.0], [9.0, 9.0]]))  # the last is far away
    mount = np.array([0.5, 0.0, 0.0])
    scan = LaserScan(0, 0.0, 0.0, 1.0, 0.0, 0.025, 0.05, 30.0,
                     np.array([1.0], dtype=np.float32))
    pts = _parking_memory(mem, pose, [scan], mount)  # type: ignore[arg-type]
    # The beam: 1 m straight ahead of a laser 0.5 m ahead of base_link.
    np.testing.assert_allclose(pts[0], [1.5, 0.0], atol=1e-6)
    # Remembered hits: 1 m behind the robot (it faces +y) and 0.5 m to its right.
    np.testing.assert_allclose(pts[1:], [[-1.0, 0.0], [0.0, -0.5]], atol=1e-9)
    assert mem.asked == [(2.0, 1.0, 2.5)]
    # No scan this tick: the memory alone.
    assert _parking_memory(mem, pose, [], mount).shape == (2, 2)  # type: ignore[arg-type]
