"""The thesis's open-loop parking script (section 4.6), with numeric phase ends.

Right side (left: every angular sign flipped), each command clamped to the profile (the
thesis's omega/v ratios ask for radii of 0.22 m and 0.67 m, tighter than the Hunter turns, so
they saturate at full lock). The thesis ends each phase in words; the fixed numeric
conditions used here, measured from odometry only (the script never looks at the laser):

1. forward v 0.1, omega 0.45 "until aligned with the slot": until the heading has turned
   ``align_heading_deg`` (40 deg) from the row direction;
2. reverse straight -0.3 "until the rear is inside": until the rear corner nearest the kerb
   is ``rear_inside_fraction`` (half) of the detected depth past the slot's front line (in
   the detected slot's frame; without a slot estimate, after ``rear_inside_m`` of travel);
3. reverse -0.2 / omega -0.3 "until nearly aligned": until the heading is within
   ``nearly_aligned_deg`` (5 deg) of the row direction;
4. forward 0.2 / -0.3, reverse -0.2 / -0.3, forward 0.2 / -0.3: ``align_move_m`` (0.15 m)
   each.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.geometry.se2 import wrap_angle
from ackernav.parking.detection import DetectedSlot
from ackernav.parking.manoeuvre import ManoeuvreStatus
from ackernav.robot.interface import LaserScan, Odometry, SteerCommand, Twist

__all__ = ["ScriptedManoeuvre", "ScriptedOptions"]


@dataclass(frozen=True)
class ScriptedOptions:
    """The fixed phase-end thresholds (documented in the module text)."""

    align_heading_deg: float = opt(40.0, gt=0.0, le=90.0)
    rear_inside_m: float = opt(0.9, gt=0.0, le=5.0)
    rear_inside_fraction: float = opt(0.5, gt=0.0, le=1.0)
    nearly_aligned_deg: float = opt(5.0, gt=0.0, le=45.0)
    align_move_m: float = opt(0.15, gt=0.0, le=2.0)
    phase_timeout_s: float = opt(30.0, gt=0.0, le=300.0)


#: (v, omega, end condition) per phase; omega for the right side.
_PHASES = (
    (0.1, 0.45, "heading_from_row"),
    (-0.3, 0.0, "distance_rear"),
    (-0.2, -0.3, "heading_to_row"),
    (0.2, -0.3, "distance"),
    (-0.2, -0.3, "distance"),
    (0.2, -0.3, "distance"),
)


class ScriptedManoeuvre:
    """The thesis's velocity sequence, open loop."""

    name = "scripted"

    def __init__(self, options: ScriptedOptions | None = None) -> None:
        self.options = options or ScriptedOptions()
        self._status: ManoeuvreStatus = "idle"
        self._reason = ""
        self._phase = 0
        self._gears = 0
        self._sign = 1.0
        self._row_yaw = 0.0
        self._phase_start = np.zeros(3)
        self._t_phase = 0.0
        self._slot: DetectedSlot | None = None
        self.rear_m = 0.165
        self.half_width_m = 0.3725

    @property
    def status(self) -> ManoeuvreStatus:
        """Where the script stands."""
        return self._status

    @property
    def reason(self) -> str:
        """Why it ended."""
        return self._reason

    @property
    def gear_changes(self) -> int:
        """Forward/reverse switches so far."""
        return self._gears

    @property
    def slot(self) -> DetectedSlot | None:
        """The slot it parks in (the script never re-estimates it)."""
        return self._slot

    def start(self, slot: DetectedSlot, pose: NDArray[np.float64], t_s: float) -> None:
        """Begin the script where the robot stands (the thesis hands over on detection)."""
        self._status = "active"
        self._phase = 0
        self._sign = 1.0 if slot.side == "right" else -1.0
        self._row_yaw = float(pose[2])
        self._slot = slot
        self._phase_start = np.asarray(pose, dtype=float).copy()
        self._t_phase = t_s

    def _rear_inside(self, pose: NDArray[np.float64], moved: float) -> bool:
        """The rear corner nearest the kerb is far enough past the slot's front line."""
        o, slot = self.options, self._slot
        if slot is None or slot.depth_m <= 0:
            return moved >= o.rear_inside_m
        c, s = math.cos(pose[2]), math.sin(pose[2])
        # Rear corner on the slot side (right side: -y of the robot).
        cy = -self._sign * self.half_width_m
        x = pose[0] - c * self.rear_m - s * cy
        y = pose[1] - s * self.rear_m + c * cy
        p = slot.pose
        lat = -math.sin(p.yaw) * (x - p.x) + math.cos(p.yaw) * (y - p.y)
        # Towards the kerb is -y for a right-side slot (slot yaw = driving direction).
        depth_past_front = slot.depth_m / 2 - self._sign * lat
        return depth_past_front >= o.rear_inside_fraction * slot.depth_m or moved > 3.0

    def tick(self, t_s: float, pose: NDArray[np.float64], odom: Odometry,
             scans: Sequence[LaserScan]) -> Twist | SteerCommand:
        """The next command of the script."""
        if self._status != "active":
            return Twist(0.0, 0.0)
        o = self.options
        pose = np.asarray(pose, dtype=float)
        v, w, cond = _PHASES[self._phase]
        w *= self._sign
        moved = math.hypot(pose[0] - self._phase_start[0], pose[1] - self._phase_start[1])
        dyaw = abs(float(wrap_angle(pose[2] - self._row_yaw)))
        done = {
            "heading_from_row": dyaw >= math.radians(o.align_heading_deg),
            "distance_rear": self._rear_inside(pose, moved),
            "heading_to_row": dyaw <= math.radians(o.nearly_aligned_deg),
            "distance": moved >= o.align_move_m,
        }[cond]
        if done or t_s - self._t_phase > o.phase_timeout_s:
            self._phase += 1
            if self._phase >= len(_PHASES):
                self._status, self._reason = "done", "script finished"
                return Twist(0.0, 0.0)
            if (_PHASES[self._phase][0] > 0) != (_PHASES[self._phase - 1][0] > 0):
                self._gears += 1
            self._phase_start, self._t_phase = pose.copy(), t_s
            v, w, _ = _PHASES[self._phase]
            w *= self._sign
        return Twist(v, w)
