"""plan_in_polygons: exact goal, exact swept clearance, far-from-origin coordinates, errors;
and the search's swept check between primitive ends."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import Polygon

from ackernav.planning import errors as E  # noqa: N812
from ackernav.planning.polygons import (
    default_resolution_m,
    plan_in_polygons,
    swept_clearance_m,
)
from ackernav.robot.profile import load_profile


def _box(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])


def test_default_resolution_follows_the_profile() -> None:
    assert default_resolution_m(load_profile("tpcap_car")) == pytest.approx(0.05)
    assert default_resolution_m(load_profile("hunter2")) == pytest.approx(0.02)


def test_reaches_the_exact_goal_clear_of_the_polygons(profile) -> None:  # type: ignore[no-untyped-def]
    polys = [_box(-1.0, -1.5, 6.0, -1.0), _box(2.0, 1.2, 3.0, 3.0)]
    start, goal = (0.0, 0.0, 0.0), (4.3, 0.4, 0.3)
    res = plan_in_polygons(profile, polys, start, goal, resolution_m=0.05)
    assert res.goal_error_m < 1e-6 and res.goal_yaw_error_rad < 1e-6
    assert np.allclose(res.path.poses[0], start)
    assert res.stats.reached_goal
    assert res.min_clearance_m > 0.0
    # the clearance is the exact one: nothing closer than it at the path poses
    shapes = [Polygon(p) for p in polys]
    d = min(min(s.distance(profile.footprint.polygon_at(q)) for s in shapes)
            for q in res.path.poses)
    assert res.min_clearance_m <= d + 1e-9


def test_far_from_the_origin_is_the_same_plan(profile) -> None:  # type: ignore[no-untyped-def]
    polys = [_box(-1.0, -1.5, 6.0, -1.0)]
    start, goal = np.array([0.0, 0.0, 0.0]), np.array([3.5, 0.5, 0.2])
    near = plan_in_polygons(profile, polys, start, goal, resolution_m=0.05)
    off = np.array([4.5e9, -3.5e8, 0.0])
    far = plan_in_polygons(profile, [p + off[:2] for p in polys], start + off, goal + off,
                           resolution_m=0.05)
    assert far.goal_error_m < 1e-5
    assert np.allclose(far.path.poses - off, near.path.poses, atol=1e-5)


def test_bad_polygon_and_nan_are_errors(profile) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(E.InvalidPlannerRequest, match=r"polygons\[0\]"):
        plan_in_polygons(profile, [np.zeros((2, 2))], (0, 0, 0), (1, 0, 0))
    with pytest.raises(E.InvalidPlannerRequest, match="finite"):
        plan_in_polygons(profile, [], (math.nan, 0, 0), (1, 0, 0))


def test_swept_clearance_sees_contact_between_poses(profile) -> None:  # type: ignore[no-untyped-def]
    """A thin post between two footprints that both miss it: the sweep hits it."""
    fp = profile.footprint
    post = Polygon(_box(1.55, -0.01, 1.57, 0.01))
    a = np.array([0.0, 0.0, 0.0])
    b = np.array([2.5, 0.0, 0.0])
    assert fp.polygon_at(a).distance(post) > 0 and fp.polygon_at(b).distance(post) > 0
    assert swept_clearance_m(fp, [post], np.stack([a, b])) <= 0.0


def test_search_never_jumps_a_thin_wall(profile) -> None:  # type: ignore[no-untyped-def]
    """A one-cell wall across a corridor with no way round: the primitive ends could hop
    over it, the swept check must not let them."""
    from ackernav.planning.hybrid_astar import HybridAStar, HybridAStarOptions
    from tests.planning.test_hybrid_astar import bordered, make_costmap

    occ = bordered(60, 240)
    occ[:, 120] = True
    cm = make_costmap(occ)
    pl = HybridAStar(HybridAStarOptions(lookup_table_size=4.0), profile)
    with pytest.raises(E.NoValidPathCouldBeFound):
        pl.plan(cm, (2.0, 1.5, 0.0), (9.0, 1.5, 0.0))


def test_tolerance_is_opt_in_and_reports_the_miss(profile) -> None:  # type: ignore[no-untyped-def]
    """The goal lies in a pocket behind a gap a point passes but the footprint does not:
    no path reaches it; only with a tolerance does a path come back, saying how far off."""
    from ackernav.planning.hybrid_astar import HybridAStar, HybridAStarOptions
    from tests.planning.test_hybrid_astar import bordered, make_costmap

    occ = bordered(120, 200)
    occ[40:, 150] = True
    occ[40, 150:] = True
    occ[70:85, 150] = False        # a 0.75 m gap: the 0.745 m wide body (+ margins) sticks
    cm = make_costmap(occ)
    goal = (8.7, 4.5, math.pi / 2)
    kw = {"lookup_table_size": 4.0, "max_iterations": 100_000}
    strict = HybridAStar(HybridAStarOptions(**kw), profile)  # type: ignore[arg-type]
    with pytest.raises(E.PlannerError):
        strict.plan(cm, (2.0, 2.0, 0.0), goal)
    loose = HybridAStar(HybridAStarOptions(**kw, tolerance=2.0), profile)  # type: ignore[arg-type]
    path = loose.plan(cm, (2.0, 2.0, 0.0), goal)
    assert loose.stats.status.endswith("+tolerance")
    assert not loose.stats.reached_goal
    assert 1.0 < loose.stats.goal_error_m <= 2.0
    assert loose.stats.goal_error_m == pytest.approx(math.dist(path.poses[-1, :2], goal[:2]))
