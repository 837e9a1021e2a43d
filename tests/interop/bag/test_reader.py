"""Reading the real ROS 1 bag (Pioneer 3-DX, Birmingham) into records; ``bag info``."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest

from ackernav.cli import main
from ackernav.datasets import dataset
from ackernav.interop.bag import TopicNotFoundError, open_bag

BAG = dataset("bags/pioneer3dx_bham_lgfloor2/lgfloor2.bag")


def test_bag_info_lists_topics_counts_and_duration(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bag", "info", str(BAG), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["format"] == "ROS 1 bag"
    assert out["duration_s"] == pytest.approx(163.368, abs=1e-3)
    assert {t["name"]: t["count"] for t in out["topics"]} == {"/base_scan": 1640, "/tf": 3263}
    assert main(["bag", "info", str(BAG)]) == 0
    assert "/base_scan     1640  sensor_msgs/msg/LaserScan" in capsys.readouterr().out


def test_scans_into_records() -> None:
    with open_bag(BAG) as bag:
        scans = list(bag.scans("/base_scan"))
    assert len(scans) == 1640
    s = scans[0]
    assert s.frame_id == "laser" and s.ranges.size == 512 and s.ranges.dtype == np.float32
    assert s.angle_min == pytest.approx(-np.pi / 2, abs=1e-6)
    assert s.range_max == pytest.approx(5.6, abs=1e-6)
    assert all(b.stamp_ns > a.stamp_ns for a, b in itertools.pairwise(scans))
    assert s.points().shape[1] == 2 and len(s.points()) > 100


def test_odometry_from_tf_and_laser_mount() -> None:
    with open_bag(BAG) as bag:
        odom = bag.odometry_from_tf("odom", "base_link")
        mounts = [t for t in bag.transforms() if t.child_frame_id == "laser"]
        with pytest.raises(TopicNotFoundError, match="'/odom' is not in bag"):
            list(bag.odometry())
    assert len(odom) > 1500
    travelled = float(np.hypot(*np.diff(np.array([[o.x, o.y] for o in odom]), axis=0).T).sum())
    assert 5.0 < travelled < 200.0
    speeds = np.array([o.v_mps for o in odom])
    assert np.all(np.abs(speeds) < 2.0)  # a Pioneer 3-DX tops out near 1.2 m/s
    assert mounts and mounts[0].frame_id == "base_link"


def test_missing_bag_is_a_clear_cli_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                          ) -> None:
    assert main(["bag", "info", str(tmp_path / "none.mcap")]) == 2
    assert "none.mcap' does not exist" in capsys.readouterr().err
