"""The manoeuvre interface shared by the scripted (thesis) and planned (ours) methods."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal, Protocol

import numpy as np
from numpy.typing import NDArray

from ackernav.parking.detection import DetectedSlot
from ackernav.robot.interface import LaserScan, Odometry, SteerCommand, Twist

__all__ = ["Manoeuvre", "ManoeuvreStatus"]

ManoeuvreStatus = Literal["idle", "active", "done", "aborted"]


class Manoeuvre(Protocol):
    """Parks in a detected slot; ticked at the controller rate with odometry-frame poses."""

    @property
    def name(self) -> str:
        """Registry name (``scripted`` or ``planned``)."""
        ...

    @property
    def status(self) -> ManoeuvreStatus:
        """Where the manoeuvre stands."""
        ...

    @property
    def reason(self) -> str:
        """Why it ended (or aborted)."""
        ...

    @property
    def gear_changes(self) -> int:
        """Forward/reverse switches so far."""
        ...

    @property
    def slot(self) -> DetectedSlot | None:
        """The slot it parks in, as last estimated (None before ``start``)."""
        ...

    def start(self, slot: DetectedSlot, pose: NDArray[np.float64], t_s: float) -> None:
        """Begin parking in ``slot`` (odometry frame) from base_link ``pose``."""
        ...

    def tick(self, t_s: float, pose: NDArray[np.float64], odom: Odometry,
             scans: Sequence[LaserScan]) -> Twist | SteerCommand:
        """The next command."""
        ...
