"""Parameters of the ROS 2 node: topics and frames (``Ros2Options``) and the mission it runs
(``MissionNodeOptions``), read from a ROS 2 parameters file
(``ackernav: {ros__parameters: {...}}``, as ``--ros-args --params-file`` takes) or a plain
mapping, validated key by key (unknown keys, types, ranges: ConfigError naming the file)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ackernav.config import from_mapping, load_yaml, opt
from ackernav.errors import ConfigError

__all__ = ["MissionNodeOptions", "Ros2Options", "load_node_params", "node_params_from_mapping"]


@dataclass(frozen=True)
class Ros2Options:
    """Topic names, frames and buffers of the node."""

    node_name: str = opt("ackernav")
    scan_topic: str = opt("/scan")
    odom_topic: str = opt("/odom")
    tf_topic: str = opt("/tf")
    tf_static_topic: str = opt("/tf_static")
    cmd_vel_topic: str = opt("/cmd_vel")
    plan_topic: str = opt("/plan")
    amcl_pose_topic: str = opt("/amcl_pose")
    goal_topic: str = opt("/goal_pose")
    park_topic: str = opt("/park")
    status_topic: str = opt("/ackernav/status")
    map_to_odom_topic: str = opt("/ackernav/map_to_odom",
                                 doc="map -> odom as TransformStamped where tf2_msgs is missing")
    map_frame_id: str = opt("map")
    odom_frame_id: str = opt("odom")
    base_frame_id: str = opt("base_link")
    laser_frame_id: str = opt("laser_link", doc="urg_node's laser_frame_id")
    mount_tolerance_m: float = opt(0.02, gt=0.0, le=1.0,
                                   doc="base_link -> laser_link on tf vs the profile's mount")
    mount_tolerance_rad: float = opt(0.02, gt=0.0, le=math.pi)
    scan_queue: int = opt(200, gt=0, le=100_000)
    wait_for_odom_s: float = opt(5.0, gt=0.0, le=120.0)
    command_period_s: float = opt(0.05, gt=0.0, le=0.25,
                                  doc="/cmd_vel period (hunter_ros2 times out)")
    command_hold_s: float = opt(0.1, ge=0.0, le=0.5,
                                doc="a mission's command is repeated this long past its "
                                    "step before the keeper sends zero")
    max_catch_up_s: float = opt(0.25, ge=0.0, le=5.0,
                                doc="late steps catch up on the schedule up to this much, "
                                    "further behind it restarts")
    zero_tail_s: float = opt(0.5, ge=0.0, le=10.0,
                             doc="zero commands after a mission before /cmd_vel goes quiet")
    graph_check_period_s: float = opt(1.0, gt=0.0, le=60.0,
                                      doc="how often topic types are checked")
    flush_timeout_s: float = opt(0.2, gt=0.0, le=2.0,
                                 doc="wait this long for the last zero command's acks")


@dataclass(frozen=True)
class MissionNodeOptions:
    """What the node drives with: profile, map, start, pose source, controller, limits.
    There is no default map: exactly one of ``scene`` and ``map_file`` must be given."""

    profile: str = opt("hunter2", doc="profile name or YAML")
    scene: str = opt("", doc="built-in scene or scene file (map, parking rows, aisle goal)")
    map_file: str = opt("", doc="Nav2 map YAML (goals only; parking needs a scene)")
    initial_pose: tuple[float, float, float] = opt((0.0, 0.0, 0.0),
                                                   doc="x, y, yaw of base_link in the map")
    pose_source: str = opt("amcl", choices=("odometry", "amcl"))
    controller: str = opt("rpp", choices=("rpp", "mppi"))
    desired_linear_vel: float = opt(0.3, gt=0.0, le=1.5, doc="navigation speed, m/s")
    inflation_radius_m: float = opt(0.5, ge=0.0, le=5.0)
    park_side: str = opt("right", choices=("left", "right"))
    park_method: str = opt("planned", choices=("planned", "scripted"))
    max_time_s: float = opt(300.0, gt=0.0, le=7200.0)
    seed: int = opt(0, ge=0)
    warm_up: bool = opt(True, doc="compile the numba kernels before accepting requests")

    def __post_init__(self) -> None:
        if not self.scene and not self.map_file:
            raise ConfigError("give exactly one of scene and map_file: neither is set; set "
                              "scene (a built-in scene or scene file, needed for /park) or "
                              "map_file (a Nav2 map YAML, goals only)")
        if self.scene and self.map_file:
            raise ConfigError(f"give exactly one of scene and map_file: both are set (scene "
                              f"{self.scene!r}, map_file {self.map_file!r}); keep scene to "
                              "park, or map_file to drive goals on a Nav2 map")
        if not all(math.isfinite(v) for v in self.initial_pose):
            raise ConfigError(f"initial_pose: values must be finite, got {self.initial_pose}")


def node_params_from_mapping(data: Any, source: str = "<params>", node_name: str = "ackernav"
                             ) -> tuple[Ros2Options, MissionNodeOptions]:
    """Both records from ``{node: {ros__parameters: {...}}}`` or a flat mapping."""
    if not isinstance(data, Mapping):
        raise ConfigError(f"{source}: expected a mapping of parameters, got "
                          f"{type(data).__name__}")
    section = ""
    if node_name in data or "/**" in data:
        key = node_name if node_name in data else "/**"
        node = data[key]
        if not isinstance(node, Mapping) or set(node) != {"ros__parameters"}:
            raise ConfigError(f"{source}: {key}: expected only 'ros__parameters' under the "
                              "node name")
        extra = sorted(set(data) - {key})
        if extra:
            raise ConfigError(f"{source}: {extra[0]}: parameters for another node; this file "
                              f"configures '{key}'")
        data, section = node["ros__parameters"], f"{key}.ros__parameters"
        if not isinstance(data, Mapping):
            raise ConfigError(f"{source}: {section} must be a mapping")
    ros_keys = {f.name for f in dataclasses.fields(Ros2Options)}
    mission_keys = {f.name for f in dataclasses.fields(MissionNodeOptions)}
    unknown = sorted(set(data) - ros_keys - mission_keys)
    if unknown:
        raise ConfigError(f"{source}: {section + '.' if section else ''}{unknown[0]}: unknown "
                          "parameter; allowed: " + ", ".join(sorted(ros_keys | mission_keys)))
    ros = from_mapping(Ros2Options, {k: v for k, v in data.items() if k in ros_keys},
                       source=source, section=section)
    mission = from_mapping(MissionNodeOptions,
                           {k: v for k, v in data.items() if k in mission_keys},
                           source=source, section=section)
    return ros, mission


def load_node_params(path: str | Path, node_name: str = "ackernav"
                     ) -> tuple[Ros2Options, MissionNodeOptions]:
    """Read and validate a parameters YAML (see ``config/ros2_node.yaml``)."""
    return node_params_from_mapping(load_yaml(path), str(path), node_name)
