"""``ackernav slam carmen --poses --perturb-odometry`` and ``ackernav slam score``: on a prefix
of the Intel log, and on a generated time-free log."""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import numpy as np
import pytest

from ackernav.cli import main
from ackernav.datasets import dataset

INTEL = dataset("slam/intel/intel-corrected.log.gz")


def _json(capsys: pytest.CaptureFixture[str]) -> dict:  # type: ignore[type-arg]
    return json.loads(capsys.readouterr().out.strip().splitlines()[-1])


def test_carmen_writes_poses_and_score_reads_them(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    tum = tmp_path / "poses.tum"
    rc = main(["slam", "carmen", str(INTEL), "--scans", "120", "-o", str(tmp_path / "m.yaml"),
               "--poses", str(tum), "--perturb-odometry", "0.05,2", "--seed", "3", "--json"])
    assert rc == 0
    s = _json(capsys)
    assert s["odometry_noise"] == {"distance_fraction": 0.05, "deg_per_m": 2.0, "seed": 3}
    assert s["has_stamps"] and s["realtime_factor"] > 0
    rows = [ln.split() for ln in tum.read_text().splitlines() if not ln.startswith("#")]
    assert len(rows) == 120 and all(len(r) == 8 for r in rows)
    rc = main(["slam", "score", str(tum), str(INTEL), "--json"])
    assert rc == 0
    sc = _json(capsys)
    assert sc["matched_poses"] == 120 and sc["association"].startswith("timestamps")
    assert 0.0 < sc["rpe_m"] < 0.1 and sc["ate_m"] < 0.5
    # the same poses scored against themselves: zero error
    rc = main(["slam", "score", str(tum), str(tum), "--json"])
    self_score = _json(capsys)
    assert rc == 0 and self_score["ate_m"] == pytest.approx(0.0, abs=1e-6)


def _time_free_log(path: Path, scans: int = 60) -> None:
    """A square room scanned along a straight line, every stamp 0."""
    lines = []
    for k in range(scans):
        x = 0.1 * k
        ranges = []
        for b in range(181):
            a = np.radians(b - 90.0)
            c, s = np.cos(a), np.sin(a)
            t = [d / v for d, v in ((10.0 - x, c), (-4.0 - x, c), (4.0, s), (-4.0, s))
                 if abs(v) > 1e-9 and d / v > 0]
            ranges.append(f"{min(t):.3f}")
        lines.append(f"FLASER 181 {' '.join(ranges)} {x} 0 0 {x} 0 0 0 nohost 0")
    with gzip.open(path, "wt") as fh:
        fh.write("\n".join(lines) + "\n")


def test_time_free_log_maps_with_null_realtime_factor(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    log = tmp_path / "room.log.gz"
    _time_free_log(log)
    tum = tmp_path / "p.tum"
    rc = main(["slam", "carmen", str(log), "-o", str(tmp_path / "m.yaml"), "--poses", str(tum),
               "--json"])
    assert rc == 0
    s = _json(capsys)
    assert not s["has_stamps"] and s["realtime_factor"] is None and s["duration_s"] is None
    rc = main(["slam", "score", str(tum), str(log), "--json"])
    sc = _json(capsys)
    assert rc == 0 and sc["association"].startswith("scan order")
    assert sc["matched_poses"] == 60 and sc["ate_m"] < 0.05


def test_bad_score_input_names_the_file(tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    seven = tmp_path / "seven.tum"
    seven.write_text("0 1 2 0 0 0 1\n")
    good = tmp_path / "good.tum"
    good.write_text("100 0 0 0 0 0 0 1\n101 1 0 0 0 0 0 1\n")
    other = tmp_path / "other.tum"
    other.write_text("5 0 0 0 0 0 0 1\n6 1 0 0 0 0 0 1\n")
    assert main(["slam", "score", str(seven), str(good)]) != 0
    assert "seven.tum:1: expected 8 columns" in capsys.readouterr().err
    assert main(["slam", "score", str(good), str(other)]) != 0
    assert "no common timestamps" in capsys.readouterr().err
    assert main(["slam", "carmen", str(good), "-o", str(tmp_path / "m.yaml"),
                 "--perturb-odometry", "5"]) != 0
    assert "--perturb-odometry '5': expected FRACTION,DEG_PER_M" in capsys.readouterr().err
    odom_only = tmp_path / "odom.log"
    odom_only.write_text("ODOM 1 2 0.5 0 0 0 11.0 host 11.0\n")
    assert main(["slam", "carmen", str(odom_only), "-o", str(tmp_path / "m.yaml")]) != 0
    assert "no laser lines" in capsys.readouterr().err
