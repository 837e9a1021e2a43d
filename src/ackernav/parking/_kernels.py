"""Numba kernels of the scan-gaps detector: binning hits into its row grid, reading the
fine hit memory back around a point, and gathering cells aligned on the local kerb line.

The grid is ``(nx, ny)``: x along the row, y across; per cell a hit count and the sums of
the hits' row-frame x and y (float32, added in the order given, as ``numpy.add.at`` does).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = ["accumulate_hits", "accumulate_passes", "aligned_cells", "cell_means_near"]


@njit(cache=True)
def accumulate_hits(hits: NDArray[np.uint16], xsum: NDArray[np.float32],
                    ysum: NDArray[np.float32], seen3: NDArray[np.bool_],
                    seen3_cols: NDArray[np.int64], lat_hits: NDArray[np.int64],
                    ix: NDArray[np.int64], iy: NDArray[np.int64], x: NDArray[np.float32],
                    y: NDArray[np.float32]) -> None:
    """Add hits at cells (ix, iy) (in the grid) with row-frame (x, y), in place; a cell hit
    for the first time marks itself and its lateral neighbours in ``seen3`` (within rows
    1 .. ny-2) and counts each newly marked cell in ``seen3_cols`` of its lateral bin."""
    ny = hits.shape[1]
    for k in range(ix.shape[0]):
        i = ix[k]
        j = iy[k]
        if hits[i, j] == 0:
            for dj in range(-1, 2):
                jj = j + dj
                if 1 <= jj <= ny - 2 and not seen3[i, jj]:
                    seen3[i, jj] = True
                    seen3_cols[jj] += 1
        if hits[i, j] < 65535:  # uint16: saturate (a robot standing still keeps adding)
            hits[i, j] += 1
        ysum[i, j] += y[k]
        xsum[i, j] += x[k]
        lat_hits[j] += 1


@njit(cache=True)
def cell_means_near(hits: NDArray[np.uint16], xsum: NDArray[np.float32],
                    ysum: NDArray[np.float32], i0: int, i1: int, j0: int, j1: int,
                    cx: float, cy: float, radius: float, min_hits: int
                    ) -> NDArray[np.float64]:
    """Mean hit (x, y) of every cell in ``[i0, i1) x [j0, j1)`` hit at least ``min_hits``
    times whose mean lies within ``radius`` of (cx, cy), in row-major cell order."""
    n = 0
    for i in range(i0, i1):
        for j in range(j0, j1):
            if hits[i, j] >= min_hits:
                n += 1
    out = np.empty((n, 2))
    m = 0
    r2 = radius * radius
    for i in range(i0, i1):
        for j in range(j0, j1):
            h = hits[i, j]
            if h >= min_hits:
                px = np.float64(xsum[i, j]) / np.float64(h)
                py = np.float64(ysum[i, j]) / np.float64(h)
                dx = px - cx
                dy = py - cy
                if dx * dx + dy * dy < r2:
                    out[m, 0] = px
                    out[m, 1] = py
                    m += 1
    return out[:m]


@njit(cache=True)
def aligned_cells(hits: NDArray[np.uint16], xsum: NDArray[np.float32],
                  ysum: NDArray[np.float32], base: NDArray[np.int64], t0: int, t1: int,
                  i0: int, i1: int
                  ) -> tuple[NDArray[np.uint16], NDArray[np.float32], NDArray[np.float32]]:
    """Per column ``i`` in ``[i0, i1)``, the cells ``base[i] + t0 .. base[i] + t1 - 1`` of the
    grid (hits, y sums, x sums; zero off the grid and in the other columns), as
    ``(nx, t1 - t0)`` arrays."""
    nx, ny = hits.shape
    m = t1 - t0
    h = np.zeros((nx, m), np.uint16)
    ys = np.zeros((nx, m), np.float32)
    xs = np.zeros((nx, m), np.float32)
    for i in range(max(i0, 0), min(i1, nx)):
        for t in range(m):
            j = base[i] + t0 + t
            if 0 <= j < ny:
                h[i, t] = hits[i, j]
                ys[i, t] = ysum[i, j]
                xs[i, t] = xsum[i, j]
    return h, ys, xs


@njit(cache=True)
def accumulate_passes(passes: NDArray[np.uint16], lx: float, ly: float,
                      ex: NDArray[np.float64], ey: NDArray[np.float64], x0: float, y0: float,
                      cell: float, stop_cells: int) -> None:
    """Count, per grid cell, the beams from the laser at row-frame (lx, ly) to the ends
    (ex, ey) that crossed the cell's lateral centre line inside it and went on at least
    ``stop_cells`` cells further (the laser looked through it), in place. The grid's cell
    (i, j) spans x0 + i * cell .. and y0 + j * cell .."""
    nx, ny = passes.shape
    jl = int(np.floor((ly - y0) / cell))
    for k in range(ex.shape[0]):
        je = int(np.floor((ey[k] - y0) / cell))
        dy = ey[k] - ly
        if abs(dy) < 1e-9:
            continue
        step = 1 if je > jl else -1
        j = jl + step
        last = je - step * stop_cells
        while (step > 0 and j <= last) or (step < 0 and j >= last):
            if 0 <= j < ny:
                yc = y0 + (j + 0.5) * cell
                x = lx + (ex[k] - lx) * (yc - ly) / dy
                i = int(np.floor((x - x0) / cell))
                if 0 <= i < nx and passes[i, j] < 65535:
                    passes[i, j] += 1
            j += step
