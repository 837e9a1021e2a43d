"""PathAlignCritic: mean distance from trajectory points to the path point at the same
travelled distance; inactive near the goal, before samples reach far enough, when blocked."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from ackernav.control.mppi.critics.path_align import PathAlignCritic, PathAlignCriticOptions

from ._ctx import context, scored, straight_path, traj

PATH = straight_path(41)                 # 2 m along +x, 5 cm apart, s = 0.05 i


def _parallel(offset: float, yaw: float = 0.0, T: int = 8) -> np.ndarray:
    """One rollout along y = ``offset`` from x = 0, 5 cm per step."""
    x = 0.05 * np.arange(1, T + 1)[:, None]
    return traj(x, offset, yaw)


def _score(tr: np.ndarray, pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
           furthest: int = 20, dist: float = 2.0, path: np.ndarray = PATH,
           valid: np.ndarray | None = None, **options: float) -> np.ndarray:
    critic = PathAlignCritic(PathAlignCriticOptions(**options))  # type: ignore[arg-type]
    return scored(critic, context(tr, pose=pose, path=path, valid=valid, furthest=furthest,
                                  dist=dist))


@pytest.mark.parametrize("step", [1, 4])
def test_hand_values(step: int) -> None:
    assert _score(_parallel(0.0), trajectory_point_step=step) == pytest.approx([0.0], abs=1e-12)
    # 0.2 m beside the path (the robot too): 14 * 0.2
    assert _score(_parallel(0.2), pose=(0.0, 0.2, 0.0),
                  trajectory_point_step=step) == pytest.approx([2.8])
    # 0.1 rad off the path's heading combines as Nav2's: 14 * sqrt(0.2^2 + 0.1^2)
    assert _score(_parallel(0.2, yaw=0.1), pose=(0.0, 0.2, 0.0),
                  trajectory_point_step=step) == pytest.approx([14.0 * math.hypot(0.2, 0.1)])
    assert _score(_parallel(0.2, yaw=0.1), pose=(0.0, 0.2, 0.0), trajectory_point_step=step,
                  use_path_orientations=False) == pytest.approx([2.8])


def test_matches_by_travelled_distance_not_nearest_point() -> None:
    # driving along +y from the path start: after d metres the reference is (d, 0), sqrt 2 d away
    d = 0.05 * np.arange(1, 9)
    tr = traj(np.zeros((8, 1)), d[:, None], math.pi / 2)
    costs = _score(tr, trajectory_point_step=1, use_path_orientations=False)
    assert costs == pytest.approx([14.0 * math.sqrt(2.0) * d.mean()])


def test_closer_rollout_costs_less() -> None:
    tr = np.concatenate([_parallel(0.05), _parallel(0.3)], axis=2)
    costs = _score(tr)
    assert costs[0] < costs[1]


def test_points_past_the_path_end_match_its_last_pose() -> None:
    short = straight_path(5)                           # ends at x = 0.2
    costs = _score(_parallel(0.0, T=8), path=short, furthest=4, trajectory_point_step=1)
    # points at x = 0.05 .. 0.40 against 0.05, 0.10, 0.15, 0.20, 0.20, 0.20, 0.20, 0.20
    assert costs == pytest.approx([14.0 * np.mean([0, 0, 0, 0, 0.05, 0.1, 0.15, 0.2])])


def test_inactive_near_the_goal() -> None:
    tr = _parallel(0.2)
    assert _score(tr, dist=0.49, threshold_to_consider=0.5)[0] == 0.0
    assert _score(tr, dist=0.5, threshold_to_consider=0.5)[0] > 0.0


def test_inactive_until_samples_reach_offset_from_furthest() -> None:
    tr = _parallel(0.2)
    assert _score(tr, furthest=9, offset_from_furthest=10)[0] == 0.0
    assert _score(tr, furthest=10, offset_from_furthest=10)[0] > 0.0


def test_short_window_needs_only_its_end() -> None:
    # a 5-point window (near a cusp): reaching its end (index 4) is enough
    short = straight_path(5)
    tr = _parallel(0.2, T=4)
    assert _score(tr, path=short, furthest=3)[0] == 0.0
    assert _score(tr, path=short, furthest=4)[0] > 0.0
    assert _score(tr, path=short[:1], furthest=0)[0] == 0.0


def test_inactive_when_path_blocked() -> None:
    tr = _parallel(0.2, T=40)
    valid = np.ones(41, bool)
    valid[[10, 11, 12]] = False                       # 3 / 41 = 7.3 % > 5 %
    assert _score(tr, valid=valid, max_path_occupancy_ratio=0.05)[0] == 0.0
    valid[12] = True                                  # 2 / 41 = 4.9 %
    assert _score(tr, valid=valid, max_path_occupancy_ratio=0.05)[0] > 0.0


def test_blocked_path_points_are_skipped() -> None:
    # the robot at (0, 0.2); points matched to blocked path poses are left out of the mean
    x = 0.05 * np.arange(1, 9)[:, None]
    y = np.array([0.2, 0.2, 0.2, 0.2, 0.6, 0.6, 0.6, 0.6])[:, None]
    tr = traj(x, y)
    tr[0, 4:] = x[3, 0]       # after the jump to 0.6 the rollout stands still beside s = 0.6
    valid = np.ones(41, bool)
    opts: dict[str, Any] = {"trajectory_point_step": 1, "max_path_occupancy_ratio": 1.0}
    base = _score(tr, pose=(0.0, 0.2, 0.0), **opts)[0]
    valid[8:20] = False                               # path poses the later points match
    skipped = _score(tr, pose=(0.0, 0.2, 0.0), valid=valid, **opts)[0]
    assert skipped == pytest.approx(14.0 * 0.2)
    assert base > skipped
    valid[:] = False                                  # nothing valid matched: no cost
    assert _score(tr, pose=(0.0, 0.2, 0.0), valid=valid, **opts)[0] == 0.0


def _reference(tr: np.ndarray, path: np.ndarray, s: np.ndarray, valid: np.ndarray,
               pose: np.ndarray, weight: float, step: int, use_yaw: bool) -> np.ndarray:
    _, T, B = tr.shape
    out = np.zeros(B)
    idx = np.arange(step - 1, T, step)
    for b in range(B):
        pts = np.concatenate([pose[None, :2], tr[:2, idx, b].T])
        travelled = np.cumsum(np.hypot(*np.diff(pts, axis=0).T))
        errs = []
        for k, t in enumerate(idx):
            j = int(np.argmin(np.abs(s - travelled[k])))
            if not valid[j]:
                continue
            e = math.hypot(path[j, 0] - tr[0, t, b], path[j, 1] - tr[1, t, b])
            if use_yaw:
                e = math.hypot(e, math.remainder(tr[2, t, b] - path[j, 2], 2.0 * math.pi))
            errs.append(e)
        out[b] = weight * np.mean(errs) if errs else 0.0
    return out


@pytest.mark.parametrize(("step", "use_yaw"), [(1, True), (3, True), (4, False)])
def test_matches_numpy_reference(step: int, use_yaw: bool) -> None:
    rng = np.random.default_rng(6)
    th = np.linspace(0.0, 1.5, 60)                      # an arc of radius 2 m
    path = np.stack([2.0 * np.sin(th), 2.0 * (1.0 - np.cos(th)), th], axis=1)
    T, B = 24, 30
    heading = np.cumsum(rng.normal(0.0, 0.1, (T, B)), axis=0)
    speed = rng.uniform(0.0, 0.12, (T, B))
    tr = traj(np.cumsum(speed * np.cos(heading), axis=0),
              np.cumsum(speed * np.sin(heading), axis=0), heading)
    valid = rng.random(len(path)) > 0.2
    ctx = context(tr, pose=(0.0, 0.0, 0.0), path=path, valid=valid, furthest=30, dist=3.0)
    critic = PathAlignCritic(PathAlignCriticOptions(
        cost_weight=3.0, trajectory_point_step=step, use_path_orientations=use_yaw,
        max_path_occupancy_ratio=1.0))
    costs = scored(critic, ctx)
    ref = _reference(tr, path, ctx.path_s, valid, ctx.pose, 3.0, step, use_yaw)
    assert np.allclose(costs, ref, rtol=1e-9, atol=1e-12)
    assert np.count_nonzero(ref) > B // 2


def test_power_applies_to_weighted_cost() -> None:
    costs = _score(_parallel(0.2), pose=(0.0, 0.2, 0.0), cost_power=2)
    assert costs[0] == pytest.approx((14.0 * 0.2) ** 2)


def test_orientation_combines_as_nav2() -> None:
    costs = _score(_parallel(0.2, yaw=0.1), pose=(0.0, 0.2, 0.0), trajectory_point_step=1)
    assert costs[0] == pytest.approx(14.0 * math.hypot(0.2, 0.1))
