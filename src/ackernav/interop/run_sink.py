"""``RunSink``: what a mission loop calls each tick to record the run (``run/run.mcap`` in
the run folder, via BagRecorder) and to show it live (LiveView), with heavy topics
rate-limited on message stamps. With both outputs off every call returns at once."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ackernav.config import opt
from ackernav.interop._run_sink_cdr import (
    laser_scan_cdr,
    odometry_cdr,
    path_cdr,
    tf_cdr,
    twist_cdr,
)
from ackernav.interop.ros2.messages import (
    Transform,
    costmap_to_occupancy_values,
    event_markers,
    footprint_to_msg,
    header,
    msg_type,
    occupancy_grid_to_msg,
    pose_with_covariance_to_msg,
    slot_markers,
    typestore,
)

if TYPE_CHECKING:
    from ackernav.geometry.footprint import Footprint
    from ackernav.interop.bag.recorder import BagRecorder
    from ackernav.interop.foxglove.live import LiveView
    from ackernav.maps.grid import Costmap2D, OccupancyGrid
    from ackernav.planning.path import Path as PlanPath
    from ackernav.robot.interface import LaserScan, Odometry
    from ackernav.robot.profile import RobotProfile

__all__ = ["RunSink", "RunSinkOptions"]

_GRID = "nav_msgs/msg/OccupancyGrid"
_MARKERS = "visualization_msgs/msg/MarkerArray"


@dataclass(frozen=True)
class RunSinkOptions:
    """Rates of the heavy topics (periods in seconds of message stamps; 0 keeps every one)."""

    costmap_period_s: float = opt(1.0, ge=0.0, doc="at most one costmap per topic per period")
    map_once: bool = opt(True, doc="write /map only the first time")
    map_period_s: float = opt(10.0, ge=0.0, doc="/map period when map_once is false")
    scan_period_s: float = opt(0.0, ge=0.0)
    path_period_s: float = opt(0.0, ge=0.0, doc="/plan and /local_plan")
    footprint_period_s: float = opt(0.0, ge=0.0)
    slots_period_s: float = opt(0.0, ge=0.0, doc="slot markers (unchanged slots never repeat)")
    max_event_markers: int = opt(100, ge=1, doc="newest events kept on /events")
    local_plan_max_offset_m: float = opt(1.0, gt=0.0,
                                         doc="skip a /local_plan starting further away")
    flush_period_s: float = opt(1.0, gt=0.0, doc="wall time between complete MCAP chunks")
    scan_topic: str = opt("/scan")
    slots_topic: str = opt("/parking/slots")
    events_topic: str = opt("/events")


def _ns(period_s: float) -> int:
    return int(round(period_s * 1e9))


def _slot_key(slots: list[Any]) -> tuple[Any, ...]:
    return tuple((float(s.pose.x), float(s.pose.y), float(s.pose.yaw), float(s.length_m),
                  float(s.depth_m), str(getattr(s, "name", "")), bool(getattr(s, "free", True)))
                 for s in slots)


def _as_slots(records: list[Any]) -> list[Any]:
    """World ``Slot`` records for ``slot_markers`` from anything with pose/length_m/depth_m."""
    from ackernav.geometry.se2 import Pose2D
    from ackernav.world.model import Occupant, Slot

    out = []
    for i, r in enumerate(records):
        if isinstance(r, Slot):
            out.append(r)
            continue
        occupant: Occupant | None = None if bool(getattr(r, "free", True)) else "car"
        out.append(Slot(str(getattr(r, "name", f"slot{i}")), str(getattr(r, "row", "")), i,
                        Pose2D(float(r.pose.x), float(r.pose.y), float(r.pose.yaw)),
                        float(r.length_m), float(r.depth_m), occupant))
    return out


def _clear_earlier_bag(folder: Path) -> None:
    """Remove the bag an earlier run left in ``folder`` (only ``metadata.yaml`` and
    ``.mcap`` files, or nothing): a run into the same folder replaces its bag as it replaces
    the summary and pictures. A folder holding anything else is left alone (the recorder then
    refuses it with an error naming it)."""
    if not folder.is_dir():
        return
    entries = list(folder.iterdir())
    if all(e.is_file() and (e.name == "metadata.yaml" or e.suffix == ".mcap") for e in entries):
        for e in entries:
            e.unlink()
        folder.rmdir()


class RunSink:
    """Fans each tick's records out to a bag in ``out_dir/run/`` (``record`` and an
    ``out_dir``) and to ``live``; stamps are integer nanoseconds. ``close`` (or leaving the
    ``with`` block, also on an exception) finishes a bag that opens; the LiveView stays
    its owner's to close. Calls after ``close`` do nothing."""

    def __init__(self, out_dir: str | Path | None, record: bool = True,
                 live: LiveView | None = None, options: RunSinkOptions | None = None) -> None:
        self.options = options or RunSinkOptions()
        o = self.options
        self._bag: BagRecorder | None = None
        if out_dir is not None and record:
            from ackernav.interop.bag.recorder import BagRecorder, bag_folder

            Path(out_dir).mkdir(parents=True, exist_ok=True)
            folder = bag_folder(out_dir)
            _clear_earlier_bag(folder)
            self._bag = BagRecorder(folder, flush_period_s=o.flush_period_s)
        self._live = live
        self.enabled = self._bag is not None or live is not None
        self._period_ns = {"scan": _ns(o.scan_period_s), "path": _ns(o.path_period_s),
                           "costmap": _ns(o.costmap_period_s), "map": _ns(o.map_period_s),
                           "footprint": _ns(o.footprint_period_s),
                           "slots": _ns(o.slots_period_s)}
        self._last: dict[str, int] = {}
        self._last_stamp = 0
        self._pose = (0.0, 0.0)
        self._slots_key: tuple[Any, ...] | None = None
        self._events: list[tuple[int, float, float, str]] = []
        self._amcl_stamp = -1
        self._nav_events: dict[int, int] = {}
        self.counts: dict[str, int] = {}

    # Where things go -------------------------------------------------------------------------
    @property
    def bag_path(self) -> Path | None:
        """The rosbag2 folder (``run/`` with ``run.mcap`` and metadata.yaml), if recording."""
        return None if self._bag is None else self._bag.path

    @property
    def mcap_path(self) -> Path | None:
        """The .mcap file Foxglove opens, if recording."""
        return None if self._bag is None else self._bag.mcap_path

    def _due(self, topic: str, stamp_ns: int, period_ns: int) -> bool:
        last = self._last.get(topic)
        return last is None or period_ns <= 0 or stamp_ns < last or \
            stamp_ns - last >= period_ns

    def _emit(self, topic: str, msgtype: str, build: Callable[[], Any], stamp_ns: int,
              period_ns: int = 0) -> bool:
        """Build the message (CDR bytes or a typestore message) only if an output takes it,
        serialize it once for both; True if it was sent."""
        stamp = int(stamp_ns)
        if period_ns and not self._due(topic, stamp, period_ns):
            return False
        live = self._live if self._live is not None and self._live.wants(topic) else None
        if self._bag is None and live is None:
            return False
        data = build()
        if not isinstance(data, bytes):
            data = bytes(typestore().serialize_cdr(data, msgtype))
        if self._bag is not None:
            self._bag.write_raw(topic, msgtype, data, stamp)
        if live is not None:
            live.publish_raw(topic, msgtype, data, stamp)
        self._last[topic] = stamp
        self._last_stamp = max(self._last_stamp, stamp)
        self.counts[topic] = self.counts.get(topic, 0) + 1
        return True

    # The standard topics ---------------------------------------------------------------------
    def scan(self, stamp_ns: int, scan: LaserScan) -> None:
        """sensor_msgs/LaserScan on /scan (stamped with ``stamp_ns``)."""
        if not self.enabled:
            return

        if scan.stamp_ns != stamp_ns:
            scan = replace(scan, stamp_ns=int(stamp_ns))
        self._emit(self.options.scan_topic, "sensor_msgs/msg/LaserScan",
                   lambda: laser_scan_cdr(scan), stamp_ns, self._period_ns["scan"])

    def odom(self, stamp_ns: int, odom: Odometry) -> None:
        """nav_msgs/Odometry on /odom (odom -> base_link)."""
        if not self.enabled:
            return

        if odom.stamp_ns != stamp_ns:
            odom = replace(odom, stamp_ns=int(stamp_ns))
        self._emit("/odom", "nav_msgs/msg/Odometry", lambda: odometry_cdr(odom), stamp_ns)

    def tf(self, stamp_ns: int, map_to_odom: ArrayLike | None, odom_to_base: ArrayLike) -> None:
        """One /tf message: ``map -> odom`` (omitted if None) and ``odom -> base_link``."""
        if not self.enabled:
            return

        stamp = int(stamp_ns)
        edges = []
        if map_to_odom is not None:
            mx, my, myaw = (float(v) for v in np.asarray(map_to_odom, float)[:3])
            edges.append(Transform(stamp, "map", "odom", mx, my, myaw))
        ox, oy, oyaw = (float(v) for v in np.asarray(odom_to_base, float)[:3])
        edges.append(Transform(stamp, "odom", "base_link", ox, oy, oyaw))
        self._emit("/tf", "tf2_msgs/msg/TFMessage", lambda: tf_cdr(edges), stamp)

    def static_tf(self, profile: RobotProfile, stamp_ns: int | None = None) -> None:
        """/tf_static ``base_link -> laser_link`` from the profile's laser mount (stamped
        with the newest stamp seen so far unless given)."""
        if not self.enabled:
            return

        m = profile.laser_mount
        stamp = self._last_stamp if stamp_ns is None else int(stamp_ns)
        edge = Transform(stamp, "base_link", "laser_link", float(m.x_m), float(m.y_m),
                         float(m.yaw_rad), float(m.z_m))
        self._emit("/tf_static", "tf2_msgs/msg/TFMessage", lambda: tf_cdr([edge]), stamp)

    def grid(self, stamp_ns: int, grid: OccupancyGrid | Costmap2D, topic: str = "/map") -> None:
        """nav_msgs/OccupancyGrid: /map once (``map_once``), other topics as costmaps."""
        if not self.enabled:
            return
        if topic == "/map":
            if self.options.map_once and topic in self._last:
                return
            period = self._period_ns["map"]
        else:
            period = self._period_ns["costmap"]

        self._emit(topic, _GRID, lambda: occupancy_grid_to_msg(_translated(grid),
                                                                int(stamp_ns)),
                   stamp_ns, period)

    def costmap(self, stamp_ns: int, costmap: Costmap2D, topic: str) -> None:
        """A costmap as Nav2 publishes it (costs translated to 0..100, -1): at most one per
        ``costmap_period_s`` per topic (``/global_costmap/costmap``, ``/local_costmap/costmap``)."""
        if not self.enabled:
            return

        self._emit(topic, _GRID, lambda: occupancy_grid_to_msg(_translated(costmap),
                                                                int(stamp_ns)),
                   stamp_ns, self._period_ns["costmap"])

    def path(self, stamp_ns: int, path: PlanPath, topic: str = "/plan") -> None:
        """nav_msgs/Path on /plan or /local_plan."""
        if not self.enabled:
            return

        self._emit(topic, "nav_msgs/msg/Path", lambda: path_cdr(path, int(stamp_ns)),
                   stamp_ns, self._period_ns["path"])

    def cmd_vel(self, stamp_ns: int, v: float, omega: float) -> None:
        """geometry_msgs/Twist on /cmd_vel (m/s, rad/s)."""
        if not self.enabled:
            return

        self._emit("/cmd_vel", "geometry_msgs/msg/Twist",
                   lambda: twist_cdr(v, omega), stamp_ns)

    def amcl_pose(self, stamp_ns: int, pose: ArrayLike, cov: ArrayLike) -> None:
        """geometry_msgs/PoseWithCovarianceStamped on /amcl_pose (3x3 x, y, yaw covariance)."""
        if not self.enabled:
            return

        p = np.asarray(pose, float)
        self._pose = (float(p[0]), float(p[1]))
        self._emit("/amcl_pose", "geometry_msgs/msg/PoseWithCovarianceStamped",
                   lambda: pose_with_covariance_to_msg(int(stamp_ns), p, cov), stamp_ns)

    def footprint(self, stamp_ns: int, pose: ArrayLike, footprint: Footprint) -> None:
        """geometry_msgs/PolygonStamped on /footprint: the outline at a base_link map pose."""
        if not self.enabled:
            return

        p = np.asarray(pose, float)
        self._pose = (float(p[0]), float(p[1]))
        self._emit("/footprint", "geometry_msgs/msg/PolygonStamped",
                   lambda: footprint_to_msg(int(stamp_ns), p, footprint), stamp_ns,
                   self._period_ns["footprint"])

    def slots(self, stamp_ns: int, slots: Iterable[Any]) -> None:
        """Slot outlines and names as a MarkerArray (records with ``.pose`` x/y/yaw,
        ``.length_m``, ``.depth_m``; optional ``.name``, ``.free``); repeats are skipped."""
        if not self.enabled:
            return
        items = list(slots)
        key = _slot_key(items)
        if key == self._slots_key:
            return

        def build() -> Any:
            array = slot_markers(_as_slots(items), int(stamp_ns))
            return _with_delete_all(array, int(stamp_ns))

        if self._emit(self.options.slots_topic, _MARKERS, build, stamp_ns,
                      self._period_ns["slots"]):
            self._slots_key = key

    def event(self, stamp_ns: int, text: str) -> None:
        """A text marker at the newest known map pose on /events (the newest
        ``max_event_markers`` events are kept in each message)."""
        if not self.enabled:
            return

        self._events.append((int(stamp_ns), self._pose[0], self._pose[1], str(text)))
        del self._events[:-self.options.max_event_markers]
        events = list(self._events)
        self._emit(self.options.events_topic, _MARKERS, lambda: event_markers(events),
                   stamp_ns)

    def navigation(self, stamp_ns: int, navigator: Any, pose_source: Any = None,
                   pose: ArrayLike | None = None) -> None:
        """What a navigator and its pose source expose beyond the standard topics:
        ``/local_plan`` (the controller's ``local_plan``, if it has one and, given the robot's
        map ``pose``, it starts within ``local_plan_max_offset_m`` of it: a controller not
        being ticked keeps a stale one), ``/amcl_pose`` (an AMCL source's last filter update:
        mean and covariance, each once) and the navigator's new events (not plans) on
        ``/events``."""
        if not self.enabled:
            return
        local = getattr(getattr(navigator, "controller", None), "local_plan", None)
        if local is not None and len(local) >= 1:
            near = True
            if pose is not None:
                p = np.asarray(pose, float)
                near = bool(np.hypot(*(local.poses[0, :2] - p[:2]))
                            <= self.options.local_plan_max_offset_m)
            if near:
                self.path(stamp_ns, local, "/local_plan")
        est = getattr(pose_source, "last", None)
        if getattr(pose_source, "name", "") == "amcl" and est is not None:
            first = "/amcl_pose" not in self._last
            if (est.updated or first) and est.stamp_ns != self._amcl_stamp:
                self._amcl_stamp = int(est.stamp_ns)
                self.amcl_pose(int(est.stamp_ns), est.pose.as_array(), est.covariance)
        events = getattr(navigator, "events", None)
        if events is not None:
            done = self._nav_events.get(id(navigator), 0)
            for e in events[done:]:
                if e.kind != "plan":
                    self.event(stamp_ns, str(e.kind))
            self._nav_events[id(navigator)] = len(events)

    # Life cycle ------------------------------------------------------------------------------
    def close(self) -> None:
        """Finish the bag (MCAP summary and metadata.yaml); later calls do nothing."""
        self.enabled = False
        if self._bag is not None:
            self._bag.close()

    def __enter__(self) -> RunSink:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@lru_cache(maxsize=1)
