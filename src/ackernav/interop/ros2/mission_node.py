"""The ackernav ROS 2 node: goals on /goal_pose run :func:`ackernav.missions.goto.drive`,
parking requests on /park run :func:`ackernav.missions.park.park_on_robot`, on the
robot behind /cmd_vel and /odom (hunter_ros2), with /scan from urg_node. The node only
converts and forwards: /plan, /amcl_pose and map -> odom come from the mission's ticks
(:class:`RosSink`), each mission's summary goes out as JSON on the status topic (an error
as ``{"outcome": "error", "error": ..., "pose_estimate": ...}``). The pose is kept on every
tick, so a request after a failed mission starts where the robot is.

Run it with ``python -m ackernav.interop.ros2.mission_node config/ros2_node.yaml`` after
sourcing ROS 2 Humble. /park takes ``right`` / ``left`` (search that side), a slot name of
the scene, or ``x,y,yaw,length,depth`` (a known slot, map frame, yaw along the row).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ackernav.errors import AckernavError, ConfigError
from ackernav.geometry.se2 import Pose2D, compose, relative
from ackernav.interop.ros2.params import MissionNodeOptions
from ackernav.parking.slot_spec import SlotSpec, check_slot_geometry, parse_slot

if TYPE_CHECKING:
    from ackernav.interop.ros2.node import RosBridge
    from ackernav.robot.interface import Observation, Robot

__all__ = ["MissionNode", "RosSink", "main", "parse_park_request"]


class RosSink:
    """The RunSink interface of the missions, publishing what the ROS graph needs: /plan
    (each new plan), /amcl_pose and map -> odom (each tick); the rest is not republished.

    /amcl_pose is the pose the navigator drove on (``map -> odom`` of the tick composed with
    odometry: AMCL's pose, scan-refined and smoothed where the mission refines it) with the
    pose source's covariance: AMCL's last estimate when the mission reports its pose source
    through :meth:`navigation`, zeros before that (and for odometry, whose covariance is
    zero)."""

    def __init__(self, bridge: RosBridge) -> None:
        self.bridge = bridge
        self._path: Any = None
        self.covariance = np.zeros((3, 3))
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
        self.bridge.publish_amcl_pose(pose, self.covariance)
        self.bridge.publish_map_to_odom(map_to_odom)
        self.counts["amcl_pose"] += 1
        self.counts["tf"] += 1

    def navigation(self, stamp_ns: int, navigator: Any, pose_source: Any = None,
                   pose: Any = None) -> None:
        """Keep the pose source's newest covariance (its ``last`` PoseEstimate) for
        /amcl_pose; the navigator's plans come through :meth:`path`."""
        est = getattr(pose_source, "last", None)
        cov = getattr(est, "covariance", None)
        if cov is not None:
            c = np.asarray(cov, dtype=float).reshape(3, 3)
            if np.all(np.isfinite(c)):
                self.covariance = c.copy()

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

    def event(self, *args: Any) -> None:
        """Not published (the node reports on its status topic)."""


def parse_park_request(text: str, world: Any, default_side: str
                       ) -> tuple[str, SlotSpec | None]:
    """(side, known slot or None) of a /park string; a given slot is checked as ``park
    --slot`` checks it (:mod:`ackernav.parking.slot_spec`)."""
    t = text.strip()
    if t in ("left", "right"):
        return t, None
    if "," in t:
        slot = parse_slot(t, "/park")
        check_slot_geometry(world, slot, "/park")
        return default_side, slot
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
            from ackernav.missions.common import load_static_map

            self.map = load_static_map(options.map_file)
        self.robot = robot if robot is not None else Ros2Robot(self.profile, bridge)
        self.pose = Pose2D(*options.initial_pose)
        # (map pose, odometry pose) of the newest estimate: each tick's, or a summary's.
        self._anchor: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None
        self.sink = RosSink(bridge)
        self.summaries: list[dict[str, Any]] = []

    def _odom_pose(self) -> NDArray[np.float64] | None:
        odom = self.bridge.odom
        return None if odom is None else np.asarray(odom.pose, dtype=float).copy()

    def _on_tick(self, t: float, obs: Observation, pose: NDArray[np.float64],
                 cmd: Any) -> None:
        """The missions' ``on_tick``: the pose is current on every tick."""
        p = np.asarray(pose, dtype=float).copy()
        self._anchor = (p, np.asarray(obs.odom.pose, dtype=float).copy())
        self.pose = Pose2D.from_array(p)

    def current_pose(self) -> Pose2D:
        """The newest estimate moved on by the odometry since (the robot's start pose for
        the next request)."""
        now = self._odom_pose()
        if self._anchor is None or now is None:
            return self.pose
        pose, odom = self._anchor
        return Pose2D.from_array(compose(pose, relative(odom, now)))

    def _run(self, mission: Callable[[Pose2D], dict[str, Any]]) -> dict[str, Any]:
        """``mission(start)`` from the current pose; the pose stays current if it raises."""
        start = self.current_pose()
        self.pose = start
        now = self._odom_pose()
        self._anchor = None if now is None else (start.as_array(), now)
        try:
            s = mission(start)
        finally:
            self.pose = self.current_pose()
        self.pose = Pose2D(*s["final_pose_estimate"])
        now = self._odom_pose()
        self._anchor = None if now is None else (self.pose.as_array(), now)
        return s

    def _stack_options(self) -> Any:
        from ackernav.config import from_mapping
        from ackernav.missions.stack import StackOptions

        o = self.options
        return from_mapping(StackOptions, {
            "controller": o.controller, "pose_source": o.pose_source,
            "inflation_radius_m": o.inflation_radius_m,
            "controller_overrides": (("desired_linear_vel", o.desired_linear_vel),)
            if o.controller == "rpp" else ()}, source="ros2 node")

    def navigate(self, goal: Pose2D) -> dict[str, Any]:
        """Drive to ``goal`` (map frame) from the current estimate."""
        from ackernav.missions.goto import drive

        return self._run(lambda start: drive(
            self.robot, self.map, goal, self._stack_options(), initial_pose=start,
            seed=self.options.seed, sink=self.sink, max_time_s=self.options.max_time_s,
            on_tick=self._on_tick))

    def park(self, text: str) -> dict[str, Any]:
        """Run the parking mission of a /park request from the current estimate."""
        from ackernav.missions.common import load_static_map
        from ackernav.missions.park import (
            ParkingTask,
            ParkMissionOptions,
            aisle_goal,
            park_on_robot,
        )

        if self.world is None:
            raise ConfigError("/park: parking needs a scene (its parking rows and aisle); the "
                              "node runs on map_file only")
        side, slot = parse_park_request(text, self.world, self.options.park_side)
        task = ParkingTask(side, aisle_goal(self.world),  # type: ignore[arg-type]
                           self.options.park_method, slot)
        opts = ParkMissionOptions(search_speed_mps=min(0.4, self.options.desired_linear_vel))
        grid = load_static_map(self.world)

        def run(start: Pose2D) -> dict[str, Any]:
            s = park_on_robot(self.robot, grid, task, initial_pose=start,
                              pose_source=self.options.pose_source, seed=self.options.seed,
                              max_time_s=self.options.max_time_s, sink=self.sink,
                              on_tick=self._on_tick, options=opts)
            s["scenario"] = self.world.name
            return s

        return self._run(run)

    def poll(self) -> dict[str, Any] | None:
        """Run the oldest pending request, if any; publish and return its summary. Errors
        stop the robot (the missions do) and are reported on the status topic; ackernav's
        errors are not raised, others are after the report."""
        goal = self.bridge.pop_goal()
        text = None if goal is not None else self.bridge.pop_park_request()
        if goal is None and text is None:
            return None
        request = "goal" if goal is not None else f"park {text}"
        try:
            if goal is not None:
                _, frame, xyz = goal
                want = self.bridge.options.map_frame_id
                if frame not in (want, ""):
                    raise ConfigError(f"goal in frame '{frame}': send goals in '{want}'")
                s = {"request": "goal", **self.navigate(Pose2D(*(float(v) for v in xyz)))}
            else:
                s = {"request": f"park {text}", **self.park(str(text))}
        except Exception as exc:
            s = self._error_status(request, exc)
            self.bridge.log(s["message"], error=True)
            self.bridge.publish_status(s)
            self.summaries.append(s)
            if not isinstance(exc, AckernavError):
                raise
            return s
        self.bridge.publish_status(s)
        self.summaries.append(s)
        return s

    def _error_status(self, request: str, exc: Exception) -> dict[str, Any]:
        """The status of a request that raised: what failed, and where the next starts."""
        p = self.current_pose()
        return {"request": request, "outcome": "error", "error": str(exc),
                "error_type": type(exc).__name__, "robot_stopped": True,
                "pose_estimate": [p.x, p.y, p.yaw],
                "message": f"ackernav: {request} failed ({type(exc).__name__}): {exc}; robot "
                           f"stopped; the next request starts from ({p.x:.2f}, {p.y:.2f}, "
                           f"{math.degrees(p.yaw):.0f} deg)"}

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
