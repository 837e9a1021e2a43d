"""Numba kernels of the simulator: the uniform bucket grid, exact ray casting, exact footprint
contacts at a pose and swept along an arc. Checked against shapely references and dense
sampling in ``tests/sim``.

Geometry arrays: ``segs`` ``(S, 4)`` polygon edges oriented with the obstacle on their left
(exterior rings counter-clockwise), ``circles`` ``(C, 3)`` static circles, ``agents`` ``(A, 3)``
moving circles at the current time. Items are numbered segments first, then circles. The grid
is ``gp = (origin_x, origin_y, cell_m, nx, ny)`` with CSR buckets ``cell_start``,
``cell_items``; cell ``(ix, iy)`` is bucket ``iy * nx + ix``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = ["build_grid", "footprint_hits", "scan_ranges", "sweep_hits"]

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]

_TWO_PI = 2.0 * math.pi


@njit(cache=True)
def _seg_box(x0: float, y0: float, x1: float, y1: float, bx0: float, by0: float,
             bx1: float, by1: float) -> bool:  # pragma: no cover - numba
    """True if the segment touches the closed box (Liang-Barsky clipping)."""
    dx = x1 - x0
    dy = y1 - y0
    s0 = 0.0
    s1 = 1.0
    for k in range(4):
        if k == 0:
            p, q = -dx, x0 - bx0
        elif k == 1:
            p, q = dx, bx1 - x0
        elif k == 2:
            p, q = -dy, y0 - by0
        else:
            p, q = dy, by1 - y0
        if p == 0.0:
            if q < 0.0:
                return False
        else:
            r = q / p
            if p < 0.0:
                s0 = max(s0, r)
            else:
                s1 = min(s1, r)
            if s0 > s1:
                return False
    return True


@njit(cache=True)
def _item_cells(segs: F64, circles: F64, k: int, gp: F64) -> tuple[int, int, int, int]:
    """Clipped cell range (ix0, iy0, ix1, iy1) of item k's bounding box."""  # pragma: no cover
    ns = segs.shape[0]
    if k < ns:
        xa, xb = min(segs[k, 0], segs[k, 2]), max(segs[k, 0], segs[k, 2])
        ya, yb = min(segs[k, 1], segs[k, 3]), max(segs[k, 1], segs[k, 3])
    else:
        c = k - ns
        r = circles[c, 2]
        xa, xb = circles[c, 0] - r, circles[c, 0] + r
        ya, yb = circles[c, 1] - r, circles[c, 1] + r
    nx, ny = int(gp[3]), int(gp[4])
    ix0 = min(max(int(math.floor((xa - gp[0]) / gp[2])), 0), nx - 1)
    ix1 = min(max(int(math.floor((xb - gp[0]) / gp[2])), 0), nx - 1)
    iy0 = min(max(int(math.floor((ya - gp[1]) / gp[2])), 0), ny - 1)
    iy1 = min(max(int(math.floor((yb - gp[1]) / gp[2])), 0), ny - 1)
    return ix0, iy0, ix1, iy1


@njit(cache=True)
def _item_in_cell(segs: F64, circles: F64, k: int, gp: F64, ix: int,
                  iy: int) -> bool:  # pragma: no cover - numba
    eps = 1e-9 * gp[2]
    bx0 = gp[0] + ix * gp[2] - eps
    by0 = gp[1] + iy * gp[2] - eps
    bx1 = bx0 + gp[2] + 2 * eps
    by1 = by0 + gp[2] + 2 * eps
    ns = segs.shape[0]
    if k < ns:
        return _seg_box(segs[k, 0], segs[k, 1], segs[k, 2], segs[k, 3], bx0, by0, bx1, by1)
    c = k - ns
    qx = min(max(circles[c, 0], bx0), bx1) - circles[c, 0]
    qy = min(max(circles[c, 1], by0), by1) - circles[c, 1]
    return bool(qx * qx + qy * qy <= circles[c, 2] * circles[c, 2])


