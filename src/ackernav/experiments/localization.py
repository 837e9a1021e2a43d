"""Localisation against the ground truth: the ``experiments localization`` suite.

Three parts, each labelled in the summary's ``inputs`` with the AMCL configuration it used:

- ``closed_loop`` (the headline, :mod:`ackernav.experiments.localization_loop`): the
  navigation stack drives routes 1-4 on its own estimate with its own AMCL options, and the
  raw AMCL pose and the navigator's refined pose are scored apart; ``closed_loop_tuned``
  (on request) repeats it with this module's tuned laser model ``EXPERIMENT_AMCL``.
- ``motion_models`` (open loop): one drive per trial feeds every motion model's filter the
  same odometry and scans (20 Hz ticks), so they are compared on identical data. The route
  follower steers on the ground truth (``drive_on="truth"``), so a poor estimate cannot change
  the path the others see; ``drive_on="estimate"`` closes the loop on the first source.
- ``global`` (open loop): global localisation from a uniform cloud.

Every part runs the same seeds (``--trials N``: 0..N-1, or ``--seeds A:B``); the seed is
the simulator's and part of each ``trial_id``, so a rerun resumes by seed.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.errors import ConfigError
from ackernav.experiments.seeds import resolve_seeds, seed_tuple
from ackernav.geometry.se2 import Pose2D, wrap_angle
from ackernav.localization.options import AmclOptions
from ackernav.localization.pose_source import AmclPoseSource, PoseSource, make_pose_source
from ackernav.maps.grid import OccupancyGrid

__all__ = [
    "DEFAULT_TRIALS",
    "EXPERIMENT_AMCL",
    "GLOBAL_AMCL",
    "GLOBAL_SCENES",
    "MODEL_TYPES",
    "OPEN_LOOP_PARTS",
    "PARTS",
    "ROUTE_SCENES",
    "EvalOptions",
    "LocalizationRun",
    "drive_route",
    "error_metrics",
    "experiment_specs",
    "global_metrics",
    "perturbed_estimate",
    "run_experiment",
    "scene_and_map",
    "suite_trial",
    "summarize",
    "trial",
]

F = NDArray[np.float64]
ROUTE_SCENES = {"route1": "campus_buildings", "route2": "campus_buildings",
                "route3": "tourism_car_park", "route4": "justice_park"}
GLOBAL_SCENES = {"campus_buildings": ("route1", "route2"), "justice_park": ("route4",)}
MODEL_TYPES = {"ackermann": "ackermann", "omni": "omnidirectional",
               "differential": "differential"}
# The experiment's laser model (all three motion models share it); Nav2's defaults otherwise.
# Measured with this suite: Nav2's 60 beams / sigma_hit 0.2 / z_hit 0.5 track at ~0.15 m.
EXPERIMENT_AMCL: dict[str, Any] = {"max_beams": 180, "sigma_hit": 0.05, "z_hit": 0.9,
                                   "z_rand": 0.1, "update_min_d": 0.1}
# Global localisation needs a wider beam model (a 5 cm sigma finds no particle near the truth
# among 10^5 spread over the free space) and more particles than Nav2's 2000.
GLOBAL_AMCL: dict[str, Any] = {"global_localization_max_particles": 100000, "sigma_hit": 0.2,
                               "z_hit": 0.5, "z_rand": 0.5}
#: The suite's parts, in the order they run; the open-loop ones drive on the truth.
PARTS = ("closed_loop", "motion_models", "global")
OPEN_LOOP_PARTS = ("motion_models", "global")
#: Default trials (seeds 0..N-1) per route of each part and per global scene.
DEFAULT_TRIALS = 20
#: The open-loop route follower's speed and control rate.
DRIVE_SPEED_MPS = 0.5
CONTROL_RATE_HZ = 20.0


@dataclass(frozen=True)
class EvalOptions:
    """Thresholds that turn error series into outcomes."""

    converge_pos_m: float = opt(0.15, gt=0.0, doc="tracking: converged below this ...")
    converge_yaw_deg: float = opt(3.0, gt=0.0, doc="... and this")
    diverge_pos_m: float = opt(0.5, gt=0.0, doc="tracking: diverged above this after "
                                                "converging (or never converged)")
    global_pos_m: float = opt(0.5, gt=0.0, doc="global: converged once below this ...")
    global_yaw_deg: float = opt(10.0, gt=0.0, doc="... and this, for the rest of the trial")
    global_window_m: float = opt(10.0, gt=0.0, doc="global: must converge within this travel")


@dataclass
class LocalizationRun:
    """Arrays of one drive: per tick ``t_s``, travelled ``distance_m``, ``true_poses``
    (N, 3); per source its ``estimates`` (N, 3) and covariance traces; particle snapshots
    ``(distance_m, (K, 4))`` of the first AMCL source; contacts and the stop reason."""

    t_s: F
    distance_m: F
    true_poses: F
    estimates: dict[str, F]
    cov_xy_m2: dict[str, F]
    snapshots: list[tuple[float, F]] = field(default_factory=list)
    contacts: int = 0
    stop_reason: str = ""

    def errors(self, source: str) -> tuple[F, F]:
        """(position error m, absolute heading error rad) per tick of ``source``."""
        e = self.estimates[source]
        pos = np.hypot(e[:, 0] - self.true_poses[:, 0], e[:, 1] - self.true_poses[:, 1])
        return pos, np.abs(wrap_angle(e[:, 2] - self.true_poses[:, 2]))


@lru_cache(maxsize=8)
def scene_and_map(name: str) -> tuple[Any, OccupancyGrid]:
    """The scene and its exact 0.05 m raster (cached per process)."""
    from ackernav.maps import rasterize_world
    from ackernav.world import load_world

    world = load_world(name)
    return world, rasterize_world(world, 0.05)


def drive_route(world: Any, route_name: str, sources: dict[str, PoseSource],
                initial_estimate: Pose2D | Callable[[Pose2D], Pose2D] | None, seed: int,
                max_distance_m: float, *, noise: str = "default", laser: str = "utm30lx",
                drive_on: str = "truth", speed_mps: float = DRIVE_SPEED_MPS,
                snapshot_at_m: Sequence[float] = (), profile: Any = None) -> LocalizationRun:
    """Drive ``route_name`` (perturbed start) for ``max_distance_m`` or to its goal, feeding
    every source each 20 Hz tick. ``initial_estimate`` (a pose, or a function of the true
    start) is what the sources are reset with; None gives them the true start."""
    from ackernav.missions.route_follower import RouteFollower, RouteFollowerOptions
    from ackernav.robot.profile import load_profile
    from ackernav.sim import Simulator
    from ackernav.sim.options import SimOptions

    if drive_on not in ("truth", "estimate"):
        raise ConfigError(f"drive_on: {drive_on!r}; allowed: truth, estimate")
    if not sources:
        raise ConfigError("drive_route needs at least one pose source")
    profile = profile if profile is not None else load_profile("hunter2")
    route = world.route(route_name)
    sim = Simulator(world, profile, SimOptions(noise=noise, laser=laser))
    obs, info = sim.reset(seed, start=route.start, perturb_start=True)
    follower = RouteFollower(route, profile.wheelbase_m, RouteFollowerOptions(speed_mps=speed_mps))
    start = info.true_pose
    if callable(initial_estimate):
        init = initial_estimate(start)
    else:
        init = start if initial_estimate is None else initial_estimate
    for src in sources.values():
        src.reset(init, obs.odom, obs.scan)
    names = list(sources)
    first = names[0]
    amcl_name = next((n for n in names if isinstance(sources[n], AmclPoseSource)), None)
    rows_t, rows_d, rows_true = [0.0], [0.0], [start.as_array()]
    est = {n: [init.as_array()] for n in names}
    cov = {n: [0.0] for n in names}
    snaps: list[tuple[float, F]] = []
    pending = sorted(float(s) for s in snapshot_at_m)
    if amcl_name is not None and pending and pending[0] <= 0.0:
        snaps.append((0.0, sources[amcl_name].particles))  # type: ignore[attr-defined]
        pending = [s for s in pending if s > 0.0]
    dist, contacts, reason = 0.0, 0, "distance"
    steer_pose = start.as_array()
    dt = 1.0 / CONTROL_RATE_HZ
    max_ticks = int(math.ceil(3.0 * max_distance_m / speed_mps / dt)) + 200
    for _ in range(max_ticks):
        cmd = follower.command(steer_pose)
        if follower.done:
            reason = "goal"
            break
        prev = info.true_pose
        obs, info = sim.step(cmd, dt)
        p = info.true_pose
        dist += math.hypot(p.x - prev.x, p.y - prev.y)
        contacts += len(info.contacts)
        rows_t.append(info.time_s)
        rows_d.append(dist)
        rows_true.append(p.as_array())
        for n in names:
            e = sources[n].update(obs.odom, obs.scans)
            est[n].append(e.pose.as_array())
            cov[n].append(float(e.covariance[0, 0] + e.covariance[1, 1]))
            if n == first:
                steer_pose = p.as_array() if drive_on == "truth" else e.pose.as_array()
        while amcl_name is not None and pending and dist >= pending[0]:
            snaps.append((dist, sources[amcl_name].particles))  # type: ignore[attr-defined]
            pending.pop(0)
        if info.contacts:
            reason = "contact"
            break
        if dist >= max_distance_m:
            break
    else:
        reason = "time"
    if amcl_name is not None and pending:
        snaps.append((dist, sources[amcl_name].particles))  # type: ignore[attr-defined]
    return LocalizationRun(np.array(rows_t), np.array(rows_d), np.array(rows_true),
                           {n: np.array(v) for n, v in est.items()},
                           {n: np.array(v) for n, v in cov.items()}, snaps, contacts, reason)


def error_metrics(distance_m: F, pos_err: F, yaw_err: F,
                  ev: EvalOptions | None = None) -> dict[str, Any]:
    """Tracking figures: convergence distance (first tick within the converge thresholds),
    mean / max errors after it, ``diverged`` (never converged or above ``diverge_pos_m``)."""
    ev = ev or EvalOptions()
    ok = (pos_err <= ev.converge_pos_m) & (yaw_err <= math.radians(ev.converge_yaw_deg))
    hit = np.flatnonzero(ok)
    if hit.size == 0:
        return {"converged": False, "convergence_distance_m": None, "mean_pos_err_m": None,
                "max_pos_err_m": float(pos_err.max()), "mean_yaw_err_deg": None,
                "max_yaw_err_deg": float(np.degrees(yaw_err.max())), "diverged": True,
                "final_pos_err_m": float(pos_err[-1])}
    k = int(hit[0])
    pe, ye = pos_err[k:], yaw_err[k:]
    return {"converged": True, "convergence_distance_m": float(distance_m[k]),
            "mean_pos_err_m": float(pe.mean()), "max_pos_err_m": float(pe.max()),
            "mean_yaw_err_deg": float(np.degrees(ye.mean())),
            "max_yaw_err_deg": float(np.degrees(ye.max())),
            "diverged": bool(pe.max() > ev.diverge_pos_m), "final_pos_err_m": float(pe[-1])}


def global_metrics(distance_m: F, pos_err: F, yaw_err: F,
                   ev: EvalOptions | None = None) -> dict[str, Any]:
    """Global localisation: the travel after which the error stays within the global
    thresholds to the end; converged if that is within ``global_window_m``."""
    ev = ev or EvalOptions()
    bad = (pos_err > ev.global_pos_m) | (yaw_err > math.radians(ev.global_yaw_deg))
    idx = np.flatnonzero(bad)
    k = 0 if idx.size == 0 else int(idx[-1]) + 1
    if k >= distance_m.size:
        return {"converged": False, "convergence_distance_m": None,
                "mean_pos_err_m": None, "mean_yaw_err_deg": None,
                "final_pos_err_m": float(pos_err[-1])}
    d = float(distance_m[k])
    return {"converged": d <= ev.global_window_m, "convergence_distance_m": d,
            "mean_pos_err_m": float(pos_err[k:].mean()),
            "mean_yaw_err_deg": float(np.degrees(yaw_err[k:].mean())),
            "final_pos_err_m": float(pos_err[-1])}


def _amcl_options(model: str, overrides: dict[str, Any]) -> AmclOptions:
    from ackernav.config import from_mapping

    data = {**overrides, "robot_model_type": MODEL_TYPES.get(model, model)}
    return from_mapping(AmclOptions, data, source="experiment localization", section="amcl")


def perturbed_estimate(rng: np.random.Generator, xy_m: float, yaw_rad: float
                       ) -> Callable[[Pose2D], Pose2D]:
    """A function adding one uniform draw within +-xy_m and +-yaw_rad to the true start."""
    dx, dy = rng.uniform(-xy_m, xy_m, 2)
    dyaw = rng.uniform(-yaw_rad, yaw_rad)
    return lambda p: Pose2D(p.x + float(dx), p.y + float(dy), float(wrap_angle(p.yaw + dyaw)))


def trial(spec: dict[str, Any]) -> dict[str, Any]:
    """One trial (picklable for ``run_batch``): ``kind`` tracking (every model on one drive)
    or global; returns the per-model metrics."""
    from ackernav.robot.profile import load_profile

    kind, route, seed = spec["kind"], spec["route"], int(spec["seed"])
    world, grid = scene_and_map(spec["scene"])
    profile = load_profile("hunter2")
    ev = EvalOptions(**spec.get("eval", {}))
    root = np.random.default_rng([seed, 7])
    init_rng, *filter_rngs = root.spawn(1 + len(spec["models"]))
    sources: dict[str, PoseSource] = {}
    for model, rng in zip(spec["models"], filter_rngs, strict=True):
        sources[model] = make_pose_source(
            "amcl", grid=grid, profile=profile, rng=rng,
            options=_amcl_options(model, spec.get("amcl", {})),
            global_localization=kind == "global")
    init = None if kind == "global" else perturbed_estimate(
        init_rng, float(spec["init_xy_m"]), math.radians(float(spec["init_yaw_deg"])))
    run = drive_route(world, route, sources, init, seed, float(spec["max_distance_m"]),
                      noise=spec.get("noise", "default"), laser=spec.get("laser", "utm30lx"),
                      profile=profile)
    out: dict[str, Any] = {"kind": kind, "scene": spec["scene"], "route": route, "seed": seed,
                           "distance_m": float(run.distance_m[-1]), "ticks": int(run.t_s.size),
                           "stop_reason": run.stop_reason, "contacts": run.contacts,
                           "models": {}}
    for model in spec["models"]:
        pos, yaw = run.errors(model)
        fn = global_metrics if kind == "global" else error_metrics
        out["models"][model] = fn(run.distance_m, pos, yaw, ev)
    return out


def experiment_specs(seeds: int | Sequence[int], max_distance_m: float,
                     global_distance_m: float, models: Sequence[str] = tuple(MODEL_TYPES),
                     amcl: dict[str, Any] | None = None, init_xy_m: float = 0.3,
                     init_yaw_deg: float = 10.0,
                     parts: Sequence[str] = OPEN_LOOP_PARTS) -> list[dict[str, Any]]:
    """The open-loop trials: ``motion_models`` (kind ``tracking``: routes 1-4 x seeds, every
    model on each drive, the first ``max_distance_m``) and ``global`` (each global scene x
    seeds, its routes alternating by seed). ``seeds``: N (seeds 0..N-1) or the seeds."""
    chosen = seed_tuple(seeds)
    if not (max_distance_m > 0.0 and global_distance_m > 0.0):
        raise ConfigError("max_distance_m and global_distance_m must be > 0")
    unknown = [m for m in models if m not in MODEL_TYPES]
    if unknown:
        raise ConfigError(f"models: unknown {unknown}; allowed: {', '.join(MODEL_TYPES)}")
    a = dict(EXPERIMENT_AMCL if amcl is None else amcl)
    # A different filter configuration or distance must not reuse old records.
    h = hashlib.sha1(json.dumps(a, sort_keys=True).encode()).hexdigest()[:8]
    specs: list[dict[str, Any]] = []
    if "motion_models" in parts:
        for route, scene in ROUTE_SCENES.items():
            specs += [{"trial_id": f"tracking:{route}:{seed}:d{max_distance_m:g}:a{h}",
                       "kind": "tracking", "scene": scene, "route": route, "seed": seed,
                       "models": list(models), "amcl": a, "max_distance_m": max_distance_m,
                       "init_xy_m": init_xy_m, "init_yaw_deg": init_yaw_deg}
                      for seed in chosen]
    if "global" in parts:
        for scene, routes in GLOBAL_SCENES.items():
            specs += [{"trial_id": f"global:{scene}:{seed}:d{global_distance_m:g}:a{h}",
                       "kind": "global", "scene": scene, "route": routes[seed % len(routes)],
                       "seed": seed, "models": ["ackermann"], "amcl": {**a, **GLOBAL_AMCL},
                       "max_distance_m": global_distance_m}
                      for seed in chosen]
    return specs


def _mean(values: Sequence[float | None]) -> float | None:
    v = [x for x in values if x is not None]
    return float(np.mean(v)) if v else None


def summarize(records: Sequence[dict[str, Any]], models: Sequence[str] = tuple(MODEL_TYPES)
              ) -> dict[str, Any]:
    """The open-loop parts: per motion model the means over trials (of the per-trial means
    after convergence) and diverged counts (``motion_models``), and the global convergence
    rate (``global``); ``open_loop_contacts``: of those drives. Parts with no trials are left
    out."""
    tr = [r for r in records if r.get("kind") == "tracking" and "error" not in r]
    gl = [r for r in records if r.get("kind") == "global" and "error" not in r]
    tracking: dict[str, Any] = {}
    for m in models:
        ms = [r["models"][m] for r in tr if m in r["models"]]
        if not ms:
            continue
        tracking[m] = {
            "mean_pos_err_m": _mean([x["mean_pos_err_m"] for x in ms]),
            "mean_yaw_err_deg": _mean([x["mean_yaw_err_deg"] for x in ms]),
            "max_pos_err_m": float(max(x["max_pos_err_m"] for x in ms)),
            "diverged_count": int(sum(bool(x["diverged"]) for x in ms)),
            "mean_convergence_distance_m": _mean([x["convergence_distance_m"] for x in ms]),
            "trials": len(ms),
            "per_route": {route: {
                "mean_pos_err_m": _mean([r["models"][m]["mean_pos_err_m"] for r in tr
                                         if r["route"] == route]),
                "mean_yaw_err_deg": _mean([r["models"][m]["mean_yaw_err_deg"] for r in tr
                                           if r["route"] == route]),
                "diverged_count": int(sum(bool(r["models"][m]["diverged"]) for r in tr
                                          if r["route"] == route))}
                for route in sorted({r["route"] for r in tr})},
        }
    out: dict[str, Any] = {"open_loop_contacts": int(sum(r.get("contacts", 0) for r in tr + gl))}
    if tracking:
        out["motion_models"] = tracking
    if gl:
        g = [r["models"]["ackermann"] for r in gl]
        by_scene = {s: [r["models"]["ackermann"] for r in gl if r["scene"] == s]
                    for s in sorted({r["scene"] for r in gl})}
        conv_d = [x["convergence_distance_m"] for x in g if x["converged"]]
        out["global"] = {
            "converged_rate": float(np.mean([bool(x["converged"]) for x in g])),
            "median_convergence_distance_m": float(np.median(conv_d)) if conv_d else None,
            "mean_pos_err_m": _mean([x["mean_pos_err_m"] for x in g if x["converged"]]),
            "trials": len(g),
            "per_scene": {s: float(np.mean([bool(x["converged"]) for x in v])) for s, v in
                          by_scene.items()},
        }
    return out


def suite_trial(spec: dict[str, Any]) -> dict[str, Any]:
    """Any trial of the suite (picklable): closed-loop ones by ``run_navigation``, the
    open-loop ones by :func:`trial`."""
    if spec["kind"] == "closed_loop":
        from ackernav.experiments.localization_loop import closed_loop_trial

        return closed_loop_trial(spec)
    return trial(spec)


def _parts(parts: Sequence[str]) -> tuple[str, ...]:
    chosen = tuple(dict.fromkeys(parts))
    unknown = [p for p in chosen if p not in PARTS]
    if unknown or not chosen:
        raise ConfigError(f"--parts: {', '.join(unknown) or 'nothing'} given; a comma list "
                          f"of {', '.join(PARTS)}")
    return chosen


def run_experiment(out_dir: str | Path, trials: int | None = None,
                   max_distance_m: float = 40.0, global_distance_m: float = 20.0,
                   workers: int | None = None, amcl: dict[str, Any] | None = None,
                   progress: bool = True, models: Sequence[str] = tuple(MODEL_TYPES),
                   seeds: str | Sequence[int] | None = None, parts: Sequence[str] = PARTS,
                   compare_tuned: bool = False, noise: str = "default",
                   closed_loop_routes: Mapping[str, str] | None = None,
                   closed_loop_max_time_s: float | None = None) -> dict[str, Any]:
    """Run (or resume) the suite into ``out_dir/results.jsonl`` and return its summary.

    ``closed_loop`` (the headline): the stack drives each route on its own AMCL estimate
    with its own AMCL options; ``compare_tuned`` adds ``closed_loop_tuned``, the same trials
    with ``EXPERIMENT_AMCL``'s laser model. ``motion_models`` and ``global`` are open loop
    (the robot drives on the truth) with ``amcl`` (default ``EXPERIMENT_AMCL``). ``trials``
    N runs seeds 0..N-1 (default ``DEFAULT_TRIALS``) of every part, ``seeds`` the given ones.
    ``closed_loop_routes`` (route -> scene, default routes 1-4) and ``closed_loop_max_time_s``
    (default: the navigation time budget) shrink the closed loop (tests).
    """
    from ackernav.experiments.batch import run_batch
    from ackernav.experiments.localization_loop import (
        CLOSED_LOOP_CONFIGS,
        closed_loop_block,
        closed_loop_specs,
    )

    chosen = resolve_seeds(trials, seeds, DEFAULT_TRIALS)
    chosen_parts = _parts(parts)
    ev = EvalOptions()
    configs = [c for c in CLOSED_LOOP_CONFIGS if c == "stack" or compare_tuned]
    loop_routes = dict(ROUTE_SCENES if closed_loop_routes is None else closed_loop_routes)
    specs: list[dict[str, Any]] = []
    if "closed_loop" in chosen_parts:
        for config in configs:
            specs += closed_loop_specs(config, loop_routes, chosen, noise, ev.diverge_pos_m,
                                       closed_loop_max_time_s)
    specs += experiment_specs(chosen, max_distance_m, global_distance_m, models, amcl,
                              parts=chosen_parts)
    records = run_batch(suite_trial, specs, out_dir, workers=workers, progress=progress)
    summary: dict[str, Any] = {}
    if "closed_loop" in chosen_parts:
        for config in configs:
            key = "closed_loop" if config == "stack" else f"closed_loop_{config}"
            summary[key] = closed_loop_block(
                [r for r, s in zip(records, specs, strict=True)
                 if s["kind"] == "closed_loop" and s["config"] == config], list(loop_routes))
    summary.update(summarize(records, models))
    summary.update({"pose_source": "amcl", "seeds": list(chosen), "trials": len(records),
                    "failed_trials": sum(1 for r in records if "error" in r)})
    summary["inputs"] = _inputs(chosen, chosen_parts, configs, max_distance_m,
                                global_distance_m, models, amcl, noise, ev, out_dir)
    if "closed_loop" in chosen_parts:
        summary["inputs"]["closed_loop_routes"] = loop_routes
        summary["inputs"]["closed_loop_max_time_s"] = closed_loop_max_time_s
    return summary


def _inputs(seeds: Sequence[int], parts: Sequence[str], configs: Sequence[str],
            max_distance_m: float, global_distance_m: float, models: Sequence[str],
            amcl: dict[str, Any] | None, noise: str, ev: EvalOptions,
            out_dir: str | Path) -> dict[str, Any]:
    """What each part measured, with the AMCL configuration of each figure."""
    from ackernav.experiments.localization_loop import (
        CLOSED_LOOP_CONFIGS,
        amcl_inputs,
        stack_amcl_options,
    )
    from ackernav.missions.stack import StackOptions

    a = dict(EXPERIMENT_AMCL if amcl is None else amcl)
    stack = StackOptions()
    out: dict[str, Any] = {"seeds": list(seeds), "parts": list(parts), "routes":
                           dict(ROUTE_SCENES), "noise": noise, "laser": "utm30lx",
                           "eval": {k: getattr(ev, k) for k in EvalOptions.__dataclass_fields__},
                           "out_dir": str(out_dir)}
    for config in configs if "closed_loop" in parts else ():
        key = "closed_loop" if config == "stack" else f"closed_loop_{config}"
        out[key] = {
            **amcl_inputs(stack_amcl_options(CLOSED_LOOP_CONFIGS[config]), True,
                          "estimate (the navigator's refined pose)"),
            "amcl_config": config, "amcl_overrides": dict(CLOSED_LOOP_CONFIGS[config]),
            "call": "ackernav.evaluation.navigation.run_navigation", "controller": "rpp",
            "pose_source": "amcl", "noise": noise,
            "pose_refinement": {"scan_refiner": stack.scan_refiner.enabled,
                                "pose_smoother": stack.pose_smoother.enabled},
            "distance": "the whole route (run_navigation has no distance limit; the time "
                        "budget is 3x the planned path at the nominal speed)",
            "start": "the true start perturbed +-0.2 m, +-5 deg; AMCL starts at the nominal "
                     "start with the stack's by-hand covariance",
            "diverged_above_m": ev.diverge_pos_m,
            "error_rms_m": "mean over trials of each trial's RMS position error over every "
                           "controller tick; error_max_m: the largest at any tick"}
    if "motion_models" in parts:
        out["motion_models"] = {
            **amcl_inputs(_amcl_options("ackermann", a), False, "truth"),
            "robot_model_type": {m: MODEL_TYPES[m] for m in models}, "amcl_overrides": a,
            "max_distance_m": max_distance_m, "speed_mps": DRIVE_SPEED_MPS,
            "control_rate_hz": CONTROL_RATE_HZ,
            "initial_pose_perturbation": "uniform +-0.3 m in x and y, +-10 deg; covariance "
                                         "diag(0.25, 0.25, (pi/12)^2) as Nav2's RViz default",
            "scan_match": "AmclOptions defaults: initial_pose_scan_match on"}
    if "global" in parts:
        g = _amcl_options("ackermann", {**a, **GLOBAL_AMCL})
        out["global"] = {**amcl_inputs(g, False, "truth"),
                         "global_localization_max_particles":
                             g.global_localization_max_particles,
                         "amcl_overrides": {**a, **GLOBAL_AMCL},
                         "scenes": {k: list(v) for k, v in GLOBAL_SCENES.items()},
                         "global_distance_m": global_distance_m,
                         "scan_match": "global_localization_scan_match on"}
    return out
