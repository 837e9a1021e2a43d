"""Experiments over families: specs from the generated scenes, noise lists, and one seeded
trial on each built-in family (parking on the parallel ones, avoidance on the others)."""

from __future__ import annotations

from pathlib import Path

import pytest

from ackernav.errors import ConfigError
from ackernav.experiments.families import (
    _navigation_trial,
    family_avoidance_specs,
    family_parking_specs,
    noise_list,
    run_family_parking,
)
from ackernav.io import read_jsonl
from ackernav.world.generate import generate_scene


def test_noise_lists() -> None:
    assert noise_list("default") == ("default",)
    assert noise_list("default, harsh") == ("default", "harsh")
    for bad, match in (("loud", "unknown loud"), ("", "one or more"),
                       ("none,none", "repeats")):
        with pytest.raises(ConfigError, match=match):
            noise_list(bad)


def test_parking_specs_follow_the_scenes() -> None:
    specs = family_parking_specs("parallel_car_park", (0, 1, 2), ("planned",), "amcl",
                                 ("default", "harsh"))
    assert len(specs) == 6 and len({s["trial_id"] for s in specs}) == 6
    for s in specs:
        meta = generate_scene("parallel_car_park", s["seed"]).metadata
        assert s["scene"] == f"family:parallel_car_park:{s['seed']}"
        assert s["side"] == meta["factors"]["target_side"]
        assert s["factors"]["noise"] == s["noise"] and s["factors"]["method"] == "planned"
        assert s["factors"]["kerb"] == meta["factors"]["kerb"]
    with pytest.raises(ConfigError, match="parking needs a car park family"):
        family_parking_specs("office", (0,), ("planned",), "amcl", ("default",))


def test_avoidance_specs_drive_each_scenes_route() -> None:
    specs = family_avoidance_specs("outdoor", (4,), ("rpp", "rpp_thesis"), "amcl",
                                   ("default",))
    assert [s["config"] for s in specs] == ["rpp", "rpp_thesis"]
    assert all(s["route"] == "main" and s["scene"] == "family:outdoor:4" for s in specs)
    assert specs[0]["trial_id"] == "outdoor:4:plain:rpp:amcl:default:exact"


@pytest.mark.parametrize("family, map_source", [("parallel_car_park", "slam"),
                                                ("street", "exact")])
def test_one_parking_trial_per_parallel_family(family: str, map_source: str,
                                               tmp_path: Path) -> None:
    kw = {"seeds": [4], "pose_source": "ground_truth", "noise": "none", "workers": 1,
          "progress": False, "max_time_s": 40.0, "map_source": map_source}
    s = run_family_parking(tmp_path, family, **kw)  # type: ignore[arg-type]
    block = s["methods"]["planned"]
    assert block["trials"] == 1 and block["errors"] == 0 and block["contact_count"] == 0
    assert s["seeds"] == [4] and s["family"] == family
    table = s["breakdown"]["planned"]
    assert table["kerb"] and set(table["noise"]) == {"none"}
    assert table["noise"]["none"]["trials"] == 1
    worst = s["worst_trials"][0]
    assert worst["seed"] == 4
    assert worst["rerun"].startswith(f"ackernav park family:{family}:4 --side ")
    rec = read_jsonl(tmp_path / "results.jsonl")
    assert len(rec) == 1 and rec[0]["scenario"] == f"{family}_4"
    assert rec[0]["map_source"] == map_source and rec[0]["map_agreement"] > 0.9


@pytest.mark.parametrize("family", ["corridor", "office", "outdoor", "bay_car_park"])
def test_one_navigation_trial_per_other_family(family: str) -> None:
    # Bay car parks get a drive down their aisle until a bay-parking method exists.
    spec = family_avoidance_specs(family, (1,), ("rpp",), "ground_truth", ("none",), 15.0)[0]
    r = _navigation_trial(spec)
    assert "error" not in r and r["collision_count"] == 0
    assert r["path_length_m"] > 1.0 and r["scenario"] == f"{family}_1"
