"""``ackernav bench planner``: the navigator's planner configuration is the headline, the
planner's defaults beside it; excluded pairs are counted with the checker's reason."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from ackernav.bench import planner as bench
from ackernav.cli import main
from ackernav.io import read_jsonl
from ackernav.planning.hybrid_astar import HybridAStar
from ackernav.robot.profile import load_profile

_RES = 0.05


def _walled_pocket() -> np.ndarray:
    """A 12 m map with a closed 5 m x 5 m box of 0.3 m walls around (8.5, 6)."""
    n = int(round(12.0 / _RES))
    occ = np.zeros((n, n), np.bool_)

    def wall(x0: float, x1: float, y0: float, y1: float) -> None:
        occ[int(round(y0 / _RES)):int(round(y1 / _RES)),
            int(round(x0 / _RES)):int(round(x1 / _RES))] = True

    wall(6.0, 11.0, 3.5, 3.8)
    wall(6.0, 11.0, 8.2, 8.5)
    wall(6.0, 6.3, 3.5, 8.5)
    wall(10.7, 11.0, 3.5, 8.5)
    return occ


def test_configs_are_the_navigators_and_the_defaults() -> None:
    configs = bench.planner_configs(load_profile("hunter2"))
    assert list(configs) == ["navigator", "planner_defaults"]
    nav, fast = configs["navigator"], configs["planner_defaults"]
    assert (nav.heuristic_weight, nav.node_cell_factor) == (1.2, 1)
    assert (fast.heuristic_weight, fast.node_cell_factor) == (1.5, 2)


def test_a_pair_nobody_solves_is_excluded_with_the_checkers_reason() -> None:
    profile = load_profile("hunter2")
    configs = {k: dataclasses.replace(v, max_planning_time=2.0)
               for k, v in bench.planner_configs(profile).items()}
    planners = {k: HybridAStar(v, profile) for k, v in configs.items()}
    checker = HybridAStar(dataclasses.replace(configs["navigator"], max_planning_time=2.0,
                                              **bench._CHECKER), profile)
    cm = bench._costmap(_walled_pocket(), _RES, planners["navigator"].footprint)
    start = np.array([2.5, 6.0, 0.0])
    inside = bench.protocol_pair(planners, checker, cm, start, np.array([8.5, 6.0, 0.0]))
    assert inside["excluded"] and inside["excluded_reason"] == "NoValidPathCouldBeFound"
    assert not inside["navigator"]["ok"] and not inside["planner_defaults"]["ok"]
    assert inside["checker"]["error"] == "NoValidPathCouldBeFound"
    outside = bench.protocol_pair(planners, checker, cm, start, np.array([2.5, 10.0, 1.57]))
    assert not outside["excluded"] and "checker" not in outside
    for name in ("navigator", "planner_defaults"):
        assert outside[name]["ok"] and outside[name]["collision_free"]
        assert outside[name]["length_m"] > 4.0  # at least the straight-line distance
    block = bench._config_block([inside, outside], "navigator")
    assert block["success_rate"] == 1.0 and block["counted_pairs"] == 1


def test_quick_protocol_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["bench", "planner", "--quick", "--pairs", "1", "--map-m", "15", "--skip",
               "routes,parking,reeds_shepp", "--solvable-budget-s", "2", "--out",
               str(tmp_path), "--json"])
    assert rc == 0
    s = json.loads(capsys.readouterr().out.strip())
    p = s["nav2_protocol"]
    assert p["pairs"] == 3 and p["map_m"] == 15.0
    assert p["excluded_pairs"] == len(p["excluded"]) == sum(p["excluded_reasons"].values())
    for name in ("navigator", "planner_defaults"):
        b = p[name]
        assert {"success_rate", "median_ms", "p95_ms", "solved_pairs", "failures"} <= set(b)
        assert b["counted_pairs"] == 3 - p["excluded_pairs"]
        assert set(p["by_density"]) == {"10%", "15%", "20%"}
        assert sum(d[name]["counted_pairs"] for d in p["by_density"].values()) == \
            b["counted_pairs"]
    h = s["headline"]
    assert h["config"] == "navigator" and h["success_rate"] == p["navigator"]["success_rate"]
    assert h["planner_defaults_median_ms"] == p["planner_defaults"]["median_ms"]
    i = s["inputs"]
    assert i["headline_config"] == "navigator"
    assert i["config_differences"]["heuristic_weight"] == {"navigator": 1.2,
                                                           "planner_defaults": 1.5}
    assert i["config_differences"]["node_cell_factor"] == {"navigator": 1,
                                                           "planner_defaults": 2}
    assert i["pairs_per_map"] == 1 and i["map_m"] == 15.0 and s["calib_ms"] > 0
    recs = read_jsonl(tmp_path / "results.jsonl")
    assert len(recs) == 3 and all({"navigator", "planner_defaults"} <= set(r) for r in recs)


def test_bad_options_are_one_line_errors(tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["bench", "planner", "--skip", "routez", "--out", str(tmp_path / "x")])
    assert rc == 2
    assert capsys.readouterr().err.strip() == (
        "ackernav: error: --skip: unknown routez; a comma list of nav2_protocol, routes, "
        "parking, reeds_shepp")
    assert not (tmp_path / "x").exists()
    assert main(["bench", "planner", "--map-m", "5", "--out", str(tmp_path / "x")]) == 2
    assert "--map-m: must be >= 12" in capsys.readouterr().err
