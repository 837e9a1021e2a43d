"""The ackernav ROS 2 node: goals on /goal_pose run :func:`ackernav.missions.live.drive`,
parking requests on /park run :func:`ackernav.missions.live_park.park_on_robot`, on the
robot behind /cmd_vel and /odom (hunter_ros2), with /scan from urg_node. The node only
converts and forwards: /plan, /amcl_pose and map -> odom come from the mission's ticks
(:class:`RosSink`), each mission's summary goes out as JSON on the status topic.

Run it with ``python -m ackernav.interop.ros2.mission_node config/ros2_node.yaml`` after
sourcing ROS 2 Humble. /park takes ``right`` / ``left`` (search that side), a slot name of
the scene, or ``x,y,yaw,length,depth`` (a known slot, map frame, yaw along the row).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ackernav.errors import AckernavError, ConfigError
from ackernav.geometry.se2 import Pose2D, compose
from ackernav.interop.ros2.params import MissionNodeOptions

if TYPE_CHECKING:
    from ackernav.interop.ros2.node import RosBridge
    from ackernav.robot.interface import Robot

__all__ = ["MissionNode", "RosSink", "main", "parse_park_request"]


class RosSink:
    """The RunSink interface of the missions, publishing what the ROS graph needs: /plan
    (each new plan), /amcl_pose and map -> odom (each tick); the rest is not republished."""

    def __init__(self, bridge: RosBridge) -> None:
        self.bridge = bridge
        self._path: Any = None
        self.counts = {"plan": 0, "amcl_pose": 0, "tf": 0}

    def path(self, stamp_ns: int, path: Any, topic: str = "/plan") -> None:
        """A plan, once per plan."""
        if path is not self._path:
            self._path = path
            self.bridge.publish_plan(path)
            self.counts["plan"] += 1

    def tf(self, stamp_ns: int, map_to_odom: NDArray[np.float64],
           odom_pose: NDArray[np.float64]) -> None:
        """The pose estimate on /amcl_pose and map -> odom on /tf."""
        pose = compose(np.asarray(map_to_odom, dtype=float), np.asarray(odom_pose, dtype=float))
        self.bridge.publish_amcl_pose(pose, np.zeros((3, 3)))
        self.bridge.publish_map_to_odom(map_to_odom)
        self.counts["amcl_pose"] += 1
        self.counts["tf"] += 1

    def static_tf(self, *args: Any, **kw: Any) -> None:
        """base_link -> laser_link is the user's static_transform_publisher."""

    def scan(self, *args: Any) -> None:
        """/scan is urg_node's."""

    def odom(self, *args: Any) -> None:
        """/odom is the driver's."""

    def cmd_vel(self, *args: Any) -> None:
        """/cmd_vel is published by the robot itself (Ros2Robot.step)."""

    def footprint(self, *args: Any) -> None:
        """Not published."""

    def grid(self, *args: Any) -> None:
        """Not published."""

    def costmap(self, *args: Any) -> None:
        """Not published."""

    def slots(self, *args: Any) -> None:
        """Not published."""


def parse_park_request(text: str, world: Any, default_side: str
                       ) -> tuple[str, tuple[float, float, float, float, float] | None]:
    """(side, known slot or None) of a /park string."""
    t = text.strip()
    if t in ("left", "right"):
        return t, None
    if "," in t:
        try:
            x, y, yaw, length, depth = (float(v) for v in t.split(","))
        except ValueError:
            raise ConfigError(f"/park {text!r}: expected five numbers x,y,yaw,length,depth"
                              ) from None
        if not all(math.isfinite(v) for v in (x, y, yaw)) or not (length > 0 and depth > 0):
            raise ConfigError(f"/park {text!r}: finite pose and positive length and depth")
        return default_side, (x, y, yaw, length, depth)
    for row in world.parking_rows:
        for s in row.slots:
            if s.name == t:
                yaw = s.pose.yaw if row.side == "right" else s.pose.yaw + math.pi
                return row.side, (s.pose.x, s.pose.y, yaw, s.length_m, s.depth_m)
    raise ConfigError(f"/park {text!r}: expected left, right, x,y,yaw,length,depth or a slot "
                      f"name of {world.name}")


