"""Report statistics: Wilson intervals, class counts, worst trials first."""

from __future__ import annotations

import pytest

from ackernav.report.stats import class_counts, factor_table, rate, wilson, worst


def test_wilson_interval_matches_the_textbook_values() -> None:
    assert wilson(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    assert wilson(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    assert wilson(10, 10) == pytest.approx((0.7225, 1.0), abs=1e-4)
    assert wilson(0, 0) == (0.0, 1.0)


def test_rates_counts_factors_and_the_worst_trials() -> None:
    recs = [{"trial_id": 0, "outcome": "correct", "lateral_offset_m": 0.01, "method": "a"},
            {"trial_id": 1, "outcome": "contact", "method": "a"},
            {"trial_id": 2, "error": "RuntimeError: x", "method": "b"},
            {"trial_id": 3, "outcome": "correct", "lateral_offset_m": -0.04, "method": "b"},
            {"trial_id": 4, "outcome": "none_found_ok", "method": "b"}]
    r = rate("parking", recs)
    assert (r["successes"], r["trials"], r["rate"]) == (3, 5, 0.6)
    counts = class_counts("parking", recs)
    assert counts["correct"] == 2 and counts["error"] == 1 and counts["contact"] == 1
    assert [x["trial_id"] for x in worst("parking", recs, 5)] == [2, 1, 3, 0, 4]
    table = factor_table("parking", recs)
    assert table["method"]["a"]["rate"] == 0.5 and table["method"]["b"]["trials"] == 3
    nav = [{"trial_id": 0, "outcome": "reached_clean"}, {"trial_id": 1}]
    assert rate("avoidance", nav)["successes"] == 1
    assert class_counts("avoidance", nav)["failed"] == 1   # a trial that raised failed


def test_rerun_commands_name_the_trial_settings() -> None:
    from ackernav.report.traces import rerun_command

    park = {"trial_id": "empty_left:scripted:amcl:none:4", "spec": {
        "scene": "public_parking", "side": "left", "method": "scripted", "seed": 4,
        "pose_source": "amcl", "noise": "none", "profile": "hunter2_thesis",
        "max_time_s": 30.0}}
    assert rerun_command("parking", park) == (
        "ackernav park public_parking --side left --method scripted --pose-source amcl "
        "--noise none --profile hunter2_thesis --seed 4 --max-time-s 30.0 "
        "-o runs/rerun/empty_left_scripted_amcl_none_4")
    lab = {"trial_id": "lab:rpp_thesis:amcl:default:7", "spec": {
        "scene": "lab_236", "config": "rpp_thesis", "seed": 7,
        "stack": {"pose_source": "amcl", "noise": "default"}}}
    assert rerun_command("lab", lab) == (
        "ackernav experiments lab --seeds 7:8 --controller rpp --pose-source amcl --noise "
        "default --baseline -o runs/rerun/lab_rpp_thesis_amcl_default_7")
    assert rerun_command("parking", {"trial_id": "x"}) is None     # no settings kept


def test_settings_that_vary_are_factors_too() -> None:
    recs = [{"trial_id": i, "outcome": "correct" if i % 2 else "contact",
             "spec": {"noise": ("none", "harsh")[i % 2], "pose_source": "amcl"}}
            for i in range(4)]
    table = factor_table("parking", recs)
    assert table["noise"]["none"]["rate"] == 0.0 and table["noise"]["harsh"]["rate"] == 1.0
    assert "pose_source" not in table          # one value: no breakdown