def _cost_table() -> NDArray[np.int8]:
    """Nav2's cost -> occupancy translation of every uint8 cost (a lookup table)."""
    return costmap_to_occupancy_values(np.arange(256))


def _translated(grid: OccupancyGrid | Costmap2D) -> OccupancyGrid:
    """An OccupancyGrid as published: costmaps translated as Nav2 does, maps as they are."""
    from ackernav.maps.grid import Costmap2D, OccupancyGrid

    if isinstance(grid, Costmap2D):
        return OccupancyGrid(grid.geometry, _cost_table()[grid.data])
    return grid


def _with_delete_all(array: Any, stamp_ns: int) -> Any:
    """``array`` led by a DELETEALL marker, so slots that disappeared are cleared."""
    from ackernav.geometry.se2 import Pose2D
    from ackernav.world.model import Slot

    M = msg_type("visualization_msgs/msg/Marker")
    template = array.markers[0] if array.markers else slot_markers(
        [Slot("", "", 0, Pose2D(0.0, 0.0, 0.0), 1.0, 1.0)], stamp_ns).markers[0]
    clear = replace(template, header=header(stamp_ns, "map"), ns="", id=0,
                    action=M.DELETEALL, points=[], text="")
    return msg_type("visualization_msgs/msg/MarkerArray")(markers=[clear, *array.markers])
