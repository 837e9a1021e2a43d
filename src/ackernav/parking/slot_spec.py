"""A parking slot given by hand, ``x,y,yaw,length,depth`` (map frame; yaw along the row in
the driving direction): parsed and checked against a scene, shared by ``ackernav park`` /
``unpark --slot`` and the ROS 2 node's /park requests. A given slot must be free and hold the
robot: anything else is refused before the robot moves."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from ackernav.errors import ConfigError

if TYPE_CHECKING:
    from ackernav.geometry.footprint import Footprint
    from ackernav.world.model import World

__all__ = ["SlotSpec", "check_slot_geometry", "parse_slot"]

SlotSpec = tuple[float, float, float, float, float]
"""(x_m, y_m, yaw_rad, length_m, depth_m) of a slot's centre and size."""


def parse_slot(text: str, what: str = "--slot") -> SlotSpec:
    """``x,y,yaw,length,depth`` (m, m, rad, m, m): five finite numbers, positive sizes;
    anything else is a ConfigError naming ``what``."""
    parts = text.split(",")
    try:
        vals = [float(v) for v in parts]
    except ValueError:
        raise ConfigError(f"{what}: expected five numbers x,y,yaw,length,depth, got "
                          f"{text!r}") from None
    if len(vals) != 5 or not all(math.isfinite(v) for v in vals):
        raise ConfigError(f"{what}: expected five finite numbers x,y,yaw,length,depth, got "
                          f"{text!r}")
    if vals[3] <= 0 or vals[4] <= 0:
        raise ConfigError(f"{what}: length and depth must be positive, got {vals[3]}, {vals[4]}")
    return vals[0], vals[1], vals[2], vals[3], vals[4]


def check_slot_geometry(world: World, slot: SlotSpec, what: str = "--slot",
                        footprint: Footprint | None = None) -> None:
    """A given slot must overlap no obstacle of ``world`` (wall, kerb, separator, parked
    car, box, tree or pillar: the robot would drive into it) and, with ``footprint``, hold
    the robot (at least its length along the row and its width across); ConfigError
    otherwise, before anything moves."""
    from shapely.geometry import Polygon

    x, y, yaw, length, depth = slot
    if footprint is not None and (length < footprint.length_m or depth < footprint.width_m):
        raise ConfigError(f"{what}: the slot {length:.2f} x {depth:.2f} m is smaller than the "
                          f"robot ({footprint.length_m:.3f} x {footprint.width_m:.3f} m); "
                          "give length >= the robot's length and depth >= its width")
    c, s = math.cos(yaw), math.sin(yaw)
    corners = [(x + c * u - s * v, y + s * u + c * v)
               for u, v in ((-length / 2, -depth / 2), (length / 2, -depth / 2),
                            (length / 2, depth / 2), (-length / 2, depth / 2))]
    poly = Polygon(corners)
    for k in world.obstacles_near(poly):
        ob = world.obstacles[k]
        overlaps = (ob.distance(poly) < -1e-6 if ob.is_circle
                    else ob.geometry.intersection(poly).area > 1e-6)
        if overlaps:
            raise ConfigError(f"{what}: the slot {length:.2f} x {depth:.2f} m at ({x:.2f}, "
                              f"{y:.2f}) overlaps {ob.kind} {ob.name!r} of {world.name}; "
                              "give a free slot")
