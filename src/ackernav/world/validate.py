"""Geometric checks of a scene: slots clear of walls, start, goals and routes collision-free.

Each failure is a ConfigError naming the source, the element and what is wrong.
"""

from __future__ import annotations

from collections.abc import Mapping

from shapely.geometry.base import BaseGeometry

from ackernav.errors import ConfigError
from ackernav.geometry.footprint import Footprint
from ackernav.geometry.se2 import Pose2D
from ackernav.world.model import Obstacle, World

__all__ = ["check_world", "touching_obstacle"]

#: Obstacle kinds a slot may not overlap (boxes, circles and parked objects may stand in one).
_WALL_KINDS = ("polygon", "wall", "kerb", "separator")
_AREA_EPS_M2 = 1e-9


def touching_obstacle(world: World, geom: BaseGeometry, clearance_m: float = 0.0) -> int | None:
    """Index of the first static obstacle within ``clearance_m`` of ``geom`` (exact), or None."""
    for k in world.obstacles_near(geom, clearance_m):
        if world.obstacles[k].distance(geom) <= clearance_m:
            return k
    return None


def _extent(ob: Obstacle) -> tuple[float, float, float, float]:
    """An obstacle's exact bounding box (a circle's from its centre and radius)."""
    if ob.is_circle:
        x, y, r = ob.geometry.x, ob.geometry.y, ob.radius_m
        return x - r, y - r, x + r, y + r
    x0, y0, x1, y1 = ob.geometry.bounds
    return x0, y0, x1, y1


def _outside(world: World, geom: BaseGeometry | tuple[float, float, float, float]) -> bool:
    x0, y0, x1, y1 = geom if isinstance(geom, tuple) else geom.bounds
    bx0, by0, bx1, by1 = world.bounds
    return bool(x0 < bx0 or y0 < by0 or x1 > bx1 or y1 > by1)


def check_world(world: World, labels: Mapping[str, str], footprint: Footprint) -> None:
    """Raise ConfigError for the first geometric problem; ``labels`` maps obstacle names to
    their element descriptions (``obstacles[3] (name 'b2')``)."""
    src = world.source

    def label(ob: Obstacle) -> str:
        return labels.get(ob.name, f"obstacle {ob.name!r}")

    for ob in world.obstacles:
        if _outside(world, _extent(ob)):
            raise ConfigError(f"{src}: {label(ob)}: lies outside the scene bounds "
                              f"{list(world.bounds)}")
    for row_index, row in enumerate(world.parking_rows):
        for slot in row.slots:
            poly = slot.polygon()
            where = f"parking_rows[{row_index}] (name {row.name!r}) slot {slot.index}"
            if _outside(world, poly):
                raise ConfigError(f"{src}: {where}: lies outside the scene bounds")
            for k in world.obstacles_near(poly):
                ob = world.obstacles[k]
                if ob.kind in _WALL_KINDS and ob.geometry.intersection(poly).area > _AREA_EPS_M2:
                    raise ConfigError(f"{src}: {where}: slot overlaps {label(ob)} (a {ob.kind}); "
                                      "move the row or the wall")

    def check_pose(pose: Pose2D, where: str) -> None:
        poly = footprint.polygon_at(pose.as_array())
        if _outside(world, poly):
            raise ConfigError(f"{src}: {where}: robot footprint at {pose} leaves the scene "
                              f"bounds {list(world.bounds)}")
        k = touching_obstacle(world, poly)
        if k is not None:
            raise ConfigError(f"{src}: {where}: robot footprint at {pose} is inside or touches "
                              f"{label(world.obstacles[k])}")

    if world.start is not None:
        check_pose(world.start, "start")
    for name, goal in world.goals.items():
        check_pose(goal, f"goals.{name}")
    for name, route in world.routes.items():
        check_pose(route.start, f"routes.{name}.start")
        check_pose(route.goal, f"routes.{name}.goal")
        for j, wp in enumerate(route.waypoints):
            pt = footprint.polygon_at(wp.as_array()).centroid
            hit = touching_obstacle(world, pt, clearance_m=footprint.width_m / 2.0)
            if hit is not None:
                raise ConfigError(f"{src}: routes.{name}.waypoints[{j}]: {wp} is closer than half "
                                  f"the robot width to {label(world.obstacles[hit])}")
