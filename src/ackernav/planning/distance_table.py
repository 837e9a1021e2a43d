"""The obstacle-free Reeds-Shepp / Dubins distance table of the Hybrid-A* heuristic, computed
once per (model, radius, resolution, bins, size) and cached on disk under
``$ACKERNAV_CACHE_DIR`` (default ``~/.cache/ackernav``) in ``planning/``."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ackernav.io import atomic_path
from ackernav.planning._kernels import rs_length_table
from ackernav.planning.errors import InvalidPlannerRequest

__all__ = ["cache_dir", "distance_table"]


def cache_dir() -> Path:
    """The cache folder of the planning tables."""
    root = os.environ.get("ACKERNAV_CACHE_DIR")
    base = Path(root) if root else Path.home() / ".cache" / "ackernav"
    return base / "planning"


def distance_table(reeds_shepp: bool, radius_m: float, resolution_m: float, bins: int,
                   size_m: float, w_turn: float = 1.0, w_reverse: float = 1.0
                   ) -> NDArray[np.float32]:
    """Table ``(2 h + 1, h + 1, bins)`` of shortest lengths in cells from the pose
    ``(i - h, j, k * 2 pi / bins)`` (cells) to the origin, ``h = ceil(size / 2 / res)``;
    Reeds-Shepp segments that turn / reverse count ``w_turn`` / ``w_reverse`` times."""
    for name, value in (("radius_m", radius_m), ("resolution_m", resolution_m),
                        ("size_m", size_m), ("w_turn", w_turn), ("w_reverse", w_reverse)):
        if not (math.isfinite(value) and value > 0.0):
            raise InvalidPlannerRequest(f"distance table: {name} must be finite and > 0, "
                                        f"got {value}")
    if bins < 1:
        raise InvalidPlannerRequest(f"distance table: bins must be >= 1, got {bins}")
    half = max(1, math.ceil(size_m / 2.0 / resolution_m - 1e-9))
    model = "rs" if reeds_shepp else "dubins"
    weights = "" if not reeds_shepp or (w_turn == 1.0 and w_reverse == 1.0) else (
        f"_w{w_turn:.4f}_{w_reverse:.4f}")
    name = f"{model}_r{radius_m:.5f}_res{resolution_m:.5f}_b{bins}_h{half}{weights}.npy"
    path = cache_dir() / name
    if path.exists():
        try:
            cached: NDArray[np.float32] = np.load(path, allow_pickle=False)
            if cached.shape == (2 * half + 1, half + 1, bins) and cached.dtype == np.float32:
                return cached
        except (OSError, ValueError):
            pass
    table: NDArray[np.float32] = rs_length_table(half, bins, radius_m / resolution_m,
                                                 reeds_shepp, w_turn, w_reverse)
    try:
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:
            np.save(fh, table, allow_pickle=False)
    except OSError:
        pass  # a read-only cache only costs the rebuild next time
    return table
