"""What every mission shares: the static map it is given, map-bounds checks and the
navigation topics of one tick for a recording."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ackernav.errors import ConfigError
from ackernav.geometry.se2 import Pose2D
from ackernav.maps.grid import OccupancyGrid
from ackernav.missions.stack import NavParts
from ackernav.robot.interface import Observation, SteerCommand, Twist
from ackernav.robot.kinematics import twist_from_central
from ackernav.robot.profile import RobotProfile
from ackernav.world.model import World

__all__ = ["check_in_map", "load_static_map", "record_tick"]


def load_static_map(world_or_map: World | OccupancyGrid | str | Path,
                    resolution_m: float = 0.05) -> OccupancyGrid:
    """The static map: a World rasterised (the ``exact`` map source), an OccupancyGrid as
    is, or a Nav2 map YAML."""
    if isinstance(world_or_map, OccupancyGrid):
        return world_or_map
    if isinstance(world_or_map, World):
        from ackernav.maps.raster import rasterize_world

        return rasterize_world(world_or_map, resolution_m)
    path = Path(world_or_map)
    if path.suffix.lower() not in (".yaml", ".yml"):
        raise ConfigError(f"map {str(path)!r}: expected a Nav2 map file (.yaml)")
    from ackernav.maps.mapfile import load_map

    return load_map(path)


def check_in_map(grid: OccupancyGrid, pose: Pose2D, what: str) -> None:
    """A clear error when ``pose`` lies outside the map."""
    x0, x1, y0, y1 = grid.geometry.extent
    if not (x0 <= pose.x <= x1 and y0 <= pose.y <= y1):
        raise ConfigError(f"{what} {pose} is outside the map ({x0:.1f}..{x1:.1f}, "
                          f"{y0:.1f}..{y1:.1f})")


def record_tick(sink: Any, obs: Observation, pose: NDArray[np.float64],
                cmd: Twist | SteerCommand, parts: NavParts, profile: RobotProfile) -> None:
    """One tick to a RunSink: scans, odom, tf, cmd_vel, footprint, map, costmaps, plan,
    local plan, AMCL pose and events. The ``map -> odom`` on /tf is the one the navigator
    drove on."""
    ns = obs.stamp_ns
    nav = parts.navigator
    for scan in obs.scans:
        sink.scan(scan.stamp_ns, scan)
    sink.odom(ns, obs.odom)
    sink.tf(ns, np.asarray(parts.navigation_map_to_odom, dtype=float), obs.odom.pose)
    if isinstance(cmd, Twist):
        sink.cmd_vel(ns, cmd.v_mps, cmd.omega_radps)
    else:
        sink.cmd_vel(ns, cmd.v_mps, float(twist_from_central(cmd.v_mps, cmd.steer_rad,
                                                               profile.wheelbase_m)))
    sink.footprint(ns, pose, profile.footprint)
    sink.grid(ns, parts.static_map, "/map")
    sink.costmap(ns, nav.local_costmap.costmap, "/local_costmap/costmap")
    sink.costmap(ns, nav.global_costmap.costmap, "/global_costmap/costmap")
    if nav.path is not None:
        sink.path(ns, nav.path, "/plan")
    sink.navigation(ns, nav, parts.pose_source, pose)  # /local_plan, /amcl_pose, /events
