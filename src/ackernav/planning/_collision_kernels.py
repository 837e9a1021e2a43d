"""Numba kernels of the Hybrid-A* collision checks: the footprint against the costmap at one
pose (offset tables with the centre-cost and empty-block shortcuts), cell by cell without
the tables' margins (near the ends of a request), and along a motion primitive (the swept
check). Coordinates are in cells of the full costmap (x along columns, y along rows); the
parameter vectors are those of :mod:`ackernav.planning._search_kernels`."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ackernav.planning._params import (
    PF_GX,
    PF_GY,
    PF_HL,
    PF_HW,
    PF_NEAR2,
    PF_OFF,
    PF_RAD,
    PF_SX,
    PF_SY,
    PI_BINS_ANY,
    PI_BSHIFT,
    PI_NSUB,
    PI_SUB,
    PI_THRESH,
    PI_UNKNOWN,
)

__all__ = ["bad_cost", "near_end", "pose_collides", "pose_collides_exact", "sweep_hits"]

_TWO_PI = 2.0 * math.pi


@njit(cache=True)
def bad_cost(c: int, allow_unknown: bool) -> bool:
    return c == 254 or (c == 255 and not allow_unknown)


@njit(cache=True)
def pose_collides(cost: np.ndarray, blocks: np.ndarray, offs: np.ndarray, counts: np.ndarray,
                  pi: np.ndarray, pf: np.ndarray, x: float, y: float, th: float, kbin: int
                  ) -> tuple[bool, int]:
    """(collides, centre cost) of the footprint at base_link (x, y, th), offsets of bin kbin."""
    h, w = cost.shape
    allow_unknown = pi[PI_UNKNOWN] != 0
    cx = x + pf[PF_OFF] * math.cos(th)
    cy = y + pf[PF_OFF] * math.sin(th)
    if not (cx >= 0.0 and cy >= 0.0 and cx < w and cy < h):
        return True, 255
    col = int(cx)
    row = int(cy)
    c = int(cost[row, col])
    if 253 <= c <= 254 or (c == 255 and not allow_unknown):
        return True, c
    rad = pf[PF_RAD]
    r0, r1 = math.floor(cy - rad), math.floor(cy + rad)
    c0, c1 = math.floor(cx - rad), math.floor(cx + rad)
    if r0 >= 0 and c0 >= 0 and r1 < h and c1 < w:
        # the shortcuts hold only where the whole footprint lies inside the grid
        if c < pi[PI_THRESH]:
            return False, c
        bshift = pi[PI_BSHIFT]
        hit = False
        for br in range(r0 >> bshift, (r1 >> bshift) + 1):
            for bc in range(c0 >> bshift, (c1 >> bshift) + 1):
                if blocks[br, bc]:
                    hit = True
        if not hit:
            return False, c
    sub = pi[PI_SUB]
    sx = min(int((cx - col) * sub), sub - 1)
    sy = min(int((cy - row) * sub), sub - 1)
    idx = (kbin * sub + sy) * sub + sx
    for k in range(counts[idx]):
        rr = row + offs[idx, k, 0]
        cc = col + offs[idx, k, 1]
        if rr < 0 or cc < 0 or rr >= h or cc >= w:
            return True, 255
        if bad_cost(cost[rr, cc], allow_unknown):
            return True, int(cost[rr, cc])
    return False, c


@njit(cache=True)
def _strip_span(xs: np.ndarray, ys: np.ndarray, y0: float, y1: float) -> tuple[float, float]:
    """x-range of the convex polygon (xs, ys) within the strip y0 <= y <= y1 (lo > hi: none)."""
    lo, hi = np.inf, -np.inf
    n = xs.shape[0]
    for i in range(n):
        ax, ay = xs[i], ys[i]
        bx, by = xs[(i + 1) % n], ys[(i + 1) % n]
        if y0 <= ay <= y1:
            lo, hi = min(lo, ax), max(hi, ax)
        for yy in (y0, y1):
            if (ay - yy) * (by - yy) < 0.0:
                xx = ax + (yy - ay) * (bx - ax) / (by - ay)
                lo, hi = min(lo, xx), max(hi, xx)
    return lo, hi


@njit(cache=True)
def pose_collides_exact(cost: np.ndarray, pi: np.ndarray, pf: np.ndarray, x: float, y: float,
                        th: float) -> bool:
    """The grown footprint at base_link (x, y, th) meets a forbidden cell (or leaves the
    grid), tested row by row on the cells it meets: no table's sub-cell or heading margin."""
    h, w = cost.shape
    allow_unknown = pi[PI_UNKNOWN] != 0
    c, s = math.cos(th), math.sin(th)
    cx = x + pf[PF_OFF] * c
    cy = y + pf[PF_OFF] * s
    hl, hw = pf[PF_HL], pf[PF_HW]
    xs = np.empty(4)
    ys = np.empty(4)
    for i, (a, b) in enumerate(((-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw))):
        xs[i] = cx + c * a - s * b
        ys[i] = cy + s * a + c * b
    for r in range(math.floor(ys.min()), math.floor(ys.max()) + 1):
        lo, hi = _strip_span(xs, ys, max(float(r), ys.min()), min(r + 1.0, ys.max()))
        if lo > hi:
            continue
        if r < 0 or r >= h:
            return True
        q0, q1 = math.floor(lo), math.floor(hi)
        if q0 < 0 or q1 >= w:
            return True
        for q in range(q0, q1 + 1):
            if bad_cost(cost[r, q], allow_unknown):
                return True
    return False


@njit(cache=True)
def near_end(pf: np.ndarray, x: float, y: float) -> bool:
    """Within the exact-check reach of the search's root or its target: where the ends of a
    tight request lie, a table hit is re-tested cell by cell."""
    ds = (x - pf[PF_SX]) ** 2 + (y - pf[PF_SY]) ** 2
    dg = (x - pf[PF_GX]) ** 2 + (y - pf[PF_GY]) ** 2
    return bool(min(ds, dg) <= pf[PF_NEAR2])


@njit(cache=True)
def sweep_hits(cost: np.ndarray, blocks: np.ndarray, offs: np.ndarray, counts: np.ndarray,
                prims: np.ndarray, pi: np.ndarray, pf: np.ndarray, p: int, x: float, y: float,
                th: float, exact: bool) -> bool:
    """True if a pose between the ends of primitive ``p`` from (x, y, th) collides
    (``exact``: a table hit is re-tested cell by cell)."""
    c, s = math.cos(th), math.sin(th)
    nb = pi[PI_BINS_ANY]
    for j in range(pi[PI_NSUB]):
        lx, ly, dt = prims[p, 5 + 3 * j], prims[p, 6 + 3 * j], prims[p, 7 + 3 * j]
        pt = th + dt
        px, py = x + c * lx - s * ly, y + s * lx + c * ly
        kb = int(round(pt * nb / _TWO_PI)) % nb
        hit, _ = pose_collides(cost, blocks, offs, counts, pi, pf, px, py, pt, kb)
        if hit and exact:
            hit = pose_collides_exact(cost, pi, pf, px, py, pt)
        if hit:
            return True
    return False
