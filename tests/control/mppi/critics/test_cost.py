"""CostCritic: centre costs (weight / 254 per point, over the horizon), critical cost at
inscribed / unknown / off-map points, collision cost where the footprint touches lethal."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import Point

from ackernav.control._collision import footprint_in_collision, outline_points
from ackernav.control.mppi.critics import CriticContext
from ackernav.control.mppi.critics.cost import CostCritic, CostCriticOptions
from ackernav.maps.grid import Costmap2D
from ackernav.robot.profile import load_profile

from ..._scenes import costmap_with_discs
from ._ctx import context, scored, traj

FOOTPRINT = load_profile("hunter2").footprint       # centre 0.325 m ahead of base_link
DISC = (3.0, 0.0, 0.5)


def _critic(**options: float) -> CostCritic:
    return CostCritic(CostCriticOptions(**options), FOOTPRINT)  # type: ignore[arg-type]


def _uniform(value: int, rows: int = 40, cols: int = 80) -> np.ndarray:
    return np.full((rows, cols), value, np.uint8)


def _still(T: int, B: int = 1, x: float = 1.0, y: float = 1.0, yaw: float = 0.0) -> np.ndarray:
    """Rollouts standing at one base_link pose (inside the 4 m x 2 m hand-built grid)."""
    return traj(np.full((T, B), x), y, yaw)


def _on(grid: np.ndarray, tr: np.ndarray, dist: float = 5.0) -> CriticContext:
    return context(tr, grid=grid, geometry=(0.0, 0.0, 20.0), dist=dist)


def _on_map(cm: Costmap2D, tr: np.ndarray, dist: float = 5.0) -> CriticContext:
    g = cm.geometry
    return context(tr, grid=cm.data, geometry=(g.origin_x_m, g.origin_y_m, 1.0 / g.resolution_m),
                   dist=dist)


def test_no_costmap_adds_nothing() -> None:
    critic = _critic()
    critic.last_collisions = 3
    assert scored(critic, context(_still(4), grid=None), start=2.0) == pytest.approx([2.0])
    assert critic.last_collisions == 0


def test_free_space_costs_nothing() -> None:
    assert scored(_critic(), _on(_uniform(0), _still(6, B=3))) == pytest.approx([0.0] * 3)


@pytest.mark.parametrize("power", [1, 2])
def test_uniform_cost_is_weighted_mean(power: int) -> None:
    # every point on cost 100: (3.81 / 254 * 100) ** power = 1.5 ** power
    costs = scored(_critic(trajectory_point_step=1, cost_power=power), _on(_uniform(100),
                                                                          _still(10)))
    assert costs == pytest.approx([1.5**power])


def test_point_step_skips_points() -> None:
    # step 2 scores t = 0, 2, 4, ... as Nav2: a cost only at odd t is unseen
    grid = _uniform(0)
    grid[:, 40:] = 100                         # x >= 2 m
    x = np.where(np.arange(10) % 2 == 1, 2.5, 0.5)[:, None] - FOOTPRINT.center_offset_m
    tr = traj(x, 1.0)
    assert scored(_critic(trajectory_point_step=2), _on(grid, tr)) == pytest.approx([0.0])
    assert scored(_critic(trajectory_point_step=1), _on(grid, tr))[0] > 0.0


def test_lower_cost_rollout_preferred() -> None:
    grid = _uniform(0)
    grid[:20] = 50                             # y < 1 m costs 50, y >= 1 m costs 150
    grid[20:] = 150
    tr = traj(np.full((6, 2), 1.0), np.array([[0.5, 1.5]] * 6))
    costs = scored(_critic(trajectory_point_step=1), _on(grid, tr))
    assert costs == pytest.approx([3.81 * 50 / 254, 3.81 * 150 / 254])


def test_critical_cost_for_inscribed_unknown_and_off_map() -> None:
    # 4 points at critical 300: 3.81 / 254 * 300 = 4.5
    for value in (253, 255):
        costs = scored(_critic(trajectory_point_step=1), _on(_uniform(value), _still(4)))
        assert costs == pytest.approx([4.5])
    off = _still(4, x=-5.0)                    # centre outside the grid
    assert scored(_critic(trajectory_point_step=1), _on(_uniform(0), off)) == pytest.approx([4.5])


def test_near_goal_drops_the_preference_not_the_critical_cost() -> None:
    critic = _critic(trajectory_point_step=1, near_goal_distance=0.5)
    assert scored(critic, _on(_uniform(100), _still(4), dist=0.4)) == pytest.approx([0.0])
    assert scored(critic, _on(_uniform(100), _still(4), dist=0.5)) == pytest.approx([1.5])
    assert scored(critic, _on(_uniform(253), _still(4), dist=0.4)) == pytest.approx([4.5])


def test_lethal_centre_is_a_collision() -> None:
    grid = _uniform(0)
    grid[15:25, 40:45] = 254                   # around (2.1, 1.0)
    x = np.linspace(0.5, 3.0, 12)[:, None] - FOOTPRINT.center_offset_m
    tr = traj(np.hstack([x, x]), np.array([[1.0, 0.1]]))    # through it; below, clear
    critic = _critic(trajectory_point_step=1, collision_cost=1e6)
    costs = scored(critic, _on(grid, tr))
    assert costs[0] == pytest.approx(1e6)
    assert costs[1] < 1.0
    assert critic.last_collisions == 1


def test_crossing_rollout_collides_and_grazing_one_costs_more_than_far_one() -> None:
    cm = costmap_with_discs([DISC])
    x = np.linspace(0.0, 5.0, 40)[:, None]
    # y = 0 drives through the disc, y = 0.95 passes 7.75 cm clear of it (inside the
    # inflation), y = 2.5 passes far away
    tr = np.concatenate([traj(x, y) for y in (0.0, 0.95, 2.5)], axis=2)
    critic = _critic()
    costs = scored(critic, _on_map(cm, tr))
    assert costs[0] == pytest.approx(1e6)
    assert 0.0 < costs[1] < 1e3
    assert costs[2] == pytest.approx(0.0)
    assert critic.last_collisions == 1


@pytest.mark.parametrize(("front_gap_m", "collides"), [(-0.1, True), (0.08, False)])
def test_footprint_corner_collides_where_centre_is_not_lethal(front_gap_m: float,
                                                              collides: bool) -> None:
    # heading at the disc; the front edge overlaps it by 10 cm (or stays 8 cm short) while
    # the footprint centre stays outside the inscribed cost
    cm = costmap_with_discs([DISC])
    x = DISC[0] - DISC[2] - front_gap_m - FOOTPRINT.front_m
    tr = traj(np.array([[x]]), 0.0)
    centre = x + FOOTPRINT.center_offset_m
    assert int(cm.cost_at([centre, 0.0])) < 253
    poly = FOOTPRINT.polygon_at([x, 0.0, 0.0])
    assert poly.intersects(Point(DISC[:2]).buffer(DISC[2])) is collides
    critic = _critic(trajectory_point_step=1)
    costs = scored(critic, _on_map(cm, tr))
    assert bool(costs[0] >= 1e6) is collides
    assert critic.last_collisions == int(collides)


def test_without_footprint_only_inscribed_centres_are_checked() -> None:
    # consider_footprint false: the front edge 10 cm into the disc goes unseen while the
    # centre stays below the inscribed cost; 20 cm further the centre is inscribed (critical)
    # and the outline test finds the overlap
    cm = costmap_with_discs([DISC])
    x = DISC[0] - DISC[2] + 0.1 - FOOTPRINT.front_m
    tr = traj(np.array([[x, x + 0.2]]), 0.0)
    assert int(cm.cost_at([x + 0.2 + FOOTPRINT.center_offset_m, 0.0])) == 253
    critic = _critic(trajectory_point_step=1, consider_footprint=False)
    costs = scored(critic, _on_map(cm, tr))
    assert 0.0 < costs[0] < 1e3
    assert costs[1] == pytest.approx(1e6)
    assert critic.last_collisions == 1


def _reference(tr: np.ndarray, cm: Costmap2D, o: CostCriticOptions, near_goal: bool
               ) -> np.ndarray:
    """Plain numpy: the exact outline test at every scored point, no circle prefilter."""
    _, T, B = tr.shape
    outline = outline_points(FOOTPRINT, cm.geometry.resolution_m)
    idx = np.arange(0, T, o.trajectory_point_step)
    out = np.zeros(B)
    for b in range(B):
        poses = tr[:3, idx, b].T
        centre = poses[:, :2] + FOOTPRINT.center_offset_m * np.stack(
            [np.cos(poses[:, 2]), np.sin(poses[:, 2])], axis=1)
        cost = cm.cost_at(centre).astype(float)
        known = cost < 255
        hit = footprint_in_collision(cm, poses, outline) & known
        if np.any(cost == 254) or np.any(hit):
            out[b] = o.collision_cost
            continue
        acc = np.where(cost >= 253, o.critical_cost, 0.0 if near_goal else cost).sum()
        out[b] = (o.cost_weight / 254.0 * acc / len(idx)) ** o.cost_power
    return out


@pytest.mark.parametrize(("step", "near_goal"), [(1, False), (2, True), (3, False)])
def test_matches_numpy_reference(step: int, near_goal: bool) -> None:
    discs = [DISC, (5.0, 1.2, 0.45), (6.5, -1.5, 0.3)]
    cm = costmap_with_discs(discs)
    rng = np.random.default_rng(8)
    T, B = 12, 300
    heading = rng.uniform(-math.pi, math.pi, B) + np.cumsum(rng.normal(0, 0.05, (T, B)), axis=0)
    # starts 0.2 .. 1.4 m from a disc centre, all round it
    centre = np.array(discs)[rng.integers(0, len(discs), B), :2]
    ang, rad = rng.uniform(-math.pi, math.pi, B), rng.uniform(0.2, 1.4, B)
    start = centre + rad[:, None] * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    x = start[:, 0] + np.cumsum(0.05 * np.cos(heading), axis=0)
    y = start[:, 1] + np.cumsum(0.05 * np.sin(heading), axis=0)
    tr = traj(x, y, heading)
    o = CostCriticOptions(trajectory_point_step=step, cost_power=1 + int(near_goal))
    critic = CostCritic(o, FOOTPRINT)
    costs = scored(critic, _on_map(cm, tr, dist=0.2 if near_goal else 5.0))
    ref = _reference(tr, cm, o, near_goal)
    hit, ref_hit = costs >= o.collision_cost, ref >= o.collision_cost
    assert critic.last_collisions == int(np.count_nonzero(hit))
    assert 10 < np.count_nonzero(ref_hit) < B - 10
    if not near_goal:        # near the goal only critical points count: none here
        assert np.count_nonzero((ref > 0) & ~ref_hit) > 5
    # the circle prefilter neither hides an outline hit nor invents one
    assert np.array_equal(hit, ref_hit)
    assert np.allclose(costs, ref, rtol=1e-9, atol=1e-9)


def test_prefilter_never_hides_an_outline_hit() -> None:
    cm = costmap_with_discs([DISC])
    pose = np.array([4.077, 0.513, 2.8])           # a rear corner 2.75 cm into the disc
    assert FOOTPRINT.polygon_at(pose).distance(Point(DISC[:2])) - DISC[2] < -0.02
    outline = outline_points(FOOTPRINT, cm.geometry.resolution_m)
    assert footprint_in_collision(cm, pose[None], outline)[0]
    critic = _critic(trajectory_point_step=1)
    costs = scored(critic, _on_map(cm, traj(np.array([[pose[0]]]), pose[1], pose[2])))
    assert costs[0] >= 1e6


def test_mean_is_over_the_scored_points() -> None:
    # Nav2: the summed cost over the floor((T - 1) / step) + 1 scored points, times weight
    costs = scored(_critic(trajectory_point_step=2), _on(_uniform(100), _still(10)))
    assert costs == pytest.approx([1.5])
