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
