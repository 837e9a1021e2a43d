"""A tiny ``experiments avoidance`` run (public_parking aisle, no noise, ground truth):
summary keys, one record per trial, resume; spec naming and bad input."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from ackernav.errors import ConfigError
from ackernav.experiments.avoidance import (
    controller_set,
    navigation_trial,
    run_avoidance,
    trial_specs,
)
from ackernav.experiments.thesis import AVOIDANCE_ROUTES
from ackernav.io import read_jsonl


def test_controller_sets_always_include_the_thesis_baseline() -> None:
    assert controller_set("both") == ("rpp", "mppi", "rpp_thesis")
    assert controller_set("mppi") == ("mppi", "rpp_thesis")
    with pytest.raises(ConfigError, match="unknown 'dwb'"):
        controller_set("dwb")


def test_specs_cover_routes_controllers_and_seeds() -> None:
    specs = trial_specs(AVOIDANCE_ROUTES, controller_set("both"), 3, "amcl", "default")
    assert len(specs) == 4 * 3 * 3
    assert len({s["trial_id"] for s in specs}) == len(specs)
    thesis = [s for s in specs if s["config"] == "rpp_thesis"]
    assert all(s["stack"]["preset"] == "thesis" and s["stack"]["inflation_radius_m"] == 0.5
               for s in thesis)
    assert {s["seed"] for s in specs} == {0, 1, 2}
    assert {s["scene"] for s in specs if s["route"] == "route3"} == {"tourism_car_park"}
    with pytest.raises(ConfigError, match="pose-source"):
        trial_specs(AVOIDANCE_ROUTES, ("rpp",), 1, "gps", "default")
    with pytest.raises(ConfigError, match="trials"):
        trial_specs(AVOIDANCE_ROUTES, ("rpp",), 0, "amcl", "default")


def test_a_short_goal_trial_reaches_cleanly() -> None:
    # A spec as trial_specs writes it (its stack mapping, the start not perturbed), with a
    # goal instead of the route.
    spec = trial_specs({"aisle": "public_parking"}, ("rpp",), 1, "ground_truth", "none",
                       perturb_start=False)[0]
    spec.pop("route")
    spec["goal"] = [8.0, 4.3, 0.0]
    r = navigation_trial(spec)
    assert r["outcome"] == "reached_clean" and r["reached"]
    assert r["collision_count"] == 0 and r["config"] == "rpp"
    assert r["true_final_error_m"] <= 0.25
    assert r["actual_start"] == r["start"]
    assert "events" not in r and isinstance(r["event_counts"], dict)


def test_tiny_run_has_the_keys_and_resumes(tmp_path) -> None:
    kw = {"trials": 1, "controller": "rpp", "pose_source": "ground_truth", "noise": "none",
          "workers": 1, "progress": False, "max_time_s": 6.0,
          "route_scenes": {"aisle": "public_parking"}, "variants": ("plain",),
          "map_source": "exact"}
    summary = run_avoidance(tmp_path, **kw)
    assert set(summary["controllers"]) == {"rpp", "rpp_thesis"}
    assert set(summary["routes"]["aisle"]) == {"rpp", "rpp_thesis"}
    assert set(summary["thesis"]["routes"]) == set(AVOIDANCE_ROUTES)
    assert summary["pose_source"] == "ground_truth" and summary["trials"] == 1
    for block in summary["controllers"].values():
        assert block["trials"] == 1 and block["errors"] == 0
        assert block["reached_clean"] + block["reached_after_recovery"] + block["failed"] == 1
        assert block["collision_count"] == 0
        assert {"reached_rate", "recovery_rate", "cross_track_rms_m", "steer_reversals_per_10m",
                "mean_time_to_goal_s", "mean_path_length_m", "min_clearance_m"} <= set(block)
        assert block["mean_path_length_m"] > 1.0  # it drove for 6 s
    lines = read_jsonl(tmp_path / "results.jsonl")
    assert len(lines) == 2 and all("error" not in r for r in lines)
    again = run_avoidance(tmp_path, **kw)
    assert len(read_jsonl(tmp_path / "results.jsonl")) == 2
    assert again["controllers"] == summary["controllers"]
    with pytest.raises(ConfigError, match="route9"):
        run_avoidance(tmp_path, routes=["route9"], **kw)


def test_lab_command_json_has_the_top_level_figures(tmp_path, capsys) -> None:
    import json

    from ackernav.cli import main

    rc = main(["experiments", "lab", "--map-source", "exact", "--trials", "1",
               "--pose-source", "ground_truth",
               "--noise", "none", "--max-time-s", "4", "--workers", "1",
               "-o", str(tmp_path), "--json"])
    assert rc == 0
    s = json.loads(capsys.readouterr().out.strip())
    assert s["scenario"] == "lab_236" and s["route"] == "lab_route" and s["trials"] == 1
    assert {"reached_rate", "collision_count", "reached_clean", "reached_after_recovery",
            "failed"} <= set(s)
    assert s["collision_count"] == 0 and s["reached_rate"] == 0.0  # 4 s is too short
    assert s["controllers"]["rpp"]["mean_path_length_m"] > 0.5
    assert len(read_jsonl(tmp_path / "results.jsonl")) == 1


def _fake_navigation(spec: dict[str, Any]) -> dict[str, Any]:
    """A stand-in trial: reached unless the seed is odd; its path length is the seed."""
    return {"outcome": "reached_clean" if spec["seed"] % 2 == 0 else "failed",
            "reached": spec["seed"] % 2 == 0, "collision_count": 0,
            "path_length_m": float(spec["seed"]), "seed": spec["seed"],
            "config": spec["config"]}


def test_seeds_name_the_trials_and_a_rerun_reuses_them(tmp_path: Path,
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    import ackernav.experiments.avoidance as av

    specs = trial_specs({"aisle": "public_parking"}, ("rpp",), [100, 101], "amcl", "default")
    assert [s["seed"] for s in specs] == [100, 101]
    # The id names every setting that changes the result (variant, map, walkers, time cap).
    assert [s["trial_id"] for s in specs] == [
        "aisle:plain:rpp:amcl:default:exact0:walk:None:100",
        "aisle:plain:rpp:amcl:default:exact0:walk:None:101"]
    other = trial_specs({"aisle": "public_parking"}, ("rpp",), [100], "amcl", "default",
                        variants=("mixed",), map_source="slam", max_time_s=30.0)
    assert other[0]["trial_id"] == "aisle:mixed:rpp:amcl:default:slam0:walk:30.0:100"
    calls: list[int] = []

    def counted(spec: dict[str, Any]) -> dict[str, Any]:
        calls.append(spec["seed"])
        return _fake_navigation(spec)

    monkeypatch.setattr(av, "navigation_trial", counted)
    kw: dict[str, Any] = {"controller": "rpp", "workers": 1, "progress": False,
                          "route_scenes": {"aisle": "public_parking"}, "variants": ("plain",),
                          "map_source": "exact"}
    s = run_avoidance(tmp_path, seeds="100:102", **kw)
    assert s["seeds"] == [100, 101] and s["inputs"]["seeds"] == [100, 101]
    assert s["trials"] == 2 and sorted(calls) == [100, 100, 101, 101]  # rpp and rpp_thesis
    assert s["controllers"]["rpp"]["reached_rate"] == 0.5
    assert s["controllers"]["rpp"]["mean_path_length_m"] == 100.5
    calls.clear()
    s = run_avoidance(tmp_path, seeds="101:103", **kw)
    assert sorted(calls) == [102, 102]  # seed 101 is reused from results.jsonl
    assert s["seeds"] == [101, 102] and s["controllers"]["rpp"]["mean_path_length_m"] == 101.5
    lines = read_jsonl(tmp_path / "results.jsonl")
    assert sorted(r["seed"] for r in lines) == [100, 100, 101, 101, 102, 102]
    calls.clear()
    s = run_avoidance(tmp_path, trials=1, **kw)
    assert s["seeds"] == [0] and calls == [0, 0]
    with pytest.raises(ConfigError, match="--trials and --seeds"):
        run_avoidance(tmp_path, trials=2, seeds="0:2", **kw)


def test_lab_runs_the_given_seeds(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from ackernav.experiments import lab

    monkeypatch.setattr(lab, "navigation_trial", _fake_navigation)
    s = lab.run_lab(tmp_path, seeds="6:9", workers=1, progress=False, map_source="exact")
    assert s["seeds"] == [6, 7, 8] and s["inputs"]["seeds"] == [6, 7, 8]
    assert s["trials"] == 3 and s["reached_rate"] == pytest.approx(2 / 3)
    lines = read_jsonl(tmp_path / "results.jsonl")
    assert [r["trial_id"] for r in lines] == [f"lab:rpp:amcl:default:exact0:None:{k}"
                                              for k in (6, 7, 8)]
    assert [r["seed"] for r in lines] == [6, 7, 8]
    assert lab.run_lab(tmp_path, workers=1, progress=False,
                       map_source="exact")["seeds"] == list(range(10))