@njit(cache=True)
def build_grid(segs: F64, circles: F64, gp: F64) -> tuple[I64, I64]:
    """CSR buckets: every segment and circle in every cell it touches."""
    nx, ny = int(gp[3]), int(gp[4])
    n = segs.shape[0] + circles.shape[0]
    counts = np.zeros(nx * ny + 1, np.int64)
    for k in range(n):
        ix0, iy0, ix1, iy1 = _item_cells(segs, circles, k, gp)
        for iy in range(iy0, iy1 + 1):
            for ix in range(ix0, ix1 + 1):
                if _item_in_cell(segs, circles, k, gp, ix, iy):
                    counts[iy * nx + ix + 1] += 1
    start = np.cumsum(counts)
    fill = start[:-1].copy()
    items = np.empty(start[-1], np.int64)
    for k in range(n):
        ix0, iy0, ix1, iy1 = _item_cells(segs, circles, k, gp)
        for iy in range(iy0, iy1 + 1):
            for ix in range(ix0, ix1 + 1):
                if _item_in_cell(segs, circles, k, gp, ix, iy):
                    b = iy * nx + ix
                    items[fill[b]] = k
                    fill[b] += 1
    return start, items


@njit(cache=True)
def _beam_span(phi_lo: float, width: float, th0: float, inc: float, nb: int,
               k: int) -> tuple[int, int]:  # pragma: no cover - numba
    """Beam index range (inclusive, one beam of margin) of angular interval part k (0: direct,
    1: wrapped round 2 pi)."""
    rel = (phi_lo - th0) % _TWO_PI
    if k == 0:
        i0 = int(math.floor(rel / inc)) - 1
        i1 = int(math.floor((rel + width) / inc)) + 1
    else:
        if rel + width < _TWO_PI - inc:
            return 0, -1
        i0 = int(math.floor((rel - _TWO_PI) / inc)) - 1
        i1 = int(math.floor((rel + width - _TWO_PI) / inc)) + 1
    return max(i0, 0), min(i1, nb - 1)


@njit(cache=True)
def _cast_segment(ax: float, ay: float, bx: float, by: float, th0: float, lp: F64,
                  dx: F64, dy: F64, row: F64) -> None:  # pragma: no cover - numba
    """Update the nearest hits ``row`` with one edge given relative to the laser origin."""
    ex = bx - ax
    ey = by - ay
    if ey * ax - ex * ay >= 0.0:  # origin on the obstacle side: a back face
        return
    ee = ex * ex + ey * ey
    s = min(max(-(ax * ex + ay * ey) / ee, 0.0), 1.0)
    px, py = ax + s * ex, ay + s * ey
    if px * px + py * py > lp[2] * lp[2]:
        return
    pa = math.atan2(ay, ax)
    pb = math.atan2(by, bx)
    width = (pa - pb) % _TWO_PI
    nb = row.shape[0]
    for part in range(2):
        i0, i1 = _beam_span(pb, width, th0, lp[1], nb, part)
        for i in range(i0, i1 + 1):
            den = dx[i] * ey - dy[i] * ex
            if den == 0.0:
                continue
            t = (ax * ey - ay * ex) / den
            u = (ax * dy[i] - ay * dx[i]) / den
            if 0.0 <= u <= 1.0 and 0.0 < t < row[i]:
                row[i] = t


@njit(cache=True)
def _cast_circle(cx: float, cy: float, r: float, th0: float, lp: F64, dx: F64, dy: F64,
                 row: F64) -> None:  # pragma: no cover - numba
    """Update the nearest hits ``row`` with one circle given relative to the laser origin."""
    d2 = cx * cx + cy * cy
    rr = r * r
    if d2 <= rr:
        return
    dist = math.sqrt(d2)
    if dist - r > lp[2]:
        return
    half = math.asin(min(r / dist, 1.0))
    phi = math.atan2(cy, cx)
    nb = row.shape[0]
    c = d2 - rr
    for part in range(2):
        i0, i1 = _beam_span(phi - half, 2.0 * half, th0, lp[1], nb, part)
        for i in range(i0, i1 + 1):
            b = dx[i] * cx + dy[i] * cy
            disc = b * b - c
            if b > 0.0 and disc >= 0.0:
                t = b - math.sqrt(disc)
                if 0.0 < t < row[i]:
                    row[i] = t


