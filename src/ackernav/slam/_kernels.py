"""Numba kernels of the SLAM layer: likelihood splatting, max pooling, the two-level
branch-and-bound correlative search, Gauss-Newton refinement and log-odds ray casting.

Grids are ``(rows, cols)`` with row 0 at the lowest y; points are world ``(x, y)``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = [
    "bnb_search",
    "gn_refine",
    "max_pool",
    "raycast_logodds",
    "score_at",
    "splat_likelihood",
]


@njit(cache=True)
def splat_likelihood(grid: NDArray[np.float32], points: NDArray[np.float64], origin_x: float,
                     origin_y: float, res: float, sigma: float, radius_cells: int) -> None:
    """Raise ``grid`` to ``exp(-d^2 / 2 sigma^2)`` around each point (maximum, in place)."""
    h, w = grid.shape
    inv = 1.0 / (2.0 * sigma * sigma)
    for k in range(points.shape[0]):
        px = points[k, 0]
        py = points[k, 1]
        c0 = int(math.floor((px - origin_x) / res))
        r0 = int(math.floor((py - origin_y) / res))
        for r in range(r0 - radius_cells, r0 + radius_cells + 1):
            if r < 0 or r >= h:
                continue
            cy = origin_y + (r + 0.5) * res
            for c in range(c0 - radius_cells, c0 + radius_cells + 1):
                if c < 0 or c >= w:
                    continue
                cx = origin_x + (c + 0.5) * res
                d2 = (cx - px) ** 2 + (cy - py) ** 2
                v = math.exp(-d2 * inv)
                grid[r, c] = max(grid[r, c], v)


@njit(cache=True)
def max_pool(grid: NDArray[np.float32], size: int) -> NDArray[np.float32]:
    """``out[r, c] = max(grid[r:r+size, c:c+size])`` (clipped at the border)."""
    h, w = grid.shape
    tmp = np.zeros((h, w), dtype=np.float32)
    for r in range(h):
        for c in range(w):
            m = grid[r, c]
            for k in range(1, size):
                if c + k < w and grid[r, c + k] > m:
                    m = grid[r, c + k]
            tmp[r, c] = m
    out = np.zeros((h, w), dtype=np.float32)
    for r in range(h):
        for c in range(w):
            m = tmp[r, c]
            for k in range(1, size):
                if r + k < h and tmp[r + k, c] > m:
                    m = tmp[r + k, c]
            out[r, c] = m
    return out


@njit(cache=True)
def _sum_cells(grid: NDArray[np.float32], cells: NDArray[np.int64], a: int, dr: int,
               dc: int) -> float:
    h, w = grid.shape
    s = 0.0
    for i in range(cells.shape[1]):
        r = cells[a, i, 0] + dr
        c = cells[a, i, 1] + dc
        if 0 <= r < h and 0 <= c < w:
            s += grid[r, c]
    return s


@njit(cache=True)
def score_at(grid: NDArray[np.float32], cells: NDArray[np.int64], a: int, dr: int,
             dc: int) -> float:
    """Mean grid value under the point cells of angle ``a`` shifted by (dr, dc)."""
    total: float = _sum_cells(grid, cells, a, dr, dc)
    n: int = max(int(cells.shape[1]), 1)
    return total / n


@njit(cache=True)
def bnb_search(fine: NDArray[np.float32], coarse: NDArray[np.float32], block: int,
               cells: NDArray[np.int64], window: int, min_score: float, ex_r: int = 0,
               ex_c: int = 0, ex_radius: float = -1.0) -> tuple[int, int, int, float]:
    """Best (angle index, row shift, col shift, score) over shifts in [-window, window].

    ``cells`` is ``(angles, points, 2)`` base cells; ``coarse`` is ``max_pool(fine, block)``,
    an upper bound of the fine score of every shift in a ``block x block`` square. Exact.
    Shifts within ``ex_radius`` cells of ``(ex_r, ex_c)`` (any angle) are left out (the
    second peak of an ambiguous match); a negative radius leaves nothing out.
    """
    ex2 = ex_radius * ex_radius if ex_radius >= 0.0 else -1.0
    n_ang = cells.shape[0]
    n = max(cells.shape[1], 1)
    nb = (2 * window + 1 + block - 1) // block
    total = n_ang * nb * nb
    bounds = np.empty(total, dtype=np.float64)
    for a in range(n_ang):
        for i in range(nb):
            for j in range(nb):
                dr = -window + i * block
                dc = -window + j * block
                bounds[(a * nb + i) * nb + j] = _sum_cells(coarse, cells, a, dr, dc) / n
    order = np.argsort(-bounds)
    best = min_score
    best_a, best_r, best_c = -1, 0, 0
    for k in range(total):
        idx = order[k]
        if bounds[idx] <= best:
            break
        a = idx // (nb * nb)
        i = (idx // nb) % nb
        j = idx % nb
        for ii in range(block):
            dr = -window + i * block + ii
            if dr > window:
                break
            for jj in range(block):
                dc = -window + j * block + jj
                if dc > window:
                    break
                if (dr - ex_r) ** 2 + (dc - ex_c) ** 2 <= ex2:
                    continue
                s = _sum_cells(fine, cells, a, dr, dc) / n
                if s > best:
                    best = s
                    best_a, best_r, best_c = a, dr, dc
    return best_a, best_r, best_c, best


@njit(cache=True)
def _bilinear(grid: NDArray[np.float32], gx: float, gy: float) -> tuple[float, float, float]:
    """Value and gradient (per cell) at continuous cell coordinates (x = col, y = row),
    cell centres at integers."""
    h, w = grid.shape
    c0 = int(math.floor(gx))
    r0 = int(math.floor(gy))
    if c0 < 0 or r0 < 0 or c0 + 1 >= w or r0 + 1 >= h:
        return 0.0, 0.0, 0.0
    fx = gx - c0
    fy = gy - r0
    v00 = grid[r0, c0]
    v01 = grid[r0, c0 + 1]
    v10 = grid[r0 + 1, c0]
    v11 = grid[r0 + 1, c0 + 1]
    v = (v00 * (1 - fx) + v01 * fx) * (1 - fy) + (v10 * (1 - fx) + v11 * fx) * fy
    dx = (v01 - v00) * (1 - fy) + (v11 - v10) * fy
    dy = (v10 - v00) * (1 - fx) + (v11 - v01) * fx
    return v, dx, dy


@njit(cache=True)
def gn_refine(grid: NDArray[np.float32], origin_x: float, origin_y: float, res: float,
              points: NDArray[np.float64], pose: NDArray[np.float64], iterations: int
              ) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    """Gauss-Newton on sum (1 - M(T p))^2 with bilinear M; returns pose, J^T J, mean M."""
    x = pose.copy()
    H = np.zeros((3, 3))
    n = points.shape[0]
    mean_m = 0.0
    for it in range(iterations + 1):
        c = math.cos(x[2])
        s = math.sin(x[2])
        H[:, :] = 0.0
        g = np.zeros(3)
        total = 0.0
        for i in range(n):
            lx = points[i, 0]
            ly = points[i, 1]
            wx = x[0] + c * lx - s * ly
            wy = x[1] + s * lx + c * ly
            gx = (wx - origin_x) / res - 0.5
            gy = (wy - origin_y) / res - 0.5
            v, dvx, dvy = _bilinear(grid, gx, gy)
            total += v
            r = 1.0 - v
            dvx /= res
            dvy /= res
            j0 = -dvx
            j1 = -dvy
            j2 = -(dvx * (-s * lx - c * ly) + dvy * (c * lx - s * ly))
            jj = (j0, j1, j2)
            for a in range(3):
                g[a] += jj[a] * r
                for b in range(3):
                    H[a, b] += jj[a] * jj[b]
        mean_m = total / max(n, 1)
        if it == iterations:
            break
        A = H.copy()
        for a in range(3):
            A[a, a] += 1e-6 + 1e-3 * H[a, a]
        step = np.linalg.solve(A, -g)
        x += step
        if abs(step[0]) + abs(step[1]) < 1e-5 and abs(step[2]) < 1e-6:
            break
    return x, H, mean_m


@njit(cache=True)
def raycast_logodds(logodds: NDArray[np.float32], r0: int, c0: int, ends: NDArray[np.int64],
                    hits: NDArray[np.bool_], l_free: float, l_occ: float, l_min: float,
                    l_max: float) -> None:
    """Bresenham from (r0, c0) to every end cell: free along the ray, occupied at hits."""
    h, w = logodds.shape
    for k in range(ends.shape[0]):
        r1 = ends[k, 0]
        c1 = ends[k, 1]
        dr = abs(r1 - r0)
        dc = abs(c1 - c0)
        sr = 1 if r1 > r0 else -1
        sc = 1 if c1 > c0 else -1
        err = dc - dr
        r = r0
        c = c0
        while r != r1 or c != c1:
            if 0 <= r < h and 0 <= c < w:
                v = logodds[r, c] + l_free
                logodds[r, c] = v if v > l_min else l_min
            e2 = 2 * err
            if e2 > -dr:
                err -= dr
                c += sc
            if e2 < dc:
                err += dc
                r += sr
        if 0 <= r1 < h and 0 <= c1 < w:
            if hits[k]:
                v = logodds[r1, c1] + l_occ
                logodds[r1, c1] = v if v < l_max else l_max
            else:
                v = logodds[r1, c1] + l_free
                logodds[r1, c1] = v if v > l_min else l_min
