"""Hybrid-A*: paths in simple maps, exact collision check, radius, reverse, typed errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely import STRtree, box

from ackernav.maps.grid import Costmap2D, GridGeometry
from ackernav.maps.inflation import inflate
from ackernav.planning import errors as E  # noqa: N812
from ackernav.planning import make_planner
from ackernav.planning.hybrid_astar import HybridAStar, HybridAStarOptions

_OPTS = {"lookup_table_size": 4.0}


def make_costmap(lethal: np.ndarray, res: float = 0.05, frame: str = "map") -> Costmap2D:
    """Inflated costmap (0.7 m, k = 10, Hunter inscribed radius about the centre)."""
    data = inflate(lethal, res, 0.7, 10.0, 0.3725)
    geom = GridGeometry(lethal.shape[1], lethal.shape[0], res, 0.0, 0.0, frame)
    return Costmap2D(geom, data, 0.7, 10.0, 0.3725)


def bordered(h: int, w: int) -> np.ndarray:
    occ = np.zeros((h, w), np.bool_)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    return occ


def _exact_free(costmap, footprint, poses) -> bool:  # type: ignore[no-untyped-def]
    """Shapely check: no lethal cell square intersects the footprint polygon (interiors)."""
    g = costmap.geometry
    rows, cols = np.nonzero(costmap.data == 254)
    res = g.resolution_m
    cells = [box(g.origin_x_m + c * res, g.origin_y_m + r * res, g.origin_x_m + (c + 1) * res,
                 g.origin_y_m + (r + 1) * res) for r, c in zip(rows, cols, strict=True)]
    tree = STRtree(cells)
    for p in poses:
        poly = footprint.polygon_at(p)
        for i in tree.query(poly):
            if cells[i].intersection(poly).area > 1e-12:
                return False
    return True


@pytest.fixture(scope="module")
def planner(profile) -> HybridAStar:  # type: ignore[no-untyped-def]
    p = make_planner("hybrid_astar", profile, _OPTS)
    assert isinstance(p, HybridAStar)
    return p


def test_open_map_path(planner: HybridAStar) -> None:
    cm = make_costmap(bordered(160, 200))
    path = planner.plan(cm, (2.0, 2.0, 0.0), (7.0, 5.5, math.pi / 2))
    assert np.allclose(path.poses[0], [2.0, 2.0, 0.0])
    assert np.allclose(path.poses[-1], [7.0, 5.5, math.pi / 2], atol=1e-6)
    assert path.frame_id == "map"
    assert 6.0 < path.length_m < 12.0
    assert _exact_free(cm, planner.footprint, path.poses)
    assert np.all(np.abs(path.curvature) <= 1.0 / planner.radius_m + 1e-3)


def test_wall_detour_is_collision_free_and_respects_radius(profile) -> None:  # type: ignore[no-untyped-def]
    occ = bordered(200, 240)
    occ[40:200, 110:120] = True  # wall with a gap at the bottom
    cm = make_costmap(occ)
    pl = HybridAStar(HybridAStarOptions(lookup_table_size=4.0, smooth_path=False), profile)
    path = pl.plan(cm, (2.0, 7.0, 0.0), (10.0, 7.0, 0.0))
    assert _exact_free(cm, pl.footprint, path.poses)
    assert np.all(np.abs(path.curvature) <= 1.0 / pl.radius_m + 1e-9)
    steps = np.hypot(*np.diff(path.poses[:, :2], axis=0).T)
    dyaw = np.abs(np.remainder(np.diff(path.poses[:, 2]) + math.pi, 2 * math.pi) - math.pi)
    ok = steps > 1e-3
    assert np.all(dyaw[ok][1:] / steps[ok][1:] <= 1.0 / pl.radius_m * 1.01)
    assert path.poses[:, 1].min() < 2.0  # went through the gap


def test_dead_end_needs_reverse(planner: HybridAStar) -> None:
    occ = bordered(80, 200)
    occ[:, 100:] = True          # corridor 1.6 m wide... closed at x = 5 m
    occ[:22, :] = True
    occ[58:, :] = True
    occ[:, :2] = True
    cm = make_costmap(occ)
    path = planner.plan(cm, (3.2, 2.0, 0.0), (1.3, 2.0, 0.0))
    assert np.any(path.direction < 0)
    assert _exact_free(cm, planner.footprint, path.poses)


def test_dubins_mode_never_reverses(profile) -> None:  # type: ignore[no-untyped-def]
    pl = make_planner("hybrid_astar", profile, {**_OPTS, "motion_model_for_search": "DUBIN"})
    cm = make_costmap(bordered(200, 200))
    path = pl.plan(cm, (3.0, 3.0, 0.0), (6.0, 6.0, math.pi))
    assert np.all(path.direction == 1)
    assert path.cusps == 0


def test_bad_requests(planner: HybridAStar, profile) -> None:  # type: ignore[no-untyped-def]
    occ = bordered(100, 100)
    occ[40:60, 40:60] = True
    cm = make_costmap(occ)
    free = (1.0, 1.0, 0.0)
    with pytest.raises(E.StartOutsideMap):
        planner.plan(cm, (-1.0, 1.0, 0.0), free)
    with pytest.raises(E.GoalOutsideMap):
        planner.plan(cm, free, (1.0, 9.0, 0.0))
    with pytest.raises(E.StartOccupied):
        planner.plan(cm, (2.5, 2.5, 0.0), free)
    with pytest.raises(E.GoalOccupied):
        planner.plan(cm, free, (2.3, 2.5, 0.0))
    with pytest.raises(E.InvalidPlannerRequest):
        planner.plan(cm, (math.nan, 1.0, 0.0), free)
    with pytest.raises(E.InvalidPlannerRequest, match="frame"):
        planner.plan(make_costmap(occ, frame="odom"), free, (3.5, 1.0, 0.0))
    with pytest.raises(E.InvalidPlannerRequest, match="resolution"):
        planner.plan(make_costmap(occ, res=0.1), free, (3.5, 1.0, 0.0))
    with pytest.raises(E.InvalidPlannerRequest, match="tighter"):
        make_planner("hybrid_astar", profile, {**_OPTS, "minimum_turning_radius": 1.0})


def test_enclosed_goal_has_no_path(planner: HybridAStar) -> None:
    occ = bordered(120, 120)
    occ[50:110, 50] = occ[50:110, 110] = True
    occ[50, 50:111] = occ[110, 50:111] = True
    cm = make_costmap(occ)
    with pytest.raises(E.NoValidPathCouldBeFound):
        planner.plan(cm, (1.0, 1.0, 0.0), (4.0, 4.0, 0.0))


def test_iteration_limit_is_reported(profile) -> None:  # type: ignore[no-untyped-def]
    pl = make_planner("hybrid_astar", profile, {**_OPTS, "max_iterations": 3, "tolerance": 0.0})
    cm = make_costmap(bordered(200, 200))
    with pytest.raises(E.NoValidPathCouldBeFound, match="max_iterations"):
        pl.plan(cm, (2.0, 2.0, 0.0), (8.0, 8.0, math.pi))


def test_footprint_stays_inside_an_open_map(planner: HybridAStar) -> None:
    """No border walls: the free-space shortcut must not let the footprint leave the grid."""
    from ackernav.planning.smoother import footprint_free

    cm = make_costmap(np.zeros((60, 240), np.bool_))
    path = planner.plan(cm, (1.0, 1.5, 0.0), (10.0, 1.5, math.pi))
    assert footprint_free(cm, planner.footprint, path.poses).all()
    assert path.cusps >= 1


def test_nav2_heuristic_mode_still_plans(profile) -> None:  # type: ignore[no-untyped-def]
    pl = make_planner("hybrid_astar", profile, {
        **_OPTS, "heuristic_weight": 1.0, "heuristic_penalty_aware": False,
        "distance_heuristic_far_field": False, "node_cell_factor": 1})
    cm = make_costmap(bordered(160, 200))
    path = pl.plan(cm, (2.0, 2.0, 0.0), (7.0, 5.5, math.pi / 2))
    assert np.allclose(path.poses[-1], [7.0, 5.5, math.pi / 2], atol=1e-6)
    assert _exact_free(cm, pl.footprint, path.poses)


def test_search_check_never_misses_a_corner_cell(planner: HybridAStar) -> None:
    """Regression (bench density 0.2, seed [0, 2], pair 71): the centre-cost shortcut at the
    bare circumscribed radius let a lethal cell under a footprint corner through."""
    from ackernav.planning.hybrid_astar import centre_cost_threshold
    from ackernav.planning.smoother import footprint_free

    occ = np.zeros((80, 80), np.bool_)
    occ[40, 40] = True
    cm = make_costmap(occ)
    assert centre_cost_threshold(cm, planner.footprint, True) == 10  # Nav2's rule: 22
    rng = np.random.default_rng(5)
    n = 40_000
    # footprint centres in a ring about the cell, where only the corners can reach it
    rad = rng.uniform(0.5, 0.75, n)
    ang = rng.uniform(-math.pi, math.pi, n)
    yaw = rng.uniform(-math.pi, math.pi, n)
    off = planner.footprint.center_offset_m
    poses = np.column_stack([2.025 + rad * np.cos(ang) - off * np.cos(yaw),
                             2.025 + rad * np.sin(ang) - off * np.sin(yaw), yaw])
    exact = footprint_free(cm, planner.footprint, poses)
    search = planner.search_free(cm, poses)
    assert 1000 < int((~exact).sum()) < n - 1000
    assert int((search & ~exact).sum()) == 0
    # conservative, not much: the search's footprint is grown by a quarter cell so its
    # checks along a motion cover the swept area between them
    assert int((~search & exact).sum()) < 0.10 * n


def test_shortcut_threshold_off_without_inflation_or_with_forbidden_unknown(
        planner: HybridAStar) -> None:
    from ackernav.planning.hybrid_astar import centre_cost_threshold

    occ = np.zeros((40, 40), np.bool_)
    occ[20, 20] = True
    data = inflate(occ, 0.05, 0.65, 10.0, 0.3725)  # does not reach radius + one diagonal
    geom = GridGeometry(40, 40, 0.05, 0.0, 0.0, "map")
    assert centre_cost_threshold(Costmap2D(geom, data, 0.65, 10.0, 0.3725),
                                 planner.footprint, True) == 0
    data = inflate(occ, 0.05, 1.0, 3.0, 0.3725)
    data[0, 0] = 255
    cm = Costmap2D(geom, data, 1.0, 3.0, 0.3725)
    assert centre_cost_threshold(cm, planner.footprint, True) == 98
    assert centre_cost_threshold(cm, planner.footprint, False) == 0


def test_exact_cell_check_matches_the_reference(planner: HybridAStar) -> None:
    """The cell-by-cell check near the ends agrees with the plain footprint check of the
    footprint grown by the sweep margin."""
    from ackernav.geometry.footprint import Footprint
    from ackernav.planning import _collision_kernels as ck
    from ackernav.planning.smoother import footprint_free

    rng = np.random.default_rng(1)
    data = np.where(rng.random((80, 80)) < 0.0004, 254, 0).astype(np.uint8)
    cm = Costmap2D(GridGeometry(80, 80, 0.05, 0.0, 0.0, "map"), data)
    m = planner.sweep_margin_m
    fp = planner.footprint
    grown = Footprint(fp.length_m + 2 * m, fp.width_m + 2 * m, fp.rear_m + m)
    poses = np.column_stack([rng.uniform(0.8, 3.2, 2000), rng.uniform(0.8, 3.2, 2000),
                             rng.uniform(-3.0, 3.0, 2000)])
    ref = ~footprint_free(cm, grown, poses)
    got = np.array([ck.pose_collides_exact(cm.data, planner._pi, planner._pf, x / 0.05, y / 0.05,
                                           t) for x, y, t in poses])
    assert 200 < int(ref.sum()) < 1800
    assert int((got != ref).sum()) <= 0.01 * len(poses)
    assert not bool((~got & ref & ~footprint_free(cm, fp, poses)).any())  # never misses
