"""Breakdown by factor: bands, text and list factors, success rates; the worst trials."""

from __future__ import annotations

from typing import Any

from ackernav.experiments.breakdown import band_of, breakdown, format_breakdown, worst_trials


def _rec(seed: int, ok: bool, **factors: Any) -> dict[str, Any]:
    return {"seed": seed, "trial_id": f"t{seed}", "ok": ok,
            "outcome": "correct" if ok else "contact", "min_clearance_m": 0.1 * seed,
            "factors": factors}


def test_band_of() -> None:
    edges = (1.45, 1.7, 2.0, 2.3, 2.6)
    assert band_of(1.45, edges) == "1.45-1.7"
    assert band_of(1.99, edges) == "1.7-2"
    assert band_of(2.6, edges) == "2.3-2.6"       # the last band keeps its top
    assert band_of(1.2, edges) == "<1.45" and band_of(2.7, edges) == ">2.6"


def test_breakdown_groups_bands_texts_and_lists() -> None:
    recs = [_rec(0, True, slot_length_m=1.5, kerb="wall", slot_neighbours=["car", "van"]),
            _rec(1, False, slot_length_m=1.6, kerb="none", slot_neighbours=["car", "car"]),
            _rec(2, True, slot_length_m=2.5, kerb="wall", slot_neighbours=[]),
            _rec(3, False, slot_length_m=None, kerb="none", slot_neighbours=["bin"])]
    t = breakdown(recs, lambda r: r["ok"], lambda r: r["outcome"])
    assert set(t) == {"slot_length_m", "kerb", "slot_neighbours"}
    assert t["slot_length_m"]["1.45-1.7"]["trials"] == 2
    assert t["slot_length_m"]["1.45-1.7"]["success_rate"] == 0.5
    assert t["slot_length_m"]["none"]["trials"] == 1
    assert t["kerb"]["none"] == {"trials": 2, "successes": 0, "success_rate": 0.0,
                                 "outcomes": {"contact": 2}}
    # A list factor counts a trial once in each of its distinct members' groups.
    assert t["slot_neighbours"]["car"]["trials"] == 2
    assert t["slot_neighbours"]["van"]["successes"] == 1
    assert t["slot_neighbours"]["none"]["trials"] == 1


def test_unknown_number_factors_get_four_bands_and_small_counts_stay_whole() -> None:
    recs = [_rec(i, i % 2 == 0, width=float(i), count=i % 3) for i in range(9)]
    t = breakdown(recs, lambda r: r["ok"], lambda r: r["outcome"])
    assert len(t["width"]) == 4 and sum(b["trials"] for b in t["width"].values()) == 9
    assert not any(k.startswith(("<", ">")) for k in t["width"])   # the extremes included
    odd = [_rec(i, True, length=14.8416 + 1.1 * i) for i in range(5)]
    assert not any(k.startswith(("<", ">")) for k in breakdown(
        odd, lambda r: r["ok"], lambda r: r["outcome"])["length"])
    assert set(t["count"]) == {"0", "1", "2"}


def test_worst_trials_first_by_severity_then_clearance() -> None:
    recs = [_rec(i, i not in (2, 5), kerb="wall") for i in range(7)]
    worst = worst_trials(recs, lambda r: 0.0 if r["ok"] else 1.0,
                         lambda r: f"rerun {r['seed']}", count=3, keys=("outcome",))
    assert [w["seed"] for w in worst] == [2, 5, 0]
    assert worst[0]["rerun"] == "rerun 2" and worst[0]["outcome"] == "contact"
    assert worst[0]["factors"] == {"kerb": "wall"}
    table = breakdown(recs, lambda r: r["ok"], lambda r: r["outcome"])
    lines = format_breakdown({"rpp": table}, worst)
    assert lines[0].startswith("rpp: breakdown") and any("rerun 2" in x for x in lines)
