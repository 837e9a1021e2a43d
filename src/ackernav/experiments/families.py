"""Experiments over generated scene families: ``experiments parking --family NAME`` and
``experiments avoidance --family NAME``.

Trial ``s`` runs on scene ``s`` of the family (``family:NAME:s``) with simulator seed ``s``,
through the same trial functions as the fixed scenes (:func:`ackernav.experiments.parking.
parking_trial`, :func:`ackernav.experiments.avoidance.navigation_trial`), so a family trial is
as reproducible as any other. A parking trial parks on the scene's ``target_side``; an
avoidance trial drives the scene's route (start and goal drawn in free space). The summary
has the overall rates per method or controller, per method or controller the breakdown by
each generating factor (:mod:`ackernav.experiments.breakdown`), and the worst trials with
their seeds and a command that re-runs each.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ackernav.errors import ConfigError
from ackernav.experiments.batch import run_batch
from ackernav.experiments.breakdown import breakdown, worst_trials
from ackernav.experiments.seeds import resolve_seeds

__all__ = ["DEFAULT_FAMILY_TRIALS", "family_parking_specs", "noise_list",
           "run_family_avoidance", "run_family_parking"]

#: Default trials (seeds) of a family run.
DEFAULT_FAMILY_TRIALS = 20
_WORST = 5
#: Parking classes from worst to best (contact worst), for the worst-trials list.
_PARK_SEVERITY = ("correct", "none_found_ok", "slightly_deviated", "very_close",
                  "partly_outside", "aborted", "not_detected", "contact")
_NOISES = ("default", "none", "harsh")


def noise_list(text: str) -> tuple[str, ...]:
    """``default`` or a comma-separated list (``default,harsh``): each a trial set."""
    out = tuple(n for n in (s.strip() for s in text.split(",")) if n)
    bad = [n for n in out if n not in _NOISES]
    if not out or bad:
        raise ConfigError(f"--noise: unknown {', '.join(bad) or repr(text)}; one or more of "
                          f"{', '.join(_NOISES)}, comma-separated")
    if len(set(out)) != len(out):
        raise ConfigError(f"--noise: {text!r} repeats a profile")
    return out


def _scenes(family: str, seeds: Sequence[int]) -> tuple[str, dict[int, Any]]:
    """The family's name and the generated World of each seed (generation is cheap; the
    specs need each scene's side and factors)."""
    from ackernav.world.generate import generate_scene, load_family

    fam = load_family(family)
    return fam.name, {s: generate_scene(fam, s, reference=family) for s in seeds}


def family_parking_specs(family: str, seeds: Sequence[int], methods: Sequence[str],
                         pose_source: str, noises: Sequence[str],
                         max_time_s: float | None = None, map_source: str = "exact",
                         map_cache: str | None = None) -> list[dict[str, Any]]:
    """One parking spec per (seed, method, noise), with the scene's factors."""
    from ackernav.experiments.parking import trial_specs

    name, worlds = _scenes(family, seeds)
    specs = []
    for seed, world in worlds.items():
        meta = world.metadata
        if meta.get("generator") not in ("parallel", "bays"):
            raise ConfigError(f"--family: {family!r} generates {meta.get('generator')} scenes; "
                              "parking needs a car park family (parallel_car_park, street, "
                              "bay_car_park)")
        side = meta["factors"]["target_side"]
        for noise in noises:
            exp = {f"{name}_{seed}": {"scene": meta["reference"], "side": side}}
            for spec in trial_specs(exp, methods, (seed,), pose_source, noise, max_time_s,
                                    map_source, 0, map_cache):
                tag = "" if map_source == "exact" else f":{map_source}"
                spec["trial_id"] = (f"{name}:{seed}:{spec['method']}:{pose_source}:{noise}"
                                    f"{tag}")
                spec["factors"] = {**meta["factors"], "noise": noise,
                                   "method": spec["method"]}
                specs.append(spec)
    return specs


def _park_rerun(r: Mapping[str, Any]) -> str:
    return (f"ackernav park {r['scene']} --side {r['side']} --method {r['method']} "
            f"--pose-source {r['pose_source']} --noise {r['noise']} --profile {r['profile']} "
            f"--seed {r['seed']} -o runs/rerun/{str(r['trial_id']).replace(':', '_')}")


