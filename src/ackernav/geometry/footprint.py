"""The robot's rectangular footprint in the frames of docs/conventions.md.

``base_link`` is the rear-axle midpoint; the rectangle spans ``[-rear, length - rear]`` along
x and ``[-width/2, width/2]`` along y, where ``rear`` is the distance from the rear axle to
the rear edge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["Footprint"]


@dataclass(frozen=True)
class Footprint:
    """Axis-aligned rectangle in ``base_link``: rear edge at ``-rear_m``, front at ``front_m``."""

    length_m: float
    width_m: float
    rear_m: float

    def __post_init__(self) -> None:
        if not (self.length_m > 0 and self.width_m > 0):
            raise ValueError("footprint length and width must be positive")
        if not 0 <= self.rear_m <= self.length_m:
            raise ValueError("footprint rear_m must lie in [0, length_m]")

    @property
    def front_m(self) -> float:
        """Distance from ``base_link`` forward to the front edge."""
        return self.length_m - self.rear_m

    @property
    def center_offset_m(self) -> float:
        """x of the footprint centre in ``base_link``."""
        return self.length_m / 2.0 - self.rear_m

    @property
    def inscribed_radius_center_m(self) -> float:
        """Inscribed radius about the footprint centre."""
        return min(self.length_m, self.width_m) / 2.0

    @property
    def circumscribed_radius_center_m(self) -> float:
        """Circumscribed radius about the footprint centre."""
        return math.hypot(self.length_m / 2.0, self.width_m / 2.0)

    @property
    def inscribed_radius_base_m(self) -> float:
        """Largest circle about ``base_link`` inside the footprint (0 if outside)."""
        return max(0.0, min(self.rear_m, self.front_m, self.width_m / 2.0))

    @property
    def circumscribed_radius_base_m(self) -> float:
        """Smallest circle about ``base_link`` containing the footprint."""
        return math.hypot(max(self.rear_m, self.front_m), self.width_m / 2.0)

    def corners(self) -> NDArray[np.float64]:
        """The four corners ``(4, 2)`` in ``base_link``, counter-clockwise from rear-right."""
        r, f, w = self.rear_m, self.front_m, self.width_m / 2.0
        return np.array([[-r, -w], [f, -w], [f, w], [-r, w]])

    def corners_at(self, poses: ArrayLike) -> NDArray[np.float64]:
        """Corners ``(..., 4, 2)`` of the footprint at ``base_link`` poses ``(..., 3)``."""
        p = np.asarray(poses, dtype=float)
        c = self.corners()
        cos, sin = np.cos(p[..., 2])[..., None], np.sin(p[..., 2])[..., None]
        x = p[..., 0][..., None] + cos * c[:, 0] - sin * c[:, 1]
        y = p[..., 1][..., None] + sin * c[:, 0] + cos * c[:, 1]
        return np.stack([x, y], axis=-1)

    def center_at(self, poses: ArrayLike) -> NDArray[np.float64]:
        """Footprint centre ``(..., 3)`` (x, y, yaw) for ``base_link`` poses."""
        p = np.asarray(poses, dtype=float)
        out = p.copy()
        out[..., 0] = p[..., 0] + self.center_offset_m * np.cos(p[..., 2])
        out[..., 1] = p[..., 1] + self.center_offset_m * np.sin(p[..., 2])
        return out

    def polygon_at(self, pose: ArrayLike) -> Any:
        """The footprint at one pose as a shapely Polygon."""
        from shapely.geometry import Polygon

        return Polygon(self.corners_at(np.asarray(pose, dtype=float)))
