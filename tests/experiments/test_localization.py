"""``experiments localization``: the closed loop (the stack's own AMCL, raw and refined pose
apart), the open-loop motion models and global localisation; seeds, resume, labels."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import ackernav.experiments.localization as loc
import ackernav.experiments.localization_loop as loop
from ackernav.errors import ConfigError
from ackernav.experiments.localization import (
    error_metrics,
    experiment_specs,
    global_metrics,
    run_experiment,
)
from ackernav.io import read_jsonl

_AISLE = {"aisle": "public_parking"}


def test_tiny_open_loop_run_has_the_keys_and_one_line_per_trial(tmp_path: Path) -> None:
    kw: dict[str, Any] = {"trials": 1, "max_distance_m": 2.0, "global_distance_m": 1.0,
                          "workers": 1, "progress": False, "parts": ("motion_models", "global")}
    summary = run_experiment(tmp_path, **kw)
    assert set(summary["motion_models"]) == {"ackermann", "omni", "differential"}
    for m in summary["motion_models"].values():
        assert {"mean_pos_err_m", "mean_yaw_err_deg", "diverged_count"} <= set(m)
        assert m["trials"] == 4
    assert "converged_rate" in summary["global"] and "closed_loop" not in summary
    assert summary["pose_source"] == "amcl" and summary["trials"] == 6
    assert summary["seeds"] == [0] and summary["open_loop_contacts"] == 0
    assert summary["motion_models"]["ackermann"]["mean_pos_err_m"] < 0.3
    i = summary["inputs"]["motion_models"]
    assert (i["closed_loop"], i["drive_on"], i["max_beams"], i["sigma_hit"]) == (
        False, "truth", 180, 0.05)
    assert i["robot_model_type"] == {"ackermann": "ackermann", "omni": "omnidirectional",
                                     "differential": "differential"}
    assert summary["inputs"]["global"]["global_localization_max_particles"] == 100000
    lines = read_jsonl(tmp_path / "results.jsonl")
    assert len(lines) == 6 and all("error" not in r and r["seed"] == 0 for r in lines)
    again = run_experiment(tmp_path, **kw)
    assert len(read_jsonl(tmp_path / "results.jsonl")) == 6
    assert again["motion_models"] == summary["motion_models"]


def test_a_short_closed_loop_stack_and_tuned(tmp_path: Path) -> None:
    s = run_experiment(tmp_path, seeds=[3], workers=1, progress=False, parts=["closed_loop"],
                       compare_tuned=True, closed_loop_routes=_AISLE,
                       closed_loop_max_time_s=6.0)
    assert set(s) >= {"closed_loop", "closed_loop_tuned", "inputs", "seeds"}
    assert "motion_models" not in s and s["seeds"] == [3] and s["trials"] == 2
    for key in ("closed_loop", "closed_loop_tuned"):
        b = s[key]
        assert b["trials"] == 1 and b["errors"] == 0 and b["collision_count"] == 0
        assert 0.0 < b["amcl_error_rms_m"] <= b["amcl_error_max_m"] < 0.3
        assert 0.0 < b["refined_error_rms_m"] <= b["refined_error_max_m"] < 0.3
        assert b["amcl_diverged_count"] == 0 and b["refined_diverged_count"] == 0
        assert b["mean_distance_m"] > 1.0  # it drove for 6 s
        assert b["per_route"]["aisle"]["amcl_error_rms_m"] == b["amcl_error_rms_m"]
    stack, tuned = s["inputs"]["closed_loop"], s["inputs"]["closed_loop_tuned"]
    assert (stack["closed_loop"], stack["max_beams"], stack["sigma_hit"],
            stack["max_particles"], stack["robot_model_type"]) == (True, 60, 0.2, 2000,
                                                                  "ackermann")
    assert (tuned["max_beams"], tuned["sigma_hit"], tuned["z_hit"]) == (180, 0.05, 0.9)
    assert stack["pose_refinement"] == {"scan_refiner": True, "pose_smoother": True}
    recs = read_jsonl(tmp_path / "results.jsonl")
    assert [(r["kind"], r["config"], r["seed"]) for r in recs] == [
        ("closed_loop", "stack", 3), ("closed_loop", "tuned", 3)]
    # The two configurations drive differently: their raw errors are not the same numbers.
    assert s["closed_loop"]["amcl_error_rms_m"] != s["closed_loop_tuned"]["amcl_error_rms_m"]


def _fake_nav(spec: dict[str, Any]) -> dict[str, Any]:
    """A stand-in navigation record: errors grow with the seed; seed 5 loses the robot."""
    k = spec["seed"]
    return {"route": spec["route"], "seed": k, "reached": k != 5,
            "outcome": "failed" if k == 5 else "reached_clean", "collision_count": 0,
            "localization_rms_m": 0.1 * k, "localization_max_m": 0.2 * k,
            "navigation_pose_rms_m": 0.01 * k, "navigation_pose_max_m": 0.02 * k,
            "cross_track_rms_true_m": 0.05, "path_length_m": 30.0}


def test_closed_loop_figures_seeds_and_resume(tmp_path: Path, monkeypatch: pytest.MonkeyPatch
                                              ) -> None:
    calls: list[tuple[str, int]] = []

    def counted(spec: dict[str, Any]) -> dict[str, Any]:
        calls.append((spec["route"], spec["seed"]))
        return _fake_nav(spec)

    monkeypatch.setattr(loop, "navigation_trial", counted)
    kw: dict[str, Any] = {"workers": 1, "progress": False, "parts": ["closed_loop"]}
    s = run_experiment(tmp_path, seeds="2:4", **kw)
    b = s["closed_loop"]
    assert s["seeds"] == [2, 3] and len(calls) == 8 and b["trials"] == 8
    assert set(b["per_route"]) == {"route1", "route2", "route3", "route4"}
    assert b["amcl_error_rms_m"] == pytest.approx(0.25)
    assert b["amcl_error_max_m"] == pytest.approx(0.6)
    assert b["refined_error_rms_m"] == pytest.approx(0.025)
    assert b["amcl_diverged_count"] == 4  # seed 3 on each route: 0.6 m > 0.5 m
    assert b["refined_diverged_count"] == 0 and b["reached_rate"] == 1.0
    assert b["per_route"]["route3"]["amcl_diverged_count"] == 1
    calls.clear()
    s = run_experiment(tmp_path, seeds="3:6", **kw)
    assert sorted({k for _, k in calls}) == [4, 5]  # seed 3 reused
    b = s["closed_loop"]
    assert b["trials"] == 12 and b["reached_rate"] == pytest.approx(2 / 3)
    assert b["failed_count"] == 4 and b["amcl_diverged_count"] == 12
    recs = read_jsonl(tmp_path / "results.jsonl")
    assert all(r["trial_id"].startswith(f"closed_loop:stack:{r['route']}:{r['seed']}:")
               for r in recs)
    assert sorted({r["seed"] for r in recs}) == [2, 3, 4, 5]


def test_specs_cover_routes_and_global_scenes() -> None:
    specs = experiment_specs([4, 5], 40.0, 20.0)
    kinds = [(s["kind"], s.get("route"), s["scene"]) for s in specs]
    assert sum(k == "tracking" for k, _, _ in kinds) == 8
    assert {sc for k, _, sc in kinds if k == "global"} == {"campus_buildings", "justice_park"}
    assert len({s["trial_id"] for s in specs}) == len(specs)
    assert {s["seed"] for s in specs} == {4, 5}
    campus = [s["route"] for s in specs if s["kind"] == "global"
              and s["scene"] == "campus_buildings"]
    assert campus == ["route1", "route2"]  # alternating by seed
    loop_specs = loop.closed_loop_specs("tuned", loc.ROUTE_SCENES, (0, 1), "default", 0.5)
    assert len(loop_specs) == 8 and loop_specs[0]["stack"]["pose_source"] == "amcl"
    assert dict(map(tuple, loop_specs[0]["stack"]["amcl_overrides"]))["max_beams"] == 180
    assert not loop.closed_loop_specs("stack", _AISLE, (0,), "default", 0.5)[0]["stack"][
        "amcl_overrides"]
    with pytest.raises(ConfigError, match="unknown 'fancy'"):
        loop.closed_loop_specs("fancy", _AISLE, (0,), "default", 0.5)
    with pytest.raises(ConfigError, match="--parts"):
        run_experiment("unused", parts=["closed_loop", "tracking"])


def test_metrics_convergence_and_divergence() -> None:
    d = np.linspace(0.0, 10.0, 11)
    pos = np.array([0.3, 0.2, 0.1, 0.05, 0.05, 0.04, 0.03, 0.6, 0.05, 0.05, 0.05])
    yaw = np.zeros(11)
    m = error_metrics(d, pos, yaw)
    assert m["convergence_distance_m"] == 2.0 and m["diverged"]
    assert abs(m["mean_pos_err_m"] - pos[2:].mean()) < 1e-12
    g = global_metrics(d, pos, yaw)
    assert g["convergence_distance_m"] == 8.0 and g["converged"]
    assert not global_metrics(d, np.full(11, 3.0), yaw)["converged"]