def _park_success(r: Mapping[str, Any]) -> bool:
    return bool(r.get("success"))


def _park_outcome(r: Mapping[str, Any]) -> str:
    return str(r["outcome"]) if "error" not in r and r.get("outcome") else "error"


def _park_severity(r: Mapping[str, Any]) -> float:
    out = _park_outcome(r)
    return float(len(_PARK_SEVERITY)) if out == "error" else float(_PARK_SEVERITY.index(out))


def _merge(raw: Sequence[Mapping[str, Any]], specs: Sequence[Mapping[str, Any]],
           keys: Sequence[str]) -> list[dict[str, Any]]:
    by_id = {r["trial_id"]: r for r in raw}
    out = []
    for s in specs:
        if s["trial_id"] in by_id:
            rec = dict(by_id[s["trial_id"]])
            for k in keys:
                rec[k] = s.get(k)
            out.append(rec)
    return out


def run_family_parking(out_dir: str | Path, family: str, trials: int | None = None,
                       seeds: str | Sequence[int] | None = None, method: str = "planned",
                       pose_source: str = "amcl", noise: str = "default",
                       workers: int | None = None, progress: bool = True,
                       max_time_s: float | None = None,
                       map_source: str = "slam") -> dict[str, Any]:
    """Park on scenes ``seeds`` of ``family`` (or resume in ``out_dir``); the summary. Each
    scene's map comes from ``map_source`` (default: our SLAM's map of a drive along the
    aisle, made per scene and cached in ``out_dir/maps``)."""
    from ackernav.experiments.parking import method_block, method_set

    chosen = resolve_seeds(trials, seeds, DEFAULT_FAMILY_TRIALS)
    methods = method_set(method)
    noises = noise_list(noise)
    specs = family_parking_specs(family, chosen, methods, pose_source, noises, max_time_s,
                                 map_source, str(Path(out_dir) / "maps"))
    raw = run_batch(_parking_trial, specs, out_dir, workers=workers, progress=progress)
    records = _merge(raw, specs, ("factors", "scene", "side", "method", "pose_source",
                                  "noise", "profile"))
    return {
        "family": family,
        "methods": {m: method_block([r for r in records if r["method"] == m])
                    for m in methods},
        "breakdown": {m: breakdown([r for r in records if r["method"] == m], _park_success,
                                   _park_outcome) for m in methods},
        "worst_trials": worst_trials(records, _park_severity, _park_rerun, _WORST,
                                     ("outcome", "failure_reason", "contact_side",
                                      "min_clearance_m", "method", "noise")),
        "pose_source": pose_source, "noise": list(noises), "trials": len(chosen),
        "seeds": list(chosen),
        "map_source": sorted({str(r.get("map_source")) for r in records if "map_source" in r}),
        "inputs": {"family": family, "scenes": f"family:{family}:SEED for each seed",
                   "methods": list(methods), "noise": list(noises), "seeds": list(chosen),
                   "perturb_start": "+-0.2 m, +-5 deg", "max_time_s": max_time_s or 180.0,
                   "results": str(Path(out_dir) / "results.jsonl")},
    }


def _parking_trial(spec: dict[str, Any]) -> dict[str, Any]:
    """The fixed scenes' parking trial, with the spec's factors kept out of its inputs."""
    from ackernav.experiments.parking import parking_trial

    return parking_trial({k: v for k, v in spec.items() if k != "factors"})


# Avoidance --------------------------------------------------------------------------------
def family_avoidance_specs(family: str, seeds: Sequence[int], controllers: Sequence[str],
                           pose_source: str, noises: Sequence[str],
                           max_time_s: float | None = None, variants: Sequence[str] = ("plain",),
                           map_source: str = "exact",
                           map_cache: str | None = None) -> list[dict[str, Any]]:
    """One navigation spec per (seed, controller, noise), on the scene's first route."""
    from ackernav.experiments.avoidance import trial_specs

    name, worlds = _scenes(family, seeds)
    specs = []
    for seed, world in worlds.items():
        meta = world.metadata
        route = next(iter(world.routes))
        for noise in noises:
            for spec in trial_specs({route: meta["reference"]}, controllers, (seed,),
                                    pose_source, noise, max_time_s=max_time_s,
                                    variants=variants, map_source=map_source,
                                    map_cache=map_cache):
                spec["trial_id"] = (f"{name}:{seed}:{spec['variant']}:{spec['config']}:"
                                    f"{pose_source}:{noise}:{map_source}")
                spec["factors"] = {**meta["factors"], "noise": noise,
                                   "controller": spec["config"], "variant": spec["variant"]}
                spec["noise"] = noise
                spec["pose_source"] = pose_source
                specs.append(spec)
    return specs


