"""The thesis's parking experiments: six virtual ones in ``public_parking`` and four in the
ETSI corridor, per method (``planned``, ours; ``scripted``, the thesis's), beside its tables;
and the slot-length sweep that measures how short a slot the planned manoeuvre parks in.

A trial is ``parking_trial(spec)``, a pure function of (scene, side, method, pose source,
noise, seed); seeds are 0..N-1 (``trials``) or given (``seeds``, ``--seeds A:B``), and the
simulator draws the start perturbation and the per-trial noise from the seed
(docs/conventions.md), which is part of each ``trial_id``. Records go to ``results.jsonl`` as each
trial finishes; a rerun in the same folder resumes. Random occupancy #1 parks on the left
and #2 on the right, as in the thesis's tables 9 and 10 (``thesis.PARKING_VIRTUAL``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from ackernav.errors import ConfigError
from ackernav.evaluation.outcome import OUTCOME_CLASSES
from ackernav.experiments.batch import check_workers, run_batch
from ackernav.experiments.seeds import resolve_seeds, seed_tuple
from ackernav.experiments.thesis import PARKING_REAL, PARKING_VIRTUAL, parking_counts
from ackernav.world.model import World

__all__ = [
    "DEFAULT_TRIALS",
    "EXPERIMENTS",
    "METHOD_PROFILES",
    "SWEEP_LENGTHS_M",
    "method_block",
    "method_set",
    "min_length_reaching",
    "parking_request",
    "parking_trial",
    "run_parking_experiments",
    "run_parking_sweep",
    "sweep_world",
    "thesis_block",
    "trial_specs",
]

#: Default trials per experiment and method (a full ``--method both`` run: about 10-15
#: minutes on 2 cores).
DEFAULT_TRIALS = 3

#: experiment -> scene, side and the thesis's table (virtual: tables 5-10, corridor: 12-15).
EXPERIMENTS: dict[str, dict[str, str]] = {
    **{name: {"scene": e["scene"], "side": e["side"], "group": "virtual", "thesis": name}
       for name, e in PARKING_VIRTUAL.items()},
    **{f"corridor_{name}": {"scene": e["scene"], "side": e["side"], "group": "corridor",
                            "thesis": name}
       for name, e in PARKING_REAL.items()},
}

#: Sweep slot lengths: the lot's 2.125 m, then 2.10 m down to 1.30 m every 0.05 m.
SWEEP_LENGTHS_M: tuple[float, ...] = (2.125, *(round(2.10 - 0.05 * k, 3) for k in range(17)))

_METHODS = ("planned", "scripted")
_POSE_SOURCES = ("ground_truth", "odometry", "amcl")
_NOISES = ("default", "none", "harsh")


def method_set(choice: str) -> tuple[str, ...]:
    """``planned`` | ``scripted`` | ``both``."""
    chosen = {"planned": ("planned",), "scripted": ("scripted",),
              "both": ("planned", "scripted")}.get(choice)
    if chosen is None:
        raise ConfigError(f"--method: unknown {choice!r}; one of planned, scripted, both")
    return chosen


def _check(pose_source: str, noise: str) -> None:
    if pose_source not in _POSE_SOURCES:
        raise ConfigError(f"--pose-source: unknown {pose_source!r}; one of "
                          f"{', '.join(_POSE_SOURCES)}")
    if noise not in _NOISES:
        raise ConfigError(f"--noise: unknown {noise!r}; one of {', '.join(_NOISES)}")


#: The robot each method runs on: ours on the Hunter 2.0, the thesis's script on the robot
#: the thesis modelled in CoppeliaSim (its wheelbase and steering limit).
METHOD_PROFILES: dict[str, str] = {"planned": "hunter2", "scripted": "hunter2_thesis"}


def trial_specs(experiments: Mapping[str, Mapping[str, str]], methods: Sequence[str],
                seeds: int | Sequence[int], pose_source: str, noise: str,
                max_time_s: float | None = None, map_source: str = "exact",
                map_seed: int = 0, map_cache: str | None = None) -> list[dict[str, Any]]:
    """One spec per (experiment, method, seed); ``trial_id`` names all of them. ``seeds``: N
    (seeds 0..N-1) or the seeds. ``map_source``: the robot's map (exact, slam, stale)."""
    from ackernav.evaluation.map_source import MapRequest

    MapRequest(map_source, map_seed)   # a clear error for an unknown source
    chosen = seed_tuple(seeds)
    _check(pose_source, noise)
    specs = []
    for name, e in experiments.items():
        for method in methods:
            if method not in _METHODS:
                raise ConfigError(f"method: unknown {method!r}; one of planned, scripted")
            for seed in chosen:
                tag = "" if map_source == "exact" else f":{map_source}{map_seed}"
                spec: dict[str, Any] = {
                    "trial_id": f"{name}:{method}:{pose_source}:{noise}{tag}:{seed}",
                    "experiment": name, "scene": e["scene"], "side": e["side"],
                    "method": method, "pose_source": pose_source, "noise": noise,
                    "seed": seed, "profile": METHOD_PROFILES[method],
                    "map_source": map_source, "map_seed": map_seed, "map_cache": map_cache}
                if max_time_s is not None:
                    spec["max_time_s"] = max_time_s
                specs.append(spec)
    return specs


