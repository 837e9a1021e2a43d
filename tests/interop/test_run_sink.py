"""RunSink: a simulated few seconds of a run recorded and read back with open_bag (topics,
counts, rate limits, values), a bag that opens after an exception, and the no-op sink."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("rosbags")

from ackernav.config import from_mapping
from ackernav.errors import ConfigError
from ackernav.geometry.se2 import Pose2D
from ackernav.interop.bag import BagError, open_bag
from ackernav.interop.run_sink import RunSink, RunSinkOptions
from ackernav.maps.grid import Costmap2D, GridGeometry, OccupancyGrid
from ackernav.planning.path import Path as PlanPath
from ackernav.robot.interface import LaserScan, Odometry
from ackernav.robot.profile import load_profile

S = 1_000_000_000


@dataclass(frozen=True)
class DetectedSlot:
    """A slot record as the detector reports it (only what RunSink needs)."""

    pose: Pose2D
    length_m: float
    depth_m: float


def _scan(stamp: int) -> LaserScan:
    ranges = np.linspace(0.5, 12.0, 1081).astype(np.float32)
    ranges[7] = np.inf
    return LaserScan(stamp, -2.356, 2.356, 4.712 / 1080, 0.0, 0.025, 0.1, 30.0, ranges)


def _grid(costmap: bool) -> OccupancyGrid | Costmap2D:
    g = GridGeometry(30, 20, 0.05, -1.0, -0.5, "map" if not costmap else "odom")
    if costmap:
        data = np.zeros((20, 30), np.uint8)
        data[2, 3], data[4, 5], data[6, 7], data[8, 9] = 254, 253, 255, 128
        return Costmap2D(g, data)
    occ = np.zeros((20, 30), np.int8)
    occ[0, :] = 100
    return OccupancyGrid(g, occ)


def _simulate(sink: RunSink, seconds: int = 3) -> None:
    """40 Hz scans, 50 Hz odom/tf, 20 Hz commands, footprints and costmaps, 1 Hz plans."""
    profile = load_profile("hunter2")
    sink.static_tf(profile, 0)
    plan = PlanPath.from_poses(np.column_stack([np.linspace(0, 5, 40), np.zeros(40),
                                                np.zeros(40)]))
    slots = [DetectedSlot(Pose2D(4.0, 2.0, 0.0), 2.0, 1.1)]
    for ms in range(0, seconds * 1000, 5):
        stamp = ms * 1_000_000
        pose = np.array([ms / 1000.0, 0.0, 0.0])
        if ms % 25 == 0:
            sink.scan(stamp, _scan(stamp))
        if ms % 20 == 0:
            sink.odom(stamp, Odometry(stamp, pose[0], 0.0, 0.0, 1.0, 0.0, 0.0))
            sink.tf(stamp, np.zeros(3), pose)
        if ms % 50 == 0:
            sink.cmd_vel(stamp, 1.0, 0.1)
            sink.footprint(stamp, pose, profile.footprint)
            sink.costmap(stamp, _grid(True), "/local_costmap/costmap")  # 20 Hz in, 1 Hz out
            sink.grid(stamp, _grid(False))                               # /map once
            sink.slots(stamp, slots)                                     # unchanged: once
        if ms % 1000 == 0:
            sink.path(stamp, plan)
            sink.path(stamp, plan, "/local_plan")
            sink.costmap(stamp, _grid(True), "/global_costmap/costmap")
            sink.amcl_pose(stamp, pose, np.diag([0.01, 0.02, 0.003]))
    sink.slots(seconds * S, [*slots, DetectedSlot(Pose2D(7.0, 2.0, 0.1), 2.2, 1.1)])
    sink.event(seconds * S, "parked")


EXPECTED = {"/scan": 120, "/odom": 150, "/tf": 150, "/tf_static": 1, "/cmd_vel": 60,
            "/footprint": 60, "/local_costmap/costmap": 3, "/global_costmap/costmap": 3,
            "/map": 1, "/plan": 3, "/local_plan": 3, "/amcl_pose": 3, "/parking/slots": 2,
            "/events": 1}


def test_records_a_bag_whose_topics_and_counts_read_back(tmp_path: Path) -> None:
    with RunSink(tmp_path / "run1") as sink:
        _simulate(sink)
    assert sink.bag_path == tmp_path / "run1" / "run"
    assert sink.mcap_path is not None and sink.mcap_path.exists()
    assert sink.counts == EXPECTED
    with open_bag(sink.bag_path) as bag:
        info = bag.info()
        counts = {t.name: t.count for t in info.topics}
        assert counts == EXPECTED
        assert bag.topics["/footprint"] == "geometry_msgs/msg/PolygonStamped"
        assert bag.topics["/parking/slots"] == "visualization_msgs/msg/MarkerArray"
        scans = list(bag.scans())
        assert [s.stamp_ns for s in scans[:3]] == [0, 25_000_000, 50_000_000]
        np.testing.assert_array_equal(scans[1].ranges, _scan(0).ranges)
        laser = [t for t in bag.transforms("/tf_static")]
        mount = load_profile("hunter2").laser_mount
        assert (laser[0].frame_id, laser[0].child_frame_id) == ("base_link", "laser_link")
        assert laser[0].x == pytest.approx(mount.x_m) and laser[0].z == pytest.approx(mount.z_m)
        edges = [(t.frame_id, t.child_frame_id) for t in bag.transforms()][:2]
        assert edges == [("map", "odom"), ("odom", "base_link")]
        stamps = [s for s, _ in bag.messages("/local_costmap/costmap")]
        assert stamps == [0, S, 2 * S]
        _, costmap = next(iter(bag.messages("/local_costmap/costmap")))
        values = np.asarray(costmap.data).reshape(20, 30)
        assert (values[2, 3], values[4, 5], values[6, 7], values[0, 0]) == (100, 99, -1, 0)
        assert values[8, 9] == 1 + 97 * 127 // 251
        arrays = [m for _, m in bag.messages("/parking/slots")]
        assert arrays[0].markers[0].action == 3  # DELETEALL first
        assert len(arrays[0].markers) == 3 and len(arrays[1].markers) == 5
        outline = np.array([(p.x, p.y) for p in arrays[0].markers[1].points])
        assert outline.min(axis=0) == pytest.approx([3.0, 1.45])
        assert outline.max(axis=0) == pytest.approx([5.0, 2.55])
        _, events = next(iter(bag.messages("/events")))
        assert events.markers[0].text == "parked"
        assert events.markers[0].pose.position.x == pytest.approx(2.95)  # last footprint pose


def test_an_exception_inside_leaves_a_bag_that_opens(tmp_path: Path) -> None:
    with pytest.raises(RuntimeError, match="boom"), RunSink(tmp_path) as sink:
        _simulate(sink, seconds=1)
        raise RuntimeError("boom")
    assert sink.bag_path is not None
    with open_bag(sink.bag_path) as bag:
        counts = {t.name: t.count for t in bag.info().topics}
    assert counts["/scan"] == 40 and counts["/odom"] == 50


def test_a_second_run_into_the_same_folder_replaces_the_bag(tmp_path: Path) -> None:
    with RunSink(tmp_path) as sink:
        _simulate(sink, seconds=2)
    with RunSink(tmp_path) as sink:
        _simulate(sink, seconds=1)
    assert sink.bag_path is not None
    with open_bag(sink.bag_path) as bag:
        counts = {t.name: t.count for t in bag.info().topics}
    assert counts["/scan"] == 40


def test_a_bag_folder_holding_other_files_is_not_touched(tmp_path: Path) -> None:
    (tmp_path / "run").mkdir()
    keep = tmp_path / "run" / "notes.txt"
    keep.write_text("mine")
    with pytest.raises(BagError, match="cannot create bag"):
        RunSink(tmp_path)
    assert keep.read_text() == "mine"


def test_noop_sink_does_nothing(tmp_path: Path) -> None:
    for sink in (RunSink(None), RunSink(tmp_path / "off", record=False)):
        assert not sink.enabled
        with sink:
            _simulate(sink, seconds=1)
        assert sink.counts == {} and sink.bag_path is None and sink.mcap_path is None
    assert list(tmp_path.iterdir()) == []


def test_calls_after_close_do_nothing(tmp_path: Path) -> None:
    sink = RunSink(tmp_path)
    sink.cmd_vel(0, 1.0, 0.0)
    sink.close()
    sink.cmd_vel(S, 1.0, 0.0)
    sink.close()
    assert sink.counts == {"/cmd_vel": 1}


def test_rate_limits_follow_the_options(tmp_path: Path) -> None:
    options = from_mapping(RunSinkOptions, {"costmap_period_s": 0.0, "map_once": False,
                                            "map_period_s": 2.0, "scan_period_s": 0.1})
    with RunSink(tmp_path, options=options) as sink:
        for k in range(10):
            stamp = k * 500_000_000
            sink.costmap(stamp, _grid(True), "/local_costmap/costmap")
            sink.grid(stamp, _grid(False))
            for j in range(4):
                sink.scan(stamp + j * 25_000_000, _scan(0))
    assert sink.counts == {"/local_costmap/costmap": 10, "/map": 3, "/scan": 10}


def test_options_are_validated() -> None:
    with pytest.raises(ConfigError, match="costmap_period"):
        from_mapping(RunSinkOptions, {"costmap_period_s": -1.0}, source="sink.yaml")
    with pytest.raises(ConfigError, match="bogus"):
        from_mapping(RunSinkOptions, {"bogus": 1}, source="sink.yaml")


def test_direct_cdr_is_byte_equal_to_rosbags() -> None:
    from ackernav.interop._run_sink_cdr import (
        laser_scan_cdr,
        odometry_cdr,
        path_cdr,
        tf_cdr,
        twist_cdr,
    )
    from ackernav.interop.ros2.messages import (
        Transform,
        laser_scan_to_msg,
        odometry_to_msg,
        path_to_msg,
        tf_to_msg,
        twist_to_msg,
        typestore,
    )
    from ackernav.robot.interface import Twist

    ts = typestore()

    def ref(msg: object, msgtype: str) -> bytes:
        return bytes(ts.serialize_cdr(msg, msgtype))

    rng = np.random.default_rng(3)
    stamp = 12 * S + 345_678_901
    for frame in ("laser", "laser_link", "l"):  # string lengths move the alignment
        scan = LaserScan(stamp, -2.1, 2.1, 0.01, 1e-5, 0.025, 0.1, 30.0,
                         rng.uniform(0, 30, 421).astype(np.float32),
                         rng.uniform(0, 1, 421).astype(np.float32), frame)
        assert laser_scan_cdr(scan) == ref(laser_scan_to_msg(scan), "sensor_msgs/msg/LaserScan")
    odom = Odometry(stamp, 1.25, -3.5, 2.9, 0.7, -0.2, 0.1)
    for frames in (("odom", "base_link"), ("o", "b"), ("odom_frame", "base")):
        assert odometry_cdr(odom, *frames) == ref(odometry_to_msg(odom, *frames),
                                                  "nav_msgs/msg/Odometry")
    edges = [Transform(stamp, "map", "odom", 0.5, -0.25, 3.0),
             Transform(stamp + 1, "odom", "base_link", 10.0, 2.0, -1.0, 0.3),
             Transform(stamp, "base_link", "laser_link", 0.3, 0.0, 0.0, 0.2)]
    for k in range(len(edges) + 1):
        assert tf_cdr(edges[:k]) == ref(tf_to_msg(edges[:k]), "tf2_msgs/msg/TFMessage")
    assert twist_cdr(0.8, -0.3) == ref(twist_to_msg(Twist(0.8, -0.3)),
                                       "geometry_msgs/msg/Twist")
    for n, frame in ((0, "map"), (1, "map"), (2, "odom"), (37, "map_x"), (5, "ma")):
        poses = np.column_stack([rng.uniform(-50, 50, (n, 2)), rng.uniform(-3.1, 3.1, n)])
        path = PlanPath.from_poses(poses, frame_id=frame)
        assert path_cdr(path, stamp) == ref(path_to_msg(path, stamp), "nav_msgs/msg/Path")


@pytest.mark.parametrize("name", ["rpp", "mppi"])
def test_navigation_records_local_plan_amcl_pose_and_events(tmp_path: Path, name: str) -> None:
    from types import SimpleNamespace

    from ackernav.control import make_controller
    from ackernav.localization.records import PoseEstimate

    prof = load_profile("hunter2")
    ctrl: Any = make_controller(name, prof, None, {}, rng=np.random.default_rng(0))
    assert ctrl.local_plan is None
    xs = np.linspace(0.0, 8.0, 161)
    ctrl.set_plan(PlanPath.from_poses(np.column_stack([xs, np.zeros_like(xs), 0 * xs])))
    local = ctrl.local_plan
    assert local is not None and local.poses[0, 0] == pytest.approx(0.0)
    o = ctrl.options  # RPP: the max lookahead; MPPI: the horizon's reach (or prune distance)
    expect = (o.max_lookahead_dist if name == "rpp" else
              max(o.prune_distance, o.vx_max * o.model_dt * o.time_steps + 0.5))
    assert local.length_m == pytest.approx(expect, abs=0.06)
    nav = SimpleNamespace(controller=ctrl, events=[SimpleNamespace(kind="plan"),
                                                   SimpleNamespace(kind="start")])
    cov = np.array([[0.01, 0.002, 0.0], [0.002, 0.02, 0.0], [0.0, 0.0, 0.003]])
    src = SimpleNamespace(name="amcl", last=PoseEstimate(Pose2D(1.0, 2.0, 0.1), cov, 500, True,
                                                         5))
    with RunSink(tmp_path) as sink:
        sink.navigation(10, nav, src, np.zeros(3))
        sink.navigation(20, nav, src, np.zeros(3))     # same estimate, no new event
        nav.events.append(SimpleNamespace(kind="goal_reached"))
        sink.navigation(30, nav, src, np.array([5.0, 0.0, 0.0]))  # far from the local plan
        sink.navigation(40, nav, SimpleNamespace(name="odometry", last=None))
    assert sink.counts == {"/local_plan": 3, "/amcl_pose": 1, "/events": 2}
    with open_bag(sink.bag_path) as bag:
        (t, m), = list(bag.messages("/amcl_pose"))
        assert t == 5 and m.pose.pose.position.x == 1.0 and m.pose.pose.position.y == 2.0
        c6 = np.asarray(m.pose.covariance).reshape(6, 6)
        np.testing.assert_allclose(c6[np.ix_([0, 1, 5], [0, 1, 5])], cov)
        paths = [p for _, p in bag.messages("/local_plan")]
        assert len(paths[0].poses) == len(local)
        texts = [mk.text for mk in list(bag.messages("/events"))[-1][1].markers]
        assert texts == ["start", "goal_reached"]