@njit(cache=True)
def scan_ranges(poses: F64, beam_cs: F64, lp: F64, segs: F64, circles: F64, agents: F64,
                cell_start: I64, cell_items: I64, gp: F64, out: F64) -> None:
    """Exact nearest hits of every beam from laser poses ``(N, 3)`` into ``out`` ``(N, B)``.

    ``beam_cs`` is ``(B, 2)`` cos/sin of the beam angles in the laser frame, ``lp`` is
    ``(angle_min, increment, range_max, range_min)``. Hits beyond range_max are +inf and
    hits closer than range_min are -inf (REP 117).
    """
    nb = beam_cs.shape[0]
    ns = segs.shape[0]
    stamp = np.zeros(ns + circles.shape[0], np.int64)
    dx = np.empty(nb)
    dy = np.empty(nb)
    nx, ny, cell = int(gp[3]), int(gp[4]), gp[2]
    rmax = lp[2]
    for p in range(poses.shape[0]):
        ox, oy, yaw = poses[p, 0], poses[p, 1], poses[p, 2]
        cy_, sy_ = math.cos(yaw), math.sin(yaw)
        for i in range(nb):
            dx[i] = beam_cs[i, 0] * cy_ - beam_cs[i, 1] * sy_
            dy[i] = beam_cs[i, 1] * cy_ + beam_cs[i, 0] * sy_
        row = out[p]
        row[:] = np.inf
        th0 = yaw + lp[0]
        ix0 = min(max(int(math.floor((ox - rmax - gp[0]) / cell)), 0), nx - 1)
        ix1 = min(max(int(math.floor((ox + rmax - gp[0]) / cell)), 0), nx - 1)
        iy0 = min(max(int(math.floor((oy - rmax - gp[1]) / cell)), 0), ny - 1)
        iy1 = min(max(int(math.floor((oy + rmax - gp[1]) / cell)), 0), ny - 1)
        for iy in range(iy0, iy1 + 1):
            for ix in range(ix0, ix1 + 1):
                b = iy * nx + ix
                for j in range(cell_start[b], cell_start[b + 1]):
                    k = cell_items[j]
                    if stamp[k] == p + 1:
                        continue
                    stamp[k] = p + 1
                    if k < ns:
                        _cast_segment(segs[k, 0] - ox, segs[k, 1] - oy, segs[k, 2] - ox,
                                      segs[k, 3] - oy, th0, lp, dx, dy, row)
                    else:
                        c = k - ns
                        _cast_circle(circles[c, 0] - ox, circles[c, 1] - oy, circles[c, 2],
                                     th0, lp, dx, dy, row)
        for a in range(agents.shape[0]):
            _cast_circle(agents[a, 0] - ox, agents[a, 1] - oy, agents[a, 2], th0, lp, dx,
                         dy, row)
        for i in range(nb):
            if row[i] > rmax:
                row[i] = np.inf
            elif row[i] < lp[3]:
                row[i] = -np.inf


@njit(cache=True)
def _footprint_cells(x: float, y: float, c: float, s: float, fp: F64, gp: F64,
                     margin: float) -> tuple[int, int, int, int]:
    """(ix0, ix1, iy0, iy1): the grid cells the footprint's bounding box at (x, y, cos,
    sin), grown by ``margin`` metres, covers (clamped to the grid)."""
    rear, front, hw = fp[0], fp[1], fp[2]
    xa, xb, ya, yb = np.inf, -np.inf, np.inf, -np.inf
    for lx, ly in ((-rear, -hw), (front, -hw), (front, hw), (-rear, hw)):
        wx, wy = x + c * lx - s * ly, y + s * lx + c * ly
        xa, xb, ya, yb = min(xa, wx), max(xb, wx), min(ya, wy), max(yb, wy)
    nx, ny, cell = int(gp[3]), int(gp[4]), gp[2]
    ix0 = min(max(int(math.floor((xa - margin - gp[0]) / cell)), 0), nx - 1)
    ix1 = min(max(int(math.floor((xb + margin - gp[0]) / cell)), 0), nx - 1)
    iy0 = min(max(int(math.floor((ya - margin - gp[1]) / cell)), 0), ny - 1)
    iy1 = min(max(int(math.floor((yb + margin - gp[1]) / cell)), 0), ny - 1)
    return ix0, ix1, iy0, iy1


