"""Small generated parking run folders for the report tests."""

from __future__ import annotations

import json
import random
from pathlib import Path
from typing import Any

import pytest

_CLASSES = ("correct", "correct", "correct", "slightly_deviated", "contact", "not_detected")


def write_run(folder: Path, n: int, seed: int, method: str = "planned") -> list[dict[str, Any]]:
    """``n`` parking-like records with settings, factors and varied outcomes."""
    rng = random.Random(seed)
    folder.mkdir(parents=True, exist_ok=True)
    records = []
    for i in range(n):
        experiment = ("empty_left", "random1")[i % 2]
        spec = {"experiment": experiment, "scene": "public_parking", "side": "left",
                "method": method, "pose_source": "amcl", "noise": "default", "seed": i,
                "profile": "hunter2", "factors": {"slot_band": ("short", "long")[i % 3 > 0]}}
        outcome = rng.choice(_CLASSES)
        records.append({"trial_id": f"{experiment}:{method}:amcl:default:{i}", "seed": i,
                        "experiment": experiment, "method": method, "outcome": outcome,
                        "lateral_offset_m": rng.gauss(0.0, 0.02),
                        "longitudinal_offset_m": rng.gauss(0.0, 0.03),
                        "heading_error_deg": rng.gauss(0.0, 1.0),
                        "time_s": rng.uniform(30.0, 60.0), "attempts": 1, "spec": spec})
    (folder / "results.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    (folder / "batch.json").write_text(json.dumps(
        {"trial_fn": "ackernav.experiments.parking:parking_trial", "backend": "local"}))
    return records


@pytest.fixture
def two_runs(tmp_path: Path) -> tuple[Path, Path]:
    """A ``before`` and an ``after`` folder of 40 trials each."""
    before, after = tmp_path / "before", tmp_path / "after"
    write_run(before, 40, seed=1)
    write_run(after, 40, seed=2)
    return before, after
