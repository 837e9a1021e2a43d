"""Run folders: corrupt lines named and skipped, different experiments refused."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ackernav.errors import ConfigError
from ackernav.report.runs import load_run, load_runs
from tests.report.conftest import write_run


def test_a_corrupt_line_is_named_with_its_number_and_skipped(tmp_path: Path) -> None:
    write_run(tmp_path, 4, seed=0)
    path = tmp_path / "results.jsonl"
    lines = path.read_text().splitlines()
    lines.insert(2, '{"trial_id": "x", "outco')
    path.write_text("\n".join(lines) + "\n")
    run = load_run(tmp_path)
    assert run.kind == "parking" and len(run.records) == 4
    assert len(run.skipped) == 1 and "results.jsonl line 3: not a JSON record" in run.skipped[0]


def test_folders_of_different_experiments_are_refused(tmp_path: Path) -> None:
    write_run(tmp_path / "park", 2, seed=0)
    nav = tmp_path / "nav"
    nav.mkdir()
    (nav / "results.jsonl").write_text(json.dumps(
        {"trial_id": "route1:rpp:amcl:default:0", "outcome": "reached_clean",
         "spec": {"scene": "scene1", "route": "route1", "stack": {}, "seed": 0}}) + "\n")
    with pytest.raises(ConfigError, match=r"different experiments \(.*park is parking, "
                                          r".*nav is avoidance\)"):
        load_runs([tmp_path / "park", nav])
    with pytest.raises(ConfigError, match=r"no results\.jsonl"):
        load_run(tmp_path)
    with pytest.raises(ConfigError, match="not a run folder"):
        load_run(tmp_path / "missing")
