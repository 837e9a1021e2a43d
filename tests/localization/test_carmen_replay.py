"""CARMEN replay: the FLASER parser, the map builder and AMCL on a real corrected log."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from ackernav.datasets import dataset
from ackernav.localization import AmclOptions, LocalizationError
from ackernav.localization.carmen_replay import build_map, make_scan, read_carmen, replay

ACES = dataset("slam/aces/aces-corrected.log.gz")


def _write_log(path: Path) -> None:
    ranges = " ".join(["2.0"] * 4)
    path.write_text("# comment\nPARAM robot_frontlaser_offset 0.0 nohost 0\n"
                    "ODOM 0 0 0 0 0 0 1.0 host 1.0\n"
                    f"FLASER 4 {ranges} 1.0 2.0 0.5 1.0 2.0 0.5 10.0 host 10.0\n"
                    f"FLASER 4 {ranges} 1.5 2.0 0.6 1.5 2.0 0.6 11.0 host 11.0\n")


def test_read_carmen_parses_flaser_lines(tmp_path):
    p = tmp_path / "a.log"
    _write_log(p)
    log = read_carmen(p)
    assert log.ranges.shape == (2, 4)
    np.testing.assert_allclose(log.poses[1], [1.5, 2.0, 0.6])
    np.testing.assert_allclose(log.stamps_s, [10.0, 11.0])
    np.testing.assert_allclose(log.angles, [-math.pi / 2, -math.pi / 4, 0.0, math.pi / 4])
    scan = make_scan(log, 0)
    assert scan.ranges.size == 4 and scan.stamp_ns == 10_000_000_000


def test_read_carmen_bad_input(tmp_path):
    p = tmp_path / "bad.log"
    p.write_text("FLASER 4 1.0 2.0\n")
    with pytest.raises(LocalizationError, match="malformed FLASER"):
        read_carmen(p)
    p.write_text("ODOM 0 0 0 0 0 0 1 h 1\n")
    with pytest.raises(LocalizationError, match="no FLASER"):
        read_carmen(p)
    with pytest.raises(LocalizationError, match="cannot read"):
        read_carmen(tmp_path / "missing.log")


def test_build_map_marks_hits_and_free_space(tmp_path):
    p = tmp_path / "a.log"
    _write_log(p)
    log = read_carmen(p)
    grid = build_map(log, np.array([0, 0, 0]), resolution_m=0.1)  # free needs 3 passes
    g = grid.geometry
    pose = log.poses[0]
    hit = pose[:2] + 2.0 * np.array([math.cos(pose[2]), math.sin(pose[2])])
    mid = pose[:2] + 1.0 * np.array([math.cos(pose[2]), math.sin(pose[2])])
    r, c = g.world_to_cell(hit)
    assert grid.data[r, c] == 100
    r, c = g.world_to_cell(mid)
    assert grid.data[r, c] == 0
    assert (grid.data == -1).any()


def test_amcl_tracks_the_aces_log():
    log = read_carmen(ACES)
    a = 0.05
    opts = AmclOptions(robot_model_type="omnidirectional", alpha1=a, alpha2=a, alpha3=a,
                       alpha4=a, alpha5=a)
    result = replay(log, opts, np.random.default_rng(0))
    assert result["scans_localised"] == 440
    assert not result["diverged"]
    assert result["mean_pos_err_m"] < 0.3
    assert result["mean_yaw_err_deg"] < 3.0
    assert result["mean_pos_err_m"] < result["odometry_only_mean_pos_err_m"]
