"""The slot-detector interface and the record of a detected slot."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np
from numpy.typing import NDArray

from ackernav.geometry.se2 import Pose2D
from ackernav.robot.interface import LaserScan

__all__ = ["DetectedSlot", "SlotDetector"]

Side = Literal["left", "right"]


@dataclass(frozen=True)
class DetectedSlot:
    """A free slot as a detector reports it, in the frame of the poses it was fed.

    ``pose`` is the slot centre with its heading along the row in the driving direction
    (the heading a robot parked forwards would have); ``side`` says on which side of the
    aisle it lies; ``sigma`` holds the (x, y, yaw) standard deviations of the estimate.
    """

    pose: Pose2D
    length_m: float
    depth_m: float
    side: Side
    stamp_ns: int
    sigma: tuple[float, float, float] = (0.0, 0.0, 0.0)
    detector: str = ""
    front_m: float = 0.0  # kerb to the row's front line (>= depth; pillars reach further)

    @property
    def reach_m(self) -> float:
        """How far the row's obstacles reach from the kerb towards the aisle."""
        return max(self.front_m, self.depth_m)

    @property
    def array(self) -> NDArray[np.float64]:
        """Slot pose as an array."""
        return self.pose.as_array()


class SlotDetector(Protocol):
    """Fed scans and poses while the robot drives along a row; reports free slots. The
    whole contract between a parking mission and its detector (like a Nav2 plugin's)."""

    @property
    def name(self) -> str:
        """Registry name of the detector."""
        ...

    @property
    def min_parkable_length_m(self) -> float:
        """The shortest slot it reports (inclusive)."""
        ...

    def update(self, scan: LaserScan, pose: NDArray[np.float64],
               report: bool = True) -> list[DetectedSlot]:
        """Process one scan taken at base_link ``pose``; return slots newly found (none when
        ``report`` is False: the scan only refines what is known)."""
        ...

    def estimate(self, min_length_m: float | None = None) -> list[DetectedSlot]:
        """The current estimate of every slot at least ``min_length_m`` long (default: the
        reporting length), refined by everything seen since it was reported."""
        ...

    def points_near(self, xy: NDArray[np.float64], radius_m: float) -> NDArray[np.float64]:
        """Obstacle points seen within ``radius_m`` of ``xy`` (frame of the poses fed)."""
        ...

    def reset(self) -> None:
        """Forget everything seen so far."""
        ...
