"""The lab 2.3.6 experiment: ``lab_route`` (room -> door -> corridor -> other room) through
0.95 m doors, seeded randomised trials per controller; the thesis's Nav2 could not plan it."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ackernav.experiments.avoidance import (
    CONTROLLERS,
    controller_set,
    navigation_trial,
    prepare_maps,
    stack_mapping,
)
from ackernav.experiments.batch import check_workers, run_batch
from ackernav.experiments.report import aggregate
from ackernav.experiments.seeds import resolve_seeds, seed_tuple
from ackernav.experiments.thesis import AVOIDANCE_CLASSES

__all__ = ["DEFAULT_TRIALS", "LAB_ROUTE", "LAB_SCENE", "lab_specs", "run_lab"]

LAB_SCENE = "lab_236"
LAB_ROUTE = "lab_route"
#: Default trials (seeds 0..N-1) per controller.
DEFAULT_TRIALS = 10


def lab_specs(seeds: int | Sequence[int], controllers: tuple[str, ...], pose_source: str,
              noise: str, max_time_s: float | None = None, map_source: str = "exact",
              map_seed: int = 0, map_cache: str | None = None) -> list[dict[str, Any]]:
    """One spec per (controller, seed) on the lab route; ``seeds``: N (0..N-1) or the seeds.
    The lab's walkers keep walking (they do not wait for the robot)."""
    chosen = seed_tuple(seeds)
    specs = []
    for name in controllers:
        stack = stack_mapping(name, pose_source, noise)
        for seed in chosen:
            tid = f"lab:{name}:{pose_source}:{noise}:{map_source}{map_seed}:{max_time_s}:{seed}"
            spec: dict[str, Any] = {"trial_id": tid,
                                    "scene": LAB_SCENE, "route": LAB_ROUTE, "config": name,
                                    "seed": seed, "stack": stack, "map_source": map_source,
                                    "map_seed": map_seed, "map_cache": map_cache}
            if max_time_s is not None:
                spec["max_time_s"] = max_time_s
            specs.append(spec)
    return specs


def run_lab(out_dir: str | Path, trials: int | None = None, controller: str = "rpp",
            pose_source: str = "amcl", noise: str = "default", workers: int | None = None,
            progress: bool = True, baseline: bool = False,
            max_time_s: float | None = None,
            seeds: str | Sequence[int] | None = None, map_source: str = "slam",
            map_seed: int = 0) -> dict[str, Any]:
    """Run (or resume) the lab experiment; top-level figures are over ``controller``'s trials
    (``both``: rpp and mppi together); ``baseline`` adds ``rpp_thesis`` (reported apart).
    ``trials`` N runs seeds 0..N-1 (default ``DEFAULT_TRIALS``), ``seeds`` the given ones."""
    check_workers(workers)
    chosen = resolve_seeds(trials, seeds, DEFAULT_TRIALS)
    names = tuple(n for n in controller_set(controller) if n != "rpp_thesis")
    run_names = (*names, "rpp_thesis") if baseline else names
    cache = str(Path(out_dir) / "maps")
    specs = lab_specs(chosen, run_names, pose_source, noise, max_time_s, map_source, map_seed,
                      cache)
    maps = prepare_maps({LAB_ROUTE: LAB_SCENE}, map_source, map_seed, Path(cache))
    records = run_batch(navigation_trial, specs, out_dir, workers=workers, progress=progress)
    for r, s in zip(records, specs, strict=True):
        r.setdefault("config", s["config"])
    main = aggregate([r for r in records if r.get("config") in names])
    summary: dict[str, Any] = {
        "scenario": LAB_SCENE, "route": LAB_ROUTE,
        "reached_rate": main["reached_rate"], "collision_count": main["collision_count"],
        **{k: main[k] for k in AVOIDANCE_CLASSES},
        "trials": main["trials"],
        "seeds": list(chosen),
        "controllers": {n: aggregate([r for r in records if r.get("config") == n])
                        for n in run_names},
        "thesis": {"reached_rate": None, "note": "Nav2 could not plan through the lab's doors "
                   "(thesis, lab tests, figure 55: even with a 0.2 m costmap margin it "
                   "made no paths between the lab and the corridor)"},
        "pose_source": pose_source, "noise": noise, "map_source": map_source,
        "map_seed": map_seed, "map": maps[LAB_ROUTE],
        "inputs": {"scene": LAB_SCENE, "route": LAB_ROUTE, "door_width_m": 0.95,
                   "controllers": {n: CONTROLLERS[n] for n in run_names},
                   "seeds": list(chosen), "max_time_s": max_time_s,
                   "results": str(Path(out_dir) / "results.jsonl")},
    }
    return summary