@njit(cache=True)
def footprint_hits(pose: F64, fp: F64, segs: F64, circles: F64, agents: F64,
                   cell_start: I64, cell_items: I64, gp: F64, hits: I64) -> int:
    """Items touching the rectangle ``fp = (rear, front, half_width)`` at base_link ``pose``.

    Writes distinct item numbers (segments, then circles, then agents) into ``hits`` and
    returns how many; touching counts as a hit.
    """
    c, s = math.cos(pose[2]), math.sin(pose[2])
    x, y = pose[0], pose[1]
    rear, front, hw = fp[0], fp[1], fp[2]
    ns, nc = segs.shape[0], circles.shape[0]
    nx = int(gp[3])
    ix0, ix1, iy0, iy1 = _footprint_cells(x, y, c, s, fp, gp, 0.0)
    n = 0
    for iy in range(iy0, iy1 + 1):
        for ix in range(ix0, ix1 + 1):
            b = iy * nx + ix
            for j in range(cell_start[b], cell_start[b + 1]):
                k = cell_items[j]
                seen = False
                for h in range(n):
                    if hits[h] == k:
                        seen = True
                if seen:
                    continue
                if k < ns:
                    ax, ay = segs[k, 0] - x, segs[k, 1] - y
                    bx, by = segs[k, 2] - x, segs[k, 3] - y
                    touch = _seg_box(c * ax + s * ay, -s * ax + c * ay, c * bx + s * by,
                                     -s * bx + c * by, -rear, -hw, front, hw)
                else:
                    q = k - ns
                    touch = _circle_box(circles[q, 0] - x, circles[q, 1] - y, circles[q, 2],
                                        c, s, rear, front, hw)
                if touch and n < hits.shape[0]:
                    hits[n] = k
                    n += 1
    for a in range(agents.shape[0]):
        if n < hits.shape[0] and _circle_box(agents[a, 0] - x, agents[a, 1] - y,
                                             agents[a, 2], c, s, rear, front, hw):
            hits[n] = ns + nc + a
            n += 1
    return n


@njit(cache=True)
def _circle_box(cx: float, cy: float, r: float, c: float, s: float, rear: float, front: float,
                hw: float) -> bool:  # pragma: no cover - numba
    """True if the circle (centre relative to base_link, world axes) touches the body box."""
    lx = c * cx + s * cy
    ly = -s * cx + c * cy
    qx = min(max(lx, -rear), front) - lx
    qy = min(max(ly, -hw), hw) - ly
    return qx * qx + qy * qy <= r * r


# Swept contacts ---------------------------------------------------------------------------
# A rigid motion along a circular arc moves every point p on the rational circle
#     p(w) = p + (w u + w^2 h u_perp) / (1 + h^2 w^2),   0 <= w <= tan(h) / h,
# with u the point's displacement rate (its velocity times the motion's duration), h half the
# turn and u_perp = (-u_y, u_x); h = 0 is a straight line. Distances to lines and points along
# it are quadratics in w, solved in closed form: no sampling.

_TOUCH_M = 1e-12  # slack of the closed tests, far below any geometry's precision
# Turns below this are straight: the arc's end differs from the line's by ds * dyaw / 2, far
# below a femtometre, while denormal turns (5e-324 rad) overflow the quadratics' roots.
_STRAIGHT_RAD = 1e-15
_MAX_PIECE_RAD = 0.5 * math.pi  # the rational form needs |h| < pi / 2; split longer turns


@njit(cache=True)
def _w_end(h: float) -> float:  # pragma: no cover - numba
    """Parameter w at the end of a motion turning by 2 h."""
    if abs(h) < 1e-6:
        return 1.0 + h * h / 3.0
    return math.tan(h) / h


@njit(cache=True)
def _arc_point(px: float, py: float, ux: float, uy: float, h: float,
               w: float) -> tuple[float, float]:  # pragma: no cover - numba
    """Where the point p has moved at parameter w."""
    d = 1.0 + h * h * w * w
    return px + (w * ux - w * w * h * uy) / d, py + (w * uy + w * w * h * ux) / d