def _nav_outcome(r: Mapping[str, Any]) -> str:
    from ackernav.experiments.report import outcome_of

    return outcome_of(r)


def _nav_success(r: Mapping[str, Any]) -> bool:
    return bool(r.get("reached")) and not int(r.get("collision_count") or 0)


def _nav_severity(r: Mapping[str, Any]) -> float:
    if "error" in r:
        return 3.0
    if int(r.get("collision_count") or 0) > 0:
        return 4.0
    return 0.0 if _nav_success(r) else 2.0


def _nav_rerun_for(family: str) -> Any:
    def rerun(r: Mapping[str, Any]) -> str:
        s = int(r["seed"])
        return (f"ackernav experiments avoidance --family {family} --seeds {s}:{s + 1} "
                f"--controller {r['config']} --pose-source {r['pose_source']} --noise "
                f"{r['noise']} -o runs/rerun/{str(r['trial_id']).replace(':', '_')}")
    return rerun


def run_family_avoidance(out_dir: str | Path, family: str, trials: int | None = None,
                         seeds: str | Sequence[int] | None = None, controller: str = "both",
                         pose_source: str = "amcl", noise: str = "default",
                         workers: int | None = None, progress: bool = True,
                         max_time_s: float | None = None, variants: Sequence[str] = ("mixed",),
                         map_source: str = "slam") -> dict[str, Any]:
    """Drive the route of scenes ``seeds`` of ``family`` per controller and variant (objects
    placed after mapping and walkers who do not wait by default), on ``map_source`` maps
    (SLAM by default, per scene, cached in ``out_dir/maps``); the summary."""
    from ackernav.experiments.avoidance import CONTROLLERS, controller_set
    from ackernav.experiments.report import aggregate

    chosen = resolve_seeds(trials, seeds, DEFAULT_FAMILY_TRIALS)
    names = (controller,) if controller == "rpp_thesis" else controller_set(controller)
    noises = noise_list(noise)
    specs = family_avoidance_specs(family, chosen, names, pose_source, noises, max_time_s,
                                   tuple(variants), map_source, str(Path(out_dir) / "maps"))
    raw = run_batch(_navigation_trial, specs, out_dir, workers=workers, progress=progress)
    records = _merge(raw, specs, ("factors", "scene", "route", "config", "pose_source",
                                  "noise"))
    return {
        "family": family,
        "controllers": {c: aggregate([r for r in records if r["config"] == c])
                        for c in names},
        "breakdown": {c: breakdown([r for r in records if r["config"] == c], _nav_success,
                                   _nav_outcome) for c in names},
        "worst_trials": worst_trials(records, _nav_severity, _nav_rerun_for(family), _WORST,
                                     ("outcome", "failure_reason", "collision_count",
                                      "min_clearance_m", "config", "noise")),
        "pose_source": pose_source, "noise": list(noises), "trials": len(chosen),
        "seeds": list(chosen),
        "inputs": {"family": family, "scenes": f"family:{family}:SEED for each seed",
                   "controllers": {n: CONTROLLERS[n] for n in names}, "noise": list(noises),
                   "seeds": list(chosen), "perturb_start": "+-0.2 m, +-5 deg",
                   "goal_tolerance": "0.25 m, 0.25 rad", "max_time_s": max_time_s,
                   "results": str(Path(out_dir) / "results.jsonl")},
    }


def _navigation_trial(spec: dict[str, Any]) -> dict[str, Any]:
    """The fixed routes' navigation trial, with the spec's labels kept out of its inputs."""
    from ackernav.experiments.avoidance import navigation_trial

    return navigation_trial({k: v for k, v in spec.items()
                             if k not in ("factors", "noise", "pose_source")})