def sweep_world(length_m: float, depth_m: float = 1.0) -> World:
    """A ``public_parking``-like lot whose right row has one free slot ``length_m`` long
    (``depth_m`` deep) between two occupied 2.125 m slots; separators 0.05 m, kerb 0.1 m,
    3.0 m aisle, an occupied left row opposite."""
    from ackernav.world.indoor import perimeter_walls
    from ackernav.world.scene_file import scene_from_mapping

    if not 0.5 <= length_m <= 10.0 or not 0.3 <= depth_m <= 5.0:
        raise ConfigError(f"sweep slot {length_m} x {depth_m} m is outside 0.5-10 x 0.3-5 m")
    full, sep, kerb, aisle, x_row, y_front = 2.125, 0.05, 0.1, 3.0, 7.0, 2.8
    lengths = (full, length_m, full)
    rows: list[dict[str, Any]] = []
    x = x_row
    for i, (slot_len, occ) in enumerate(zip(lengths, ("car", "free", "car"), strict=True)):
        # Consecutive one-slot rows share their end gap, so one separator stands between
        # neighbouring slots as in public_parking.
        rows.append({"name": f"right{i}", "origin": [x, y_front, 0.0], "side": "right",
                     "n_slots": 1, "slot_length_m": slot_len, "slot_depth_m": depth_m,
                     "kerb_thickness_m": kerb, "separator_thickness_m": sep,
                     "occupancy": occ})
        x += sep + slot_len
    row_len = x + sep - x_row
    y_left = y_front + aisle
    rows.append({"name": "left", "origin": [x_row, y_left, 0.0], "side": "left", "n_slots": 3,
                 "slot_length_m": full, "slot_depth_m": 1.0, "kerb_thickness_m": kerb,
                 "separator_thickness_m": sep, "occupancy": "car"})
    width = round(x_row + max(row_len, 3 * full + 4 * sep) + 7.0, 6)
    height = round(y_left + 1.0 + kerb + 1.5 + 0.2, 6)
    y_aisle = y_front + aisle / 2.0
    data = {
        "name": f"parking_sweep_{length_m:.3f}",
        "description": f"one free {length_m:.3f} x {depth_m:.2f} m slot between occupied "
                       "2.125 m slots (right row), public_parking geometry",
        "bounds": [0.0, 0.0, width, height],
        "obstacles": perimeter_walls(0.0, 0.0, width, height, 0.2),
        "parking_rows": rows,
        "start": [x_row - 3.0, y_aisle, 0.0],
        "goals": {"aisle_end": [width - 4.5, y_aisle, 0.0]},
    }
    return scene_from_mapping(data, source=f"<parking sweep {length_m:.3f} m>")


def _sweep_slot(world: World) -> tuple[float, float, float, float, float]:
    slot = next(s for s in world.slots if s.free)
    return (slot.pose.x, slot.pose.y, slot.pose.yaw, slot.length_m, slot.depth_m)


def _slot5(v: Sequence[Any]) -> tuple[float, float, float, float, float]:
    if len(v) != 5:
        raise ConfigError(f"slot: expected [x, y, yaw, length, depth], got {v!r}")
    return float(v[0]), float(v[1]), float(v[2]), float(v[3]), float(v[4])


