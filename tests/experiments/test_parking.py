"""``experiments parking``: the experiment table, specs, aggregation, the sweep scene and its
95 % length, and one tiny real run (no noise, ground truth) with its results.jsonl and resume."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

import ackernav.experiments.parking as pk
from ackernav.errors import ConfigError
from ackernav.experiments.parking import (
    EXPERIMENTS,
    SWEEP_LENGTHS_M,
    method_block,
    method_set,
    min_length_reaching,
    run_parking_experiments,
    run_parking_sweep,
    sweep_world,
    thesis_block,
    trial_specs,
)
from ackernav.io import read_jsonl

_KEYS = ("completed_rate", "correct_rate", "contact_count", "not_detected_count",
         "missed_slots", "false_slots", "mean_time_s", "mean_gear_changes", "counts")


def test_ten_experiments_with_the_thesis_sides() -> None:
    assert len(EXPERIMENTS) == 10
    assert EXPERIMENTS["random1"] == {"scene": "public_parking_random1", "side": "left",
                                      "group": "virtual", "thesis": "random1"}
    assert EXPERIMENTS["random2"]["side"] == "right"
    assert EXPERIMENTS["corridor_right_object"]["scene"] == "etsi_corridor_object"
    assert sum(e["group"] == "corridor" for e in EXPERIMENTS.values()) == 4


def test_thesis_numbers() -> None:
    t = thesis_block()
    done = [t["experiments"][n]["completed"] for n in ("empty_left", "empty_right",
                                                       "first_occupied_left",
                                                       "first_occupied_right", "random1",
                                                       "random2")]
    assert done == [7, 6, 8, 6, 6, 9]
    v = t["virtual"]
    assert (v["trials"], v["not_detected"], v["contact"], v["slightly_deviated"],
            v["partly_outside"], v["correct"]) == (60, 1, 17, 13, 14, 15)
    c = t["corridor"]
    assert (c["trials"], c["not_detected"], c["contact"], c["slightly_deviated"],
            c["very_close"], c["partly_outside"], c["correct"]) == (39, 4, 5, 13, 2, 3, 12)


def test_specs_and_bad_names() -> None:
    specs = trial_specs(EXPERIMENTS, method_set("both"), 2, "amcl", "default")
    assert len(specs) == 10 * 2 * 2 and len({s["trial_id"] for s in specs}) == 40
    assert {s["seed"] for s in specs} == {0, 1}
    with pytest.raises(ConfigError, match="--method"):
        method_set("greedy")
    with pytest.raises(ConfigError, match="--pose-source"):
        trial_specs(EXPERIMENTS, ("planned",), 1, "gps", "default")
    with pytest.raises(ConfigError, match="--trials"):
        trial_specs(EXPERIMENTS, ("planned",), 0, "amcl", "default")
    with pytest.raises(ConfigError, match="unknown nowhere"):
        run_parking_experiments("unused", experiments=["nowhere"])


def _rec(outcome: str, **kw: Any) -> dict[str, Any]:
    done = outcome in ("partly_outside", "very_close", "slightly_deviated", "correct")
    base = {"outcome": outcome, "completed": done, "detected": outcome != "not_detected",
            "missed_slots": 0, "false_slots": 0, "time_s": 40.0, "gear_changes": 4,
            "realtime_factor": 5.0, "contact_side": None}
    return {**base, **kw}


def test_method_block_counts_and_rates() -> None:
    recs = [_rec("correct"), _rec("correct", time_s=20.0, gear_changes=2),
            _rec("contact", contact_side="side"), _rec("not_detected", time_s=None),
            _rec("partly_outside", missed_slots=1, false_slots=2), {"error": "boom"}]
    b = method_block(recs)
    assert b["trials"] == 6 and b["errors"] == 1
    assert b["completed_rate"] == pytest.approx(3 / 6)
    assert b["correct_rate"] == pytest.approx(2 / 6)
    assert b["contact_count"] == 1 and b["contact_sides"]["side"] == 1
    assert b["not_detected_count"] == 1
    assert (b["missed_slots"], b["false_slots"]) == (1, 2)
    assert b["mean_time_s"] == pytest.approx((40 + 20 + 40 + 40) / 4)
    assert b["mean_gear_changes"] == pytest.approx((4 + 2 + 4 + 4) / 4)
    assert sum(b["counts"].values()) == 5


def test_min_length_needs_every_longer_length() -> None:
    rates = {2.1: 1.0, 1.9: 1.0, 1.7: 0.96, 1.6: 0.5, 1.5: 1.0}
    assert min_length_reaching(rates) == 1.7
    assert min_length_reaching({2.1: 0.9, 1.5: 1.0}) is None
    assert min_length_reaching({2.1: 1.0, 1.9: None}) == 2.1


def test_sweep_lengths_and_scene() -> None:
    assert SWEEP_LENGTHS_M[0] == 2.125 and SWEEP_LENGTHS_M[-1] == pytest.approx(1.30)
    assert 1.5 in SWEEP_LENGTHS_M and len(SWEEP_LENGTHS_M) == 18
    w = sweep_world(1.35)
    right = sorted((s for s in w.slots if s.pose.y < 4), key=lambda s: s.pose.x)
    assert [s.free for s in right] == [False, True, False]
    free = right[1]
    assert free.length_m == pytest.approx(1.35) and free.depth_m == pytest.approx(1.0)
    # Exactly one 0.05 m separator between neighbouring slots, as in public_parking.
    gap = (free.pose.x - free.length_m / 2) - (right[0].pose.x + right[0].length_m / 2)
    assert gap == pytest.approx(0.05)
    seps = [o for o in w.obstacles if o.kind == "separator"
            and abs(o.geometry.centroid.x - (free.pose.x - free.length_m / 2 - 0.025)) < 1e-6]
    assert seps
    assert "aisle_end" in w.goals
    with pytest.raises(ConfigError, match="outside"):
        sweep_world(0.2)


def _fake_trial(spec: dict[str, Any]) -> dict[str, Any]:
    ok = spec.get("sweep_length_m", 2.0) >= 1.5
    return _rec("correct" if ok else "slightly_deviated", gear_changes=3)


def test_sweep_summary_with_a_fake_trial(tmp_path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(pk, "parking_trial", _fake_trial)
    s = run_parking_sweep(tmp_path, trials=2, workers=1, progress=False,
                          lengths=(2.125, 1.6, 1.5, 1.4, 1.3))
    assert s["min_slot_length_95_m"] == 1.5
    assert [r["length_m"] for r in s["lengths"]] == [2.125, 1.6, 1.5, 1.4, 1.3]
    assert [r["correct_rate"] for r in s["lengths"]] == [1.0, 1.0, 1.0, 0.0, 0.0]
    assert s["lengths"][0]["mean_gear_changes"] == 3.0
    assert len(read_jsonl(tmp_path / "results.jsonl")) == 10


def test_tiny_real_run_keys_records_and_resume(tmp_path, monkeypatch: pytest.MonkeyPatch
                                               ) -> None:
    s = run_parking_experiments(tmp_path, trials=1, method="scripted", map_source="exact",
                                pose_source="ground_truth", noise="none", workers=1,
                                progress=False, experiments=["empty_right"])
    assert set(s) >= {"methods", "experiments", "thesis", "pose_source", "trials"}
    assert s["pose_source"] == "ground_truth" and s["trials"] == 1
    block = s["methods"]["scripted"]
    for key in _KEYS:
        assert key in block
    assert block["trials"] == 1 and block["errors"] == 0
    assert sum(block["counts"].values()) == 1
    row = s["experiments"]["empty_right"]
    assert row["scripted"]["trials"] == 1 and row["thesis"]["trials"] == 10
    recs = read_jsonl(tmp_path / "results.jsonl")
    assert len(recs) == 1
    assert recs[0]["trial_id"] == "empty_right:scripted:ground_truth:none:0"
    assert block["counts"][recs[0]["outcome"]] == 1

    def boom(spec: dict[str, Any]) -> dict[str, Any]:
        raise AssertionError("a finished trial ran again")

    monkeypatch.setattr(pk, "parking_trial", boom)
    again = run_parking_experiments(tmp_path, trials=1, method="scripted", map_source="exact",
                                    pose_source="ground_truth", noise="none", workers=1,
                                    progress=False, experiments=["empty_right"])
    assert again["methods"] == s["methods"]
    assert len(read_jsonl(tmp_path / "results.jsonl")) == 1


def test_seeds_of_experiments_and_sweep(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def fake(spec: dict[str, Any]) -> dict[str, Any]:
        return _rec("correct" if spec["seed"] != 41 else "contact", seed=spec["seed"])

    monkeypatch.setattr(pk, "parking_trial", fake)
    specs = trial_specs(EXPERIMENTS, ("planned",), [40, 41], "amcl", "default")
    assert {s["seed"] for s in specs} == {40, 41} and len(specs) == 20
    s = run_parking_experiments(tmp_path / "e", seeds="40:42", method="planned", workers=1,
                                map_source="exact",
                                progress=False, experiments=["empty_left"])
    assert s["seeds"] == [40, 41] and s["inputs"]["seeds"] == [40, 41] and s["trials"] == 2
    assert s["methods"]["planned"]["correct_rate"] == 0.5
    assert s["methods"]["planned"]["contact_count"] == 1
    recs = read_jsonl(tmp_path / "e" / "results.jsonl")
    assert [r["trial_id"] for r in recs] == ["empty_left:planned:amcl:default:40",
                                             "empty_left:planned:amcl:default:41"]
    sw = run_parking_sweep(tmp_path / "s", seeds="7:9", workers=1, progress=False,
                           lengths=(2.125, 1.5))
    assert sw["seeds"] == [7, 8] and sw["trials"] == 2
    assert [r["trials"] for r in sw["lengths"]] == [2, 2]
    assert sorted(r["seed"] for r in read_jsonl(tmp_path / "s" / "results.jsonl")) == [7, 7, 8, 8]
    with pytest.raises(ConfigError, match="--trials and --seeds"):
        run_parking_sweep(tmp_path / "s", trials=1, seeds="7:9")
