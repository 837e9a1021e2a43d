"""``--seeds A:B`` on every ``ackernav experiments`` command: a bad range is one line naming
the option and the allowed form, exit 2 and nothing written; a good one reaches the JSON."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from ackernav.cli import main
from ackernav.io import read_jsonl

COMMANDS = ("avoidance", "lab", "localization", "parking")


@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("seeds", ["5:5", "9:3", "a:3", "1.5:3", "-2:3", "7"])
def test_bad_seeds_fail_in_one_line_and_write_nothing(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str],
                                                      command: str, seeds: str) -> None:
    out = tmp_path / "run"
    # ``--seeds=-2:3``: argparse reads a separate "-2:3" as an option (its own exit 2)
    rc = main(["experiments", command, f"--seeds={seeds}", "-o", str(out), "--json"])
    assert rc == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("ackernav: error: --seeds: ") and "A:B" in lines[0]
    assert not out.exists()


@pytest.mark.parametrize("command", COMMANDS)
def test_trials_and_seeds_together_are_an_error(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str],
                                                command: str) -> None:
    out = tmp_path / "run"
    rc = main(["experiments", command, "--trials", "2", "--seeds", "0:2", "-o", str(out)])
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["ackernav: error: --trials and --seeds: give one of them (--trials N runs "
                   "seeds 0..N-1; --seeds A:B runs seeds A..B-1)"]
    assert not out.exists()


@pytest.mark.parametrize("command", COMMANDS)
def test_help_documents_the_range(capsys: pytest.CaptureFixture[str], command: str) -> None:
    with pytest.raises(SystemExit):
        main(["experiments", command, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--seeds A:B" in text and "range(A, B)" in text and "not with --trials" in text


def _fake(spec: dict[str, Any]) -> dict[str, Any]:
    return {"seed": spec["seed"], "outcome": "reached_clean", "reached": True,
            "collision_count": 0, "config": spec.get("config")}


def test_good_seeds_reach_the_json_and_the_records(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str],
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    from ackernav.experiments import lab

    monkeypatch.setattr(lab, "navigation_trial", _fake)
    out = tmp_path / "lab"
    rc = main(["experiments", "lab", "--map-source", "exact", "--seeds", "100:103",
               "--workers", "1", "-o", str(out),
               "--json"])
    assert rc == 0
    s = json.loads(capsys.readouterr().out.strip())
    assert s["seeds"] == [100, 101, 102] and s["trials"] == 3 and s["reached_rate"] == 1.0
    assert [r["seed"] for r in read_jsonl(out / "results.jsonl")] == [100, 101, 102]
    assert json.loads((out / "summary.json").read_text())["seeds"] == [100, 101, 102]
    rc = main(["experiments", "lab", "--map-source", "exact", "--seeds", "100:101",
               "--workers", "1", "-o", str(out)])
    assert rc == 0
    assert "seed 100" in capsys.readouterr().out
