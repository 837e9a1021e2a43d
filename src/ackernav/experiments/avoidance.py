"""The thesis's obstacle-avoidance experiment: routes 1-4, seeded randomised trials per
controller (``rpp``, ``mppi`` and the thesis baseline ``rpp_thesis``), aggregated beside the
thesis's table. One record per trial goes to ``results.jsonl`` as it finishes (resumable).

A trial is ``navigation_trial(spec)``: a pure function of (scene, route or goal, controller
configuration, pose source, noise, map source, variant, seed). Seeds are 0..N-1 (``trials``)
or given (``seeds``, ``--seeds A:B``); the simulator perturbs the start (+-0.2 m, +-5 deg)
and draws the per-trial noise from the seed, which is part of each ``trial_id`` (resume by
seed).

The world is not the map: by default the map is the one the project's SLAM builds from a
mapping drive of the route (``map_source`` ``slam``, built once per scene and route, cached in
the run folder's ``maps/``), the route gets objects placed after mapping and pedestrians who
do not wait (variant ``mixed``), and a second variant closes the route (``blocked``: the right
answer is a safe stop reported as blocked, or another way round). See
:mod:`ackernav.experiments.variants`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ackernav.errors import ConfigError
from ackernav.evaluation.map_source import MapRequest
from ackernav.experiments.batch import check_workers, run_batch
from ackernav.experiments.report import aggregate
from ackernav.experiments.seeds import resolve_seeds, seed_tuple
from ackernav.experiments.thesis import AVOIDANCE_ROUTES, avoidance_thesis

__all__ = [
    "CONTROLLERS",
    "DEFAULT_TRIALS",
    "controller_set",
    "navigation_request",
    "navigation_trial",
    "run_avoidance",
    "stack_mapping",
    "summarise",
    "trial_specs",
]

#: Named controller configurations: StackOptions fields of each.
CONTROLLERS: dict[str, dict[str, Any]] = {
    "rpp": {"controller": "rpp"},
    "mppi": {"controller": "mppi"},
    # The thesis's stack is stock Nav2: the controller sees every AMCL correction.
    # Nav2's goal checker stops within 0.25 m of the estimate (ours within 0.10 m).
    "rpp_thesis": {"controller": "rpp", "preset": "thesis", "inflation_radius_m": 0.5,
                   "inf_is_valid": False, "pose_smoother": {"enabled": False},
                   "scan_refiner": {"enabled": False},
                   # Stock Nav2 slows and stops for people; it does not step aside.
                   "navigator": {"xy_goal_tolerance": 0.25, "give_way": {"enabled": False}}},
}

#: Default trials per route and controller: 4 x 3 x 2 = 24 trials, about 10-15 minutes on
#: 2 workers (a trial takes 10-60 s of CPU with amcl); ``--trials 25`` is the full run.
DEFAULT_TRIALS = 2
#: The variants every route runs by default (``--variants``).
DEFAULT_VARIANTS = ("mixed", "blocked")

_POSE_SOURCES = ("ground_truth", "odometry", "amcl")
_NOISES = ("default", "none", "harsh")


def controller_set(choice: str) -> tuple[str, ...]:
    """``rpp`` | ``mppi`` | ``both`` (rpp and mppi); ``rpp_thesis`` always runs as baseline."""
    chosen = {"rpp": ("rpp",), "mppi": ("mppi",), "both": ("rpp", "mppi"),
              "rpp_thesis": ()}.get(choice)
    if chosen is None:
        raise ConfigError(f"--controller: unknown {choice!r}; one of rpp, mppi, both")
    return (*chosen, "rpp_thesis")


def stack_mapping(controller: str, pose_source: str, noise: str) -> dict[str, Any]:
    """The StackOptions mapping of a named configuration, validated names."""
    if controller not in CONTROLLERS:
        raise ConfigError(f"controller: unknown {controller!r}; one of {', '.join(CONTROLLERS)}")
    if pose_source not in _POSE_SOURCES:
        raise ConfigError(f"--pose-source: unknown {pose_source!r}; one of "
                          f"{', '.join(_POSE_SOURCES)}")
    if noise not in _NOISES:
        raise ConfigError(f"--noise: unknown {noise!r}; one of {', '.join(_NOISES)}")
    return {**CONTROLLERS[controller], "pose_source": pose_source, "noise": noise}


def trial_specs(routes: Mapping[str, str], controllers: Sequence[str],
                seeds: int | Sequence[int], pose_source: str, noise: str,
                perturb_start: bool = True,
                max_time_s: float | None = None, variants: Sequence[str] = ("plain",),
                map_source: str = "exact", map_seed: int = 0,
                agents_yield: bool = False,
                map_cache: str | None = None) -> list[dict[str, Any]]:
    """One spec per (route, variant, controller, seed); ``trial_id`` names every setting that
    changes the result. ``seeds``: N (seeds 0..N-1) or the seeds."""
    from ackernav.experiments.variants import VARIANTS

    bad = [v for v in variants if v not in VARIANTS]
    if bad:
        raise ConfigError(f"--variants: unknown {', '.join(bad)}; one of {', '.join(VARIANTS)}")
    chosen = seed_tuple(seeds)
    specs = []
    for route, scene in routes.items():
        for variant in variants:
            for name in controllers:
                stack = stack_mapping(name, pose_source, noise)
                stack["perturb_start"] = perturb_start
                for seed in chosen:
                    tid = (f"{route}:{variant}:{name}:{pose_source}:{noise}:{map_source}"
                           f"{map_seed}:{'yield' if agents_yield else 'walk'}:"
                           f"{max_time_s}:{seed}")
                    spec: dict[str, Any] = {
                        "trial_id": tid, "scene": scene, "route": route, "config": name,
                        "seed": seed, "stack": stack, "variant": variant,
                        "map_source": map_source, "map_seed": map_seed,
                        "agents_yield": agents_yield, "map_cache": map_cache}
                    if max_time_s is not None:
                        spec["max_time_s"] = max_time_s
                    specs.append(spec)
    return specs


def navigation_request(spec: Mapping[str, Any]) -> Any:
    """The ``NavigationRequest`` of a trial spec (see :func:`navigation_trial` for its keys)."""
    from ackernav.config import from_mapping
    from ackernav.evaluation.navigation import NavigationRequest
    from ackernav.geometry.se2 import Pose2D
    from ackernav.missions.stack import StackOptions
    from ackernav.robot.profile import load_profile
    from ackernav.world import load_world

    world = load_world(spec["scene"])
    profile = load_profile(spec.get("profile", "hunter2"))
    stack = dict(spec["stack"])
    perturb = bool(stack.pop("perturb_start", True))
    options = from_mapping(StackOptions, stack, source=str(spec["trial_id"]))
    goal = spec.get("goal")
    cache = spec.get("map_cache")
    map_req = MapRequest(str(spec.get("map_source", "exact")), int(spec.get("map_seed", 0)),
                         resolution_m=options.map_resolution_m,
                         cache_dir=None if cache is None else Path(cache))
    req = NavigationRequest(world, profile, options, seed=int(spec["seed"]),
                            route=spec.get("route"), perturb_start=perturb,
                            goal=None if goal is None else Pose2D(*map(float, goal)),
                            map=map_req, agents_yield=bool(spec.get("agents_yield", False)))
    variant = str(spec.get("variant", "plain"))
    if variant != "plain" and req.route is not None:
        from ackernav.evaluation.navigation import way_exists
        from ackernav.experiments.variants import route_variant

        def check(w: Any, s: Pose2D, g: Pose2D) -> bool:
            return way_exists(w, profile, options, s, g)

        v = route_variant(world, world.route(req.route), variant, int(spec["seed"]), check,
                          turn_radius_m=profile.min_turning_radius_m)
        req = dataclasses.replace(req, objects=v.objects, extra_agents=v.agents,
                                  way_exists=v.way_exists if v.objects else None,
                                  notes=v.notes)
    if spec.get("max_time_s") is not None:
        req = dataclasses.replace(req, max_time_s=float(spec["max_time_s"]))
    return req


def navigation_trial(spec: dict[str, Any]) -> dict[str, Any]:
    """Run one navigation trial from a spec (module level: picklable for the batch runner).

    Keys: ``scene``, ``stack`` (StackOptions fields), ``seed``, and ``route`` or ``goal``
    ``[x, y, yaw]``; optional ``config`` (a label), ``profile``, ``max_time_s``.
    """
    from ackernav.evaluation.navigation import run_navigation

    req = navigation_request(spec)
    summary = run_navigation(req)
    events = summary.pop("events", [])
    summary["event_counts"] = _count(e.get("kind", "") for e in events)
    summary["config"] = spec.get("config", req.options.controller)
    summary["variant"] = str(spec.get("variant", "plain"))
    summary["variant_notes"] = list(req.notes)
    summary.setdefault("way_exists", req.way_exists)
    return summary


def _count(kinds: Any) -> dict[str, int]:
    out: dict[str, int] = {}
    for k in kinds:
        out[k] = out.get(k, 0) + 1
    return out


def summarise(records: list[dict[str, Any]], routes: Mapping[str, str],
              controllers: Sequence[str], variants: Sequence[str] = ("plain",)
              ) -> tuple[dict[str, Any], dict[str, Any]]:
    """Per-controller blocks over all routes, and per route (``route`` for the plain
    variant, else ``route/variant``) the blocks beside the thesis."""
    thesis = avoidance_thesis()["routes"]
    by_ctrl = {c: aggregate([r for r in records if r.get("config") == c]) for c in controllers}
    by_route: dict[str, Any] = {}
    for route in routes:
        for variant in variants:
            mine = [r for r in records if r.get("route") == route
                    and r.get("variant", "plain") == variant]
            blocks: dict[str, Any] = {c: aggregate([r for r in mine if r.get("config") == c])
                                      for c in controllers}
            if route in thesis:
                blocks["thesis"] = thesis[route]
            by_route[route if variant == "plain" else f"{route}/{variant}"] = blocks
    return by_ctrl, by_route


def run_avoidance(out_dir: str | Path, trials: int | None = None, controller: str = "both",
                  pose_source: str = "amcl", noise: str = "default", workers: int | None = None,
                  progress: bool = True, routes: Sequence[str] | None = None,
                  max_time_s: float | None = None,
                  route_scenes: Mapping[str, str] | None = None,
                  seeds: str | Sequence[int] | None = None,
                  variants: Sequence[str] = DEFAULT_VARIANTS, map_source: str = "slam",
                  map_seed: int = 0, agents_yield: bool = False) -> dict[str, Any]:
    """Run (or resume) the experiment in ``out_dir``; return the summary record.

    ``trials`` N runs seeds 0..N-1 (default ``DEFAULT_TRIALS``), ``seeds`` (``"A:B"`` or a
    list) the given ones instead; giving both is an error. ``routes`` picks a subset of
    routes 1-4; ``route_scenes`` (route -> scene) replaces them with any scene's routes
    (tests, new scenes). ``variants`` (:data:`ackernav.experiments.variants.VARIANTS`),
    ``map_source`` (exact, slam, stale; maps built once in ``out_dir/maps``) and
    ``agents_yield`` (pedestrians wait for the robot) set the world the robot meets.
    """
    check_workers(workers)
    chosen_seeds = resolve_seeds(trials, seeds, DEFAULT_TRIALS)
    chosen = dict(AVOIDANCE_ROUTES) if route_scenes is None else dict(route_scenes)
    if routes is not None:
        unknown = [r for r in routes if r not in chosen]
        if unknown:
            raise ConfigError(f"--routes: unknown {', '.join(unknown)}; known: "
                              f"{', '.join(chosen)}")
        chosen = {r: chosen[r] for r in routes}
    names = controller_set(controller)
    cache = str(Path(out_dir) / "maps")
    specs = trial_specs(chosen, names, chosen_seeds, pose_source, noise, max_time_s=max_time_s,
                        variants=tuple(variants), map_source=map_source, map_seed=map_seed,
                        agents_yield=agents_yield, map_cache=cache)
    maps = prepare_maps(chosen, map_source, map_seed, Path(cache))
    raw = run_batch(navigation_trial, specs, out_dir, workers=workers, progress=progress)
    records = [_labelled(r, s) for r, s in zip(raw, specs, strict=True)]
    by_ctrl, by_route = summarise(records, chosen, names, tuple(variants))
    return {
        "map_source": map_source, "map_seed": map_seed, "maps": maps,
        "variants": list(variants), "agents_yield": agents_yield,
        "controllers": by_ctrl,
        "routes": by_route,
        "thesis": avoidance_thesis(),
        "pose_source": pose_source,
        "noise": noise,
        "trials": len(chosen_seeds),
        "seeds": list(chosen_seeds),
        "inputs": {"scenes": chosen, "controllers": {n: CONTROLLERS[n] for n in names},
                   "seeds": list(chosen_seeds), "perturb_start": "+-0.2 m, +-5 deg",
                   "goal_tolerance": "0.25 m, 0.25 rad", "max_time_s": max_time_s,
                   "results": str(Path(out_dir) / "results.jsonl")},
    }


def prepare_maps(routes: Mapping[str, str], map_source: str, map_seed: int,
                 cache: Path) -> dict[str, Any]:
    """Each route's map (mapped with default noise, driving the route), built once before
    the trials; per route its source and agreement with the truth."""
    from ackernav.evaluation.map_source import prepare_maps as build_all
    from ackernav.robot.profile import load_profile
    from ackernav.world import load_world

    worlds = {route: load_world(scene) for route, scene in routes.items()}
    return build_all({r: (w, w.route(r)) for r, w in worlds.items()},
                     MapRequest(map_source, map_seed, cache_dir=cache), load_profile("hunter2"))


def _labelled(record: dict[str, Any], spec: Mapping[str, Any]) -> dict[str, Any]:
    """A record with the spec's labels (a trial that raised has only its error)."""
    out = dict(record)
    for key in ("config", "route", "seed", "scene", "variant"):
        out.setdefault(key, spec.get(key))
    return out
