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


def _corridor_scans(poses: np.ndarray, max_range: float = 6.0) -> list:
    """Scans of a 44 m corridor with an identical door recess every 3 m on both walls (a
    repetitive corridor) and plain end walls, by exact ray casting against its segments."""
    from ackernav.robot.interface import LaserScan

    segs = [(-2.0, -1.0, -2.0, 1.0), (42.0, -1.0, 42.0, 1.0)]
    for side in (-1.0, 1.0):
        x = -2.0
        for k in range(15):
            d0 = 3.0 * k + 1.0
            segs += [(x, side, d0, side), (d0, side, d0, 1.5 * side),
                     (d0, 1.5 * side, d0 + 1.0, 1.5 * side), (d0 + 1.0, 1.5 * side, d0 + 1.0, side)]
            x = d0 + 1.0
        segs.append((x, side, 42.0, side))
    s = np.asarray(segs)
    angles = np.radians(np.arange(-90.0, 90.5, 1.0))
    scans = []
    for k, (px, py, pyaw) in enumerate(poses):
        dx, dy = np.cos(pyaw + angles)[:, None], np.sin(pyaw + angles)[:, None]
        ex, ey = (s[:, 2] - s[:, 0])[None], (s[:, 3] - s[:, 1])[None]
        den = dx * ey - dy * ex
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((s[:, 0] - px) * ey - (s[:, 1] - py) * ex) / den
            u = ((s[:, 0] - px)[None] * dy - (s[:, 1] - py)[None] * dx) / den
        t = np.where((np.abs(den) > 1e-12) & (t > 0) & (u >= 0) & (u <= 1), t, np.inf)
        r = t.min(axis=1)
        r[r > max_range] = np.inf
        scans.append(LaserScan(stamp_ns=k * 100_000_000, angle_min=float(angles[0]),
                               angle_max=float(angles[-1]), angle_increment=float(np.radians(1)),
                               time_increment=0.0, scan_time=0.0, range_min=0.05,
                               range_max=max_range, ranges=r.astype(np.float32)))
    return scans


def test_repetitive_corridor_closures_are_verified() -> None:
    """Down a corridor of identical doors and back: a closure that would join two different
    doors is refused as ambiguous; every accepted closure joins the same place."""
    from ackernav.geometry.se2 import relative
    from ackernav.slam.mapper import Mapper, MapperOptions

    out = [[x, -0.4, 0.0] for x in np.arange(0.0, 40.0, 0.5)]
    turn = [[40.0, -0.4 + 0.8 * f, math.pi * f] for f in np.linspace(0.1, 0.9, 9)]
    back = [[x, 0.4, math.pi] for x in np.arange(40.0, -0.01, -0.5)]
    truth = np.array(out + turn + back)
    odom = perturb_odometry(truth, np.random.default_rng(4))
    scans = _corridor_scans(truth)

    def closure_errors(options: MapperOptions) -> tuple[Mapper, list[float]]:
        mapper = Mapper(options)
        for scan, pose in zip(scans, odom, strict=True):
            mapper.add_scan(scan, pose)
        mapper.optimize()
        kf, g = mapper.keyframe_scans, mapper.graph
        errs = []
        for e in np.flatnonzero(g.robust):
            i, j = int(g.edge_i[e]), int(g.edge_j[e])
            err = relative(relative(truth[kf[i]], truth[kf[j]]), g.measurements[e])
            errs.append(math.hypot(err[0], err[1]))
        return mapper, errs

    mapper, errs = closure_errors(MapperOptions())
    assert mapper.stats["loops_rejected_ambiguous"] > 0
    assert errs and max(errs) < 0.5
    # without the checks (the old closure logic) a closure joins two different doors
    _, old = closure_errors(MapperOptions(loop_ambiguity_ratio=1.0,
                                          loop_reject_window_edge=False))
    assert max(old) > 0.5
