"""Parking moves: arcs, unparking sequences and their reversal, greedy corrections."""

from __future__ import annotations

import math
from itertools import pairwise

import numpy as np
import pytest

from ackernav.parking.moves import (
    Move,
    MoveSearchOptions,
    arc_poses,
    best_move,
    move_error,
    reverse_moves,
    unpark_moves,
)
from ackernav.parking.region import ParkingRegion
from ackernav.robot.profile import load_profile

PROFILE = load_profile("hunter2")
FP = PROFILE.footprint
KAPPA = 0.92 * math.tan(PROFILE.effective_max_central_steer_rad) / PROFILE.wheelbase_m


def _region(length: float, depth: float = 1.0) -> ParkingRegion:
    return ParkingRegion.for_slot(length, depth, FP.center_offset_m, 2.5, 0.03)


@pytest.mark.parametrize(("kappa", "direction"), [(0.7, 1), (-0.7, 1), (0.5, -1), (0.0, -1)])
def test_arc_poses_radius_length_and_heading(kappa: float, direction: int) -> None:
    start = np.array([1.0, -2.0, 0.4])
    n, step = 120, 0.01
    p = arc_poses(start, direction, kappa, n, step)
    assert p.shape == (n + 1, 3)
    np.testing.assert_allclose(p[0], start, atol=1e-12)
    # Chords of the arc: each one step long (to second order), total length n * step.
    chords = np.hypot(*np.diff(p[:, :2], axis=0).T)
    np.testing.assert_allclose(chords, step, rtol=1e-4)
    np.testing.assert_allclose(p[:, 2], start[2] + kappa * direction * step * np.arange(n + 1))
    if kappa == 0.0:
        d = (p[:, :2] - start[:2]) @ np.array([math.cos(start[2]), math.sin(start[2])])
        np.testing.assert_allclose(d, direction * step * np.arange(n + 1), atol=1e-12)
        return
    # Every pose lies on the circle of radius 1/|kappa| about the turning centre (to the
    # left of the start heading for kappa > 0).
    r = 1.0 / kappa
    centre = start[:2] + r * np.array([-math.sin(start[2]), math.cos(start[2])])
    np.testing.assert_allclose(np.hypot(*(p[:, :2] - centre).T), abs(r), atol=1e-12)
    # The heading is tangent to the motion, forward or reverse.
    mid = np.diff(p[:, :2], axis=0)
    tangent = np.arctan2(mid[:, 1], mid[:, 0]) + (math.pi if direction < 0 else 0.0)
    err = np.angle(np.exp(1j * (tangent - (p[:-1, 2] + p[1:, 2]) / 2)))
    np.testing.assert_allclose(err, 0.0, atol=1e-9)


@pytest.mark.parametrize("length", [2.125, 1.8, 1.5])
def test_unpark_moves_stay_in_the_region_and_reverse_into_the_slot(length: float) -> None:
    region = _region(length)
    moves = unpark_moves(region, FP, KAPPA)
    assert moves is not None
    for m in moves:
        assert bool(np.all(region.contains_footprint(FP, m.poses)))
        assert m.direction in (1, -1)
        # Constant curvature and driving direction along the move.
        assert m.length_m > 0.0
    # Consecutive moves join up.
    for a, b in pairwise(moves):
        np.testing.assert_allclose(a.poses[-1], b.poses[0], atol=1e-9)
    np.testing.assert_allclose(moves[0].poses[0], 0.0, atol=1e-12)
    park = reverse_moves(moves)
    first = park[0].poses[0]
    corners = FP.corners_at(first)
    assert float(corners[:, 1].min()) >= region.sy1       # starts wholly in the aisle
    assert abs(math.remainder(float(first[2]), 2 * math.pi)) < 1e-6  # along the row
    np.testing.assert_allclose(park[-1].poses[-1], 0.0, atol=1e-9)  # ends at the target
    assert [m.direction for m in park] == [-m.direction for m in reversed(moves)]
    assert park[-1].direction == -1 or len(park) > 2


def test_more_moves_for_shorter_slots() -> None:
    counts = []
    for length in (2.125, 1.8, 1.5, 1.35):
        moves = unpark_moves(_region(length), FP, KAPPA)
        assert moves is not None
        counts.append(len(moves))
    assert counts == sorted(counts)
    assert counts[0] < counts[1]
    assert counts[-1] > counts[0] + 4
    # Gear changes (direction switches) grow too.
    switches = [sum(a.direction != b.direction for a, b in pairwise(m))
                for m in (unpark_moves(_region(x), FP, KAPPA) or [] for x in (2.125, 1.35))]
    assert switches[1] > switches[0]


def test_unpark_impossible_in_a_slot_shorter_than_the_robot() -> None:
    assert unpark_moves(_region(0.9), FP, KAPPA) is None


def test_unpark_with_a_lane_ends_on_the_lane() -> None:
    region = _region(2.125)
    moves = unpark_moves(region, FP, KAPPA, lane_y=1.5)
    assert moves is not None
    end = moves[-1].poses[-1]
    assert end[1] == pytest.approx(1.5, abs=0.01)
    assert abs(end[2]) < 0.01
    for m in moves:
        assert bool(np.all(region.contains_footprint(FP, m.poses)))


