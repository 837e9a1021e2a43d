"""Trajectories as TUM files (``stamp x y z qx qy qz qw``, one pose a line) and their score
against a reference: RPE over pairs a fixed travel apart and ATE after a rigid 2D alignment.
Poses are associated by timestamps, or, where either side has no usable clock (a time-free
log), row by row (both trajectories list the same scans in order)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ackernav.errors import AckernavError
from ackernav.io import atomic_write_text
from ackernav.slam.evaluation import absolute_trajectory_error, relative_pose_error

__all__ = ["Trajectory", "TrajectoryError", "associate", "format_tum", "parse_tum",
           "read_tum", "score", "write_tum"]

FloatArray = NDArray[np.float64]


class TrajectoryError(AckernavError):
    """A trajectory file is malformed, or two trajectories have nothing in common."""


@dataclass(frozen=True)
class Trajectory:
    """Stamps in seconds ``(N,)`` and planar poses ``(N, 3)``; ``has_stamps`` False when the
    stamps are no clock (all equal: a time-free log)."""

    stamps_s: FloatArray
    poses: FloatArray
    source: str = "<trajectory>"

    @property
    def has_stamps(self) -> bool:
        """Whether the stamps can associate poses (they advance from first to last)."""
        st = self.stamps_s
        return bool(st.size > 1 and st[-1] > st[0])


def format_tum(stamps_s: ArrayLike, poses: ArrayLike) -> str:
    """TUM text of planar poses (z = 0, rotation about z only)."""
    st = np.asarray(stamps_s, dtype=float).reshape(-1)
    p = np.asarray(poses, dtype=float).reshape(-1, 3)
    if st.size != p.shape[0]:
        raise ValueError(f"{st.size} stamps for {p.shape[0]} poses")
    qz, qw = np.sin(p[:, 2] / 2.0), np.cos(p[:, 2] / 2.0)
    rows = [f"{t:.9f} {x:.6f} {y:.6f} 0 0 0 {z:.9f} {w:.9f}"
            for t, (x, y, _), z, w in zip(st, p, qz, qw, strict=True)]
    return "# stamp x y z qx qy qz qw\n" + "\n".join(rows) + ("\n" if rows else "")


def write_tum(path: str | Path, stamps_s: ArrayLike, poses: ArrayLike) -> None:
    """Write a TUM file atomically."""
    atomic_write_text(path, format_tum(stamps_s, poses))


def parse_tum(text: str, source: str = "<tum>") -> Trajectory:
    """Parse TUM lines (``#`` comments skipped); a line without 8 numbers is an error naming
    it. Yaw is taken from the quaternion's rotation about z."""
    rows: list[list[float]] = []
    for number, line in enumerate(text.splitlines(), start=1):
        parts = line.split()
        if not parts or parts[0].startswith("#"):
            continue
        if len(parts) != 8:
            raise TrajectoryError(f"{source}:{number}: expected 8 columns (stamp x y z qx qy qz "
                                  f"qw), got {len(parts)}")
        try:
            vals = [float(v) for v in parts]
        except ValueError:
            raise TrajectoryError(f"{source}:{number}: not a number in {line.strip()!r}"
                                  ) from None
        if not all(math.isfinite(v) for v in vals):
            raise TrajectoryError(f"{source}:{number}: non-finite value")
        rows.append(vals)
    if not rows:
        raise TrajectoryError(f"{source}: no poses (expected lines 'stamp x y z qx qy qz qw')")
    a = np.asarray(rows)
    qx, qy, qz, qw = a[:, 4], a[:, 5], a[:, 6], a[:, 7]
    yaw = np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
    return Trajectory(a[:, 0], np.column_stack([a[:, 1], a[:, 2], yaw]), source)


def read_tum(path: str | Path) -> Trajectory:
    """Read a TUM file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise TrajectoryError(f"{p}: cannot read ({exc})") from None
    return parse_tum(text, str(p))


def associate(result: Trajectory, reference: Trajectory, max_dt_s: float = 0.02
              ) -> tuple[NDArray[np.int64], NDArray[np.int64], str]:
    """Index pairs (result, reference) of the same instants: the nearest reference stamp
    within ``max_dt_s``, or row by row when either side is time-free (then both must list the
    same number of scans)."""
    if not (result.has_stamps and reference.has_stamps):
        if result.poses.shape[0] != reference.poses.shape[0]:
            raise TrajectoryError(
                f"{result.source} ({result.poses.shape[0]} poses) and {reference.source} "
                f"({reference.poses.shape[0]}): no usable timestamps, and the scans cannot be "
                "paired row by row (different counts)")
        k = np.arange(result.poses.shape[0], dtype=np.int64)
        return k, k, "scan order (no usable timestamps)"
    rs = reference.stamps_s
    order = np.argsort(rs, kind="stable")
    srt = rs[order]
    pos = np.clip(np.searchsorted(srt, result.stamps_s), 1, max(srt.size - 1, 1))
    left, right = srt[pos - 1], srt[np.minimum(pos, srt.size - 1)]
    pick = np.where(np.abs(result.stamps_s - left) <= np.abs(result.stamps_s - right),
                    pos - 1, np.minimum(pos, srt.size - 1))
    ok = np.abs(srt[pick] - result.stamps_s) <= max_dt_s
    if not np.any(ok):
        raise TrajectoryError(f"{result.source} and {reference.source}: no common timestamps "
                              f"(none within {max_dt_s} s)")
    return (np.flatnonzero(ok).astype(np.int64), order[pick[ok]].astype(np.int64),
            f"timestamps within {max_dt_s} s")


def score(result: Trajectory, reference: Trajectory, pair_distance_m: float = 1.0,
          max_dt_s: float = 0.02) -> dict[str, float | int | str]:
    """RPE (mean, over pairs ``pair_distance_m`` of reference travel apart) and ATE (RMS after
    the best rigid 2D alignment) of ``result`` against ``reference``."""
    i, j, how = associate(result, reference, max_dt_s)
    est, ref = result.poses[i], reference.poses[j]
    rpe_m, rpe_rad, pairs = relative_pose_error(ref, est, pair_distance_m)
    return {"ate_m": absolute_trajectory_error(ref, est), "rpe_m": rpe_m,
            "rpe_deg": math.degrees(rpe_rad), "rpe_pairs": pairs,
            "rpe_pair_distance_m": pair_distance_m, "matched_poses": int(i.size),
            "result_poses": int(result.poses.shape[0]),
            "reference_poses": int(reference.poses.shape[0]), "association": how}
