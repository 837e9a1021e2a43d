"""What the scene generators share: the rejection of a draw, scene-file elements, and the
free-space check that a start and a goal are joined by room for the robot."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ackernav.geometry.footprint import Footprint
from ackernav.world.model import World

__all__ = ["Reject", "SceneDraw", "box_element", "circle_element", "connected",
           "footprint_extent", "polygon_element", "rnd"]


class Reject(Exception):
    """This draw makes no valid scene (``key`` is the family key most to blame); the
    generator draws again."""

    def __init__(self, key: str, reason: str) -> None:
        super().__init__(f"{key}: {reason}")
        self.key = key
        self.reason = reason


@dataclass(frozen=True)
class SceneDraw:
    """A drawn scene: its scene-file mapping (without metadata) and its factors."""

    mapping: dict[str, Any]
    factors: dict[str, Any]


def rnd(v: float) -> float:
    """A drawn number rounded to 0.1 mm (short factors and poses; element coordinates are
    kept exact, so that edges meant to meet do meet)."""
    return round(float(v), 4)


def box_element(name: str, kind: str, x0: float, y0: float, x1: float, y1: float
                ) -> dict[str, Any]:
    """An axis-aligned rectangle as a scene-file polygon of ``kind``."""
    pts = [[float(x0), float(y0)], [float(x1), float(y0)], [float(x1), float(y1)],
           [float(x0), float(y1)]]
    return {"type": "polygon", "name": name, "kind": kind, "points": pts}


def polygon_element(name: str, kind: str, points: Sequence[Sequence[float]]
                    ) -> dict[str, Any]:
    """A polygon of ``kind`` from its corner points."""
    return {"type": "polygon", "name": name, "kind": kind,
            "points": [[float(p[0]), float(p[1])] for p in points]}


def circle_element(name: str, kind: str, x: float, y: float, r: float) -> dict[str, Any]:
    """An exact circle of ``kind`` (``circle`` or ``parked``)."""
    return {"type": "circle", "name": name, "kind": kind, "center": [float(x), float(y)],
            "radius_m": float(r)}


def footprint_extent(footprint: Footprint, yaw: float) -> tuple[float, float, float, float]:
    """``(xmin, xmax, ymin, ymax)`` of the footprint at ``(0, 0, yaw)``."""
    c = footprint.corners_at(np.array([0.0, 0.0, yaw]))
    return float(c[:, 0].min()), float(c[:, 0].max()), float(c[:, 1].min()), float(c[:, 1].max())


def connected(world: World, a: ArrayLike, b: ArrayLike, clearance_m: float,
              resolution_m: float,
              window: tuple[float, float, float, float] | None = None) -> bool:
    """True if points ``a`` and ``b`` lie in one region of the free space that keeps more
    than ``clearance_m`` from every obstacle and from the scene bounds (a disc of that
    radius can slide from one to the other), on a grid of ``resolution_m``. Obstacles are
    grown by the clearance (polygons with mitred corners: a little more than exact), so the
    answer errs towards "not connected". ``window`` (xmin, ymin, xmax, ymax; default the
    scene bounds) limits the search to the part of the scene that matters; its edges close
    the area like the bounds do."""
    from scipy import ndimage
    from shapely.geometry import box

    from ackernav.maps.raster import grid_geometry_for, rasterize_geometry

    area = world.bounds if window is None else window
    g = grid_geometry_for(area, resolution_m)
    occ = np.zeros((g.height, g.width), dtype=np.bool_)
    for k in world.obstacles_near(box(*area), clearance_m):
        ob = world.obstacles[k]
        if ob.is_circle:
            rasterize_geometry(occ, g, ob.geometry, ob.radius_m + clearance_m)
        else:
            rasterize_geometry(occ, g, ob.geometry.buffer(clearance_m, join_style="mitre"))
    k = max(1, math.ceil(clearance_m / resolution_m))   # the bounds close the area
    occ[:k, :] = occ[-k:, :] = True
    occ[:, :k] = occ[:, -k:] = True
    labels, _ = ndimage.label(~occ)

    def cell(q: ArrayLike) -> int:
        p = np.asarray(q, dtype=float)
        i = math.floor((p[1] - g.origin_y_m) / g.resolution_m)
        j = math.floor((p[0] - g.origin_x_m) / g.resolution_m)
        if not (0 <= i < g.height and 0 <= j < g.width):
            return 0
        return int(labels[i, j])

    la, lb = cell(a), cell(b)
    return la != 0 and la == lb
