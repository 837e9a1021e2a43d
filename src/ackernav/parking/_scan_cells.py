"""Column and run helpers of the scan-gaps detector: which columns an obstacle blocks,
the main group of an obstacle's hits, runs and bridged gaps of boolean masks, and the
range noise a scan shows."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ackernav.robot.interface import LaserScan

__all__ = ["blocked_columns", "body", "bridge", "range_noise", "runs", "virtual_kerb"]

def blocked_columns(front_hits: NDArray[np.integer[Any]], kerb_hits: NDArray[np.integer[Any]],
             min_fraction: float, min_hits: int = 8) -> NDArray[np.bool_]:
    """Columns whose hits in front of the kerb are at least ``min_fraction`` of their hits in
    front and on the kerb (range noise, a wall hit a few sigma off the kerb line, is a small
    fraction at any scan rate; an obstacle hides the kerb) or at least ``min_hits`` (an
    obstacle's edge column seen from close by, with the kerb beside it in view), less lone
    hits (one hit in a column whose neighbours have none)."""
    front = np.asarray(front_hits, dtype=np.int64)
    hit = front > 0
    near = np.zeros_like(hit)
    near[1:] |= hit[:-1]
    near[:-1] |= hit[1:]
    dense = front >= min_fraction * (front + np.asarray(kerb_hits, dtype=np.int64))
    return np.asarray(hit & ((front > 1) | near) & (dense | (front >= min_hits)), dtype=bool)


def range_noise(scan: LaserScan, max_range_m: float) -> float:
    """Range noise of one scan (m): the robust spread (1.4826 median absolute deviations)
    of the second differences of neighbouring valid ranges, over sqrt(6) (three
    independent samples of a locally straight surface); NaN if too few beams."""
    r = scan.ranges.astype(float)
    ok = np.isfinite(r) & (r >= scan.range_min) & (r <= max_range_m)
    trip = ok[:-2] & ok[1:-1] & ok[2:]
    r = np.where(ok, r, 0.0)
    d2 = (r[:-2] - 2.0 * r[1:-1] + r[2:])[trip]
    if d2.size < 20:
        return math.nan
    # Edges between objects make large jumps: keep the smooth part.
    d2 = d2[np.abs(d2) < 0.3]
    if d2.size < 20:
        return math.nan
    return float(1.4826 * np.median(np.abs(d2 - np.median(d2))) / math.sqrt(6.0))


def body(profile: NDArray[np.integer[Any]], gap: int) -> NDArray[np.int64]:
    """``profile`` (hits per lateral cell) kept only in the group of hit cells, joined across
    gaps of at most ``gap`` empty cells, that holds the most hits (the obstacle itself)."""
    prof = np.asarray(profile, dtype=np.int64)
    groups = runs(bridge(prof > 0, gap))
    out = np.zeros_like(prof)
    if groups:
        a, b = max(groups, key=lambda g: int(prof[g[0]:g[1]].sum()))
        out[a:b] = prof[a:b]
    return out


def runs(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """Half-open index ranges [a, b) where ``mask`` is true."""
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    return list(zip(starts.tolist(), ends.tolist(), strict=True))


def bridge(mask: NDArray[np.bool_], gap: int) -> NDArray[np.bool_]:
    """Fill false gaps of at most ``gap`` cells between true cells."""
    out = mask.copy()
    if gap <= 0:
        return out
    for a, b in runs(~mask):
        if a > 0 and b < mask.size and b - a <= gap:
            out[a:b] = True
    return out


def virtual_kerb(hits: NDArray[np.uint16], passes: NDArray[np.uint16],
                 ysum: NDArray[np.float32], k: int, sgn: int, deep_cells: int,
                 row_cells: int, gap_cells: int, through_share: float, face_min_hits: int,
                 min_faces: int) -> tuple[int, float] | None:
    """The kerb line where no kerb wall stands behind the lateral line ``k`` of the grids
    (``sgn``: +1 if deeper is a larger index): line ``k`` is the parked objects' front line
    when, in its breaks up to ``gap_cells`` long, beams passed ``deep_cells`` behind it
    over at least ``through_share`` of the columns it was hit in, and hits lie that deep
    (up to ``row_cells`` behind it) on at least ``min_faces`` side faces of at least
    ``face_min_hits`` hits; then (index, mean row-frame y) of where the faces reach (the
    75th percentile of the faces' deepest cells: faces seen to their back corners reach
    the kerb, partly hidden ones less far). None for a kerb wall."""
    nx, ny = hits.shape
    on = hits[:, max(k - 1, 0):k + 2].sum(axis=1, dtype=np.int64) > 0
    if not on.any():
        return None
    behind = min(max(k + sgn * deep_cells, 0), ny - 1)
    gaps = np.zeros(nx, dtype=bool)   # short breaks in the line (not beyond its ends)
    for a, b in runs(~on):
        if a > 0 and b < nx and b - a <= gap_cells:
            gaps[a:b] = True
    through = gaps & (passes[:, behind] > 0)
    if int(through.sum()) < through_share * int(on.sum()):
        return None
    deep1 = k + sgn * row_cells
    lo, hi = (behind, deep1 + 1) if sgn > 0 else (deep1, behind + 1)
    lo, hi = max(lo, 0), min(hi, ny)
    if hi <= lo:
        return None
    sub = hits[:, lo:hi]
    cols = sub.sum(axis=1, dtype=np.int64) >= face_min_hits
    deepest: list[tuple[int, float]] = []
    for a, b in runs(bridge(cols, 2)):   # side faces: a few cells of range noise wide
        prof = sub[a:b].sum(axis=0, dtype=np.int64)
        occ = np.flatnonzero(prof >= 2)
        if occ.size == 0:
            continue
        j = int(occ.max() if sgn > 0 else occ.min())
        ys = ysum[a:b, lo + j].sum(dtype=np.float64)
        deepest.append((lo + j, float(ys / max(float(prof[j]), 1.0))))
    if len(deepest) < min_faces:
        return None
    deepest.sort(key=lambda d: d[1] * sgn)
    return deepest[int(round(0.75 * (len(deepest) - 1)))]
