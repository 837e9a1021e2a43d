"""``ackernav bench slam`` on the repository's data: the MITb graph alone, and a clear error
for a ``--data`` folder that lacks a file."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ackernav.cli import main


def test_bench_slam_mitb_graph_from_the_repository_data(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "slam", "--routes", "", "--logs", "", "--g2o", "MITb", "--json"]) == 0
    g = json.loads(capsys.readouterr().out.strip())["g2o"]["MITb"]
    assert (g["vertices"], g["edges"]) == (808, 827)
    assert abs(g["sesync_relative_gap"]) < 1e-3


def test_bench_slam_data_folder_without_the_log(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["bench", "slam", "--routes", "", "--logs", "aces", "--g2o", "",
               "--data", str(tmp_path)])
    assert rc == 2
    assert "aces/aces-corrected.log.gz not found" in capsys.readouterr().err


def test_bench_slam_any_time_free_log(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``--log FILE``: any CARMEN log, here one whose stamps are all 0 (no real-time factor)."""
    import math

    lines = []
    for k in range(40):
        x = 0.1 * k
        ranges = []
        for b in range(181):
            a = math.radians(b - 90.0)
            c, s = math.cos(a), math.sin(a)
            hits = [d / v for d, v in ((8.0 - x, c), (-4.0 - x, c), (3.0, s), (-3.0, s))
                    if abs(v) > 1e-9 and d / v > 0]
            ranges.append(f"{min(hits):.3f}")
        lines.append(f"FLASER 181 {' '.join(ranges)} {x} 0 0 {x} 0 0 0 nohost 0")
    log = tmp_path / "room.log"
    log.write_text("\n".join(lines) + "\n")
    assert main(["bench", "slam", "--routes", "", "--logs", "", "--g2o", "", "--log", str(log),
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out.strip())
    r = out["logs"]["room.log"]
    assert r["realtime_factor"] is None and r["has_stamps"] is False
    assert r["scans"] == 40 and r["ate_m"] < 0.1 and r["peak_rss_mb"] > 0
    assert out["inputs"]["perturb_odometry"] == "0.05,2"
    assert main(["bench", "slam", "--routes", "", "--logs", "", "--g2o", "",
                 "--log", str(tmp_path / "none.log")]) == 2
    assert "--log" in capsys.readouterr().err
