"""``ackernav slam bag``: a map from a slice of the real Pioneer bag (odometry from /tf), and
clear errors for topics the bag does not have."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ackernav.cli import main
from ackernav.datasets import dataset

BAG = dataset("bags/pioneer3dx_bham_lgfloor2/lgfloor2.bag")


def test_slam_bag_slice_makes_a_map(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from ackernav.maps.mapfile import load_map

    out = tmp_path / "m.yaml"
    rc = main(["slam", "bag", str(BAG), "--scan", "/base_scan", "--duration", "25",
               "-o", str(out), "--json"])
    assert rc == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert s["odometry"] == "/tf odom->base_link"  # the bag has no /odom
    assert s["laser_offset"] == pytest.approx([0.135, 0.0, 0.0])
    assert 230 <= s["scans"] <= 260  # 10 Hz for 25 s
    assert s["keyframes"] >= 5
    grid = load_map(out)
    assert (grid.data == 100).sum() > 300
    assert (grid.data == 0).sum() > 5000


def test_missing_scan_topic_names_it(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["slam", "bag", str(BAG), "--scan", "/scan", "-o", str(tmp_path / "m.yaml")])
    assert rc != 0
    err = capsys.readouterr().err
    assert "'/scan'" in err and "/base_scan" in err
    assert not (tmp_path / "m.yaml").exists()


def test_missing_odometry_names_it(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["slam", "bag", str(BAG), "--scan", "/base_scan", "--odom", "/odom",
               "--tf", "/tf_missing", "-o", str(tmp_path / "m.yaml")])
    assert rc != 0
    err = capsys.readouterr().err
    assert "'/odom'" in err and "'/tf_missing'" in err
    rc = main(["slam", "bag", str(BAG), "--scan", "/base_scan", "--base-frame", "chassis",
               "-o", str(tmp_path / "m.yaml")])
    assert rc != 0
    assert "'odom' -> 'chassis'" in capsys.readouterr().err


def test_missing_bag_file_is_a_clear_error(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["slam", "bag", str(tmp_path / "none.bag"), "-o", str(tmp_path / "m.yaml")])
    assert rc != 0
    assert "none.bag" in capsys.readouterr().err
