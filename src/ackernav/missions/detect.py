"""Slot detection replayed on recorded scans and odometry (a bag), fed as the live parking
search feeds it: ``scan_gaps`` on laser odometry (wheel odometry corrected by scan matching),
``side_beams`` on wheel odometry, every scan with the odometry interpolated at its stamp.

Slots come out in the odometry's ``odom`` frame (through the detector frame -> odom transform
when the slot was reported, with the detector's final estimate) and, where ``map -> odom``
transforms are given, also in the map.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ackernav.errors import AckernavError, ConfigError
from ackernav.geometry.se2 import Pose2D, compose, inverse
from ackernav.parking.detection import DetectedSlot, Side, SlotDetector
from ackernav.parking.scan_gaps import ScanGapsDetector, ScanGapsOptions
from ackernav.parking.side_beams import SideBeamsDetector, SideBeamsOptions
from ackernav.robot.interface import LaserScan, Odometry
from ackernav.slam.laser_odometry import LaserOdometry
from ackernav.slam.offline import interpolate_odometry

__all__ = ["DETECTORS", "NoOverlapError", "ReplayedSlot", "SlotReplay", "detect_in_records",
           "make_detector"]

DETECTORS = ("scan_gaps", "side_beams")

FloatArray = NDArray[np.float64]


class NoOverlapError(AckernavError):
    """The odometry does not cover the scans' time span: nothing can be replayed."""