@njit(cache=True)
def _quad_roots(qa: float, qb: float, qc: float) -> tuple[int, float, float]:
    """Real roots of qa w^2 + qb w + qc = 0 in the stable form; -1 when every w is one."""
    if qa == 0.0:
        if qb == 0.0:
            return (-1 if qc == 0.0 else 0), 0.0, 0.0
        return 1, -qc / qb, 0.0
    disc = qb * qb - 4.0 * qa * qc
    if disc < 0.0:
        return 0, 0.0, 0.0
    q = -0.5 * (qb + math.copysign(math.sqrt(disc), qb))
    if q == 0.0:
        return 1, 0.0, 0.0
    return 2, q / qa, qc / q


@njit(cache=True)
def _arc_meets_segment(px: float, py: float, ux: float, uy: float, h: float, w_end: float,
                       ax: float, ay: float, bx: float, by: float) -> bool:  # pragma: no cover
    """True if the moving point p(w), 0 <= w <= w_end, meets the closed segment a-b."""
    ex, ey = bx - ax, by - ay
    length = math.hypot(ex, ey)
    mx, my = ex / length, ey / length
    k = mx * (py - ay) - my * (px - ax)   # signed distance to the segment's line
    a = mx * uy - my * ux                 # its rate
    b = mx * ux + my * uy                 # the rate along the line (turns into distance)
    n, r0, r1 = _quad_roots(k * h * h + h * b, a, k)
    if n < 0:  # sliding along the line: compare the spans
        qx, qy = _arc_point(px, py, ux, uy, h, w_end)
        t0 = mx * (px - ax) + my * (py - ay)
        t1 = mx * (qx - ax) + my * (qy - ay)
        return max(t0, t1) >= -_TOUCH_M and min(t0, t1) <= length + _TOUCH_M
    slack = _TOUCH_M * w_end
    for i in range(n):
        w = r0 if i == 0 else r1
        if -slack <= w <= w_end + slack:
            qx, qy = _arc_point(px, py, ux, uy, h, min(max(w, 0.0), w_end))
            t = mx * (qx - ax) + my * (qy - ay)
            if -_TOUCH_M <= t <= length + _TOUCH_M:
                return True
    return False


@njit(cache=True)
def _arc_near_point(px: float, py: float, ux: float, uy: float, h: float, w_end: float,
                    kx: float, ky: float, r: float) -> bool:  # pragma: no cover - numba
    """True if the moving point p(w), 0 <= w <= w_end, comes within r of the point k.

    (|p(w) - k|^2 - r^2) (1 + h^2 w^2) is the quadratic A w^2 + B w + C; test its minimum.
    """
    ex, ey = px - kx, py - ky
    c = ex * ex + ey * ey - r * r
    qa = c * h * h + 2.0 * h * (ey * ux - ex * uy) + ux * ux + uy * uy
    qb = 2.0 * (ex * ux + ey * uy)
    low = min(c, (qa * w_end + qb) * w_end + c)
    if qa > 0.0 and 0.0 < -qb < 2.0 * qa * w_end:
        low = min(low, c - qb * qb / (4.0 * qa))
    return low <= 0.0


@njit(cache=True)
def _segment_sweep(ax: float, ay: float, bx: float, by: float, ds: float, dyaw: float,
                   rear: float, front: float, hw: float) -> bool:  # pragma: no cover - numba
    """True if the segment (in the body frame at the motion's start) touches the body box at
    any time of the motion ``ds``, ``dyaw`` (|dyaw| <= pi / 2).

    The first touch of a segment and a box puts a box corner on the segment or a segment end
    on a box edge, so the start pose, the four corner arcs against the segment and the two
    end arcs (relative to the body) against the four edges decide it exactly.
    """
    if _seg_box(ax, ay, bx, by, -rear, -hw, front, hw):
        return True
    h = 0.5 * dyaw
    w_end = _w_end(h)
    corners = ((-rear, -hw), (front, -hw), (front, hw), (-rear, hw))
    for cx, cy in corners:
        if _arc_meets_segment(cx, cy, ds - dyaw * cy, dyaw * cx, h, w_end, ax, ay, bx, by):
            return True
    for px, py in ((ax, ay), (bx, by)):
        ux, uy = -ds + dyaw * py, -dyaw * px  # the world point as the body sees it
        for i in range(4):
            (x0, y0), (x1, y1) = corners[i], corners[(i + 1) % 4]
            if _arc_meets_segment(px, py, ux, uy, -h, w_end, x0, y0, x1, y1):
                return True
    return False


