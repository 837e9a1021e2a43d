"""Numba kernels of the raster walls: exact ray casting through the cells, exact footprint
contacts at a pose and swept along an arc. Checked against a slab test of every occupied
square and against shapely in ``tests/sim``.

Every occupied cell is a closed square. ``cheb`` ``(H, W)`` uint8 holds each cell's
Chebyshev distance in cells to the nearest occupied cell (0: occupied, capped at 255), so a
cell with ``d >= 1`` is the centre of a free block of ``2 d - 1`` cells a side. A beam crosses
such a block in one step, to the block's exit face, and enters the next cell by integer
arithmetic: with ``d == 1`` the step is one cell (Amanatides and Woo's traversal), so the hit
is the entry into the first occupied square, exactly. ``gp = (origin_x, origin_y, cell_m,
W, H)``; cell (row, col) covers ``[x0 + col cell_m, x0 + (col + 1) cell_m]`` along x.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from ackernav.sim._kernels import _MAX_PIECE_RAD, _pose_after, _seg_box, _segment_sweep

__all__ = ["raster_footprint_hits", "raster_scan", "raster_sweep_hits"]

_STRIDE = 4  # every 4th beam cast from the origin (in cones), the others between two of them

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]
U8 = NDArray[np.uint8]


@njit(cache=True)
def _along_line(u0: float, row: int, sx: int, ix: int, t_lim: float, inv: float,
                cheb: U8, w: int, h: int) -> float:  # pragma: no cover - numba
    """Beam running exactly along the horizontal grid line ``y = row`` from cell column
    ``ix`` in direction ``sx``: it touches the rows on both sides; entry t or inf."""
    while 0 <= ix < w:
        t = 0.0
        if sx > 0:
            t = max((ix - u0) * inv, 0.0)
        else:
            t = max((ix + 1 - u0) * inv, 0.0)
        if t > t_lim:
            return np.inf
        if (row < h and cheb[row, ix] == 0) or (row >= 1 and cheb[row - 1, ix] == 0):
            return t
        ix += sx
    return np.inf


@njit(cache=True)
def _on_occupied(u0: float, v0: float, ix: int, iy: int, cheb: U8, w: int,
                 h: int) -> bool:  # pragma: no cover - numba
    """True if the point (u0, v0) in cell (ix, iy) lies in an occupied closed square (its
    own, or a neighbour's when it sits on a grid line)."""
    if cheb[iy, ix] == 0:
        return True
    if cheb[iy, ix] > 1:
        return False
    xs = (ix, ix - 1) if u0 == ix and ix >= 1 else (ix, ix)
    ys = (iy, iy - 1) if v0 == iy and iy >= 1 else (iy, iy)
    for jx in xs:
        for jy in ys:
            if cheb[jy, jx] == 0:
                return True
    return False


@njit(cache=True)
def _corner_touch(ix: int, iy: int, sx: int, sy: int, cheb: U8, w: int,
                  h: int) -> bool:  # pragma: no cover - numba
    """True if a cell beside the corner a ray passes into cell (ix, iy) through is occupied."""
    jx, jy = ix - sx, iy - sy
    if 0 <= ix < w and 0 <= jy < h and cheb[jy, ix] == 0:
        return True
    return 0 <= jx < w and 0 <= iy < h and cheb[iy, jx] == 0


@njit(cache=True, inline="always")
def _cast_from(u0: float, v0: float, dx: float, dy: float, t_free: float, t_max: float,
               cheb: U8, w: int, h: int) -> float:  # pragma: no cover - numba
    """``_cast`` resumed at ``t_free`` inside the grid, or -1 where that point's cell is not
    a free cell inside the grid (rounding at a wall: start again from the origin)."""
    if t_free > t_max:
        return np.inf
    ix = int(math.floor(u0 + t_free * dx))
    iy = int(math.floor(v0 + t_free * dy))
    if ix < 0 or ix >= w or iy < 0 or iy >= h:  # left the grid (convex) with nothing met
        return np.inf if 0.0 <= u0 < w and 0.0 <= v0 < h else -1.0
    d = int(cheb[iy, ix])
    if d == 0:
        return -1.0
    return _march(u0, v0, dx, dy, t_free, t_max, ix, iy, d, cheb, w, h)


@njit(cache=True, inline="always")
def _cast(u0: float, v0: float, dx: float, dy: float, t_free: float, t_max: float, cheb: U8,
          w: int, h: int) -> float:  # pragma: no cover - numba
    """Entry t (cell units) of the ray (u0, v0) + t (dx, dy) into the first occupied square,
    or inf when none is met before ``t_max``; the ray is known to be free before
    ``t_free`` (0: nothing known)."""
    if t_free > 0.0:
        t = _cast_from(u0, v0, dx, dy, t_free, t_max, cheb, w, h)
        if t >= 0.0:
            return t
    t0, t1 = 0.0, t_max
    inv_x = 1.0 / dx if dx != 0.0 else np.inf
    inv_y = 1.0 / dy if dy != 0.0 else np.inf
    if dx != 0.0:
        ta, tb = -u0 * inv_x, (w - u0) * inv_x
        t0, t1 = max(t0, min(ta, tb)), min(t1, max(ta, tb))
    elif not 0.0 <= u0 <= w:
        return np.inf
    if dy != 0.0:
        ta, tb = -v0 * inv_y, (h - v0) * inv_y
        t0, t1 = max(t0, min(ta, tb)), min(t1, max(ta, tb))
    elif not 0.0 <= v0 <= h:
        return np.inf
    if t0 > t1:
        return np.inf
    sx = 1 if dx > 0.0 else -1
    sy = 1 if dy > 0.0 else -1
    ix = min(max(int(math.floor(u0 + t0 * dx)), 0), w - 1)
    iy = min(max(int(math.floor(v0 + t0 * dy)), 0), h - 1)
    if t0 == 0.0 and _on_occupied(u0, v0, ix, iy, cheb, w, h):
        return 0.0
    if dy == 0.0 and v0 == math.floor(v0):
        return _along_line(u0, int(v0), sx, ix, t1, inv_x, cheb, w, h)
    if dx == 0.0 and u0 == math.floor(u0):
        return _along_line(v0, int(u0), sy, iy, t1, inv_y, cheb.T, h, w)
    return _march(u0, v0, dx, dy, t0, t1, ix, iy, int(cheb[iy, ix]), cheb, w, h)


@njit(cache=True, inline="always")
def _march(u0: float, v0: float, dx: float, dy: float, t: float, t1: float, ix: int, iy: int,
           d0: int, cheb: U8, w: int, h: int) -> float:  # pragma: no cover - numba
    """The traversal from cell (ix, iy), which the ray occupies at ``t`` and whose distance
    ``d0`` the caller has read, up to ``t1``."""
    sx = 1 if dx > 0.0 else -1
    sy = 1 if dy > 0.0 else -1
    inv_x = 1.0 / dx if dx != 0.0 else np.inf
    inv_y = 1.0 / dy if dy != 0.0 else np.inf
    d = d0
    while True:
        if d == 0:
            return t
        # exit faces of the free block centred on (ix, iy): d - 1 cells beyond it each way
        fx = ix + d if sx > 0 else ix - d + 1
        fy = iy + d if sy > 0 else iy - d + 1
        tx = (fx - u0) * inv_x if dx != 0.0 else np.inf
        ty = (fy - v0) * inv_y if dy != 0.0 else np.inf
        if tx < ty:
            t = max(t, tx)
            ix += sx * d
            if d > 1:  # (one cell: the row stays)
                iy = min(max(int(math.floor(v0 + t * dy)), iy - d + 1), iy + d - 1)
        elif ty < tx:
            t = max(t, ty)
            iy += sy * d
            if d > 1:
                ix = min(max(int(math.floor(u0 + t * dx)), ix - d + 1), ix + d - 1)
        else:  # through the block's corner: the two cells beside it touch there too
            t = max(t, tx)
            ix += sx * d
            iy += sy * d
            if t <= t1 and _corner_touch(ix, iy, sx, sy, cheb, w, h):
                return t
        if t > t1 or ix < 0 or ix >= w or iy < 0 or iy >= h:
            return np.inf
        d = int(cheb[iy, ix])


@njit(cache=True, inline="always")
def _cone_step(u0: float, v0: float, ax: float, ay: float, half: float, t: float,
               cheb: U8, w: int, h: int) -> float:  # pragma: no cover - numba
    """How far every ray within ``half`` radians of the axis (ax, ay) can go from parameter
    ``t`` on (cell units) inside the free block around the axis point's cell: each ray's
    point stays within ``t' half`` of the axis point at the same t', which moves at most
    ``max(|ax|, |ay|)`` a unit in Chebyshev distance. 0 when the point is not in a free cell."""
    ix = int(math.floor(u0 + t * ax))
    iy = int(math.floor(v0 + t * ay))
    if ix < 0 or ix >= w or iy < 0 or iy >= h:
        return 0.0
    d = int(cheb[iy, ix])
    if d == 0:
        return 0.0
    step = (d - 1 - t * half) / (max(abs(ax), abs(ay)) + half)
    return max(step * (1.0 - 1e-9), 0.0)


_FACE_TOL = 1e-9  # cell units: a hit this close to a grid line lies on it


@njit(cache=True, inline="always")
def _on_face(u0: float, v0: float, dx: float, dy: float,
             t: float) -> tuple[int, int, int]:  # pragma: no cover - numba
    """(axis, line, row) of the face a hit at t entered strictly inside (away from its
    corners), or (-1, 0, 0): axis 0 is the grid line x = line in row ``row``, axis 1 the
    line y = line in column ``row``."""
    if not (0.0 < t < np.inf):
        return -1, 0, 0
    u, v = u0 + t * dx, v0 + t * dy
    ru, rv = math.floor(u + 0.5), math.floor(v + 0.5)
    if abs(u - ru) < _FACE_TOL and abs(v - rv) > _FACE_TOL:
        return 0, int(ru), int(math.floor(v))
    if abs(v - rv) < _FACE_TOL and abs(u - ru) > _FACE_TOL:
        return 1, int(rv), int(math.floor(u))
    return -1, 0, 0


@njit(cache=True, inline="always")
def _same_face(u0: float, v0: float, dxs: F64, dys: F64, raw: F64, a: int, b: int,
               i: int) -> float:  # pragma: no cover - numba
    """Beam i's hit when beams a < i < b both entered occupied cells through faces on the same
    grid line, in the same or adjacent rows, strictly inside them (so the cells in front are
    free): where beam i crosses those faces, if it does; else -1. Called with both hits
    nearer than the wedge bound: a square beam i met first would reach a neighbour's ray
    beyond its hit, so hold a point of the faces and one in front of them, and be one of
    the free cells in front."""
    ax, la, ka = _on_face(u0, v0, dxs[a], dys[a], raw[a])
    if ax < 0:
        return -1.0
    bx, lb, kb = _on_face(u0, v0, dxs[b], dys[b], raw[b])
    if bx != ax or lb != la or abs(kb - ka) > 1:
        return -1.0
    if ax == 0:
        d, da, db, o, q, dq = float(dxs[i]), dxs[a], dxs[b], u0, v0, float(dys[i])
    else:
        d, da, db, o, q, dq = float(dys[i]), dys[a], dys[b], v0, u0, float(dxs[i])
    if d == 0.0 or (d > 0.0) != (da > 0.0) or (d > 0.0) != (db > 0.0):
        return -1.0
    t = (la - o) * (1.0 / d)
    c = q + t * dq
    if t <= 0.0 or not min(ka, kb) + _FACE_TOL < c < max(ka, kb) + 1 - _FACE_TOL:
        return -1.0
    return t


@njit(cache=True)
def raster_scan(poses: F64, beam_cs: F64, lp: F64, cheb: U8, gp: F64, cone: int,
                out: F64) -> None:
    """Exact nearest hits of every beam on the occupied squares from laser poses ``(N, 3)``
    into ``out`` ``(N, B)`` (metres; +inf beyond range_max, -inf closer than range_min).

    ``beam_cs`` is ``(B, 2)`` cos/sin of beam angles ``increment`` apart in the laser frame,
    ``lp`` is ``(angle_min, increment, range_max, range_min)`` as for ``scan_ranges``.

    The even beams go out in bundles of ``cone`` (every other beam): a bundle steps through
    the free blocks as one cone (``_cone_step``) while the blocks are wide enough for all its
    rays, then splits in two; a single beam finishes with the exact traversal from where its
    cone got to (known free so far). Each odd beam then starts where its two neighbours' hits
    r-, r+ (cell units, a cell a unit square) show it free: a square it meets at t either
    reaches a neighbour's ray, at s >= min(r-, r+) and within the square's diameter sqrt(2)
    of t, or lies between the two rays, whose wedge of half-angle ``increment`` holds a unit
    square only beyond 1 / (2 sin increment) - sqrt(2) / 2. Every hit is the exact entry
    into the first square.
    """
    nb = beam_cs.shape[0]
    cell = gp[2]
    w, h = int(gp[3]), int(gp[4])
    t_max = lp[2] / cell
    inc = abs(lp[1])
    dxs = np.empty(nb)
    dys = np.empty(nb)
    raw = np.empty(nb)
    stack = np.empty((64, 3), np.int64)
    stack_t = np.empty(64)
    for p in range(poses.shape[0]):
        u0 = (poses[p, 0] - gp[0]) / cell
        v0 = (poses[p, 1] - gp[1]) / cell
        c, s = math.cos(poses[p, 2]), math.sin(poses[p, 2])
        for i in range(nb):
            dxs[i] = beam_cs[i, 0] * c - beam_cs[i, 1] * s
            dys[i] = beam_cs[i, 1] * c + beam_cs[i, 0] * s
        inside = 0.0 <= u0 < w and 0.0 <= v0 < h
        top_dx, top_dy, top_raw = dxs[::_STRIDE], dys[::_STRIDE], raw[::_STRIDE]
        nt = top_raw.shape[0]
        for first in range(0, nt, cone):
            stack[0, 0], stack[0, 1] = first, min(first + cone, nt) - 1
            stack_t[0] = 0.0
            _bundle(u0, v0, top_dx, top_dy, _STRIDE * inc, inside, t_max, cheb, w, h, stack,
                    stack_t, top_raw)
        gap = _STRIDE // 2
        while gap >= 1:  # each beam between two cast ones, gap beams either side
            wedge = 0.0
            if 0.0 < gap * inc < 0.25 * math.pi:
                wedge = 0.5 / math.sin(gap * inc) - 0.5 * math.sqrt(2.0)
            for i in range(gap, nb, 2 * gap):
                free = 0.0
                if i + gap < nb and inside:
                    a, b = i - gap, i + gap
                    if max(raw[a], raw[b]) <= wedge:
                        t = _same_face(u0, v0, dxs, dys, raw, a, b, i)
                        if t > 0.0:
                            raw[i] = t
                            continue
                    near = min(raw[a], raw[b], t_max) - math.sqrt(2.0)
                    free = (1.0 - 1e-12) * min(near, wedge)
                raw[i] = _cast(u0, v0, dxs[i], dys[i], free, t_max, cheb, w, h)
            gap //= 2
        for i in range(nb):
            r = raw[i] * cell
            if r > lp[2]:
                r = np.inf
            elif r < lp[3]:
                r = -np.inf
            out[p, i] = r


@njit(cache=True)
def _bundle(u0: float, v0: float, dxs: F64, dys: F64, inc: float, inside: bool, t_max: float,
            cheb: U8, w: int, h: int, stack: I64, stack_t: F64,
            raw: F64) -> None:  # pragma: no cover - numba
    """Cast the bundle on ``stack[0]`` (beams a..b from t), halving it where its cone stops."""
    top = 1
    while top > 0:
        top -= 1
        a, b, t = stack[top, 0], stack[top, 1], stack_t[top]
        if a == b or not inside:
            for i in range(a, b + 1):
                raw[i] = _cast(u0, v0, dxs[i], dys[i], t, t_max, cheb, w, h)
            continue
        ax, ay = dxs[a] + dxs[b], dys[a] + dys[b]
        norm = math.hypot(ax, ay)
        half = 0.5 * (b - a) * inc
        if norm < 1e-9 or half > 0.25 * math.pi:
            for i in range(a, b + 1):
                raw[i] = _cast(u0, v0, dxs[i], dys[i], 0.0, t_max, cheb, w, h)
            continue
        ax, ay = ax / norm, ay / norm
        while t < t_max:
            step = _cone_step(u0, v0, ax, ay, half, t, cheb, w, h)
            if step < 1.0:
                break
            t += step
        if t >= t_max:
            for i in range(a, b + 1):
                raw[i] = np.inf
            continue
        m = (a + b) // 2
        stack[top, 0], stack[top, 1] = a, m
        stack_t[top] = t
        stack[top + 1, 0], stack[top + 1, 1] = m + 1, b
        stack_t[top + 1] = t
        top += 2


# Contacts ------------------------------------------------------------------------------------
_LEFT, _RIGHT, _DOWN, _UP = 1, 2, 4, 8  # exposed faces: the neighbour across is free


@njit(cache=True)
def _cell_range(xa: float, xb: float, ya: float, yb: float,
                gp: F64) -> tuple[int, int, int, int]:  # pragma: no cover - numba
    """(ix0, ix1, iy0, iy1) of the cells whose closed squares may meet the box, clamped."""
    w, h, cell = int(gp[3]), int(gp[4]), gp[2]
    ix0 = max(int(math.floor((xa - gp[0]) / cell)) - 1, 0)
    ix1 = min(int(math.floor((xb - gp[0]) / cell)) + 1, w - 1)
    iy0 = max(int(math.floor((ya - gp[1]) / cell)) - 1, 0)
    iy1 = min(int(math.floor((yb - gp[1]) / cell)) + 1, h - 1)
    return ix0, ix1, iy0, iy1


@njit(cache=True)
def _footprint_box(x: float, y: float, c: float, s: float, fp: F64,
                   grow: float) -> tuple[float, float, float, float]:  # pragma: no cover
    """World bounding box of the footprint at (x, y, cos, sin) grown by ``grow``."""
    xa, xb, ya, yb = np.inf, -np.inf, np.inf, -np.inf
    for lx, ly in ((-fp[0], -fp[2]), (fp[1], -fp[2]), (fp[1], fp[2]), (-fp[0], fp[2])):
        wx, wy = x + c * lx - s * ly, y + s * lx + c * ly
        xa, xb, ya, yb = min(xa, wx), max(xb, wx), min(ya, wy), max(yb, wy)
    return xa - grow, xb + grow, ya - grow, yb + grow


@njit(cache=True)
def _add_tile(ix: int, iy: int, tiles: I64, tile_cells: int, base: int, hits: I64,
              n: int) -> int:  # pragma: no cover - numba
    """Append the item of cell (ix, iy)'s tile to ``hits`` unless there; the new count."""
    k = base + tiles[iy // tile_cells, ix // tile_cells]
    for j in range(n):
        if hits[j] == k:
            return n
    if n < hits.shape[0]:
        hits[n] = k
        n += 1
    return n


@njit(cache=True)
def _square_overlaps(x: float, y: float, c: float, s: float, fp: F64, sx0: float,
                     sy0: float, cell: float) -> bool:  # pragma: no cover - numba
    """True if the closed square at (sx0, sy0) meets the closed footprint rectangle: an edge
    of the square touches the rectangle, or the rectangle lies inside the square."""
    if _square_near(x, y, c, s, fp[0], fp[1], fp[2], sx0, sy0, cell):
        return True
    return sx0 <= x <= sx0 + cell and sy0 <= y <= sy0 + cell


@njit(cache=True)
def _square_near(x: float, y: float, c: float, s: float, rear: float, front: float,
                 hw: float, sx0: float, sy0: float, cell: float) -> bool:  # pragma: no cover
    """True if an edge of the closed square at (sx0, sy0) touches the box (rear, front, hw)
    about base_link at (x, y, cos, sin)."""
    pts = ((sx0, sy0), (sx0 + cell, sy0), (sx0 + cell, sy0 + cell), (sx0, sy0 + cell))
    for k in range(4):
        ax, ay = pts[k][0] - x, pts[k][1] - y
        bx, by = pts[(k + 1) % 4][0] - x, pts[(k + 1) % 4][1] - y
        if _seg_box(c * ax + s * ay, -s * ax + c * ay, c * bx + s * by, -s * bx + c * by,
                    -rear, -hw, front, hw):
            return True
    return False


@njit(cache=True)
def raster_footprint_hits(pose: F64, fp: F64, cheb: U8, gp: F64, tiles: I64, tile_cells: int,
                          base: int, hits: I64, n: int) -> int:
    """Add to ``hits[:n]`` the items ``base + tile slot`` of the tiles whose occupied squares
    touch the footprint ``fp = (rear, front, half_width)`` at base_link ``pose``; returns the
    new count. ``tiles`` ``(TH, TW)`` maps a tile to its slot."""
    x, y = pose[0], pose[1]
    c, s = math.cos(pose[2]), math.sin(pose[2])
    cell = gp[2]
    xa, xb, ya, yb = _footprint_box(x, y, c, s, fp, 0.0)
    ix0, ix1, iy0, iy1 = _cell_range(xa, xb, ya, yb, gp)
    for iy in range(iy0, iy1 + 1):
        for ix in range(ix0, ix1 + 1):
            if cheb[iy, ix] == 0 and _square_overlaps(x, y, c, s, fp, gp[0] + ix * cell,
                                                      gp[1] + iy * cell, cell):
                n = _add_tile(ix, iy, tiles, tile_cells, base, hits, n)
    return n


@njit(cache=True)
def _face_sweep(ax: float, ay: float, bx: float, by: float, pose: F64, ds: float, dyaw: float,
                pieces: int, fp: F64) -> bool:  # pragma: no cover - numba
    """True if the world segment a-b touches the footprint during the motion."""
    for j in range(pieces):
        x, y, yaw = _pose_after(pose[0], pose[1], pose[2], ds * j / pieces, dyaw * j / pieces)
        c, s = math.cos(yaw), math.sin(yaw)
        px, py, qx, qy = ax - x, ay - y, bx - x, by - y
        if _segment_sweep(c * px + s * py, -s * px + c * py, c * qx + s * qy,
                          -s * qx + c * qy, ds / pieces, dyaw / pieces, fp[0], fp[1], fp[2]):
            return True
    return False


@njit(cache=True)
def raster_sweep_hits(pose: F64, motion: F64, fp: F64, cheb: U8, exposed: U8, gp: F64,
                      tiles: I64, tile_cells: int, base: int, hits: I64, n: int) -> int:
    """Add to ``hits[:n]`` the tile items whose occupied squares the footprint touches while
    base_link moves from ``pose`` along the arc ``motion = (ds, dyaw, ...)``; the new count.

    Exact: the start pose against every occupied square, then the swept test of every
    exposed face (a face with free space across it) within the motion's reach. A first touch
    during the motion lies on the boundary of the occupied cells, so on an exposed face.
    """
    ds, dyaw = motion[0], motion[1]
    rear, front, hw = fp[0], fp[1], fp[2]
    reach = abs(ds) + abs(dyaw) * math.hypot(max(rear, front), hw)
    pieces = max(1, int(math.ceil(abs(dyaw) / _MAX_PIECE_RAD)))
    x, y = pose[0], pose[1]
    c, s = math.cos(pose[2]), math.sin(pose[2])
    cell = gp[2]
    n = raster_footprint_hits(pose, fp, cheb, gp, tiles, tile_cells, base, hits, n)
    if ds == 0.0 and dyaw == 0.0:
        return n
    xa, xb, ya, yb = _footprint_box(x, y, c, s, fp, reach)
    ix0, ix1, iy0, iy1 = _cell_range(xa, xb, ya, yb, gp)
    for iy in range(iy0, iy1 + 1):
        for ix in range(ix0, ix1 + 1):
            faces = exposed[iy, ix]
            if faces == 0:
                continue
            x0, y0 = gp[0] + ix * cell, gp[1] + iy * cell
            x1, y1 = gp[0] + (ix + 1) * cell, gp[1] + (iy + 1) * cell
            if not _square_near(x, y, c, s, rear + reach, front + reach, hw + reach, x0, y0,
                                cell):
                continue
            hit = ((faces & _LEFT and _face_sweep(x0, y0, x0, y1, pose, ds, dyaw, pieces, fp))
                   or (faces & _RIGHT
                       and _face_sweep(x1, y0, x1, y1, pose, ds, dyaw, pieces, fp))
                   or (faces & _DOWN
                       and _face_sweep(x0, y0, x1, y0, pose, ds, dyaw, pieces, fp))
                   or (faces & _UP and _face_sweep(x0, y1, x1, y1, pose, ds, dyaw, pieces, fp)))
            if hit:
                n = _add_tile(ix, iy, tiles, tile_cells, base, hits, n)
    return n
