"""End to end: a prefix of the Intel log with perturbed odometry, and map output."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from ackernav.datasets import dataset
from ackernav.slam.evaluation import (
    absolute_trajectory_error,
    perturb_odometry,
    relative_pose_error,
)

INTEL = dataset("slam/intel/intel-corrected.log.gz")


def test_rpe_and_ate_of_known_errors() -> None:
    ref = np.array([[k * 0.5, 0.0, 0.0] for k in range(10)])
    est = ref.copy()
    est[:, 1] = 0.01 * np.arange(10)  # constant sideways drift: 0.02 m per 1 m pair
    m, _, n = relative_pose_error(ref, est, 1.0)
    assert n == 8
    assert m == pytest.approx(0.02, abs=1e-3)
    shifted = ref + np.array([1.0, 2.0, 0.0])
    assert absolute_trajectory_error(ref, shifted) == pytest.approx(0.0, abs=1e-9)


def test_perturbation_is_seeded_and_scaled() -> None:
    ref = np.array([[k * 1.0, 0.0, 0.0] for k in range(2001)])
    a = perturb_odometry(ref, np.random.default_rng(1))
    b = perturb_odometry(ref, np.random.default_rng(1))
    np.testing.assert_array_equal(a, b)
    inc = np.diff(a[:, 2])
    assert np.std(inc) == pytest.approx(math.radians(2.0), rel=0.1)


def test_intel_prefix_meets_the_rpe_target(tmp_path: Path) -> None:
    from ackernav.maps.mapfile import load_map, save_map
    from ackernav.slam.carmen import read_carmen
    from ackernav.slam.offline import map_log

    log = read_carmen(INTEL).head(150)
    odom = perturb_odometry(log.laser_poses, np.random.default_rng(0))
    mapper = map_log(log, odom)
    rpe_m, rpe_rad, _ = relative_pose_error(log.laser_poses, mapper.poses())
    odo_m, _, _ = relative_pose_error(log.laser_poses, odom)
    assert rpe_m <= 0.05
    assert math.degrees(rpe_rad) <= 1.0
    assert rpe_m < odo_m
    grid = mapper.build_grid()
    known = grid.data >= 0
    assert known.mean() > 0.2
    assert np.count_nonzero(grid.data > 65) > 500
    save_map(grid, tmp_path / "m.yaml")
    back = load_map(tmp_path / "m.yaml")
    assert back.geometry.width == grid.geometry.width
