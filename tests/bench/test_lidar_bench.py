"""``bench lidar --mode raster``: the raster entry's figures and its exactness check."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pytest

from ackernav.bench import lidar
from ackernav.errors import AckernavError
from ackernav.maps.grid import GridGeometry, OccupancyGrid
from ackernav.maps.mapfile import save_map


def _args(**kw: object) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    lidar.add_arguments(parser)
    args = parser.parse_args([])
    for k, v in kw.items():
        setattr(args, k, v)
    return args


def _map(tmp_path: Path) -> Path:
    data = np.zeros((60, 90), np.int8)
    data[[0, -1], :] = 100
    data[:, [0, -1]] = 100
    data[20:30, 40:44] = 100
    path = tmp_path / "room.yaml"
    save_map(OccupancyGrid(GridGeometry(90, 60, 0.05, 0.0, 0.0), data), path)
    return path


def test_raster_mode_on_a_map_file(tmp_path: Path) -> None:
    out = lidar.run(_args(mode="raster", scenes="", maps=str(_map(tmp_path)), poses=5,
                          repeats=1, check_poses=2))
    entry = out["raster"]["room"]
    assert entry["beams"] == 1081 and entry["scans_per_s"] > 0
    assert entry["max_error_m"] < 1e-9
    assert entry["finite_beam_rate"] == 1.0  # a closed room: every beam hits a wall
    assert out["inputs"]["raster"]["room"]["cells"] == [90, 60]
    assert out["calib_ms"] > 0


def test_f1tenth_missing_is_one_clear_error(tmp_path: Path, monkeypatch: pytest.MonkeyPatch
                                            ) -> None:
    import sys

    monkeypatch.setitem(sys.modules, "f110_gym", None)  # not importable
    with pytest.raises(AckernavError, match="f1tenth_gym"):
        lidar.run(_args(mode="raster", scenes="", maps=str(_map(tmp_path)), poses=2,
                        repeats=1, f1tenth=True))