def parking_request(spec: Mapping[str, Any]) -> Any:
    """The ``ParkingRequest`` of a trial spec (see :func:`parking_trial` for its keys)."""
    from ackernav.evaluation.parking import ParkingRequest
    from ackernav.robot.profile import load_profile
    from ackernav.world import load_world

    given = spec.get("slot")
    slot = None if given is None else _slot5(given)
    if spec.get("sweep_length_m") is not None:
        world = sweep_world(float(spec["sweep_length_m"]), float(spec.get("depth_m", 1.0)))
        slot = _sweep_slot(world)
    else:
        world = load_world(spec["scene"])
    from pathlib import Path

    from ackernav.evaluation.map_source import MapRequest

    cache = spec.get("map_cache")
    map_req = MapRequest(str(spec.get("map_source", "exact")), int(spec.get("map_seed", 0)),
                         cache_dir=None if cache is None else Path(cache))
    req = ParkingRequest(world, load_profile(spec.get("profile", "hunter2")), spec["side"],
                         method=spec["method"], pose_source=spec["pose_source"],
                         noise=spec["noise"], seed=int(spec["seed"]),
                         slot=slot,
                         max_time_s=float(spec.get("max_time_s") or 180.0), map=map_req)
    return req


def parking_trial(spec: dict[str, Any]) -> dict[str, Any]:
    """Run one parking trial from a spec (module level: picklable for the batch runner).

    Keys: ``scene`` (name or path) or ``sweep_length_m``, ``side``, ``method``,
    ``pose_source``, ``noise``, ``seed``; optional ``slot`` [x, y, yaw, length, depth]
    (known slot, no search; sweep trials use their free slot), ``max_time_s``, ``profile``.
    """
    from ackernav.evaluation.parking import run_parking

    record = run_parking(parking_request(spec))
    for key in ("experiment", "sweep_length_m"):
        if key in spec:
            record[key] = spec[key]
    return record


def _mean(values: Iterable[Any]) -> float | None:
    vals = [float(v) for v in values if v is not None and math.isfinite(float(v))]
    return sum(vals) / len(vals) if vals else None