def test_reverse_moves_reverses_order_direction_and_steering() -> None:
    a = Move(1, np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]), (0.1,))
    b = Move(-1, np.array([[1.0, 0.0, 0.0], [0.5, 0.1, 0.2]]), (0.2, -0.3))
    r = reverse_moves([a, b])
    assert [m.direction for m in r] == [1, -1]
    np.testing.assert_allclose(r[0].poses, b.poses[::-1])
    assert r[0].steer_rad == (-0.3, 0.2)
    np.testing.assert_allclose(r[1].poses, a.poses[::-1])
    assert r[0].length_m == pytest.approx(math.hypot(0.5, 0.1))
    # The input is left untouched.
    np.testing.assert_allclose(b.poses[0], [1.0, 0.0, 0.0])


def _best_second_move_error(pose: np.ndarray, direction: int, region: ParkingRegion,
                            o: MoveSearchOptions) -> float:
    """Brute force: the smallest error reachable by one feasible arc driven ``direction``."""
    best = math.inf
    n = round(o.max_move_m / o.step_m)
    for kappa in np.linspace(-KAPPA, KAPPA, o.steer_values):
        arc = arc_poses(pose, direction, float(kappa), n, o.step_m)
        ok = region.contains_footprint(FP, arc)
        stop = int(np.argmin(ok)) if not ok.all() else len(ok)
        if stop > 0:
            best = min(best, float(move_error(arc[:stop], o).min()))
    return best


@pytest.mark.parametrize("start", [[0.05, 0.03, 0.02], [-0.06, 0.02, -0.03], [0.1, -0.02, 0.0]])
def test_best_move_reduces_the_error(start: list[float]) -> None:
    region = _region(2.125)
    o = MoveSearchOptions()
    pose = np.array(start)
    e0 = float(move_error(pose, o))
    mv = best_move(pose, region, FP, KAPPA, o)
    assert mv is not None
    assert mv.cost < 0.98 * e0
    np.testing.assert_allclose(mv.poses[0], pose, atol=1e-12)
    assert mv.length_m >= o.min_move_m - 1e-9
    assert bool(np.all(region.contains_footprint(FP, mv.poses)))
    assert abs(math.tan(mv.steer_rad[0])) <= KAPPA + 1e-9
    # The promised two-move sequence exists: from the end of the first move one opposite
    # move reaches (at most) the promised error, well below the starting error.
    end_error = min(float(move_error(mv.poses[-1], o)),
                    _best_second_move_error(mv.poses[-1], -mv.direction, region, o))
    assert end_error <= mv.cost / o.second_move_weight + 1e-6
    assert end_error < 0.2 * e0


@pytest.mark.parametrize("start", [[0.05, 0.03, 0.02], [-0.06, 0.02, -0.03], [0.1, -0.02, 0.0]])
def test_greedy_corrections_reach_the_manoeuvre_tolerances(start: list[float]) -> None:
    # PlannedManoeuvre's done bounds: 0.06 m, 0.03 m, 2 deg, within its 8 gear changes.
    region = _region(2.125)
    pose = np.array(start)
    for _ in range(8):
        mv = best_move(pose, region, FP, KAPPA)
        assert mv is not None
        pose = mv.poses[-1]
        if abs(pose[0]) <= 0.06 and abs(pose[1]) <= 0.03 and abs(pose[2]) <= math.radians(2):
            break
    assert abs(pose[0]) <= 0.06
    assert abs(pose[1]) <= 0.03
    assert abs(pose[2]) <= math.radians(2.0)


def test_best_move_at_the_target_is_none() -> None:
    assert best_move(np.zeros(3), _region(2.125), FP, KAPPA) is None


def test_move_error_weights() -> None:
    o = MoveSearchOptions(scale_x_m=0.1, scale_y_m=0.05, scale_yaw_rad=0.02)
    assert float(move_error(np.array([0.1, 0.0, 0.0]), o)) == pytest.approx(1.0)
    assert float(move_error(np.array([0.0, 0.1, 0.0]), o)) == pytest.approx(4.0)
    assert float(move_error(np.array([0.0, 0.0, 2 * math.pi + 0.02]), o)) == pytest.approx(1.0)


def _gears(moves: list[Move]) -> int:
    return sum(1 for a, b in pairwise(moves) if a.direction != b.direction)


def test_unpark_backwards_first_starts_with_a_reverse_arc_and_stays_inside() -> None:
    region = _region(1.40, 0.99)
    full = math.tan(PROFILE.effective_max_central_steer_rad) / PROFILE.wheelbase_m
    moves = unpark_moves(region, FP, full, lane_y=1.8, first=-1)
    assert moves is not None
    assert moves[0].direction == -1
    np.testing.assert_allclose(moves[0].poses[0], 0.0, atol=1e-12)
    for m in moves:
        assert bool(np.all(region.contains_footprint(FP, m.poses)))
    for a, b in pairwise(moves):
        np.testing.assert_allclose(a.poses[-1], b.poses[0], atol=1e-9)
    # A 1.40 m slot within 8 gear changes parking (the approach drives forward first):
    # at full lock one way or the other, with 3 cm margins on every wall.
    counts = [_gears([Move(1, np.zeros((2, 3)), (0.0,)), *reverse_moves(mv)])
              for first in (1, -1)
              if (mv := unpark_moves(region, FP, full, lane_y=1.8, first=first)) is not None]
    assert counts and min(counts) <= 8
