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