@dataclass(frozen=True)
class ReplayedSlot:
    """One reported slot: the detector's record (final estimate) in the odom frame, stamped
    with the scan that first reported it, and its map pose (None without map -> odom)."""

    slot: DetectedSlot
    pose_map: Pose2D | None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: poses as [x, y, yaw], sizes, side, uncertainty (None if not given)."""
        s = self.slot
        sigma = list(s.sigma) if any(v > 0 for v in s.sigma) else None
        return {"side": s.side, "pose_odom": s.pose.as_array().tolist(),
                "pose_map": None if self.pose_map is None else self.pose_map.as_array().tolist(),
                "length_m": float(s.length_m), "depth_m": float(s.depth_m),
                "sigma_xy_yaw": sigma, "stamp_ns": int(s.stamp_ns), "detector": s.detector}


@dataclass(frozen=True)
class SlotReplay:
    """Every slot reported over the replay, and what was fed."""

    detector: str
    slots: tuple[ReplayedSlot, ...]
    scans_used: int
    scans_skipped: int  # outside the odometry's time span (throttled ones are neither)
    duration_s: float
    distance_m: float


def make_detector(name: str, sides: tuple[Side, ...], mount: ArrayLike) -> SlotDetector:
    """A slot detector by name for a laser at ``mount`` (x, y, yaw in base_link)."""
    mount = np.asarray(mount, dtype=float)
    if name == "scan_gaps":
        o = replace(ScanGapsOptions(), laser_x_m=float(mount[0]), laser_y_m=float(mount[1]),
                    laser_yaw_rad=float(mount[2]))
        return ScanGapsDetector(o, sides=sides)
    if name == "side_beams":
        if abs(mount[1]) > 1e-6 or abs(mount[2]) > 1e-6:
            raise ConfigError("side_beams: the thesis's detector needs a laser on the centre "
                              f"line facing forwards; this mount is {mount.tolist()}")
        return SideBeamsDetector(SideBeamsOptions(sides=sides, laser_x_m=float(mount[0])))
    raise ConfigError(f"detector: unknown {name!r}; one of {', '.join(DETECTORS)}")


def _map_to_odom_at(stamp_ns: int, edges: Sequence[tuple[int, FloatArray]]) -> FloatArray | None:
    """The newest ``map -> odom`` at or before ``stamp_ns`` (the first one before any)."""
    if not edges:
        return None
    stamps = [t for t, _ in edges]
    i = int(np.searchsorted(stamps, stamp_ns, side="right")) - 1
    return edges[max(i, 0)][1]


def detect_in_records(scans: Sequence[LaserScan], odometry: Sequence[Odometry],
                      laser_mount: ArrayLike, detector: str = "scan_gaps",
                      sides: tuple[Side, ...] = ("left", "right"),
                      map_to_odom: Sequence[tuple[int, ArrayLike]] = (),
                      scan_period_s: float = 0.05,
                      on_scan: Callable[[int], None] | None = None) -> SlotReplay:
    """Feed ``scans`` (odometry interpolated at their stamps; scans outside its span are
    skipped) to ``detector``, at most one per ``scan_period_s`` as the live search feeds it
    at the 20 Hz controller rate (0: every scan; the result does not depend on it);
    ``map_to_odom`` is ``(stamp_ns, x/y/yaw)`` pairs in time order."""
    if not (math.isfinite(scan_period_s) and scan_period_s >= 0):
        raise ConfigError(f"scan_period_s: must be >= 0, got {scan_period_s}")
    mount = np.asarray(laser_mount, dtype=float).reshape(3)
    det = make_detector(detector, sides, mount)
    poses, used = interpolate_odometry(odometry, [s.stamp_ns for s in scans])
    in_span = used.copy()
    used &= _throttled([int(s.stamp_ns) for s in scans], in_span, scan_period_s)
    if scans and not in_span.any():
        raise NoOverlapError("the odometry does not overlap the scans in time "
                             f"(scans {scans[0].stamp_ns}..{scans[-1].stamp_ns} ns)")
    edges = [(int(t), np.asarray(p, dtype=float)) for t, p in map_to_odom]
    lo = LaserOdometry(mount) if detector == "scan_gaps" else None
    found: list[tuple[DetectedSlot, FloatArray, int]] = []
    for k, scan in enumerate(scans):
        if on_scan is not None:
            on_scan(k)
        if not used[k]:
            continue
        odom_pose = poses[k]
        det_pose = lo.update(scan, odom_pose) if lo is not None else odom_pose
        odom_from_det = compose(odom_pose, inverse(det_pose))
        for slot in det.update(scan, det_pose):
            found.append((slot, odom_from_det, int(scan.stamp_ns)))
    final = det.estimate()
    out = []
    for slot, tf, stamp in found:
        best = _refined(slot, final)
        pose_odom = Pose2D.from_array(compose(tf, best.pose.as_array()))
        rec = replace(best, pose=pose_odom, stamp_ns=stamp)
        m2o = _map_to_odom_at(stamp, edges)
        pose_map = None if m2o is None else Pose2D.from_array(compose(m2o, pose_odom.as_array()))
        out.append(ReplayedSlot(rec, pose_map))
    fed = poses[used]
    dist = float(np.hypot(*np.diff(fed[:, :2], axis=0).T).sum()) if len(fed) > 1 else 0.0
    t_used = [s.stamp_ns for s, u in zip(scans, used, strict=True) if u]
    duration = (t_used[-1] - t_used[0]) / 1e9 if t_used else 0.0
    return SlotReplay(detector, tuple(out), int(used.sum()), int((~in_span).sum()), duration,
                      dist)


def _throttled(stamps: list[int], ok: NDArray[np.bool_], period_s: float) -> NDArray[np.bool_]:
    """Keep a scan if it comes at least ``period_s`` (less 1 ms) after the last one kept."""
    keep = np.zeros(len(stamps), dtype=bool)
    gap = int(round(period_s * 1e9)) - 1_000_000
    last: int | None = None
    for k, t in enumerate(stamps):
        if ok[k] and (last is None or t - last >= gap):
            keep[k] = True
            last = t
    return keep


def _refined(slot: DetectedSlot, final: list[DetectedSlot]) -> DetectedSlot:
    """The detector's final estimate of ``slot`` (same side, within 0.5 m), else ``slot``."""
    same = [f for f in final if f.side == slot.side]
    if not same:
        return slot
    near = min(same, key=lambda f: math.hypot(f.pose.x - slot.pose.x, f.pose.y - slot.pose.y))
    ok = math.hypot(near.pose.x - slot.pose.x, near.pose.y - slot.pose.y) < 0.5
    return near if ok else slot
