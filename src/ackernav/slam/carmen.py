"""CARMEN log reader: ``FLASER``, ``ROBOTLASER1`` and ``ODOM`` lines (plain or gzip).

Malformed or truncated lines, scans whose beam count differs from the first scan's, and
non-finite poses are skipped and counted; NaN ranges are kept as NaN (invalid, REP 117) and
counted; readings at or beyond ``max_range_m`` become +inf (no return). Logs whose stamps are
missing, zero or constant (some corrected logs) are read as *time-free*: offline mapping needs
only the order of the scans, so their stamps become 0 and ``has_stamps`` is False."""

from __future__ import annotations

import dataclasses
import gzip
import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ackernav.errors import AckernavError
from ackernav.robot.interface import LaserScan

__all__ = ["CarmenError", "CarmenLog", "parse_carmen", "read_carmen"]

FloatArray = NDArray[np.float64]


class CarmenError(AckernavError):
    """A CARMEN log is unreadable, empty, or holds no usable laser scan."""


@dataclass(frozen=True)
class CarmenLog:
    """Scans in file order with the laser and robot (odometry) poses logged with each scan,
    the ODOM records ``(K, 4)`` as (stamp_s, x, y, yaw), and what was skipped."""

    scans: tuple[LaserScan, ...]
    laser_poses: FloatArray
    robot_poses: FloatArray
    odometry: FloatArray
    skipped: dict[str, int] = field(default_factory=dict)
    first_problems: tuple[str, ...] = ()
    nan_ranges: int = 0
    has_stamps: bool = True

    @property
    def stamps_s(self) -> FloatArray:
        """Scan times in seconds (all 0 in a time-free log)."""
        return np.array([s.stamp_ns * 1e-9 for s in self.scans])

    @property
    def duration_s(self) -> float | None:
        """Time from the first to the last scan; None in a time-free log."""
        if not self.has_stamps:
            return None
        st = self.stamps_s
        return float(st[-1] - st[0]) if st.size > 1 else 0.0

    def head(self, count: int) -> CarmenLog:
        """The first ``count`` scans (a prefix for quick runs)."""
        n = max(0, min(count, len(self.scans)))
        return CarmenLog(self.scans[:n], self.laser_poses[:n], self.robot_poses[:n],
                         self.odometry, dict(self.skipped), self.first_problems,
                         self.nan_ranges, self.has_stamps)


class _Problem(ValueError):
    pass


def _nums(parts: list[str], start: int, count: int) -> list[float]:
    if len(parts) < start + count:
        raise _Problem("truncated")
    try:
        return [float(p) for p in parts[start:start + count]]
    except ValueError:
        raise _Problem("not a number") from None


def _stamp(parts: list[str], ipc_index: int) -> float:
    """The IPC stamp, else the logger stamp (last field); NaN when neither is a positive
    number (the caller decides whether the log is time-free)."""
    vals = []
    for k in (ipc_index, len(parts) - 1):
        try:
            vals.append(float(parts[k]))
        except (ValueError, IndexError):
            continue
    good = [v for v in vals if math.isfinite(v) and v > 0.0]
    return good[0] if good else math.nan


def _usable_stamps(stamps: list[float]) -> bool:
    """Stamps a real-time factor can be taken from: all present, later at the end than at
    the start (a few small steps back, as in some logs, are kept)."""
    st = np.asarray(stamps, dtype=float)
    return bool(st.size > 1 and np.all(np.isfinite(st)) and st[-1] > st[0])


def _flaser(parts: list[str]) -> tuple[list[float], float, float, list[float], list[float],
                                       float]:
    n = int(_nums(parts, 1, 1)[0])
    if n <= 0 or n > 100_000:
        raise _Problem("bad beam count")
    ranges = _nums(parts, 2, n)
    poses = _nums(parts, 2 + n, 6)
    if len(parts) < 2 + n + 9:
        raise _Problem("truncated")
    stamp = _stamp(parts, 2 + n + 6)
    fov = math.pi
    inc = math.radians(1.0 if n <= 181 else (0.5 if n <= 361 else 180.0 / (n - 1)))
    if n not in (180, 181, 360, 361):
        inc = fov / max(n - 1, 1)
    return ranges, -math.pi / 2, inc, poses[0:3], poses[3:6], stamp


