"""Message conversions against rosbags' ROS 2 Humble types (no ROS needed): CDR round trips
and record round trips."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ackernav.interop.ros2 import messages as m
from ackernav.robot.interface import LaserScan, Odometry, Twist


def _cdr(msg: object, name: str) -> object:
    ts = m.typestore()
    return ts.deserialize_cdr(ts.serialize_cdr(msg, name), name)


@settings(deadline=None)   # the first call builds rosbags' typestore (hundreds of ms)
@given(st.integers(0, 2**62))
def test_stamps_round_trip(ns: int) -> None:
    assert m.stamp_from_msg(m.time_msg(ns)) == ns


@settings(deadline=None)
@given(st.floats(-math.pi + 1e-9, math.pi))
def test_yaw_quaternion_round_trip(yaw: float) -> None:
    assert m.yaw_from_quaternion(m.quaternion_from_yaw(yaw)) == pytest.approx(yaw, abs=1e-12)


def test_laser_scan_round_trip_keeps_inf_and_nan() -> None:
    r = np.array([0.5, np.inf, np.nan, 29.9], np.float32)
    scan = LaserScan(123_456_789_012, -2.356194, 2.356194, 0.0043633, 0.0, 0.025, 0.1, 30.0,
                     r, np.ones(4, np.float32))
    back = m.laser_scan_from_msg(_cdr(m.laser_scan_to_msg(scan), "sensor_msgs/msg/LaserScan"))
    assert back.stamp_ns == scan.stamp_ns and back.frame_id == "laser_link"
    assert np.array_equal(back.ranges, r, equal_nan=True)
    assert back.angle_increment == pytest.approx(0.0043633, rel=1e-7)


def test_odometry_and_twist_round_trip() -> None:
    odom = Odometry(5, 1.0, -2.0, 0.7, 0.5, 0.25, 0.3)
    back = m.odometry_from_msg(_cdr(m.odometry_to_msg(odom), "nav_msgs/msg/Odometry"), 0.65)
    assert (back.x, back.y, back.v_mps, back.omega_radps) == (1.0, -2.0, 0.5, 0.25)
    assert back.yaw == pytest.approx(0.7)
    assert back.steer_rad == pytest.approx(math.atan(0.65 * 0.25 / 0.5))
    tw = m.twist_from_msg(_cdr(m.twist_to_msg(Twist(-0.3, 0.2)), "geometry_msgs/msg/Twist"))
    assert tw == Twist(-0.3, 0.2)


def test_tf_and_amcl_pose_round_trip() -> None:
    tfs = [m.Transform(9, "map", "odom", 1.0, 2.0, -3.0), m.Transform(9, "odom", "base_link",
                                                                    0.5, 0.0, 0.1)]
    back = m.tf_from_msg(_cdr(m.tf_to_msg(tfs), "tf2_msgs/msg/TFMessage"))
    assert [(t.frame_id, t.child_frame_id) for t in back] == [("map", "odom"),
                                                              ("odom", "base_link")]
    assert back[0].yaw == pytest.approx(-3.0)
    cov = np.array([[0.1, 0.01, 0.0], [0.01, 0.2, 0.0], [0.0, 0.0, 0.05]])
    msg = m.pose_with_covariance_to_msg(11, (1.0, 2.0, 0.3), cov)
    stamp, pose, cov_back = m.pose_with_covariance_from_msg(
        _cdr(msg, "geometry_msgs/msg/PoseWithCovarianceStamped"))
    assert stamp == 11 and np.allclose(pose, [1.0, 2.0, 0.3])
    assert np.array_equal(cov_back, cov)
    assert msg.pose.covariance[35] == 0.05  # yaw variance is the (5, 5) entry


def test_costmap_translation_matches_nav2() -> None:
    values = m.costmap_to_occupancy_values(np.array([0, 1, 128, 252, 253, 254, 255]))
    assert values.tolist() == [0, 1, 50, 98, 99, 100, -1]


def test_path_directions_are_inferred() -> None:
    path_mod = pytest.importorskip("ackernav.planning.path")
    poses = np.array([[0, 0, 0], [0.5, 0, 0], [1.0, 0, 0], [0.5, 0, 0], [0.0, 0, 0]], float)
    plan = path_mod.Path.from_poses(poses, np.array([1, 1, 1, -1, -1], np.int8))
    back = m.path_from_msg(_cdr(m.path_to_msg(plan, 3), "nav_msgs/msg/Path"))
    assert back.direction.tolist() == [1, 1, 1, -1, -1]
    assert back.cusps == 1


def test_footprint_and_slot_markers() -> None:
    from ackernav.geometry.footprint import Footprint
    from ackernav.geometry.se2 import Pose2D
    from ackernav.world.model import Slot

    fp = Footprint(0.98, 0.745, 0.165)
    msg = _cdr(m.footprint_to_msg(1, (0.0, 0.0, 0.0), fp), "geometry_msgs/msg/PolygonStamped")
    xs = sorted(p.x for p in msg.polygon.points)  # type: ignore[attr-defined]
    assert xs[0] == pytest.approx(-0.165) and xs[-1] == pytest.approx(0.815)
    slots = [Slot("L1", "left", 0, Pose2D(1.0, 2.0, 0.0), 2.125, 1.0)]
    arr = _cdr(m.slot_markers(slots, 4), "visualization_msgs/msg/MarkerArray")
    outline, name = arr.markers  # type: ignore[attr-defined]
    assert len(outline.points) == 5 and name.text == "L1"
    assert outline.color.g == pytest.approx(0.8)
