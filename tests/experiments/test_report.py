"""Aggregation of trial records and the thesis's tables as data."""

from __future__ import annotations

import pytest

from ackernav.experiments.report import aggregate, format_avoidance, outcome_of
from ackernav.experiments.thesis import (
    AVOIDANCE_ROUTES,
    PARKING_REAL,
    avoidance_row,
    avoidance_thesis,
    parking_counts,
)


def _rec(outcome: str, **kw: object) -> dict[str, object]:
    base = {"outcome": outcome, "reached": outcome != "failed", "collision_count": 0,
            "recovery_count": 1 if outcome == "reached_after_recovery" else 0,
            "cross_track_rms_m": 0.02, "steer_reversals_per_10m": 1.0,
            "time_to_goal_s": 10.0 if outcome != "failed" else None, "path_length_m": 5.0,
            "min_clearance_m": 0.5, "longest_monitor_stop_s": 0.0, "failure_reason": ""}
    base.update(kw)
    return base


def test_aggregate_counts_classes_and_means() -> None:
    recs = [_rec("reached_clean", cross_track_rms_m=0.01, min_clearance_m=0.3),
            _rec("reached_after_recovery", time_to_goal_s=20.0, longest_monitor_stop_s=2.0),
            _rec("failed", collision_count=1, failure_reason="contact with tree3",
                 cross_track_rms_m=None),
            {"error": "ValueError: boom", "trial_id": "x"}]
    b = aggregate(recs)
    assert b["trials"] == 4 and b["errors"] == 1
    assert (b["reached_clean"], b["reached_after_recovery"], b["failed"]) == (1, 1, 2)
    assert b["reached_rate"] == pytest.approx(0.5)
    assert b["recovery_rate"] == pytest.approx(0.25)
    assert b["collision_count"] == 1
    assert b["cross_track_rms_m"] == pytest.approx(0.015)
    assert b["mean_time_to_goal_s"] == pytest.approx(15.0)
    assert b["min_clearance_m"] == pytest.approx(0.3)
    assert b["longest_monitor_stop_s"] == pytest.approx(2.0)
    assert b["failure_reasons"] == {"contact with tree3": 1, "ValueError: boom": 1}
    assert outcome_of({"error": "x"}) == "failed"
    empty = aggregate([])
    assert empty["trials"] == 0 and empty["reached_rate"] is None


def test_a_trial_reached_after_a_stop_is_not_counted_failed() -> None:
    # reached_after_stop (a true stop > 1 s on the way; the evaluator's new class) is a
    # reached trial: it must not land in the thesis table's failed column.
    b = aggregate([_rec("reached_after_stop"), _rec("reached_clean")])
    assert b["reached_rate"] == pytest.approx(1.0)
    assert b["failed"] == 0
    assert outcome_of({"outcome": "reached_after_stop"}) != "failed"


def test_thesis_rows_match_reference_section_5() -> None:
    rows = {r: avoidance_row(r) for r in AVOIDANCE_ROUTES}
    assert [(rows[r]["reached_clean"], rows[r]["reached_after_recovery"], rows[r]["failed"])
            for r in AVOIDANCE_ROUTES] == [(5, 3, 2), (5, 5, 0), (7, 0, 3), (9, 0, 1)]
    t = avoidance_thesis()
    assert t["tables_total"]["trials"] == 40
    assert t["tables_total"]["reached_clean"] + t["tables_total"]["reached_after_recovery"] == 34
    assert t["text_total"]["reached"] == 35


def test_parking_tables_match_the_thesis_totals() -> None:
    v = parking_counts()
    assert v["trials"] == 60
    assert (v["not_detected"], v["contact"], v["slightly_deviated"], v["partly_outside"],
            v["correct"]) == (1, 17, 13, 14, 15)
    assert v["completed_rate"] == pytest.approx(0.70)
    assert v["correct_rate"] == pytest.approx(0.25)
    r = parking_counts(PARKING_REAL)
    assert r["trials"] == 39
    assert (r["not_detected"], r["contact"], r["slightly_deviated"], r["very_close"],
            r["partly_outside"], r["correct"]) == (4, 5, 13, 2, 3, 12)
    assert r["completed_rate"] == pytest.approx(30 / 39)
    assert parking_counts(names=("random2",))["completed"] == 9


def test_format_avoidance_prints_ours_beside_the_thesis() -> None:
    block = aggregate([_rec("reached_clean")])
    summary = {"pose_source": "amcl", "noise": "default", "trials": 1,
               "inputs": {"scenes": {"route1": "campus_buildings"}},
               "routes": {"route1": {"rpp": block, "thesis": avoidance_row("route1")}},
               "controllers": {"rpp": block}, "thesis": avoidance_thesis()}
    text = format_avoidance(summary)
    assert "route1 (campus_buildings)" in text
    lines = [ln for ln in text.splitlines() if ln.strip().startswith("thesis")]
    assert lines[0].split()[1:4] == ["5", "3", "2"]


def test_the_avoidance_report_names_each_route_and_variant() -> None:
    from ackernav.experiments.avoidance import summarise
    from ackernav.experiments.report import format_avoidance
    from ackernav.experiments.thesis import avoidance_thesis

    records = [{"config": c, "route": "route1", "variant": v, "outcome": "reached_clean",
                "reached": True, "collision_count": 0}
               for c in ("rpp", "rpp_thesis") for v in ("mixed", "blocked")]
    by_ctrl, by_route = summarise(records, {"route1": "campus_buildings"},
                                  ("rpp", "rpp_thesis"), ("mixed", "blocked"))
    assert set(by_route) == {"route1/mixed", "route1/blocked"}
    text = format_avoidance({"pose_source": "amcl", "noise": "default", "trials": 1,
                             "seeds": [0], "routes": by_route, "controllers": by_ctrl,
                             "thesis": avoidance_thesis(),
                             "inputs": {"scenes": {"route1": "campus_buildings"}}})
    assert "route1/mixed (campus_buildings)" in text and "route1/blocked" in text
    assert text.count("thesis") >= 3
