"""Pose-graph optimiser: Jacobians, known optima, robust kernels, intel.g2o."""

from __future__ import annotations

import numpy as np
import pytest

from ackernav.datasets import dataset
from ackernav.geometry.se2 import compose, relative
from ackernav.slam import pose_graph as pg
from ackernav.slam.g2o import read_g2o

INTEL_G2O = dataset("slam/intel/intel.g2o")


def _square_graph(rng: np.random.Generator, noise: float) -> tuple[pg.PoseGraph, np.ndarray]:
    truth = [np.zeros(3)]
    for k in range(1, 16):
        truth.append(compose(truth[-1], [1.0, 0.0, np.pi / 2 if k % 4 == 0 else 0.0]))
    truth_a = np.asarray(truth)
    g = pg.PoseGraph()
    for p in truth_a:
        g.add_vertex(p + rng.normal(0, noise, 3))
    g.poses[0] = truth_a[0]
    info = np.diag([100.0, 100.0, 400.0])
    for i in range(len(truth_a) - 1):
        g.add_edge(i, i + 1, relative(truth_a[i], truth_a[i + 1]), info)
    g.add_edge(0, 12, relative(truth_a[0], truth_a[12]), info)
    g.add_edge(3, 15, relative(truth_a[3], truth_a[15]), info)
    return g, truth_a


def test_exact_measurements_reach_zero_objective() -> None:
    g, truth = _square_graph(np.random.default_rng(1), 0.1)
    res = pg.optimize(g)
    assert res.chi2 < 1e-12
    np.testing.assert_allclose(res.poses, truth, atol=1e-6)


def test_jacobians_match_finite_differences() -> None:
    g, _ = _square_graph(np.random.default_rng(2), 0.2)
    A, B = pg._jacobians(g.poses, g)
    e0 = pg.edge_errors(g.poses, g)
    h = 1e-7
    for k in range(3):
        for which, J in ((g.edge_i, A), (g.edge_j, B)):
            x = g.poses.copy()
            x[which[0], k] += h
            num = (pg.edge_errors(x, g)[0] - e0[0]) / h
            np.testing.assert_allclose(num, J[0][:, k], atol=1e-5)


def test_linear_case_matches_closed_form() -> None:
    # three poses on a line, no rotation: chi2 optimum is the weighted mean
    g = pg.PoseGraph()
    for x in (0.0, 1.0, 2.0):
        g.add_vertex([x, 0.0, 0.0])
    g.add_edge(0, 1, [1.0, 0, 0], np.diag([1.0, 1.0, 1.0]))
    g.add_edge(1, 2, [1.0, 0, 0], np.diag([1.0, 1.0, 1.0]))
    g.add_edge(0, 2, [2.3, 0, 0], np.diag([1.0, 1.0, 1.0]))
    res = pg.optimize(g)
    # residual 0.3 spread over three unit-weight edges: each 0.1 -> chi2 0.03
    assert res.chi2 == pytest.approx(0.03, rel=1e-6)
    assert res.poses[2, 0] == pytest.approx(2.2, abs=1e-6)


def test_robust_kernel_rejects_a_false_closure() -> None:
    g, truth = _square_graph(np.random.default_rng(3), 0.0)
    g.add_edge(2, 10, [0.0, 0.0, 0.0], np.diag([100.0, 100.0, 400.0]), robust=True)
    plain = pg.optimize(g)
    robust = pg.optimize(g, pg.PoseGraphOptions(robust_kernel="dcs", robust_kernel_width=1.0))
    err_plain = np.abs(plain.poses[:, :2] - truth[:, :2]).max()
    err_robust = np.abs(robust.poses[:, :2] - truth[:, :2]).max()
    assert err_plain > 0.3
    assert err_robust < 0.05


def test_intel_g2o_reaches_the_optimum() -> None:
    g = read_g2o(INTEL_G2O).graph
    res = pg.optimize(g, pg.PoseGraphOptions(initialization="chordal"))
    assert res.converged
    # chi2 optimum (checked against the SE-Sync-weighted optimum 52.348 in the benchmark)
    assert res.chi2 == pytest.approx(45.0047, rel=1e-4)
