"""One drive out of a bag, as the replaying tools need it: the scans of a topic, the odometry
(a nav_msgs/Odometry topic, or the ``odom -> base_link`` tf edge when the bag has none), the
laser mount (``base_link -> laser`` from /tf_static or /tf) and the ``map -> odom`` edges."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ackernav.interop.bag.errors import TopicNotFoundError
from ackernav.interop.bag.reader import open_bag
from ackernav.interop.ros2.messages import Transform
from ackernav.robot.interface import LaserScan, Odometry

__all__ = ["BagDrive", "read_drive"]


@dataclass(frozen=True)
class BagDrive:
    """Scans, odometry and transforms of one bag (time order); ``odometry_source`` says
    where the odometry came from, ``map_to_odom`` is empty if the bag has no such edge."""

    path: str
    scan_topic: str
    scans: tuple[LaserScan, ...]
    odometry: tuple[Odometry, ...]
    odometry_source: str
    laser_mount: tuple[float, float, float]
    map_to_odom: tuple[Transform, ...]
    topics: dict[str, str]


def _have(topics: dict[str, str]) -> str:
    return ", ".join(f"{n} ({m})" for n, m in sorted(topics.items())) or "none"


def read_drive(path: str | Path, scan_topic: str = "/scan", odom_topic: str = "/odom",
               tf_topic: str = "/tf", odom_frame: str = "odom", base_frame: str = "base_link",
               map_frame: str = "map") -> BagDrive:
    """Read one drive; a missing scan or odometry topic (and no tf to take odometry from) is a
    TopicNotFoundError naming it and listing the bag's topics."""
    with open_bag(path) as reader:
        topics = reader.topics
        if scan_topic not in topics:
            raise TopicNotFoundError(f"scan topic '{scan_topic}' is not in bag '{path}'; it "
                                     f"has: {_have(topics)}")
        scans = tuple(reader.scans(scan_topic))
        if not scans:
            raise TopicNotFoundError(f"scan topic '{scan_topic}' in bag '{path}' has no "
                                     "messages")
        tf: list[Transform] = []
        for name in ("/tf_static", tf_topic):
            if name in topics:
                tf.extend(reader.transforms(name))
        if odom_topic in topics:
            odometry = tuple(reader.odometry(odom_topic))
            source = odom_topic
        elif any(t.frame_id == odom_frame and t.child_frame_id == base_frame for t in tf):
            odometry = tuple(reader.odometry_from_tf(odom_frame, base_frame, tf_topic))
            source = f"{tf_topic} {odom_frame}->{base_frame}"
        else:
            raise TopicNotFoundError(f"odometry topic '{odom_topic}' is not in bag '{path}' "
                                     f"and no '{odom_frame}' -> '{base_frame}' transform is on "
                                     f"'{tf_topic}' to take it from; it has: {_have(topics)}")
    laser = scans[0].frame_id.lstrip("/")
    mount = (0.0, 0.0, 0.0)
    if laser not in ("", base_frame):
        edges = [t for t in tf if t.frame_id == base_frame and t.child_frame_id == laser]
        if not edges:
            raise TopicNotFoundError(f"no '{base_frame}' -> '{laser}' transform on /tf_static "
                                     f"or '{tf_topic}' in bag '{path}': the laser mount is "
                                     "unknown")
        mount = (edges[0].x, edges[0].y, edges[0].yaw)
    m2o = tuple(sorted((t for t in tf if t.frame_id == map_frame
                        and t.child_frame_id == odom_frame), key=lambda t: t.stamp_ns))
    return BagDrive(str(path), scan_topic, scans, odometry, source, mount, m2o, topics)
