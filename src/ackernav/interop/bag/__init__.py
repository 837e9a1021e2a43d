"""Bags without ROS: read rosbag2 / ROS 1 bags into records, record runs as rosbag2 MCAP."""

from ackernav.interop.bag.drive import BagDrive, read_drive
from ackernav.interop.bag.errors import (
    BagError,
    BagOpenError,
    TopicNotFoundError,
    UnknownMessageTypeError,
)
from ackernav.interop.bag.reader import BagInfo, BagReader, TopicInfo, open_bag
from ackernav.interop.bag.recorder import BagRecorder, bag_folder
from ackernav.interop.bag.repair import repair_bag

__all__ = [
    "BagDrive",
    "BagError",
    "BagInfo",
    "BagOpenError",
    "BagReader",
    "BagRecorder",
    "TopicInfo",
    "TopicNotFoundError",
    "UnknownMessageTypeError",
    "bag_folder",
    "open_bag",
    "read_drive",
    "repair_bag",
]
