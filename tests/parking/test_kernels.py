"""The scan-gaps kernels against plain numpy references."""

from __future__ import annotations

import numpy as np

from ackernav.parking._kernels import accumulate_hits, aligned_cells, cell_means_near


def _grid(nx: int, ny: int) -> tuple[np.ndarray, ...]:
    return (np.zeros((nx, ny), np.uint16), np.zeros((nx, ny), np.float32),
            np.zeros((nx, ny), np.float32), np.zeros((nx, ny), bool),
            np.zeros(ny, np.int64), np.zeros(ny, np.int64))


def test_accumulate_matches_add_at_and_the_seen_summaries() -> None:
    rng = np.random.default_rng(3)
    nx, ny = 12, 9
    hits, xs, ys, seen3, cols, lat = _grid(nx, ny)
    ref_h, ref_x, ref_y = (np.zeros((nx, ny), np.uint16), np.zeros((nx, ny), np.float32),
                           np.zeros((nx, ny), np.float32))
    for _ in range(5):  # several batches, repeated cells within and across them
        ix = rng.integers(0, nx, 40)
        iy = rng.integers(0, ny, 40)
        x = rng.normal(size=40).astype(np.float32)
        y = rng.normal(size=40).astype(np.float32)
        accumulate_hits(hits, xs, ys, seen3, cols, lat, ix, iy, x, y)
        np.add.at(ref_h, (ix, iy), 1)
        np.add.at(ref_x, (ix, iy), x)
        np.add.at(ref_y, (ix, iy), y)
    np.testing.assert_array_equal(hits, ref_h)
    np.testing.assert_array_equal(xs, ref_x)  # same float32 additions in the same order
    np.testing.assert_array_equal(ys, ref_y)
    np.testing.assert_array_equal(lat, ref_h.sum(axis=0))
    seen = ref_h > 0
    ref3 = np.zeros_like(seen)
    ref3[:, 1:-1] = seen[:, 1:-1] | seen[:, :-2] | seen[:, 2:]
    np.testing.assert_array_equal(seen3, ref3)
    np.testing.assert_array_equal(cols, ref3.sum(axis=0))


def test_cell_means_near_matches_numpy() -> None:
    rng = np.random.default_rng(4)
    hits = rng.integers(0, 4, (30, 20)).astype(np.uint16)
    xs = (rng.uniform(0, 30, (30, 20)) * hits).astype(np.float32)
    ys = (rng.uniform(0, 20, (30, 20)) * hits).astype(np.float32)
    i0, i1, j0, j1, c, r = 3, 25, 2, 18, np.array([14.0, 9.0]), 6.0
    got = cell_means_near(hits, xs, ys, i0, i1, j0, j1, c[0], c[1], r, 2)
    h = hits[i0:i1, j0:j1]
    ii, jj = np.nonzero(h >= 2)
    n = h[ii, jj].astype(np.float64)
    ref = np.stack([xs[i0:i1, j0:j1][ii, jj] / n, ys[i0:i1, j0:j1][ii, jj] / n], axis=1)
    ref = ref[np.hypot(*(ref - c).T) < r]
    assert len(ref) > 10
    np.testing.assert_array_equal(got, ref)
    assert cell_means_near(hits, xs, ys, 0, 0, 0, 5, 0.0, 0.0, 1.0, 1).shape == (0, 2)


def test_aligned_cells_match_fancy_indexing() -> None:
    rng = np.random.default_rng(5)
    nx, ny = 10, 8
    hits = rng.integers(0, 50, (nx, ny)).astype(np.uint16)
    xs = rng.normal(size=(nx, ny)).astype(np.float32)
    ys = rng.normal(size=(nx, ny)).astype(np.float32)
    base = rng.integers(-2, ny + 2, nx).astype(np.int64)  # some windows run off the grid
    h, y, x = aligned_cells(hits, xs, ys, base, -2, 3, 1, nx - 2)
    cols = base[:, None] + np.arange(-2, 3)[None, :]
    inside = (cols >= 0) & (cols < ny)
    inside[[0, nx - 2, nx - 1]] = False  # columns outside [1, nx - 2)
    rows = np.arange(nx)[:, None]
    cc = np.clip(cols, 0, ny - 1)
    assert h.shape == (nx, 5) and h.dtype == np.uint16
    np.testing.assert_array_equal(h, np.where(inside, hits[rows, cc], 0))
    np.testing.assert_array_equal(y, np.where(inside, ys[rows, cc], 0.0))
    np.testing.assert_array_equal(x, np.where(inside, xs[rows, cc], 0.0))


def test_accumulate_passes_matches_a_plain_reference() -> None:
    from ackernav.parking._kernels import accumulate_passes

    rng = np.random.default_rng(3)
    nx, ny, cell, x0, y0 = 60, 50, 0.1, -1.0, -2.5
    lx, ly = 1.5, 0.05
    ang = rng.uniform(-np.pi, np.pi, 200)
    r = rng.uniform(0.1, 3.0, 200)
    ex, ey = lx + r * np.cos(ang), ly + r * np.sin(ang)
    got = np.zeros((nx, ny), np.uint16)
    accumulate_passes(got, lx, ly, ex, ey, x0, y0, cell, 2)
    ref = np.zeros((nx, ny), np.uint16)
    jl = int(np.floor((ly - y0) / cell))
    for k in range(200):
        je = int(np.floor((ey[k] - y0) / cell))
        if je == jl:
            continue
        step = 1 if je > jl else -1
        for j in range(jl + step, je - 2 * step + step, step):
            yc = y0 + (j + 0.5) * cell
            x = lx + (ex[k] - lx) * (yc - ly) / (ey[k] - ly)
            i = int(np.floor((x - x0) / cell))
            if 0 <= i < nx and 0 <= j < ny:
                ref[i, j] += 1
    np.testing.assert_array_equal(got, ref)
    assert got.sum() > 0
