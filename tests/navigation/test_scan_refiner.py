"""Tests for the scan-to-map pose refiner (against poses known exactly)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ackernav.geometry.se2 import inverse, transform_points
from ackernav.maps.grid import GridGeometry, OccupancyGrid
from ackernav.navigation.scan_refiner import ScanPoseRefiner, ScanRefinerOptions

RES = 0.05


def _grid(walls: list[tuple[float, float, float, float]]) -> OccupancyGrid:
    """A 10 m x 8 m map with occupied axis-aligned boxes (x0, x1, y0, y1)."""
    g = GridGeometry(200, 160, RES, 0.0, 0.0, "map")
    data = np.zeros((160, 200), dtype=np.int8)
    yy, xx = np.mgrid[0:160, 0:200]
    cx, cy = (xx + 0.5) * RES, (yy + 0.5) * RES
    for x0, x1, y0, y1 in walls:
        data[(cx >= x0) & (cx <= x1) & (cy >= y0) & (cy <= y1)] = 100
    return OccupancyGrid(g, data)


def _wall_points(walls: list[tuple[float, float, float, float]], pose: np.ndarray,
                 rng: np.random.Generator) -> np.ndarray:
    """Points on the faces of the boxes within 4 m of ``pose``, in its frame, 1 cm noise."""
    pts = []
    for x0, x1, y0, y1 in walls:
        for t in np.arange(0.0, 1.0, 0.01):
            pts += [(x0 + t * (x1 - x0), y0), (x0 + t * (x1 - x0), y1),
                    (x0, y0 + t * (y1 - y0)), (x1, y0 + t * (y1 - y0))]
    p = np.array(pts)
    p = p[np.hypot(p[:, 0] - pose[0], p[:, 1] - pose[1]) < 4.0]
    p = p + rng.normal(0.0, 0.01, p.shape)
    return transform_points(inverse(pose), p)


ROOM = [(0.0, 10.0, 0.0, 0.3), (0.0, 10.0, 7.7, 8.0), (0.0, 0.3, 0.0, 8.0),
        (9.7, 10.0, 0.0, 8.0), (4.0, 5.0, 3.0, 4.5)]
CORRIDOR = [(0.0, 10.0, 2.0, 2.3), (0.0, 10.0, 3.7, 4.0)]


def test_recovers_the_pose_in_a_room() -> None:
    rng = np.random.default_rng(0)
    truth = np.array([2.5, 3.2, 0.3])
    ref = ScanPoseRefiner(_grid(ROOM))
    pts = _wall_points(ROOM, truth, rng)
    guess = truth + np.array([0.08, -0.06, 0.03])
    out = ref.refine(guess, guess, pts)
    assert out is not None
    assert math.hypot(out[0] - truth[0], out[1] - truth[1]) < 0.015
    assert abs(out[2] - truth[2]) < 0.005


def test_corridor_keeps_the_prior_along_it() -> None:
    rng = np.random.default_rng(1)
    truth = np.array([5.0, 3.0, 0.0])
    ref = ScanPoseRefiner(_grid(CORRIDOR))
    pts = _wall_points(CORRIDOR, truth, rng)
    prior = truth + np.array([0.1, 0.05, 0.0])    # 0.1 m along, 0.05 m across the corridor
    out = ref.refine(prior, prior, pts)
    assert out is not None
    assert out[1] == pytest.approx(truth[1], abs=0.01)   # across: from the walls
    assert out[0] == pytest.approx(prior[0], abs=0.02)   # along: unconstrained, prior kept


def test_rejects_without_map_structure() -> None:
    ref = ScanPoseRefiner(_grid(ROOM), ScanRefinerOptions(min_inliers=40))
    far = np.array([[0.5, 0.0], [1.0, 0.2]])          # too few points
    assert ref.refine(np.array([5.0, 6.0, 0.0]), np.array([5.0, 6.0, 0.0]), far) is None
    nowhere = np.random.default_rng(2).uniform(-0.5, 0.5, (100, 2))  # none near a wall
    assert ref.refine(np.array([2.0, 6.0, 0.0]), np.array([2.0, 6.0, 0.0]), nowhere) is None
    assert ref.rejected == 2


def test_disabled_returns_none() -> None:
    ref = ScanPoseRefiner(_grid(ROOM), ScanRefinerOptions(enabled=False))
    pts = _wall_points(ROOM, np.array([2.5, 3.2, 0.3]), np.random.default_rng(3))
    assert ref.refine(np.array([2.5, 3.2, 0.3]), np.array([2.5, 3.2, 0.3]), pts) is None
