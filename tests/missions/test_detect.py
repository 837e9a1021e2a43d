"""Slot detection replayed on records: scans are fed at the live search's rate, odometry that
does not cover the scans and unknown detectors are clear errors. (Replays of recorded bags
against the scene are in tests/cli/test_recorded_runs.py.)"""

from __future__ import annotations

import numpy as np
import pytest

from ackernav.errors import ConfigError
from ackernav.missions.detect import NoOverlapError, detect_in_records
from ackernav.robot.interface import LaserScan, Odometry

MS = 1_000_000


def _scan(stamp: int) -> LaserScan:
    ranges = np.full(1081, 3.0, np.float32)
    return LaserScan(stamp, -2.356, 2.356, 4.712 / 1080, 0.0, 0.025, 0.1, 30.0, ranges)


def _odom(stamp: int, x: float) -> Odometry:
    return Odometry(stamp, x, 0.0, 0.0, 0.4, 0.0, 0.0)


def test_scans_are_fed_at_the_controller_rate() -> None:
    scans = [_scan(k * 25 * MS) for k in range(41)]            # 40 Hz for 1 s
    odom = [_odom(k * 50 * MS, 0.02 * k) for k in range(21)]   # 20 Hz, 0.4 m/s
    r = detect_in_records(scans, odom, (0.541, 0.0, 0.0), "side_beams")
    assert r.scans_used == 21 and r.scans_skipped == 0
    assert r.distance_m == pytest.approx(0.4) and r.duration_s == pytest.approx(1.0)
    every = detect_in_records(scans, odom, (0.541, 0.0, 0.0), "side_beams", scan_period_s=0.0)
    assert every.scans_used == 41 and every.slots == ()
    late = detect_in_records([_scan(-MS), *scans], odom, (0.541, 0.0, 0.0), "side_beams")
    assert late.scans_skipped == 1 and late.scans_used == 21


def test_bad_inputs_are_named() -> None:
    scans, odom = [_scan(0), _scan(50 * MS)], [_odom(0, 0.0), _odom(50 * MS, 0.02)]
    with pytest.raises(ConfigError, match="unknown 'sonar'"):
        detect_in_records(scans, odom, (0.5, 0.0, 0.0), "sonar")
    with pytest.raises(ConfigError, match="centre line"):
        detect_in_records(scans, odom, (0.5, 0.1, 0.0), "side_beams")
    with pytest.raises(ConfigError, match="scan_period_s"):
        detect_in_records(scans, odom, (0.5, 0.0, 0.0), scan_period_s=-1.0)
    with pytest.raises(NoOverlapError, match="does not overlap"):
        detect_in_records(scans, [_odom(10**12, 0.0), _odom(10**12 + MS, 0.0)], (0.5, 0, 0))
