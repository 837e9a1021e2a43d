"""Numba kernels of the scan-gaps detector: binning hits into its row grid and reading the
fine hit memory back around a point.

The grid is ``(nx, ny)``: x along the row, y across; per cell a hit count and the sums of
the hits' row-frame x and y (float32, added in the order given, as ``numpy.add.at`` does).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = ["accumulate_hits", "cell_means_near"]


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