@njit(cache=True)
def _circle_sweep(px: float, py: float, r: float, ds: float, dyaw: float, rear: float,
                  front: float, hw: float) -> bool:  # pragma: no cover - numba
    """True if the circle (centre in the body frame at the motion's start) touches the body
    box at any time of the motion ``ds``, ``dyaw`` (|dyaw| <= pi / 2).

    At a first touch the centre is r from a corner or r out from an edge, so the start pose,
    the centre's arc (relative to the body) against the four corners and against the four
    edges pushed out by r decide it exactly.
    """
    if _circle_box(px, py, r, 1.0, 0.0, rear, front, hw):
        return True
    h = -0.5 * dyaw
    w_end = _w_end(h)
    ux, uy = -ds + dyaw * py, -dyaw * px
    for cx, cy in ((-rear, -hw), (front, -hw), (front, hw), (-rear, hw)):
        if _arc_near_point(px, py, ux, uy, h, w_end, cx, cy, r):
            return True
    for x0, y0, x1, y1 in ((-rear, -hw - r, front, -hw - r), (front + r, -hw, front + r, hw),
                           (front, hw + r, -rear, hw + r), (-rear - r, hw, -rear - r, -hw)):
        if _arc_meets_segment(px, py, ux, uy, h, w_end, x0, y0, x1, y1):
            return True
    return False


@njit(cache=True)
def _pose_after(x: float, y: float, yaw: float, ds: float,
                dyaw: float) -> tuple[float, float, float]:  # pragma: no cover - numba
    """The pose after an arc of length ds turning by dyaw (as ``vehicle.arc``, yaw unwrapped)."""
    if abs(dyaw) < 1e-9:
        sinc, cosc = 1.0 - dyaw * dyaw / 6.0, dyaw / 2.0
    else:
        sinc, cosc = math.sin(dyaw) / dyaw, (1.0 - math.cos(dyaw)) / dyaw
    c, s = math.cos(yaw), math.sin(yaw)
    return x + ds * (c * sinc - s * cosc), y + ds * (s * sinc + c * cosc), yaw + dyaw


@njit(cache=True)
def _static_sweep(k: int, pose: F64, ds: float, dyaw: float, pieces: int, fp: F64, segs: F64,
                  circles: F64) -> bool:  # pragma: no cover - numba
    """True if static item k touches the footprint during the motion (in ``pieces`` parts)."""
    ns = segs.shape[0]
    for j in range(pieces):
        x, y, yaw = _pose_after(pose[0], pose[1], pose[2], ds * j / pieces, dyaw * j / pieces)
        c, s = math.cos(yaw), math.sin(yaw)
        if k < ns:
            ax, ay = segs[k, 0] - x, segs[k, 1] - y
            bx, by = segs[k, 2] - x, segs[k, 3] - y
            if _segment_sweep(c * ax + s * ay, -s * ax + c * ay, c * bx + s * by,
                              -s * bx + c * by, ds / pieces, dyaw / pieces, fp[0], fp[1],
                              fp[2]):
                return True
        else:
            q = k - ns
            cx, cy = circles[q, 0] - x, circles[q, 1] - y
            if _circle_sweep(c * cx + s * cy, -s * cx + c * cy, circles[q, 2], ds / pieces,
                             dyaw / pieces, fp[0], fp[1], fp[2]):
                return True
    return False


