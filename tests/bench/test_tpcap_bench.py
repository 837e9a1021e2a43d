"""``ackernav bench tpcap DIR``: generated cases in the TPCAP format, per-case records with the
exact goal and clearance, one-line errors for a bad folder or a bad case file."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ackernav.cli import main
from ackernav.interop.tpcap import TpcapCase, write_case
from ackernav.io import read_jsonl


def _cases(folder: Path) -> None:
    """Two small cases at the Hunter's size: a bay beside a wall, and a detour round a box."""
    wall = np.array([[-1.0, -1.2], [6.0, -1.2], [6.0, -1.0], [-1.0, -1.0]])
    write_case(TpcapCase("Case1", np.array([0.0, 0.0, 0.0]), np.array([3.5, 0.3, 0.2]),
                         (wall,)), folder / "Case1.csv")
    box = np.array([[2.0, -0.6], [2.6, -0.6], [2.6, 0.6], [2.0, 0.6]])
    write_case(TpcapCase("Case2", np.array([0.0, 0.0, 0.0]), np.array([5.0, 0.0, 0.0]),
                         (box,)), folder / "Case2.csv")


def test_bench_reports_every_case(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _cases(tmp_path)
    out = tmp_path / "run"
    rc = main(["bench", "tpcap", str(tmp_path), "--robot", "hunter2", "--no-pictures",
               "--max-planning-time-s", "60", "--out", str(out), "--json"])
    assert rc == 0
    s = json.loads(capsys.readouterr().out)
    assert s["case_count"] == 2 and s["solved_count"] == 2
    assert s["max_final_error_m"] < 1e-6 and s["max_final_yaw_error_deg"] < 1e-6
    assert s["min_clearance_m"] > 0.0
    assert s["inputs"]["robot"] == "hunter2" and s["inputs"]["scale"] == 1.0
    recs = read_jsonl(out / "results.jsonl")
    assert [r["case"] for r in recs] == ["Case1", "Case2"]
    assert recs[1]["path_length_m"] > 5.0  # round the box, not through it
    assert "calib_ms" in s and s["first_plan_s"] > 0.0


def test_bad_folder_and_bad_case_are_one_line(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "tpcap", str(tmp_path / "none"), "--json"]) == 2
    assert "not a folder" in capsys.readouterr().err
    (tmp_path / "Case1.csv").write_text("1,2,3,4,5,6,1,2,0,0,1,1\n")
    assert main(["bench", "tpcap", str(tmp_path), "--no-pictures", "--json"]) == 2
    err = capsys.readouterr().err
    assert "Case1.csv: value #8" in err and err.count("\n") == 1
