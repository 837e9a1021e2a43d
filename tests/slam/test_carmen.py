"""CARMEN log parsing, including malformed input."""

from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np
import pytest

from ackernav.slam.carmen import CarmenError, parse_carmen, read_carmen


def _flaser(n: int, ranges: list[str] | None = None, pose: str = "1 2 0.5") -> str:
    r = ranges if ranges is not None else ["1.5"] * n
    return f"FLASER {n} {' '.join(r)} {pose} {pose} 12.5 host 12.6"


def test_parses_flaser_odom_and_robotlaser() -> None:
    rl = ("ROBOTLASER1 0 -1.5708 3.14159 0.0174533 81.9 0.01 0 3 1.0 2.0 3.0 0 "
          "0.1 0.2 0.3 1 2 0.5 0 0 0.5 0.5 0 13.0 host 13.1")
    lines = ["# comment", "PARAM x 1", "ODOM 1 2 0.5 0 0 0 11.0 host 11.0", _flaser(3), rl]
    log = parse_carmen(lines)
    assert len(log.scans) == 2
    assert log.odometry.shape == (1, 4)
    s = log.scans[0]
    assert s.stamp_ns == 12_500_000_000
    assert s.angle_min == pytest.approx(-np.pi / 2)
    np.testing.assert_allclose(log.laser_poses[0], [1, 2, 0.5])


def test_robotlaser_fields() -> None:
    rl = ("ROBOTLASER1 0 -1.5708 3.14159 0.0174533 81.9 0.01 0 3 1.0 2.0 3.0 0 "
          "0.1 0.2 0.3 1 2 0.5 0 0 0.5 0.5 0 13.0 host 13.1")
    log = parse_carmen([rl])
    assert log.scans[0].angle_increment == pytest.approx(0.0174533)
    np.testing.assert_allclose(log.laser_poses[0], [0.1, 0.2, 0.3])
    np.testing.assert_allclose(log.robot_poses[0], [1, 2, 0.5])


def test_malformed_lines_are_skipped_and_counted() -> None:
    lines = [
        _flaser(4),
        "FLASER 4 1.0 1.0",                      # truncated
        "FLASER 4 1 1 x 1 0 0 0 0 0 0 1 h 1",   # not a number
        _flaser(5),                              # beam count changed
        _flaser(4, ["nan", "1", "90", "1"]),     # NaN range, beyond max range
        "ODOM 1 2",                              # truncated odometry
        _flaser(4, pose="nan 0 0"),              # non-finite pose
    ]
    log = parse_carmen(lines, "t.log")
    assert len(log.scans) == 2
    assert log.skipped == {"FLASER truncated": 1, "FLASER not a number": 1,
                           "FLASER beam count changed": 1, "ODOM truncated": 1,
                           "FLASER non-finite pose": 1}
    assert log.first_problems[0] == "t.log:2: FLASER truncated"
    r = log.scans[1].ranges
    assert np.isnan(r[0]) and np.isinf(r[2]) and log.nan_ranges == 1


def test_empty_and_useless_logs_raise_clear_errors(tmp_path: Path) -> None:
    with pytest.raises(CarmenError, match="empty log"):
        parse_carmen([], "e.log")
    with pytest.raises(CarmenError, match=r"no usable .* e\.log:1: FLASER truncated"):
        parse_carmen(["FLASER 3 1"], "e.log")
    p = tmp_path / "x.log.gz"
    with gzip.open(p, "wt") as fh:
        fh.write(_flaser(3) + "\n")
    assert len(read_carmen(p).scans) == 1
    with pytest.raises(CarmenError, match="cannot read"):
        read_carmen(tmp_path / "missing.log")


def test_zero_or_constant_stamps_read_as_a_time_free_log() -> None:
    zero = [f"FLASER 3 1 1 1 {k} 0 0 {k} 0 0 0 host 0" for k in range(4)]
    log = parse_carmen(zero, "z.log")
    assert len(log.scans) == 4 and not log.has_stamps and log.duration_s is None
    assert all(s.stamp_ns == 0 for s in log.scans)
    np.testing.assert_allclose(log.laser_poses[:, 0], [0, 1, 2, 3])
    # a stamp that never changes (4294967295 in some logs) is no clock either
    const = [f"FLASER 3 1 1 1 {k} 0 0 {k} 0 0 4.29497e+09 host 4.29497e+09" for k in range(3)]
    assert not parse_carmen(const).has_stamps
    timed = [f"FLASER 3 1 1 1 {k} 0 0 {k} 0 0 {10 + k} host {10 + k}" for k in range(3)]
    t = parse_carmen(timed)
    assert t.has_stamps and t.duration_s == pytest.approx(2.0)
    assert t.head(2).has_stamps and t.head(2).duration_s == pytest.approx(1.0)


def test_log_without_laser_lines_names_what_is_missing() -> None:
    with pytest.raises(CarmenError, match=r"o\.log: no laser lines \(FLASER or ROBOTLASER1\)"):
        parse_carmen(["ODOM 1 2 0.5 0 0 0 11.0 host 11.0"], "o.log")
