"""The thesis's slot detector (section 4.6), exactly: the two beams at +-90 deg.

Per side, the detector keeps the nearest reading seen so far as the reference depth (the
front line of the row). A reading at least ``min_depth_m`` (0.745 m) deeper than the
reference starts or continues a candidate; its length is the distance travelled (from the
poses fed, i.e. odometry) since the candidate began. A shallower reading resets the length;
a jump of more than ``max_depth_jump_m`` (2 m) or a reading beyond ``max_range_m`` (4 m) ends
the lot, invalidating the candidate. A reading counts only after ``min_cycles`` consecutive
cycles agree (the thesis's fix for oscillation). A slot is reported as soon as the length
reaches ``min_length_m`` (0.98 m) while the depth is still valid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.geometry.se2 import Pose2D
from ackernav.parking.detection import DetectedSlot, Side
from ackernav.robot.interface import LaserScan

__all__ = ["SideBeamsDetector", "SideBeamsOptions"]


@dataclass(frozen=True)
class SideBeamsOptions:
    """The thesis's thresholds."""

    min_length_m: float = opt(0.98, gt=0.0, le=20.0)
    min_depth_m: float = opt(0.745, gt=0.0, le=20.0)
    max_range_m: float = opt(4.0, gt=0.0, le=100.0)
    max_depth_jump_m: float = opt(2.0, gt=0.0, le=100.0)
    min_cycles: int = opt(3, ge=1, le=100)
    sides: tuple[str, ...] = opt(("left", "right"))
    laser_x_m: float = opt(0.541, ge=-5.0, le=5.0)


@dataclass
class _SideState:
    reference_m: float = math.inf
    start_s: float | None = None
    valid_cycles: int = 0
    shallow_cycles: int = 0
    found: bool = False
    depth_sum: float = 0.0
    depth_n: int = 0
    start_pose: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))


class SideBeamsDetector:
    """Slot detection from the beams at +-90 deg and the distance travelled."""

    name = "side_beams"

    def __init__(self, options: SideBeamsOptions | None = None) -> None:
        self.options = options or SideBeamsOptions()
        self._state: dict[str, _SideState] = {}
        self._travel_m = 0.0
        self._last: NDArray[np.float64] | None = None
        self.reset()

    def reset(self) -> None:
        """Forget all candidates and the travelled distance."""
        self._state = {s: _SideState() for s in self.options.sides}
        self._travel_m = 0.0
        self._last = None

    @staticmethod
    def _beam(scan: LaserScan, angle: float) -> float:
        i = round((angle - scan.angle_min) / scan.angle_increment)
        if not 0 <= i < scan.ranges.size:
            return math.nan
        return float(scan.ranges[i])

    @property
    def min_parkable_length_m(self) -> float:
        """The shortest gap reported."""
        return float(self.options.min_length_m)

    def estimate(self, min_length_m: float | None = None) -> list[DetectedSlot]:
        """Nothing: the thesis's detector keeps no memory to re-estimate a slot from."""
        return []

    def points_near(self, xy: NDArray[np.float64], radius_m: float) -> NDArray[np.float64]:
        """Nothing: the side beams keep no obstacle memory."""
        return np.zeros((0, 2))

    def update(self, scan: LaserScan, pose: NDArray[np.float64],
               report: bool = True) -> list[DetectedSlot]:
        """One cycle; returns the slots found in this cycle (none unless ``report``)."""
        p = np.asarray(pose, dtype=float)
        if self._last is not None:
            self._travel_m += math.hypot(p[0] - self._last[0], p[1] - self._last[1])
        self._last = p.copy()
        out = []
        for side, st in self._state.items():
            angle = math.pi / 2 if side == "left" else -math.pi / 2
            slot = self._side(st, self._beam(scan, angle), p, side, scan.stamp_ns)  # type: ignore[arg-type]
            if slot is not None and report:
                out.append(slot)
        return out

    def _side(self, st: _SideState, r: float, pose: NDArray[np.float64], side: Side,
              stamp_ns: int) -> DetectedSlot | None:
        o = self.options
        if math.isnan(r):
            return None  # a dropped beam carries no information
        if r > o.max_range_m or r - st.reference_m > o.max_depth_jump_m:
            # The lot ends: the candidate is not valid.
            st.start_s, st.valid_cycles, st.depth_sum, st.depth_n = None, 0, 0.0, 0
            return None
        if r - st.reference_m >= o.min_depth_m:
            st.valid_cycles += 1
            st.shallow_cycles = 0
            if st.valid_cycles < o.min_cycles:
                return None
            if st.start_s is None:
                st.start_s = self._travel_m
                st.start_pose = pose.copy()
                st.found = False
            st.depth_sum += r - st.reference_m
            st.depth_n += 1
            length = self._travel_m - st.start_s
            if length >= o.min_length_m and not st.found:
                st.found = True
                return self._slot(st, pose, side, length, stamp_ns)
            return None
        st.shallow_cycles += 1
        if st.shallow_cycles >= o.min_cycles or st.start_s is None:
            st.reference_m = min(st.reference_m, r)
            st.start_s, st.valid_cycles, st.depth_sum, st.depth_n = None, 0, 0.0, 0
        return None

    def _slot(self, st: _SideState, pose: NDArray[np.float64], side: Side, length: float,
              stamp_ns: int) -> DetectedSlot:
        depth = st.depth_sum / max(st.depth_n, 1)
        sign = 1.0 if side == "left" else -1.0
        yaw = float(pose[2])
        # Centre of the measured stretch, seen from the laser, half the depth behind the
        # row's front line (the reference reading).
        mid = (st.start_pose + pose) / 2.0
        lx = mid[0] + self.options.laser_x_m * math.cos(yaw)
        ly = mid[1] + self.options.laser_x_m * math.sin(yaw)
        off = sign * (st.reference_m + depth / 2.0)
        cx, cy = lx - off * math.sin(yaw), ly + off * math.cos(yaw)
        return DetectedSlot(Pose2D(cx, cy, yaw), length, depth, side, stamp_ns,
                            detector=self.name)
