"""``ackernav report``: a page from a run folder, corrupt lines named, mixed experiments and
bad folders as one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ackernav.cli import main
from tests.report.conftest import write_run


def test_report_writes_one_page_and_names_a_corrupt_line(tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]
                                                          ) -> None:
    run = tmp_path / "run"
    write_run(run, 6, seed=3)
    with (run / "results.jsonl").open("a") as fh:
        fh.write("{broken\n")
    out = tmp_path / "r.html"
    assert main(["report", str(run), "-o", str(out), "--no-rerun", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["trials"] == [6] and out.stat().st_size == summary["html_bytes"]
    assert len(summary["skipped_lines"]) == 1 and "line 7" in summary["skipped_lines"][0]
    assert "results.jsonl line 7: not a JSON record" in out.read_text()


def test_report_bad_input_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                      ) -> None:
    write_run(tmp_path / "a", 2, seed=0)
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "results.jsonl").write_text(json.dumps(
        {"trial_id": "t", "kind": "tracking", "spec": {"kind": "tracking", "seed": 0}}) + "\n")
    assert main(["report", str(tmp_path / "a"), str(tmp_path / "b"), "-o",
                 str(tmp_path / "r.html")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "different experiments" in err and "localization" in err
    assert main(["report", str(tmp_path / "nowhere"), "-o", str(tmp_path / "r.html")]) == 2
    assert "not a run folder" in capsys.readouterr().err
    assert not (tmp_path / "r.html").exists()


def test_experiments_refuse_an_unreachable_ray_address(tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]
                                                        ) -> None:
    pytest.importorskip("ray")
    rc = main(["experiments", "parking", "--trials", "1", "--backend", "ray", "--address",
               "127.0.0.1:1", "-o", str(tmp_path / "p")])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "--address 127.0.0.1:1" in err
    assert not (tmp_path / "p").exists()       # refused before anything is written
    assert main(["experiments", "lab", "--backend", "dask", "-o", str(tmp_path / "l")]) == 2
    assert "--backend: unknown 'dask'; one of local, ray" in capsys.readouterr().err
