"""Our slot detector: the whole scan, accumulated along the drive, in a row-aligned grid.

While the robot drives along the row, every scan's hits are binned (2 cm cells) in a frame
aligned with the row (found once from the first scan: the heading within +-10 deg that makes
the kerb's lateral histogram sharpest). Per side:

1. the kerb is the strongest lateral peak at least ``min_kerb_distance_m`` from the track,
   followed along the row within ``kerb_track_cells`` (a row frame a fraction of a degree
   off, or odometry drift, moves it a few cells over a drive): every column's cells are
   taken relative to its local kerb line, so the kerb's range noise stays in the kerb band;
2. a cell column along the row is *blocked* if hits lie between ``kerb_band_m`` and
   ``max_depth_m`` in front of the kerb (separators, parked objects, pillars) and make at
   least ``min_block_fraction`` of the column's hits in front of and on the kerb (every
   beam that reached the kerb looked through the front: range noise off the kerb line is
   a fixed small fraction of those, however many scans are fed; an obstacle hides the
   kerb); a lone hit, one in a column whose neighbours have none, blocks nothing either. A
   column is *seen free* if the kerb itself was hit there (the laser looked through);
3. a slot is a run of seen-free, unblocked columns bounded by blocked columns at both ends;
   its depth comes from the obstacles that bound it (their far face if they touch the kerb,
   like separators, else their near face, like pillars; an obstacle's lateral extent is its
   main group of hits, so a stray wall hit behind a pillar does not join it to the kerb), its
   pose from a line fit of the kerb hits inside the run.

A slot is reported once, when it is complete and at least ``min_length_m`` long and
``min_depth_m`` deep; its estimate keeps improving with every scan (:meth:`estimate`).
Heading oscillation does not matter: every beam is used at its true angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.geometry.se2 import Pose2D, compose, transform_points
from ackernav.parking._kernels import (
    accumulate_hits,
    accumulate_passes,
    aligned_cells,
    cell_means_near,
)
from ackernav.parking._scan_cells import blocked_columns as _blocked
from ackernav.parking._scan_cells import body as _body
from ackernav.parking._scan_cells import bridge as _bridge
from ackernav.parking._scan_cells import range_noise as _range_noise
from ackernav.parking._scan_cells import runs as _runs
from ackernav.parking._scan_cells import virtual_kerb as _virtual_kerb
from ackernav.parking.detection import DetectedSlot, Side
from ackernav.robot.interface import LaserScan

__all__ = ["MIN_PARKABLE_LENGTH_M", "ScanGapsDetector", "ScanGapsOptions"]

_Cells = NDArray[np.uint16]

#: The acceptance length: the shortest slot the planned manoeuvre parks the Hunter in,
#: measured by ``ackernav experiments parking --sweep --trials 5`` (slots 1.0 m deep between
#: parked cars, odometry): 5/5 correct within 8 gear changes at 1.45 m and every longer
#: length (``min_slot_length_95_m``); 1.40 m 3/5 (7-8 gear changes, no spare for the
#: corrections); 1.35 m needs 12 gear changes with the planner's 3 cm wall margins.
MIN_PARKABLE_LENGTH_M = 1.45


@dataclass(frozen=True)
class ScanGapsOptions:
    """Grid, thresholds and search ranges."""

    cell_m: float = opt(0.02, gt=0.0, le=0.2)
    min_length_m: float = opt(MIN_PARKABLE_LENGTH_M, gt=0.0, le=20.0)
    min_depth_m: float = opt(0.80, gt=0.0, le=10.0)
    max_depth_m: float = opt(1.60, gt=0.0, le=10.0)
    max_lateral_m: float = opt(5.5, gt=0.0, le=30.0)
    min_kerb_distance_m: float = opt(0.9, gt=0.0, le=30.0)
    kerb_band_m: float = opt(0.05, gt=0.0, le=0.5)
    touch_kerb_m: float = opt(0.12, ge=0.0, le=1.0)
    bridge_cells: int = opt(4, ge=0, le=50)
    behind_m: float = opt(10.0, gt=0.0, le=100.0)
    ahead_m: float = opt(70.0, gt=0.0, le=500.0)
    angle_search_deg: float = opt(10.0, ge=0.0, le=45.0)
    laser_x_m: float = opt(0.541, ge=-5.0, le=5.0)
    laser_y_m: float = opt(0.0, ge=-5.0, le=5.0)
    laser_yaw_rad: float = opt(0.0, ge=-math.pi, le=math.pi)
    max_range_m: float = opt(8.0, gt=0.0, le=100.0)
    extract_every: int = opt(4, ge=1, le=100)
    start_margin_m: float = opt(0.5, ge=0.0, le=10.0)
    kerb_min_length_m: float = opt(1.5, gt=0.0, le=100.0)
    frame_after_m: float = opt(1.5, ge=0.0, le=20.0)
    max_face_shift_m: float = opt(0.05, ge=0.0, le=0.5)
    min_block_fraction: float = opt(0.05, gt=0.0, le=1.0)
    kerb_track_cells: int = opt(3, ge=0, le=20)
    kerb_track_m: float = opt(1.0, gt=0.0, le=20.0)
    kerb_track_min_hits: int = opt(20, ge=1, le=100000)
    face_gap_m: float = opt(0.10, ge=0.0, le=1.0)
    # The depth of a standard parallel slot: objects that touch the kerb line but reach
    # less far (short boxes) do not make the slot shallower; the floor in front is free.
    nominal_depth_m: float = opt(1.0, gt=0.0, le=10.0)
    min_neighbour_reach_m: float = opt(0.5, gt=0.0, le=10.0)
    # Measured lengths within this of ``min_length_m`` count as long enough (the ends are
    # measured to about a cell; the threshold is inclusive).
    length_tolerance_m: float = opt(0.02, ge=0.0, le=0.5)
    # The kerb is the deepest line within this of the row's front line (a wall further
    # behind the kerb, seen past the row's ends, is not it).
    max_row_depth_m: float = opt(1.4, gt=0.0, le=10.0)
    # No kerb wall (only parked objects in view): the line found is the objects' front
    # line when, in its breaks up to ``virtual_gap_max_m`` long, beams passed
    # ``virtual_deep_m`` behind it over at least ``virtual_through_share`` of its length,
    # and hits lie that deep on at least ``virtual_min_faces`` side faces; the kerb line
    # is where the faces reach.
    # The search band about a face covers ``face_band_sigmas`` of the range noise measured
    # on the scans (the second differences of neighbouring beams' ranges).
    face_band_sigmas: float = opt(2.5, ge=0.0, le=10.0)
    max_face_spread_m: float = opt(0.10, ge=0.0, le=1.0)
    virtual_deep_m: float = opt(0.15, gt=0.0, le=2.0)
    virtual_through_share: float = opt(0.2, gt=0.0, le=10.0)
    virtual_gap_max_m: float = opt(4.0, gt=0.0, le=50.0)
    virtual_min_faces: int = opt(2, ge=1, le=100)
    virtual_face_min_hits: int = opt(3, ge=1, le=1000)


class ScanGapsDetector:
    """Free-rectangle slot detection on accumulated scans (see the module text)."""

    name = "scan_gaps"

    def __init__(self, options: ScanGapsOptions | None = None,
                 sides: tuple[Side, ...] = ("left", "right")) -> None:
        self.options = options or ScanGapsOptions()
        self.sides = sides
        o = self.options
        self._nx = int(math.ceil((o.behind_m + o.ahead_m) / o.cell_m))
        self._ny = int(math.ceil(2 * o.max_lateral_m / o.cell_m))
        self.reported: list[DetectedSlot] = []
        self._frame: NDArray[np.float64] | None = None
        self._hits = np.zeros((self._nx, self._ny), dtype=np.uint16)
        # Beams that looked through each cell (free floor, where no kerb wall is hit).
        self._passes = np.zeros((self._nx, self._ny), dtype=np.uint16)
        self._ysum = np.zeros((self._nx, self._ny), dtype=np.float32)
        self._xsum = np.zeros((self._nx, self._ny), dtype=np.float32)
        # Incremental summaries for the kerb search (kept by ``accumulate_hits``): per cell,
        # "this lateral bin or a neighbour was hit in this column"; per lateral bin, how
        # many columns that holds and how many hits it has.
        self._seen3 = np.zeros((self._nx, self._ny), dtype=np.bool_)
        self._seen3_cols = np.zeros(self._ny, dtype=np.int64)
        self._lat_hits = np.zeros(self._ny, dtype=np.int64)
        self._mount = np.array([o.laser_x_m, o.laser_y_m, o.laser_yaw_rad])
        self._scans = 0
        self._cols_hit = [self._nx, 0]  # the range of columns with hits, [first, last + 1)
        self._pending: list[NDArray[np.float64]] = []
        self._pending_ends: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = []
        self._noise_samples: list[float] = []
        self._first: NDArray[np.float64] | None = None

    def reset(self) -> None:
        """Forget the row frame, the hits and the reported slots."""
        self._frame = None
        self._pending = []
        self._pending_ends = []
        self._first = None
        self._hits[:] = 0
        self._passes[:] = 0
        self._ysum[:] = 0.0
        self._xsum[:] = 0.0
        self._seen3[:] = False
        self._seen3_cols[:] = 0
        self._lat_hits[:] = 0
        self._cols_hit = [self._nx, 0]
        self.reported = []

    def accept_length(self, min_length_m: float) -> None:
        """Report slots from ``min_length_m`` on (inclusive): the acceptance length of the
        manoeuvre that will park in them."""
        if not (math.isfinite(min_length_m) and min_length_m > 0):
            raise ValueError(f"min_length_m must be a positive length, got {min_length_m}")
        self.options = replace(self.options, min_length_m=float(min_length_m))

    @property
    def range_noise_m(self) -> float:
        """The laser's range noise (standard deviation, m) as measured on the recent scans
        (median over scans), capped at ``max_face_spread_m``."""
        if not self._noise_samples:
            return 0.0
        v = float(np.median(self._noise_samples))
        return min(v, self.options.max_face_spread_m) if math.isfinite(v) else 0.0

    @property
    def frame(self) -> NDArray[np.float64] | None:
        """The row frame (x along the row) in the frame of the poses fed."""
        return self._frame

    # Accumulation ------------------------------------------------------------------------
    def _points(self, scan: LaserScan, pose: NDArray[np.float64]) -> NDArray[np.float64]:
        return transform_points(compose(pose, self._mount), scan.points(self.options.max_range_m))

    def _beam_ends(self, scan: LaserScan, pose: NDArray[np.float64]) -> NDArray[np.float64]:
        """Where every valid beam ended (a hit, or ``max_range_m`` for no return), in the
        frame of the poses fed; NaN beams and returns closer than the minimum are left out."""
        r = scan.ranges.astype(float)
        limit = min(self.options.max_range_m, scan.range_max)
        far = np.isposinf(r) | (np.isfinite(r) & (r > limit))
        ok = far | (np.isfinite(r) & (r >= scan.range_min))
        rr = np.where(far, limit, r)[ok]
        a = scan.angles[ok]
        local = np.stack([rr * np.cos(a), rr * np.sin(a)], axis=1)
        return transform_points(compose(pose, self._mount), local)

    def _add_passes(self, pose: NDArray[np.float64], ends: NDArray[np.float64]) -> None:
        o = self.options
        laser = compose(pose, self._mount)[:2].reshape(1, 2)
        lr = self._to_row(laser)[0]
        er = self._to_row(ends)
        accumulate_passes(self._passes, float(lr[0]), float(lr[1]), er[:, 0], er[:, 1],
                          -o.behind_m, -o.max_lateral_m, o.cell_m, 2)

    def _choose_frame(self, pts: NDArray[np.float64], pose: NDArray[np.float64]) -> None:
        o = self.options
        c0, s0 = math.cos(pose[2]), math.sin(pose[2])
        dx, dy = pts[:, 0] - pose[0], pts[:, 1] - pose[1]
        fwd, lat0 = c0 * dx + s0 * dy, -s0 * dx + c0 * dy
        # One fixed set of points beside the track, so every angle is scored on the same data.
        keep = ((np.abs(lat0) > o.min_kerb_distance_m) & (np.abs(lat0) < o.max_lateral_m - 0.5)
                & (fwd > -3.0) & (fwd < 15.0))
        dx, dy = dx[keep], dy[keep]
        best, best_yaw = -1.0, float(pose[2])
        span = math.radians(o.angle_search_deg)
        for dyaw in np.linspace(-span, span, max(1, int(2 * o.angle_search_deg / 0.2) + 1)):
            yaw = float(pose[2] + dyaw)
            lat = -dx * math.sin(yaw) + dy * math.cos(yaw)
            if lat.size == 0:
                break
            idx = np.clip(((lat + o.max_lateral_m) / o.cell_m).astype(np.int64), 0, self._ny - 1)
            score = float(np.sum(np.bincount(idx, minlength=self._ny).astype(np.float64) ** 2))
            if score > best:
                best, best_yaw = score, yaw
        self._frame = np.array([pose[0], pose[1], best_yaw])

    def _to_row(self, pts: NDArray[np.float64]) -> NDArray[np.float64]:
        f = self._frame
        assert f is not None
        c, s = math.cos(f[2]), math.sin(f[2])
        dx, dy = pts[:, 0] - f[0], pts[:, 1] - f[1]
        return np.stack([c * dx + s * dy, -s * dx + c * dy], axis=1)

    def update(self, scan: LaserScan, pose: NDArray[np.float64], report: bool = True
               ) -> list[DetectedSlot]:
        """Add one scan taken at base_link ``pose``; return slots reported for the first time
        (``report`` False: only accumulate, e.g. while parking, when no search needs them)."""
        o = self.options
        p = np.asarray(pose, dtype=float)
        pts = self._points(scan, p)
        if pts.size == 0:
            return []
        ends = self._beam_ends(scan, p)
        self._noise_samples.append(_range_noise(scan, o.max_range_m))
        if len(self._noise_samples) > 200:
            del self._noise_samples[:100]
        if self._frame is None:
            # Choose the row frame once the robot has travelled far enough to have seen a
            # good stretch of kerb; until then keep the points.
            if self._first is None:
                self._first = p.copy()
            self._pending.append(pts)
            self._pending_ends.append((p.copy(), ends))
            if math.hypot(p[0] - self._first[0], p[1] - self._first[1]) < o.frame_after_m:
                return []
            pts = np.vstack(self._pending)
            self._pending = []
            self._choose_frame(pts, self._first)
            for q, e in self._pending_ends[:-1]:
                self._add_passes(q, e)
            self._pending_ends = []
        self._add_passes(p, ends)
        rp = self._to_row(pts)
        ix = np.floor((rp[:, 0] + o.behind_m) / o.cell_m).astype(np.int64)
        iy = np.floor((rp[:, 1] + o.max_lateral_m) / o.cell_m).astype(np.int64)
        ok = (ix >= 0) & (ix < self._nx) & (iy >= 0) & (iy < self._ny)
        if ok.any():
            self._cols_hit = [min(self._cols_hit[0], int(ix[ok].min())),
                              max(self._cols_hit[1], int(ix[ok].max()) + 1)]
        accumulate_hits(self._hits, self._xsum, self._ysum, self._seen3, self._seen3_cols,
                        self._lat_hits, ix[ok], iy[ok], rp[ok, 0].astype(np.float32),
                        rp[ok, 1].astype(np.float32))
        self._scans += 1
        if not report or self._scans % self.options.extract_every:
            return []
        new = []
        for slot in self.estimate():
            if all(math.hypot(slot.pose.x - r.pose.x, slot.pose.y - r.pose.y) > 0.5
                   for r in self.reported if r.side == slot.side):
                self.reported.append(slot)
                new.append(slot)
        return new

    def obstacle_points(self, slot: DetectedSlot, reach_m: float = 7.0,
                        min_hits: int = 2) -> NDArray[np.float64]:
        """What the laser saw within ``reach_m`` of the slot centre (see :meth:`points_near`)."""
        return self.points_near(np.array([slot.pose.x, slot.pose.y]), reach_m, min_hits)

    def points_near(self, xy: NDArray[np.float64], radius_m: float, min_hits: int = 2
                    ) -> NDArray[np.float64]:
        """Mean hit position of every cell hit at least ``min_hits`` times within
        ``radius_m`` of ``xy`` (in the frame of the poses fed): a fine obstacle memory."""
        o = self.options
        if self._frame is None:
            return np.zeros((0, 2))
        c = self._to_row(np.asarray(xy, dtype=float).reshape(1, 2))[0]
        ix0 = max(int((c[0] - radius_m + o.behind_m) / o.cell_m), 0)
        ix1 = min(int((c[0] + radius_m + o.behind_m) / o.cell_m) + 1, self._nx)
        iy0 = max(int((c[1] - radius_m + o.max_lateral_m) / o.cell_m), 0)
        iy1 = min(int((c[1] + radius_m + o.max_lateral_m) / o.cell_m) + 1, self._ny)
        if ix1 <= ix0 or iy1 <= iy0:
            return np.zeros((0, 2))
        xy_row = cell_means_near(self._hits, self._xsum, self._ysum, ix0, ix1, iy0, iy1,
                                 float(c[0]), float(c[1]), float(radius_m), int(min_hits))
        return transform_points(self._frame, xy_row)

    # Extraction --------------------------------------------------------------------------
    def _kerb_index(self, side: Side) -> int | None:
        """The kerb: the deepest lateral line seen over at least ``kerb_min_length_m`` of
        the row within ``max_row_depth_m`` of the nearest such line (parked cars' fronts
        also make lines, nearer to the track; a wall far behind the kerb is not it)."""
        o = self.options
        # Length seen per lateral bin, counting a column if the bin or a neighbour was hit
        # (kept up to date by ``accumulate_hits``).
        length = self._seen3_cols * o.cell_m
        y = (np.arange(self._ny) + 0.5) * o.cell_m - o.max_lateral_m
        inner = np.abs(y) < o.max_lateral_m - 0.5  # the window's edge cuts lines obliquely
        mask = ((y > o.min_kerb_distance_m) if side == "left"
                else (y < -o.min_kerb_distance_m)) & inner
        strong = np.flatnonzero(mask & (length >= o.kerb_min_length_m))
        if strong.size == 0:
            return None
        nearest = np.abs(y[strong]).min()
        strong = strong[np.abs(y[strong]) <= nearest + o.max_row_depth_m]
        k = int(strong.max() if side == "left" else strong.min())
        # Refine to the densest bin of that line.
        lo, hi = max(k - 2, 0), min(k + 3, self._ny)
        prof = self._lat_hits[lo:hi]
        return lo + int(np.argmax(prof))

    def _virtual_kerb(self, k: int, sgn: int) -> tuple[int, float] | None:
        """Where no kerb wall stands behind line ``k`` (only parked objects in view, ``k``
        their front line): (index, row-frame y) of the kerb line the objects' side faces
        reach, or None if ``k`` is a kerb wall (see :func:`virtual_kerb`)."""
        o = self.options
        c = o.cell_m
        return _virtual_kerb(self._hits, self._passes, self._ysum, k, sgn,
                             round(o.virtual_deep_m / c), round(o.max_row_depth_m / c),
                             round(o.virtual_gap_max_m / c), o.virtual_through_share,
                             o.virtual_face_min_hits, o.virtual_min_faces)

    @property
    def min_parkable_length_m(self) -> float:
        """The shortest slot reported (the options' acceptance length)."""
        return float(self.options.min_length_m)

    def estimate(self, min_length_m: float | None = None, stamp_ns: int = 0
                 ) -> list[DetectedSlot]:
        """Every complete, acceptable slot seen so far, with its current best estimate;
        ``min_length_m`` (default: the options' acceptance length) lets a manoeuvre already
        under way re-estimate a slot shorter than what the search reports."""
        out: list[DetectedSlot] = []
        if self._frame is None:
            return out
        shortest = self.options.min_length_m if min_length_m is None else min_length_m
        for side in self.sides:
            out.extend(self._side_slots(side, stamp_ns, shortest))
        return out

    def _side_slots(self, side: Side, stamp_ns: int, min_length_m: float
                    ) -> list[DetectedSlot]:
        o = self.options
        k = self._kerb_index(side)
        if k is None:
            return []
        sgn = 1 if side == "left" else -1
        # No kerb wall behind the line found: it is the parked objects' front line, and the
        # kerb line is where their side faces end; the floor is seen free where beams
        # passed the kerb line.
        virtual = self._virtual_kerb(k, sgn)
        # The range noise the scans show: the face search band and the end shifts widen
        # with it (two columns and ``max_face_shift_m`` cover the default laser's).
        noise = self.range_noise_m
        extra = max(0, math.ceil(o.face_band_sigmas * noise / o.cell_m) - 2)
        shift_max = max(o.max_face_shift_m, o.face_band_sigmas * noise)
        # Inclusive threshold: a slot measured within the ends' uncertainty of the length
        # asked counts as long enough.
        tolerance = max(o.length_tolerance_m, o.face_band_sigmas * noise)
        kerb_y: float | None = None
        if virtual is not None:
            k, kerb_y = virtual
        band = max(1, round(o.kerb_band_m / o.cell_m))
        depth_cells = round(o.max_depth_m / o.cell_m)
        # The side's cells with every column shifted onto the local kerb line (a row frame
        # a fraction of a degree off, or odometry drift, moves the kerb a few cells along the
        # row; its range noise would otherwise spill into the front cells).
        t0, t1 = (-depth_cells, band + 1) if sgn > 0 else (-band, depth_cells + 1)
        hits, ysum, xsum = self._aligned(k, t0, t1, track=virtual is None)
        # Index ranges in front of the kerb (towards the track) and on the kerb itself.
        kk = -t0  # the kerb's index in the aligned cells
        j0 = 0 if sgn > 0 else kk + band + 1  # first front index
        front = hits[:, :kk - band] if sgn > 0 else hits[:, j0:]
        if virtual is None:
            kerb_hits = hits[:, kk - band:kk + band + 1].sum(axis=1, dtype=np.int64)
        else:
            kerb_hits = self._passes[:, max(k - band, 0):k + band + 1].sum(axis=1,
                                                                            dtype=np.int64)
        k = kk
        kerb = kerb_hits > 0
        blocked = _blocked(front.sum(axis=1, dtype=np.int64), kerb_hits,
                           o.min_block_fraction)
        seen = _bridge(kerb & ~blocked, o.bridge_cells) & ~blocked
        slots = []
        for a, b in _runs(seen):
            if a == 0 or b >= self._nx or not blocked[a - 1] or not blocked[b]:
                continue  # not bounded by obstacles at both ends (yet)
            if (a * o.cell_m - o.behind_m) < -o.start_margin_m:
                continue  # begins behind where the search started: not driven along
            length = (b - a) * o.cell_m
            if length + 2 * shift_max + tolerance < min_length_m:
                continue
            cells = (hits, ysum, xsum)
            (d0, f0, y0, x0), (d1, f1, y1, x1) = (
                self._end_depth(cells, front, j0, a - 1, sgn, -1, extra),
                self._end_depth(cells, front, j0, b, sgn, +1, extra))
            # The ends to a fraction of a cell (range noise blocks a cell or two in front of
            # each face), within ``max_face_shift_m`` of the cell edges.
            xa, xb = a * o.cell_m - o.behind_m, b * o.cell_m - o.behind_m
            if math.isfinite(x0):
                xa -= min(max(xa - x0, 0.0), shift_max)
            if math.isfinite(x1):
                xb += min(max(x1 - xb, 0.0), shift_max)
            length = xb - xa
            # The floor in front of the run is free out to ``max_depth_m``: neighbours that
            # reach less far (short boxes, cars seen only at their fronts through a narrow
            # gap) do not make the slot shallower than a standard one. Where no kerb wall
            # stands, the objects are parked against the kerb line (their kerb-side faces
            # hidden): the slot is as deep as they reach.
            depth = min(f0, f1) if virtual is not None else min(d0, d1)
            # ... but neighbours must reach like parked objects do: the tip of a separator
            # a few centimetres beyond a line of car fronts (taken for the kerb before the
            # wall behind them was seen) bounds no slot.
            nominal = o.min_neighbour_reach_m <= depth < o.nominal_depth_m
            if nominal:
                depth = o.nominal_depth_m
            if length + tolerance < min_length_m or depth < o.min_depth_m:
                continue
            slot = self._slot(cells, side, sgn, k, a, b, depth, length, stamp_ns,
                              ((xa, y0), (xb, y1)), kerb_y=kerb_y, fixed_depth=nominal)
            slots.append(replace(slot, front_m=max(f0, f1, depth)))
        return slots

    def _aligned(self, k: int, t0: int, t1: int, track: bool = True
                 ) -> tuple[_Cells, NDArray[np.float32], NDArray[np.float32]]:
        """Hits, y sums and x sums of lateral offsets ``t0 .. t1 - 1`` from the local kerb
        line of every column (zero off the grid); the kerb line is the densest of the bins
        within ``kerb_track_cells`` of ``k`` over ``kerb_track_m`` of row about the column
        (the nearest such column's where the kerb is hidden or unseen); ``track`` False: the
        straight line ``k``."""
        o = self.options
        r = o.kerb_track_cells if track else 0
        lo, hi = max(k - r, 0), min(k + r + 1, self._ny)
        near = self._hits[:, lo:hi].astype(np.int64)
        w = max(1, round(o.kerb_track_m / (2 * o.cell_m)))
        c = np.concatenate([np.zeros((1, hi - lo), np.int64), np.cumsum(near, axis=0)])
        idx = np.arange(self._nx)
        win = c[np.minimum(idx + w + 1, self._nx)] - c[np.maximum(idx - w, 0)]
        shift = np.zeros(self._nx, dtype=np.int64)
        ok = np.flatnonzero(win.sum(axis=1) >= o.kerb_track_min_hits)
        if ok.size:
            peak = lo + np.argmax(win[ok], axis=1) - k
            nearest = np.clip(np.searchsorted(ok, idx), 0, ok.size - 1)
            left = np.clip(nearest - 1, 0, ok.size - 1)
            use_left = np.abs(ok[left] - idx) < np.abs(ok[nearest] - idx)
            shift = peak[np.where(use_left, left, nearest)]
        h, y, x = aligned_cells(self._hits, self._xsum, self._ysum, k + shift, t0, t1,
                                *self._cols_hit)
        return h, y, x

    def _end_depth(self, cells: tuple[_Cells, NDArray[np.float32], NDArray[np.float32]],
                   front: _Cells, j0: int, i: int, sgn: int, step: int, extra: int = 0
                   ) -> tuple[float, float, float, float]:
        """(depth offered, reach towards the aisle, row-frame y of the face that sets the
        depth, row-frame x of the face towards the run or NaN) of the obstacle bounding a
        run at column ``i``: its far face if it touches the kerb (a separator), else its
        near face (a pillar); the reach is its far face either way. ``front`` starts at
        lateral index ``j0`` of the aligned ``cells`` (hits, y sums, x sums)."""
        o = self.options
        all_hits, all_ysum, all_xsum = cells
        # The obstacle's columns: from ``i`` outwards while hit, at most 0.6 m.
        reach = round(0.6 / o.cell_m)
        lo, hi = (i, min(i + reach, front.shape[0])) if step > 0 else (max(i - reach + 1, 0),
                                                                        i + 1)
        block = front[lo:hi]
        hit: NDArray[np.bool_] = np.asarray(block.any(axis=1), dtype=bool)
        if step < 0:
            hit, block = hit[::-1], block[::-1]
        n_cols = int(np.argmin(hit)) if not bool(hit.all()) else hit.size
        # Its lateral extent: the group of hit cells (gaps up to ``face_gap_m``) holding most
        # hits; a stray hit apart from it (the wall's range noise behind a pillar) would
        # otherwise make a pillar touch the kerb and offer its far face as the depth.
        profile = _body(block[:n_cols].sum(axis=0), round(o.face_gap_m / o.cell_m))
        occ = np.flatnonzero(profile)
        n = front.shape[1]
        # Distance of each front column index from the kerb face, in metres.
        dist = ((n - occ) if sgn > 0 else (occ + 1)) * o.cell_m + o.kerb_band_m
        near, far = float(dist.min()), float(dist.max())
        use_far = near <= o.touch_kerb_m
        # The face to a fraction of a cell: the hit-weighted mean lateral position about
        # the densest cell next to the extreme one (range noise scatters hits a few cm both
        # ways of a face, so the extreme cell alone reads the face too deep).
        towards_aisle = sgn < 0
        e = int(occ.max() if use_far == towards_aisle else occ.min())
        inward = -1 if e == int(occ.max()) else 1
        window = [e + inward * d for d in range(3) if 0 <= e + inward * d < n]
        peak = max(window, key=lambda j: int(profile[j]))
        js = [j for j in (peak - 1, peak, peak + 1) if 0 <= j < n and profile[j] > 0]
        cols = slice(lo, lo + n_cols) if step > 0 else slice(hi - n_cols, hi)
        hits = all_hits[cols][:, [j0 + j for j in js]]
        ysum = all_ysum[cols][:, [j0 + j for j in js]]
        face_y = float(ysum.sum() / max(float(hits.sum()), 1.0))
        # The face along the row: the mean hit position in the columns next to the run
        # (a separator's other face, 5 cm behind, stays out), over the obstacle's side
        # face (not its end face, seen from the aisle).
        far_j = int(occ.max() if towards_aisle else occ.min())
        # The end face's hits spread as far behind its densest row as in front of it.
        inward_j = -1 if towards_aisle else 1
        cand = [far_j + inward_j * d for d in range(round(o.max_face_spread_m / o.cell_m) + 1)
                if 0 <= far_j + inward_j * d < n]
        end_peak = max(cand, key=lambda j: int(profile[j]))
        clear = 2 * abs(end_peak - far_j) + 3
        rows = [j0 + int(j) for j in occ if abs(int(j) - far_j) >= clear]
        # Range noise spreads the face's hits over a few columns: the columns next to the
        # run, as many as the measured noise spreads them (``extra`` beyond two).
        face_x = math.nan
        m = min(2 + extra, n_cols)
        if rows and m > 0:
            near_cols = slice(lo, lo + m) if step > 0 else slice(hi - m, hi)
            sh = all_hits[near_cols][:, rows]
            if sh.sum() > 0:
                face_x = float(all_xsum[near_cols][:, rows].sum() / float(sh.sum()))
        return (far if use_far else near), far, face_y, face_x

    def _slot(self, cells: tuple[_Cells, NDArray[np.float32], NDArray[np.float32]],
              side: Side, sgn: int, k: int, a: int, b: int, depth: float, length: float,
              stamp_ns: int, faces: tuple[tuple[float, float], ...] = (),
              kerb_y: float | None = None, fixed_depth: bool = False) -> DetectedSlot:
        """The slot record of run [a, b): centred between ``faces``, its depth out from the
        kerb line fitted through the kerb hits of the run (or the straight line at row-frame
        ``kerb_y`` where there is no kerb wall); ``fixed_depth`` keeps ``depth`` as given."""
        o = self.options
        # Line fit of the kerb hits inside the run: lateral = c0 + c1 * x.
        band = max(1, round(o.kerb_band_m / o.cell_m))
        sub = cells[0][a:b, max(k - band, 0):k + band + 1]
        ysub = cells[1][a:b, max(k - band, 0):k + band + 1]
        ii, jj = np.nonzero(sub)
        x = (a + ii + 0.5) * o.cell_m - o.behind_m
        w = sub[ii, jj].astype(np.float64)
        y = ysub[ii, jj].astype(np.float64) / w
        if kerb_y is not None:
            c1, c0 = 0.0, kerb_y
        elif x.size >= 3 and np.ptp(x) > 0.2:
            c1, c0 = np.polyfit(x, y, 1, w=np.sqrt(w))
        else:
            c1, c0 = 0.0, float(np.average(y, weights=w)) if y.size else 0.0
        resid = (float(np.sqrt(np.average((y - (c0 + c1 * x)) ** 2, weights=w)))
                 if x.size and kerb_y is None else o.cell_m)
        xc = ((a + b) / 2.0) * o.cell_m - o.behind_m
        if faces:
            xc = (faces[0][0] + faces[1][0]) / 2.0
        kerb_y = c0 + c1 * xc  # mean lateral position of the kerb-face hits
        if faces and not fixed_depth:
            # The depth from the faces' mean hit positions and the kerb line (cell counts
            # read it up to a cell too deep), if it agrees with the cell count.
            fine = min(abs(fy - (c0 + c1 * fx)) for fx, fy in faces)
            if abs(fine - depth) <= 2 * o.cell_m + o.kerb_band_m:
                depth = fine
        yc = kerb_y - sgn * depth / 2.0
        f = self._frame
        assert f is not None
        centre = compose(f, np.array([xc, yc, math.atan(c1)]))
        sigma = (o.cell_m / math.sqrt(3.0), max(resid, o.cell_m / math.sqrt(12.0)),
                 resid / max(length, 0.1))
        return DetectedSlot(Pose2D.from_array(centre), length, depth, side, stamp_ns,
                            sigma=sigma, detector=self.name)