def _robotlaser(parts: list[str]) -> tuple[list[float], float, float, list[float],
                                           list[float], float]:
    head = _nums(parts, 2, 5)
    start, _fov, res = head[0], head[1], head[2]
    n = int(_nums(parts, 8, 1)[0])
    if n <= 0 or n > 100_000:
        raise _Problem("bad beam count")
    ranges = _nums(parts, 9, n)
    k = 9 + n
    n_rem = int(_nums(parts, k, 1)[0])
    k += 1 + n_rem
    poses = _nums(parts, k, 6)
    if len(parts) < k + 14:
        raise _Problem("truncated")
    stamp = _stamp(parts, k + 11)
    return ranges, start, res, poses[0:3], poses[3:6], stamp


def parse_carmen(lines: Iterable[str], source: str = "<carmen>",
                 max_range_m: float = 80.0) -> CarmenLog:
    """Parse CARMEN lines; raises :class:`CarmenError` only when no scan is usable."""
    scans: list[LaserScan] = []
    stamps: list[float] = []
    lposes: list[list[float]] = []
    rposes: list[list[float]] = []
    odom: list[list[float]] = []
    skipped: dict[str, int] = {}
    problems: list[str] = []
    nan_count = 0
    beams: int | None = None
    seen_any = False

    def skip(reason: str, number: int) -> None:
        skipped[reason] = skipped.get(reason, 0) + 1
        if len(problems) < 10:
            problems.append(f"{source}:{number}: {reason}")

    for number, line in enumerate(lines, start=1):
        parts = line.split()
        if not parts or parts[0].startswith("#"):
            continue
        seen_any = True
        tag = parts[0]
        try:
            if tag == "ODOM":
                vals = _nums(parts, 1, 3)
                if not all(math.isfinite(v) for v in vals):
                    raise _Problem("non-finite pose")
                odom.append([_stamp(parts, 7), *vals])
                continue
            if tag == "FLASER":
                rec = _flaser(parts)
            elif tag == "ROBOTLASER1":
                rec = _robotlaser(parts)
            else:
                continue
        except _Problem as exc:
            skip(f"{tag} {exc}", number)
            continue
        ranges, amin, inc, lpose, rpose, stamp = rec
        if not all(math.isfinite(v) for v in lpose + rpose):
            skip(f"{tag} non-finite pose", number)
            continue
        if beams is None:
            beams = len(ranges)
        elif len(ranges) != beams:
            skip(f"{tag} beam count changed", number)
            continue
        r = np.asarray(ranges, dtype=np.float32)
        nan_count += int(np.count_nonzero(np.isnan(r)))
        r[np.isfinite(r) & (r >= max_range_m)] = np.inf
        r[np.isfinite(r) & (r <= 0.0)] = np.nan
        n = r.size
        stamps.append(stamp)
        scans.append(LaserScan(stamp_ns=round(stamp * 1e9) if math.isfinite(stamp) else 0,
                               angle_min=amin,
                               angle_max=amin + (n - 1) * inc, angle_increment=inc,
                               time_increment=0.0, scan_time=0.0, range_min=0.01,
                               range_max=float(max_range_m), ranges=r))
        lposes.append(lpose)
        rposes.append(rpose)
    if not seen_any:
        raise CarmenError(f"{source}: empty log (no records)")
    if not scans:
        if not problems:
            raise CarmenError(f"{source}: no laser lines (FLASER or ROBOTLASER1); SLAM needs "
                              "the scans, not only ODOM")
        raise CarmenError(f"{source}: no usable FLASER/ROBOTLASER1 scan (first problem: "
                          f"{problems[0]})")
    timed = _usable_stamps(stamps) or (len(scans) == 1 and math.isfinite(stamps[0]))
    if not timed:
        scans = [dataclasses.replace(s, stamp_ns=0) for s in scans]
    return CarmenLog(tuple(scans), np.asarray(lposes, float), np.asarray(rposes, float),
                     np.asarray(odom, float).reshape(-1, 4), skipped, tuple(problems),
                     nan_count, timed)


def read_carmen(path: str | Path, max_range_m: float = 80.0) -> CarmenLog:
    """Read a CARMEN log (``.gz`` decompressed on the fly)."""
    p = Path(path)
    try:
        if p.suffix == ".gz":
            with gzip.open(p, "rt", encoding="utf-8", errors="replace") as fh:
                return parse_carmen(fh, str(p), max_range_m)
        with p.open("r", encoding="utf-8", errors="replace") as fh:
            return parse_carmen(fh, str(p), max_range_m)
    except (OSError, EOFError) as exc:
        raise CarmenError(f"{p}: cannot read ({exc})") from None
