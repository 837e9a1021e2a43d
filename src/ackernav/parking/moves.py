"""Moves of the closed-loop parking manoeuvre, in the canonical target frame (region.py).

A move drives in one direction at constant steering. The
manoeuvre is re-planned after every move from the measured pose: :func:`best_move` searches
every first move (direction, steering, length) and every opposite second move, and returns
the first move of the pair whose end state has the smallest weighted error, so the robot
shuffles towards the target as a careful driver does. Every candidate is checked over its
whole sweep against the exact region.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.geometry.footprint import Footprint
from ackernav.parking.region import Region

__all__ = ["Move", "MoveSearchOptions", "arc_poses", "best_move", "move_error",
           "reverse_moves", "unpark_moves"]


@dataclass(frozen=True)
class Move:
    """Drive ``direction`` (+1/-1) along ``poses`` (base_link, canonical frame)."""

    direction: int
    poses: NDArray[np.float64]
    steer_rad: tuple[float, ...]
    cost: float = 0.0

    @property
    def length_m(self) -> float:
        """Length of the move."""
        return float(np.hypot(*np.diff(self.poses[:, :2], axis=0).T).sum())


@dataclass(frozen=True)
class MoveSearchOptions:
    """Search grid, error weights and tolerances."""

    steer_values: int = opt(9, ge=3, le=41)
    step_m: float = opt(0.01, gt=0.0, le=0.1)
    max_move_m: float = opt(2.5, gt=0.0, le=10.0)
    first_stride: int = opt(4, ge=1, le=20)
    min_move_m: float = opt(0.04, gt=0.0, le=1.0)
    scale_x_m: float = opt(0.04, gt=0.0, le=1.0)
    scale_y_m: float = opt(0.015, gt=0.0, le=1.0)
    scale_yaw_rad: float = opt(0.012, gt=0.0, le=1.0)
    second_move_weight: float = opt(0.999, ge=0.0, le=1.0)


def arc_poses(start: NDArray[np.float64], direction: int, kappa: float, n: int,
              step_m: float) -> NDArray[np.float64]:
    """``n + 1`` base_link poses every ``step_m`` along an arc of curvature ``kappa``
    (tan(steer)/L) driven in ``direction``, starting at ``start``."""
    s = np.arange(n + 1) * step_m * direction
    x0, y0, a0 = float(start[0]), float(start[1]), float(start[2])
    a = a0 + kappa * s
    if abs(kappa) < 1e-9:
        return np.stack([x0 + s * math.cos(a0), y0 + s * math.sin(a0), a], axis=1)
    x = x0 + (np.sin(a) - math.sin(a0)) / kappa
    y = y0 - (np.cos(a) - math.cos(a0)) / kappa
    return np.stack([x, y, a], axis=1)


def _arcs_batch(starts: NDArray[np.float64], direction: int, kappas: NDArray[np.float64],
                n: int, step_m: float) -> NDArray[np.float64]:
    """Poses (S, K, n + 1, 3) of arcs from each start for each curvature."""
    s = np.arange(n + 1) * step_m * direction
    x0, y0, a0 = (starts[:, None, None, i] for i in range(3))
    k = kappas[None, :, None]
    a = a0 + k * s
    ks = np.where(np.abs(k) < 1e-9, 1.0, k)
    straight = np.abs(k) < 1e-9
    x = np.where(straight, x0 + s * np.cos(a0), x0 + (np.sin(a) - np.sin(a0)) / ks)
    y = np.where(straight, y0 + s * np.sin(a0), y0 - (np.cos(a) - np.cos(a0)) / ks)
    return np.stack(np.broadcast_arrays(x, y, a), axis=-1)


def move_error(poses: NDArray[np.float64], o: MoveSearchOptions) -> NDArray[np.float64]:
    """Weighted squared error of base_link poses from the target (the origin)."""
    a = (poses[..., 2] + math.pi) % (2 * math.pi) - math.pi
    return ((poses[..., 0] / o.scale_x_m) ** 2 + (poses[..., 1] / o.scale_y_m) ** 2
            + (a / o.scale_yaw_rad) ** 2)


def _feasible_prefix(ok: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """True up to (not including) the first infeasible sample along the last axis."""
    return np.cumprod(ok, axis=-1).astype(bool)


def best_move(pose: NDArray[np.float64], region: Region, footprint: Footprint,
              max_kappa: float, options: MoveSearchOptions | None = None,
              directions: tuple[int, ...] = (1, -1)) -> Move | None:
    """The first move of the best feasible two-move sequence from ``pose``; None if no move
    reduces the error."""
    o = options or MoveSearchOptions()
    kappas = np.linspace(-max_kappa, max_kappa, o.steer_values)
    n = round(o.max_move_m / o.step_m)
    start = np.asarray(pose, dtype=float)[None, :]
    e0 = float(move_error(start, o)[0])
    best: tuple[float, int, int, int] | None = None
    first_min = round(o.min_move_m / o.step_m)
    if not bool(region.contains_footprint(footprint, start)[0]):
        # The slot estimate moved under the robot: judge moves in the region without margin.
        region = region.relaxed()
    for d in directions:
        arcs = _arcs_batch(start, d, kappas, n, o.step_m)[0]       # (K, n+1, 3)
        ok = _feasible_prefix(region.contains_footprint(footprint, arcs))
        e1 = move_error(arcs, o)
        idx = np.arange(first_min, n + 1, o.first_stride)
        ends = arcs[:, idx]                                         # (K, M, 3)
        valid = ok[:, idx]
        if not np.any(valid):
            continue
        flat = ends[valid]
        kk, mm = np.nonzero(valid)
        arcs2 = _arcs_batch(flat, -d, kappas, n, o.step_m)          # (F, K, n+1, 3)
        ok2 = _feasible_prefix(region.contains_footprint(footprint, arcs2))
        e2 = np.where(ok2, move_error(arcs2, o), np.inf).reshape(len(flat), -1).min(axis=1)
        score = np.minimum(e1[kk, idx[mm]], o.second_move_weight * e2)
        j = int(np.argmin(score))
        if best is None or score[j] < best[0]:
            best = (float(score[j]), d, int(kk[j]), int(idx[mm[j]]))
    if best is None or best[0] >= e0 * 0.98:
        return None
    _, d, k, m = best
    arc = arc_poses(start[0], d, float(kappas[k]), m, o.step_m)
    return Move(d, arc, (math.atan(float(kappas[k])),), best[0])


def _prefix_end(arc: NDArray[np.float64], region: Region,
                footprint: Footprint) -> int:
    """Index of the last pose of the feasible prefix of ``arc`` (-1 if the start fails)."""
    ok = _feasible_prefix(region.contains_footprint(footprint, arc))
    return int(np.count_nonzero(ok)) - 1


def _out_of_slot(arc: NDArray[np.float64], region: Region,
                 footprint: Footprint) -> NDArray[np.bool_]:
    """True where the whole footprint is in front of the row (in the aisle strip)."""
    corners = footprint.corners_at(arc)
    return np.asarray(np.all(corners[..., 1] >= region.sy1, axis=-1), dtype=bool)


def unpark_moves(region: Region, footprint: Footprint, kappa: float,
                 max_moves: int = 12, step_m: float = 0.01, lane_max_y: float | None = None,
                 lane_y: float | None = None, lane_kappa: float = 0.4,
                 max_heading_rad: float = 1.0, first: int = 1) -> list[Move] | None:
    """Leave the slot from the target (the origin) into the aisle, heading along the row:
    alternate forward arcs steering to the aisle and reverse arcs steering to the kerb, each
    as long as its sweep stays in the region, until a forward arc gets the footprint out;
    then straighten with an opposite forward arc, and (given ``lane_y``) shift to that lane
    with two gentle opposite arcs of curvature ``lane_kappa``. ``first`` -1 begins with a
    reverse arc (the slack behind the target: parking then ends forwards). Returns the
    moves, or None."""
    k = abs(kappa)
    pose = np.zeros(3)
    moves: list[Move] = []
    if first < 0:
        back = arc_poses(pose, -1, -k, round(max_heading_rad / k / step_m), step_m)
        jb = _prefix_end(back, region, footprint)
        if jb < 2:
            return None
        moves.append(Move(-1, back[: jb + 1], (math.atan(-k),)))
        pose = back[jb]
    for _ in range(max_moves):
        # Turn towards the aisle, but never further than ``max_heading_rad`` from the row
        # (beyond it the robot would leave facing across the aisle); at the cap go straight.
        n = max(1, round((max_heading_rad - float(pose[2])) / k / step_m))
        arc = arc_poses(pose, 1, k, n, step_m)
        j = _prefix_end(arc, region, footprint)
        if j < 0:
            return None
        if j == n:
            straight_on = arc_poses(arc[j], 1, 0.0, round(3.0 / step_m), step_m)
            js = _prefix_end(straight_on, region, footprint)
            arc = np.vstack([arc, straight_on[1:js + 1]]) if js > 0 else arc
            j = len(arc) - 1
        out = np.flatnonzero(_out_of_slot(arc[: j + 1], region, footprint))
        if out.size:
            # Out: keep going until the straightening arc fits, then straighten.
            for i in range(int(out[0]), j + 1, 2):
                straight = arc_poses(arc[i], 1, -k, round(float(arc[i, 2]) / k / step_m), step_m)
                if _prefix_end(straight, region, footprint) == len(straight) - 1 and (
                        lane_max_y is None or straight[-1, 1] <= lane_max_y):
                    # Two moves in the same direction: the robot stops and re-steers between
                    # the arcs (the steering rate limit makes a flying switch inexact).
                    moves.append(Move(1, arc[: i + 1], (math.atan(k),)))
                    moves.append(Move(1, straight, (math.atan(-k),)))
                    if lane_y is not None:
                        shift = _lane_shift(straight[-1], lane_y, lane_kappa, region,
                                            footprint, step_m)
                        if shift is None:
                            return None
                        moves.extend(shift)
                    return moves
            return None
        if j < 2:
            return None
        moves.append(Move(1, arc[: j + 1], (math.atan(k),)))
        pose = arc[j]
        n_back = round(max(max_heading_rad - float(pose[2]), 0.0) / k / step_m)
        if n_back < 2:
            return None
        back = arc_poses(pose, -1, -k, n_back, step_m)
        jb = _prefix_end(back, region, footprint)
        if jb < 2:
            return None
        moves.append(Move(-1, back[: jb + 1], (math.atan(-k),)))
        pose = back[jb]
    return None


def _lane_shift(pose: NDArray[np.float64], lane_y: float, kappa: float, region: Region,
                footprint: Footprint, step_m: float) -> list[Move] | None:
    """Two opposite forward arcs taking ``pose`` (heading 0) to lateral ``lane_y``."""
    dy = lane_y - float(pose[1])
    if abs(dy) < 0.02:
        return []
    r = 1.0 / kappa
    th = math.acos(max(-1.0, 1.0 - abs(dy) / (2.0 * r)))
    sgn = 1.0 if dy > 0 else -1.0
    n = max(1, round(th * r / step_m))
    a = arc_poses(pose, 1, sgn * kappa, n, step_m)
    b = arc_poses(a[-1], 1, -sgn * kappa, n, step_m)
    if not (bool(np.all(region.contains_footprint(footprint, a)))
            and bool(np.all(region.contains_footprint(footprint, b)))):
        return None
    return [Move(1, a, (math.atan(sgn * kappa),)), Move(1, b, (math.atan(-sgn * kappa),))]


def reverse_moves(moves: list[Move]) -> list[Move]:
    """The same path driven backwards in time: an unparking path becomes a parking path."""
    return [Move(-m.direction, m.poses[::-1].copy(), tuple(reversed(m.steer_rad)))
            for m in reversed(moves)]