def method_block(records: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Rates, counts per outcome class and means over trials (a trial that raised counts in
    ``trials`` and ``errors`` but in no class). Means of time and gear changes are over
    trials that found a slot."""
    n = len(records)
    ok = [r for r in records if "error" not in r]
    counts = dict.fromkeys(OUTCOME_CLASSES, 0)
    for r in ok:
        if r.get("outcome") in counts:
            counts[str(r["outcome"])] += 1
    sides = {s: sum(1 for r in ok if r.get("contact_side") == s) for s in ("back", "side",
                                                                           "front")}
    found = [r for r in ok if r.get("detected")]
    completed = sum(1 for r in ok if r.get("completed"))
    return {
        "trials": n,
        "completed_rate": completed / n if n else None,
        "correct_rate": counts["correct"] / n if n else None,
        "contact_count": counts["contact"],
        "contact_sides": sides,
        "not_detected_count": counts["not_detected"],
        "aborted_count": counts["aborted"],
        "none_found_ok_count": counts["none_found_ok"],
        "success_rate": (counts["correct"] + counts["none_found_ok"]) / n if n else None,
        # The smallest footprint-to-obstacle distance of any trial, over its whole run.
        "min_clearance_m": min((float(r["min_clearance_m"]) for r in ok
                                if r.get("min_clearance_m") is not None), default=None),
        "missed_slots": sum(int(r.get("missed_slots") or 0) for r in ok),
        "false_slots": sum(int(r.get("false_slots") or 0) for r in ok),
        "mean_time_s": _mean(r.get("time_s") for r in found),
        "mean_gear_changes": _mean(r.get("gear_changes") for r in found),
        "max_gear_changes": max((int(r.get("gear_changes") or 0) for r in found), default=None),
        "mean_manoeuvre_path_m": _mean(r.get("manoeuvre_path_m") for r in found),
        "mean_realtime_factor": _mean(r.get("realtime_factor") for r in ok),
        "min_realtime_factor": min((float(r["realtime_factor"]) for r in ok
                                    if r.get("realtime_factor") is not None), default=None),
        "counts": counts,
        "errors": n - len(ok),
        "error_messages": sorted({str(r["error"]) for r in records if "error" in r})[:5],
    }


def thesis_block() -> dict[str, Any]:
    """The thesis's counts: per experiment, the six virtual ones and the four corridor ones."""
    per = {name: parking_counts(PARKING_VIRTUAL if e["group"] == "virtual" else PARKING_REAL,
                                (e["thesis"],))
           for name, e in EXPERIMENTS.items()}
    return {"experiments": per, "virtual": parking_counts(PARKING_VIRTUAL),
            "corridor": parking_counts(PARKING_REAL),
            "setup": "side-beam detection + open-loop script; virtual: CoppeliaSim, 10 runs "
                     "each; corridor: the real Hunter, 39 runs"}


def _prepare_maps(experiments: Mapping[str, Mapping[str, str]], map_source: str,
                  map_seed: int, cache: Path) -> dict[str, Any]:
    """Each scene's map (a SLAM drive along the aisle), built once before the trials; per
    scene its source and agreement with the truth."""
    from ackernav.evaluation.map_source import MapRequest, prepare_maps
    from ackernav.evaluation.parking import aisle_drive
    from ackernav.robot.profile import load_profile
    from ackernav.world import load_world

    worlds = {e["scene"]: load_world(e["scene"]) for e in experiments.values()}
    return prepare_maps({n: (w, aisle_drive(w, w.start_pose)) for n, w in worlds.items()},
                        MapRequest(map_source, map_seed, cache_dir=cache),
                        load_profile("hunter2"))


def run_parking_experiments(out_dir: str | Path, trials: int | None = None,
                            method: str = "both", pose_source: str = "amcl",
                            noise: str = "default", workers: int | None = None,
                            progress: bool = True, experiments: Sequence[str] | None = None,
                            max_time_s: float | None = None,
                            seeds: str | Sequence[int] | None = None,
                            map_source: str = "slam", map_seed: int = 0) -> dict[str, Any]:
    """Run (or resume) the ten experiments in ``out_dir``; return the summary record.
    ``trials`` N runs seeds 0..N-1 (default ``DEFAULT_TRIALS``), ``seeds`` the given ones;
    ``map_source`` the robot's map (default: our SLAM's map of a drive along the aisle, built
    once per scene in ``out_dir/maps``)."""
    check_workers(workers)
    chosen_seeds = resolve_seeds(trials, seeds, DEFAULT_TRIALS)
    chosen = dict(EXPERIMENTS)
    if experiments is not None:
        unknown = [e for e in experiments if e not in chosen]
        if unknown:
            raise ConfigError(f"--experiments: unknown {', '.join(unknown)}; known: "
                              f"{', '.join(chosen)}")
        chosen = {e: chosen[e] for e in experiments}
    methods = method_set(method)
    cache = str(Path(out_dir) / "maps")
    specs = trial_specs(chosen, methods, chosen_seeds, pose_source, noise, max_time_s,
                        map_source, map_seed, cache)
    maps = _prepare_maps(chosen, map_source, map_seed, Path(cache))
    raw = run_batch(parking_trial, specs, out_dir, workers=workers, progress=progress)
    by_id = {r["trial_id"]: r for r in raw}
    records = [{**by_id[s["trial_id"]], "experiment": s["experiment"], "method": s["method"]}
               for s in specs if s["trial_id"] in by_id]
    thesis = thesis_block()

    def block(names: Iterable[str], m: str) -> dict[str, Any]:
        keep = set(names)
        return method_block([r for r in records if r["method"] == m and r["experiment"] in keep])

    per_exp: dict[str, Any] = {}
    for name, e in chosen.items():
        row: dict[str, Any] = {"scene": e["scene"], "side": e["side"], "group": e["group"]}
        row.update({m: block([name], m) for m in methods})
        row["thesis"] = thesis["experiments"][name]
        per_exp[name] = row
    groups = {g: {m: block([n for n, e in chosen.items() if e["group"] == g], m)
                  for m in methods}
              for g in ("virtual", "corridor") if any(e["group"] == g for e in chosen.values())}
    return {
        "methods": {m: block(chosen, m) for m in methods},
        "groups": groups,
        "experiments": per_exp,
        "thesis": thesis,
        "pose_source": pose_source,
        "noise": noise,
        "map_source": map_source, "map_seed": map_seed, "maps": maps,
        "trials": len(chosen_seeds),
        "seeds": list(chosen_seeds),
        "inputs": {"experiments": {n: {"scene": e["scene"], "side": e["side"]}
                                   for n, e in chosen.items()},
                   "methods": list(methods), "seeds": list(chosen_seeds),
                   "profiles": {m: METHOD_PROFILES[m] for m in methods},
                   "perturb_start": "+-0.2 m, +-5 deg", "max_time_s": max_time_s or 180.0,
                   "results": str(Path(out_dir) / "results.jsonl")},
    }


def min_length_reaching(rates: Mapping[float, float | None], threshold: float = 0.95
                        ) -> float | None:
    """The smallest length L such that L and every longer length reach ``threshold``."""
    best = None
    for length in sorted(rates, reverse=True):
        rate = rates[length]
        if rate is None or rate < threshold:
            break
        best = length
    return best


def run_parking_sweep(out_dir: str | Path, trials: int | None = None,
                      pose_source: str = "amcl", noise: str = "default",
                      workers: int | None = None, progress: bool = True,
                      lengths: Sequence[float] = SWEEP_LENGTHS_M, depth_m: float = 1.0,
                      max_gear_changes: int = 8,
                      max_time_s: float | None = None,
                      seeds: str | Sequence[int] | None = None) -> dict[str, Any]:
    """Park the planned method in a known slot of each length (no search); per length the
    correct rate and gear changes, and ``min_slot_length_95_m``. ``trials`` N runs seeds
    0..N-1 per length (default ``DEFAULT_TRIALS``), ``seeds`` the given ones."""
    chosen_seeds = resolve_seeds(trials, seeds, DEFAULT_TRIALS)
    _check(pose_source, noise)
    specs = []
    for length in lengths:
        sweep_world(float(length), depth_m)  # a bad length fails before any trial runs
        for seed in chosen_seeds:
            spec: dict[str, Any] = {
                "trial_id": f"sweep:{float(length):.3f}x{depth_m:.2f}:planned:{pose_source}:"
                            f"{noise}:{seed}",
                "sweep_length_m": float(length), "depth_m": depth_m, "side": "right",
                "method": "planned", "pose_source": pose_source, "noise": noise,
                "seed": seed}
            if max_time_s is not None:
                spec["max_time_s"] = max_time_s
            specs.append(spec)
    raw = run_batch(parking_trial, specs, out_dir, workers=workers, progress=progress)
    by_id = {r["trial_id"]: r for r in raw}
    rows = []
    rates: dict[float, float | None] = {}
    for length in lengths:
        recs = [by_id[s["trial_id"]] for s in specs
                if s["sweep_length_m"] == float(length) and s["trial_id"] in by_id]
        block = method_block(recs)
        good = sum(1 for r in recs if r.get("outcome") == "correct"
                   and int(r.get("gear_changes") or 0) <= max_gear_changes)
        rate = good / len(recs) if recs else None
        rates[float(length)] = rate
        rows.append({"length_m": float(length), "depth_m": depth_m, "trials": len(recs),
                     "correct_rate": rate, "mean_gear_changes": block["mean_gear_changes"],
                     "max_gear_changes": block["max_gear_changes"],
                     "mean_time_s": block["mean_time_s"], "counts": block["counts"],
                     "errors": block["errors"],
                     "reasons": sorted({str(r.get("manoeuvre_reason") or r.get("error"))
                                        for r in recs if r.get("outcome") != "correct"})})
    return {
        "min_slot_length_95_m": min_length_reaching(rates),
        "lengths": rows,
        "method": "planned",
        "pose_source": pose_source,
        "noise": noise,
        "trials": len(chosen_seeds),
        "seeds": list(chosen_seeds),
        "inputs": {"scene": "sweep_world(L): one free slot L x depth between occupied 2.125 m "
                            "slots, right side, known slot (--slot), no search",
                   "lengths_m": [float(v) for v in lengths], "depth_m": depth_m,
                   "correct_within_gear_changes": max_gear_changes, "threshold": 0.95,
                   "seeds": list(chosen_seeds), "max_time_s": max_time_s or 180.0,
                   "results": str(Path(out_dir) / "results.jsonl")},
    }
