"""Numba kernels of the Hybrid-A* search: footprint collision check, indexed binary heap,
node hash table, the resumable cost-aware 2D heuristic (reverse resumable A* from the goal on
the 2x downsampled grid) and the resumable search loop itself. All state lives in arrays the
caller owns, so the search runs in chunks and the caller checks the clock in between.
Coordinates are in cells of the full costmap (x along columns, y along rows)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ackernav.planning._collision_kernels import (
    bad_cost,
    near_end,
    pose_collides,
    pose_collides_exact,
    sweep_hits,
)
from ackernav.planning._kernels import (
    RS_WORDS,
    dubins_solve,
    integrate_word,
    rs_solve,
    rs_weighted_length,
)
from ackernav.planning._params import (
    F_CLOSEST,
    F_LEN,
    F_TOLDIST,
    M_COUNTDOWN,
    M_GEN,
    M_HEAP,
    M_HEAP2,
    M_ITER,
    M_NODES,
    M_RESULT,
    M_TOLNODE,
    M_WORD,
    PF_ASTEP,
    PF_CHANGE,
    PF_COSTPEN,
    PF_CUSP,
    PF_DELTA,
    PF_GT,
    PF_GX,
    PF_GY,
    PF_HSCALE,
    PF_HWEIGHT,
    PF_MAXCOST,
    PF_MAXLEN,
    PF_NONSTRAIGHT,
    PF_OFF,
    PF_R,
    PF_RATIO,
    PF_REVERSE,
    PF_REWARD,
    PF_TOL,
    PF_TRAVEL,
    PF_WREV,
    PF_WTURN,
    PI_BINS,
    PI_BINS_ANY,
    PI_CELL,
    PI_FAR,
    PI_FLIP,
    PI_GOALKEY,
    PI_HALF,
    PI_MAXIT,
    PI_OVERRIDE,
    PI_RS,
    PI_UNKNOWN,
)

__all__ = [
    "EXHAUSTED",
    "FOUND_ANALYTIC",
    "FOUND_GOAL",
    "MAX_ITERATIONS",
    "RUNNING",
    "downsample_and_blocks",
    "hash_rehash",
    "heuristic",
    "node_key",
    "pose_collides",
    "search_chunk",
]

RUNNING = 0
FOUND_GOAL = 1
FOUND_ANALYTIC = 2
EXHAUSTED = 3
MAX_ITERATIONS = 4

_SQRT2 = math.sqrt(2.0)
_TWO_PI = 2.0 * math.pi


@njit(cache=True)
def _blocked2(c: int, allow_unknown: bool) -> bool:
    """The footprint centre cannot be in a cell of this cost (253: lethal within the
    footprint's inscribed radius)."""
    return 253 <= c <= 254 or (c == 255 and not allow_unknown)


@njit(cache=True)
def downsample_and_blocks(cost: np.ndarray, allow_unknown: bool, bshift: int
                          ) -> tuple[np.ndarray, np.ndarray]:
    """The 2x min-pooled costmap (optimistic, for the heuristic) and the per-block
    "holds a forbidden cell" flags (blocks of 2**bshift cells)."""
    h, w = cost.shape
    h2, w2 = (h + 1) // 2, (w + 1) // 2
    down = np.full((h2, w2), 255, np.uint8)
    bs = 1 << bshift
    blocks = np.zeros(((h + bs - 1) >> bshift, (w + bs - 1) >> bshift), np.bool_)
    for r in range(h):
        for c in range(w):
            v = cost[r, c]
            if v < down[r >> 1, c >> 1] or (v == 255 and down[r >> 1, c >> 1] == 255):
                down[r >> 1, c >> 1] = v
            if bad_cost(v, allow_unknown):
                blocks[r >> bshift, c >> bshift] = True
    return down, blocks


@njit(cache=True)
def node_key(x: float, y: float, k: int, w: int, bins: int, cell: int) -> int:
    """Closed-set key of the pose (x, y) cells, heading bin k, in node cells of ``cell``."""
    return ((int(y) // cell) * w + int(x) // cell) * bins + k


# ---- indexed binary heap (min) ------------------------------------------------------------
@njit(cache=True)
def _sift_up(heap: np.ndarray, keys: np.ndarray, pos: np.ndarray, i: int) -> None:
    item = heap[i]
    key = keys[i]
    while i > 0:
        p = (i - 1) >> 1
        if keys[p] <= key:
            break
        heap[i] = heap[p]
        keys[i] = keys[p]
        pos[heap[i]] = i
        i = p
    heap[i] = item
    keys[i] = key
    pos[item] = i


@njit(cache=True)
def _sift_down(heap: np.ndarray, keys: np.ndarray, pos: np.ndarray, i: int, n: int) -> None:
    item = heap[i]
    key = keys[i]
    while True:
        c = 2 * i + 1
        if c >= n:
            break
        if c + 1 < n and keys[c + 1] < keys[c]:
            c += 1
        if keys[c] >= key:
            break
        heap[i] = heap[c]
        keys[i] = keys[c]
        pos[heap[i]] = i
        i = c
    heap[i] = item
    keys[i] = key
    pos[item] = i


@njit(cache=True)
def _heap_set(heap: np.ndarray, keys: np.ndarray, pos: np.ndarray, size: int, item: int,
              key: float, in_heap: bool) -> int:
    """Insert ``item`` or lower its key; returns the new size."""
    if in_heap:
        i = pos[item]
        keys[i] = key
        _sift_up(heap, keys, pos, i)
        return size
    heap[size] = item
    keys[size] = key
    _sift_up(heap, keys, pos, size)
    return size + 1


@njit(cache=True)
def _heap_pop(heap: np.ndarray, keys: np.ndarray, pos: np.ndarray, size: int) -> int:
    top = int(heap[0])
    size -= 1
    if size > 0:
        heap[0] = heap[size]
        keys[0] = keys[size]
        pos[heap[0]] = 0
        _sift_down(heap, keys, pos, 0, size)
    return top


# ---- node hash table (open addressing, generation stamps) ---------------------------------
@njit(cache=True)
def _slot(key: int, mask: int) -> int:
    return ((key * 2654435761) ^ (key >> 15)) & mask


@njit(cache=True)
def _hash_get(hkeys: np.ndarray, hvals: np.ndarray, hgen: np.ndarray, gen: int, key: int
              ) -> int:
    mask = hkeys.shape[0] - 1
    i = _slot(key, mask)
    while hgen[i] == gen:
        if hkeys[i] == key:
            return int(hvals[i])
        i = (i + 1) & mask
    return -1


@njit(cache=True)
def _hash_put(hkeys: np.ndarray, hvals: np.ndarray, hgen: np.ndarray, gen: int, key: int,
              val: int) -> None:
    mask = hkeys.shape[0] - 1
    i = _slot(key, mask)
    while hgen[i] == gen:
        if hkeys[i] == key:
            hvals[i] = val
            return
        i = (i + 1) & mask
    hgen[i] = gen
    hkeys[i] = key
    hvals[i] = val


@njit(cache=True)
def hash_rehash(hkeys: np.ndarray, hvals: np.ndarray, hgen: np.ndarray, gen: int,
                nkeys: np.ndarray, nvals: np.ndarray, ngen: np.ndarray) -> None:
    """Copy the live entries of one table into a larger, empty one."""
    for i in range(hkeys.shape[0]):
        if hgen[i] == gen:
            _hash_put(nkeys, nvals, ngen, gen, hkeys[i], hvals[i])


# ---- reverse resumable 2D A* (cost-aware obstacle heuristic) ------------------------------
@njit(cache=True)
def _h2(cell: int, down: np.ndarray, g2: np.ndarray, gen2: np.ndarray, closed2: np.ndarray,
        pos2: np.ndarray, heap2: np.ndarray, keys2: np.ndarray, meta: np.ndarray,
        tr: int, tc: int, allow_unknown: bool, cost_pen: float) -> float:
    """Cost-aware 8-connected distance (downsampled cells) of the footprint centre from the
    goal's to ``cell``."""
    gen = meta[M_GEN]
    h2, w2 = down.shape
    if _blocked2(down[cell // w2, cell % w2], allow_unknown):
        return np.inf
    while closed2[cell] != gen:
        size = meta[M_HEAP2]
        if size == 0:
            return np.inf
        u = _heap_pop(heap2, keys2, pos2, size)
        meta[M_HEAP2] = size - 1
        closed2[u] = gen
        ur, uc = u // w2, u % w2
        gu = g2[u]
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                if dr == 0 and dc == 0:
                    continue
                vr, vc = ur + dr, uc + dc
                if vr < 0 or vc < 0 or vr >= h2 or vc >= w2:
                    continue
                v = vr * w2 + vc
                if closed2[v] == gen:
                    continue
                cv = down[vr, vc]
                if _blocked2(cv, allow_unknown):
                    continue
                step = _SQRT2 if dr != 0 and dc != 0 else 1.0
                ng = gu + step * (1.0 + cost_pen * min(int(cv), 252) / 252.0)
                seen = gen2[v] == gen
                if not seen or ng < g2[v]:
                    g2[v] = ng
                    gen2[v] = gen
                    ar, ac = abs(vr - tr), abs(vc - tc)
                    hv = max(ar, ac) + (_SQRT2 - 1.0) * min(ar, ac)
                    meta[M_HEAP2] = _heap_set(heap2, keys2, pos2, meta[M_HEAP2], v, ng + hv,
                                              seen)
    return float(g2[cell])


@njit(cache=True)
def _analytic_length(x: float, y: float, th: float, pi: np.ndarray, pf: np.ndarray) -> float:
    """Obstacle-free Reeds-Shepp / Dubins length (cells) from (x, y, th) to the goal."""
    r = pf[PF_R]
    c, s = math.cos(th), math.sin(th)
    dx, dy = pf[PF_GX] - x, pf[PF_GY] - y
    rx = (c * dx + s * dy) / r
    ry = (-s * dx + c * dy) / r
    phi = math.atan2(math.sin(pf[PF_GT] - th), math.cos(pf[PF_GT] - th))
    if pi[PI_RS] != 0:
        return float(rs_solve(rx, ry, phi)[0] * r)
    return float(dubins_solve(rx, ry, phi)[0] * r)


@njit(cache=True)
def _far_length(x: float, y: float, th: float, pi: np.ndarray, pf: np.ndarray,
                scratch: np.ndarray) -> float:
    """(Weighted) Reeds-Shepp / Dubins length (cells) to the goal, solved exactly (beyond
    the table)."""
    r = pf[PF_R]
    c, s = math.cos(th), math.sin(th)
    dx, dy = pf[PF_GX] - x, pf[PF_GY] - y
    rx = (c * dx + s * dy) / r
    ry = (-s * dx + c * dy) / r
    phi = math.atan2(math.sin(pf[PF_GT] - th), math.cos(pf[PF_GT] - th))
    if pi[PI_RS] != 0:
        scratch[7] = pf[PF_WTURN]
        scratch[8] = pf[PF_WREV]
        return float(rs_weighted_length(rx, ry, phi, scratch) * r)
    return float(dubins_solve(rx, ry, phi)[0] * r)


@njit(cache=True)
def heuristic(x: float, y: float, k: int, down: np.ndarray, g2: np.ndarray,
              gen2: np.ndarray, closed2: np.ndarray, pos2: np.ndarray, heap2: np.ndarray,
              keys2: np.ndarray, meta: np.ndarray, table: np.ndarray, pi: np.ndarray,
              pf: np.ndarray, tr: int, tc: int, scratch: np.ndarray) -> float:
    """Weight x max(cost-aware 2D distance of the footprint centre, obstacle-free
    Reeds-Shepp / Dubins length: table, else exact (far field) or Euclidean)."""
    h2, w2 = down.shape
    bins = pi[PI_BINS]
    th = k * _TWO_PI / bins + pf[PF_DELTA]
    r2 = min(max(int(y + pf[PF_OFF] * math.sin(th)) >> 1, 0), h2 - 1)
    c2 = min(max(int(x + pf[PF_OFF] * math.cos(th)) >> 1, 0), w2 - 1)
    ho = 2.0 * _h2(r2 * w2 + c2, down, g2, gen2, closed2, pos2, heap2, keys2, meta, tr, tc,
                   pi[PI_UNKNOWN] != 0, pf[PF_COSTPEN])
    if not ho < np.inf:
        return np.inf
    gt = pf[PF_GT]
    dx, dy = x - pf[PF_GX], y - pf[PF_GY]
    gc, gs = math.cos(gt), math.sin(gt)
    rx = gc * dx + gs * dy
    ry = -gs * dx + gc * dy
    half = pi[PI_HALF]
    ix = int(round(rx))
    iy = int(round(ry))
    rk = int(round((th - gt) * bins / _TWO_PI))
    if iy < 0:
        iy = -iy
        rk = -rk
    rk %= bins
    if abs(ix) <= half and iy <= half:
        hd = float(table[ix + half, iy, rk])
    elif pi[PI_FAR] != 0:
        hd = _far_length(x, y, th, pi, pf, scratch)
    else:
        hd = math.hypot(rx, ry)
    return float(max(ho, hd * pf[PF_HSCALE]) * pf[PF_HWEIGHT])


@njit(cache=True)
def _try_analytic(cost: np.ndarray, blocks: np.ndarray, offs: np.ndarray,
                  counts: np.ndarray, pi: np.ndarray, pf: np.ndarray, x: float, y: float,
                  k: int, meta: np.ndarray, fmeta: np.ndarray, force: bool) -> bool:
    """Connect (x, y, bin k) to the exact goal by the shortest analytic word if its swept
    footprint is free; ``force`` (at the goal's own node) lifts the length and cost caps."""
    r = pf[PF_R]
    gx, gy, gt = pf[PF_GX], pf[PF_GY], pf[PF_GT]
    if not force and math.hypot(gx - x, gy - y) > pf[PF_MAXLEN]:
        return False
    bins = pi[PI_BINS]
    th = k * _TWO_PI / bins + pf[PF_DELTA]
    c, s = math.cos(th), math.sin(th)
    dx, dy = gx - x, gy - y
    rx = (c * dx + s * dy) / r
    ry = (-s * dx + c * dy) / r
    phi = math.atan2(math.sin(gt - th), math.cos(gt - th))
    lengths = np.zeros(5)
    if pi[PI_RS] != 0:
        sol = rs_solve(rx, ry, phi)
        letters = RS_WORDS[int(sol[1])]
        lengths[:] = sol[2:7]
    else:
        sol = dubins_solve(rx, ry, phi)
        letters = np.full(5, 9, np.int8)
        if sol[1] == 0:
            letters[:3] = np.array([1, 0, 1], np.int8)
        elif sol[1] == 1:
            letters[:3] = np.array([-1, 0, -1], np.int8)
        elif sol[1] == 2:
            letters[:3] = np.array([1, 0, -1], np.int8)
        elif sol[1] == 3:
            letters[:3] = np.array([-1, 0, 1], np.int8)
        elif sol[1] == 4:
            letters[:3] = np.array([-1, 1, -1], np.int8)
        else:
            letters[:3] = np.array([1, -1, 1], np.int8)
        lengths[:3] = sol[2:5]
    total = sol[0] * r
    if not (force or total <= pf[PF_MAXLEN]):
        return False
    poses, _, _ = integrate_word(letters, lengths, pf[PF_ASTEP])
    worst = 0
    for i in range(1, poses.shape[0]):
        px = x + r * (c * poses[i, 0] - s * poses[i, 1])
        py = y + r * (s * poses[i, 0] + c * poses[i, 1])
        pt = th + poses[i, 2]
        kb = int(round(pt * pi[PI_BINS_ANY] / _TWO_PI)) % pi[PI_BINS_ANY]
        hit, cc = pose_collides(cost, blocks, offs, counts, pi, pf, px, py, pt, kb)
        if hit and near_end(pf, px, py):
            hit = pose_collides_exact(cost, pi, pf, px, py, pt)
        if hit:
            return False
        worst = max(worst, cc)
    if (not force and worst > pf[PF_MAXCOST] and pi[PI_OVERRIDE] == 0 and total > 2.0 * r):
        return False
    fmeta[F_LEN:F_LEN + 5] = lengths
    meta[M_WORD] = int(sol[1])
    return True


@njit(cache=True)
def search_chunk(cost: np.ndarray, blocks: np.ndarray,
                 offs_any: np.ndarray, counts_any: np.ndarray, prims: np.ndarray,
                 table: np.ndarray, pi: np.ndarray, pf: np.ndarray,
                 nf: np.ndarray, ni: np.ndarray, npos: np.ndarray, heap: np.ndarray,
                 hkeys_f: np.ndarray, hkeys: np.ndarray, hvals: np.ndarray, hgen: np.ndarray,
                 down: np.ndarray, g2: np.ndarray, gen2: np.ndarray, closed2: np.ndarray,
                 pos2: np.ndarray, heap2: np.ndarray, keys2: np.ndarray, target2: np.ndarray,
                 meta: np.ndarray, fmeta: np.ndarray, n_iter: int) -> int:
    """Run up to ``n_iter`` expansions; returns RUNNING or a final status.

    Nodes: ``nf[i] = (x, y, g, h)``, ``ni[i] = (bin, parent, primitive, key)``; ``npos`` is
    the heap position (-1 new, -2 closed). ``prims[p] = (dx, dy, dbin, reverse, turn, then
    (dx, dy, dyaw) of each of its PI_NSUB intermediate poses)``."""
    h, w = cost.shape
    bins = pi[PI_BINS]
    gen = meta[M_GEN]
    tr, tc = target2[0], target2[1]
    scratch = np.empty(9)
    for _ in range(n_iter):
        if meta[M_HEAP] == 0:
            return EXHAUSTED
        if meta[M_ITER] >= pi[PI_MAXIT]:
            return MAX_ITERATIONS
        meta[M_ITER] += 1
        n = _heap_pop(heap, hkeys_f, npos, meta[M_HEAP])
        meta[M_HEAP] -= 1
        npos[n] = -2
        x, y, g, hn = nf[n, 0], nf[n, 1], nf[n, 2], nf[n, 3]
        k = int(ni[n, 0])
        if ni[n, 3] == pi[PI_GOALKEY] and _try_analytic(
                cost, blocks, offs_any, counts_any, pi, pf, x, y, k, meta, fmeta, True):
            # the goal's node: the last stretch to the exact goal pose, not the node's
            meta[M_RESULT] = n
            return FOUND_GOAL
        dgoal = math.hypot(x - pf[PF_GX], y - pf[PF_GY])
        if dgoal <= pf[PF_TOL] and dgoal < fmeta[F_TOLDIST]:
            fmeta[F_TOLDIST] = dgoal
            meta[M_TOLNODE] = n
        # analytic expansion, Nav2's schedule: every max(closest h / ratio, ratio) iterations
        fmeta[F_CLOSEST] = min(fmeta[F_CLOSEST], hn)
        desired = max(int(fmeta[F_CLOSEST] / pf[PF_RATIO]), int(math.ceil(pf[PF_RATIO])))
        cd = min(meta[M_COUNTDOWN], desired) - 1
        if cd <= 0:
            cd = desired
            if _try_analytic(cost, blocks, offs_any, counts_any, pi, pf, x, y, k, meta, fmeta,
                             False):
                meta[M_RESULT] = n
                return FOUND_ANALYTIC
        meta[M_COUNTDOWN] = cd
        th = k * _TWO_PI / bins + pf[PF_DELTA]
        c, s = math.cos(th), math.sin(th)
        nbins_any = pi[PI_BINS_ANY]
        for p in range(prims.shape[0]):
            lx, ly = prims[p, 0], prims[p, 1]
            nx = x + c * lx - s * ly
            ny = y + s * lx + c * ly
            if not (nx >= 0.0 and ny >= 0.0 and nx < w and ny < h):
                continue
            nk = (k + int(prims[p, 2])) % bins
            key = node_key(nx, ny, nk, w, bins, pi[PI_CELL])
            j = _hash_get(hkeys, hvals, hgen, gen, key)
            if j >= 0 and npos[j] == -2:
                continue
            nth = nk * _TWO_PI / bins + pf[PF_DELTA]
            kb = int(round(nth * nbins_any / _TWO_PI)) % nbins_any
            hit, cc = pose_collides(cost, blocks, offs_any, counts_any, pi, pf, nx, ny, nth, kb)
            near = near_end(pf, x, y)
            if hit and near:
                # motions near the ends: no table margin, so an end the exact check
                # passes is not boxed in by the table's rounding
                hit = pose_collides_exact(cost, pi, pf, nx, ny, nth)
            if hit:
                continue
            raw = pf[PF_TRAVEL] * (pf[PF_REWARD] + pf[PF_COSTPEN] * min(cc, 252) / 252.0)
            if prims[p, 4] == 0.0:
                tcost = raw
            elif ni[n, 2] == p:
                tcost = raw * pf[PF_NONSTRAIGHT]
            else:
                tcost = raw * (pf[PF_NONSTRAIGHT] + pf[PF_CHANGE])
            if (prims[p, 3] != 0.0) != (pi[PI_FLIP] != 0):
                tcost *= pf[PF_REVERSE]
            if ni[n, 2] >= 0 and prims[p, 3] != prims[ni[n, 2], 3]:
                tcost += pf[PF_CUSP]
            ng = g + tcost
            if j >= 0 and ng >= nf[j, 2]:
                continue
            if sweep_hits(cost, blocks, offs_any, counts_any, prims, pi, pf, p, x, y, th,
                           near):
                continue
            hv = heuristic(nx, ny, nk, down, g2, gen2, closed2, pos2, heap2, keys2, meta,
                           table, pi, pf, tr, tc, scratch)
            if not hv < np.inf:
                continue
            in_heap = j >= 0
            if j < 0:
                j = meta[M_NODES]
                meta[M_NODES] += 1
                _hash_put(hkeys, hvals, hgen, gen, key, j)
                ni[j, 0] = nk
                ni[j, 3] = key
            nf[j, 0] = nx
            nf[j, 1] = ny
            nf[j, 2] = ng
            nf[j, 3] = hv
            ni[j, 1] = n
            ni[j, 2] = p
            meta[M_HEAP] = _heap_set(heap, hkeys_f, npos, meta[M_HEAP], j, ng + hv, in_heap)
    return RUNNING
