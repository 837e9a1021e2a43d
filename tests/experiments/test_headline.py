"""Seeded slices of the headline experiments in their headline configuration (AMCL, default
noise, outcomes judged on the truth), so a change that breaks them fails the suite."""

from __future__ import annotations

from collections import Counter

import pytest

from ackernav.experiments.avoidance import navigation_trial, trial_specs
from ackernav.experiments.localization_loop import closed_loop_specs, closed_loop_trial
from ackernav.experiments.parking import EXPERIMENTS, parking_trial
from ackernav.experiments.parking import trial_specs as parking_specs


def test_parking_slice_parks_correctly_with_amcl_and_default_noise() -> None:
    chosen = {n: EXPERIMENTS[n] for n in ("random1", "corridor_right")}
    specs = parking_specs(chosen, ["planned"], [0], "amcl", "default")
    records = [parking_trial(s) for s in specs]
    assert Counter(r["outcome"] for r in records) == {"correct": 2}
    for r in records:
        assert r["pose_source"] == "amcl" and r["map_source"] == "exact"
        assert r["missed_slots"] == 0 and r["false_slots"] == 0
        assert r["min_clearance_m"] > 0.0 and not r["contacts"]


def test_avoidance_slice_reaches_the_goal_on_the_truth() -> None:
    # Route 4: the walker crosses just as the robot arrives; ours yields, nobody is touched.
    [spec] = trial_specs({"route4": "justice_park"}, ["rpp"], [0], "amcl", "default")
    r = navigation_trial(spec)
    assert r["outcome"] in ("reached_clean", "reached_after_stop")
    assert r["collision_count"] == 0 and r["recovery_count"] == 0
    assert r["true_final_error_m"] <= 0.25 and r["true_final_yaw_error_deg"] <= 14.3
    assert r["min_agent_distance_m"] > 0.2


@pytest.mark.parametrize("route", ["route1"])
def test_localisation_slice_refined_pose_stays_on_the_truth(route: str) -> None:
    [spec] = closed_loop_specs("stack", {route: "campus_buildings"}, [0], "default", 0.5)
    r = closed_loop_trial(spec)
    assert r["outcome"] == "reached_clean" and r["collision_count"] == 0
    assert r["refined_diverged"] is False
    assert r["navigation_pose_rms_m"] < 0.05
    # Raw AMCL is reported apart from the pose the robot drives on.
    assert r["localization_rms_m"] is not None
    assert r["navigation_pose_rms_m"] < r["localization_rms_m"]