@njit(cache=True)
def _agent_sweep(a: int, pose: F64, ds: float, dyaw: float, pieces: int, tol: float, fp: F64,
                 agents0: F64, agents1: F64) -> bool:  # pragma: no cover - numba
    """True if agent a (moving straight from agents0[a] to agents1[a]) may touch the footprint
    during the motion: in each of n parts it stands at its midpoint, its radius grown by half
    its move in that part (<= tol), so the test is conservative by at most tol."""
    dax, day = agents1[a, 0] - agents0[a, 0], agents1[a, 1] - agents0[a, 1]
    move = math.hypot(dax, day)
    n = max(pieces, int(math.ceil(0.5 * move / tol)))
    r = agents0[a, 2] + 0.5 * move / n
    for j in range(n):
        x, y, yaw = _pose_after(pose[0], pose[1], pose[2], ds * j / n, dyaw * j / n)
        c, s = math.cos(yaw), math.sin(yaw)
        f = (j + 0.5) / n
        cx = agents0[a, 0] + f * dax - x
        cy = agents0[a, 1] + f * day - y
        if _circle_sweep(c * cx + s * cy, -s * cx + c * cy, r, ds / n, dyaw / n, fp[0], fp[1],
                         fp[2]):
            return True
    return False


@njit(cache=True)
def sweep_hits(pose: F64, motion: F64, fp: F64, segs: F64, circles: F64, agents0: F64,
               agents1: F64, cell_start: I64, cell_items: I64, gp: F64, hits: I64) -> int:
    """Items the rectangle ``fp = (rear, front, half_width)`` touches while base_link moves
    from ``pose`` along the arc ``motion = (ds, dyaw, agent_tol)``.

    Static items are exact; agents move straight from ``agents0`` to ``agents1`` meanwhile
    and are conservative by at most ``agent_tol`` metres. Writes distinct item numbers
    (segments, then circles, then agents) into ``hits`` and returns how many.
    """
    ds, dyaw, tol = motion[0], motion[1], motion[2]
    if abs(dyaw) < _STRAIGHT_RAD:  # a turn this small is a straight line (no 1/h blow-up)
        dyaw = 0.0
    rear, front, hw = fp[0], fp[1], fp[2]
    reach = abs(ds) + abs(dyaw) * math.hypot(max(rear, front), hw)  # farthest any point goes
    pieces = max(1, int(math.ceil(abs(dyaw) / _MAX_PIECE_RAD)))
    c, s = math.cos(pose[2]), math.sin(pose[2])
    x, y = pose[0], pose[1]
    ns, nc = segs.shape[0], circles.shape[0]
    nx = int(gp[3])
    ix0, ix1, iy0, iy1 = _footprint_cells(x, y, c, s, fp, gp, reach)
    n = 0
    for iy in range(iy0, iy1 + 1):
        for ix in range(ix0, ix1 + 1):
            b = iy * nx + ix
            for j in range(cell_start[b], cell_start[b + 1]):
                k = cell_items[j]
                seen = False
                for i in range(n):
                    if hits[i] == k:
                        seen = True
                if seen or n >= hits.shape[0]:
                    continue
                if k < ns:  # nothing farther than reach from the start box can be touched
                    ax, ay = segs[k, 0] - x, segs[k, 1] - y
                    bx, by = segs[k, 2] - x, segs[k, 3] - y
                    near = _seg_box(c * ax + s * ay, -s * ax + c * ay, c * bx + s * by,
                                    -s * bx + c * by, -rear - reach, -hw - reach,
                                    front + reach, hw + reach)
                else:
                    q = k - ns
                    near = _circle_box(circles[q, 0] - x, circles[q, 1] - y,
                                       circles[q, 2] + reach, c, s, rear, front, hw)
                if near and _static_sweep(k, pose, ds, dyaw, pieces, fp, segs, circles):
                    hits[n] = k
                    n += 1
    for a in range(agents0.shape[0]):
        move = math.hypot(agents1[a, 0] - agents0[a, 0], agents1[a, 1] - agents0[a, 1])
        if n < hits.shape[0] and _circle_box(
                agents0[a, 0] - x, agents0[a, 1] - y, agents0[a, 2] + move + reach, c, s,
                rear, front, hw) and _agent_sweep(a, pose, ds, dyaw, pieces, tol, fp, agents0,
                                                  agents1):
            hits[n] = ns + nc + a
            n += 1
    return n