class MissionNode:
    """Pending goals and parking requests of a RosBridge, run one at a time on ``robot``."""

    def __init__(self, bridge: RosBridge, options: MissionNodeOptions,
                 robot: Robot | None = None) -> None:
        from ackernav.interop.ros2.node import Ros2Robot
        from ackernav.robot.profile import load_profile

        self.bridge = bridge
        self.options = options
        self.profile = load_profile(options.profile)
        self.world: Any = None
        if options.scene:
            from ackernav.world import load_world

            self.world = load_world(options.scene)
            self.map: Any = self.world
        else:
            from ackernav.missions.live import load_static_map

            self.map = load_static_map(options.map_file)
        self.robot = robot if robot is not None else Ros2Robot(self.profile, bridge)
        self.pose = Pose2D(*options.initial_pose)
        self.sink = RosSink(bridge)
        self.summaries: list[dict[str, Any]] = []

    def _stack_options(self) -> Any:
        from ackernav.config import from_mapping
        from ackernav.missions.stack import StackOptions

        o = self.options
        return from_mapping(StackOptions, {
            "controller": o.controller, "pose_source": o.pose_source, "perturb_start": False,
            "inflation_radius_m": o.inflation_radius_m,
            "controller_overrides": (("desired_linear_vel", o.desired_linear_vel),)
            if o.controller == "rpp" else ()}, source="ros2 node")

    def navigate(self, goal: Pose2D) -> dict[str, Any]:
        """Drive to ``goal`` (map frame) from the current estimate."""
        from ackernav.missions.live import drive

        s = drive(self.robot, self.map, goal, self._stack_options(), initial_pose=self.pose,
                  seed=self.options.seed, sink=self.sink, max_time_s=self.options.max_time_s)
        self.pose = Pose2D(*s["final_pose_estimate"])
        return s

    def park(self, text: str) -> dict[str, Any]:
        """Run the parking mission of a /park request from the current estimate."""
        from ackernav.missions.live_park import park_on_robot
        from ackernav.missions.park import ParkingRequest

        if self.world is None:
            raise ConfigError("/park: parking needs a scene (its parking rows and aisle); the "
                              "node runs on map_file only")
        side, slot = parse_park_request(text, self.world, self.options.park_side)
        req = ParkingRequest(self.world, self.profile, side,  # type: ignore[arg-type]
                             method=self.options.park_method,  # type: ignore[arg-type]
                             pose_source=self.options.pose_source, seed=self.options.seed,
                             slot=slot, max_time_s=self.options.max_time_s,
                             search_speed_mps=min(0.4, self.options.desired_linear_vel))
        s = park_on_robot(self.robot, req, initial_pose=self.pose, sink=self.sink)
        self.pose = Pose2D(*s["final_pose_estimate"])
        return s

    def poll(self) -> dict[str, Any] | None:
        """Run the oldest pending request, if any; publish and return its summary. Errors
        stop the robot (the missions do) and are reported, not raised."""
        goal = self.bridge.pop_goal()
        text = None if goal is not None else self.bridge.pop_park_request()
        if goal is None and text is None:
            return None
        try:
            if goal is not None:
                _, frame, xyz = goal
                want = self.bridge.options.map_frame_id
                if frame not in (want, ""):
                    raise ConfigError(f"goal in frame '{frame}': send goals in '{want}'")
                s = {"request": "goal", **self.navigate(Pose2D(*(float(v) for v in xyz)))}
            else:
                s = {"request": f"park {text}", **self.park(str(text))}
        except AckernavError as exc:
            s = {"request": "goal" if goal is not None else f"park {text}", "error": str(exc)}
            self.bridge.log(f"ackernav: {exc}", error=True)
        self.bridge.publish_status(s)
        self.summaries.append(s)
        return s

    def spin(self, idle_s: float = 0.1) -> None:
        """Serve requests until interrupted."""
        while True:
            if self.poll() is None:
                self.bridge.clock.sleep(idle_s)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m ackernav.interop.ros2.mission_node PARAMS.yaml``."""
    from ackernav.interop.ros2.node import RosBridge
    from ackernav.interop.ros2.params import load_node_params

    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 1:
        print("usage: python -m ackernav.interop.ros2.mission_node PARAMS.yaml",
              file=sys.stderr)
        return 2
    try:
        ros, mission = load_node_params(args[0])
        from ackernav.robot.profile import load_profile

        bridge = RosBridge(ros, load_profile(mission.profile))
    except AckernavError as exc:
        print(f"ackernav: error: {exc}", file=sys.stderr)
        return 2
    try:
        MissionNode(bridge, mission).spin()
    except KeyboardInterrupt:
        pass
    except AckernavError as exc:
        print(f"ackernav: error: {exc}", file=sys.stderr)
        return 1
    finally:
        bridge.close()
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
