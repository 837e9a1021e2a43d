"""Localisation in the loop: drive a route in the simulator and score pose sources against the
ground truth; the ``experiments localization`` suite built on it.

One drive feeds every pose source the same odometry and scans (20 Hz ticks), so the motion
models are compared on identical data. The route follower steers on the ground truth by
default (``drive_on="truth"``), so a poor estimate cannot change the path the others see;
``drive_on="estimate"`` closes the loop on the first source instead.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.errors import ConfigError
from ackernav.geometry.se2 import Pose2D, wrap_angle
from ackernav.localization.options import AmclOptions
from ackernav.localization.pose_source import AmclPoseSource, PoseSource, make_pose_source
from ackernav.maps.grid import OccupancyGrid

__all__ = [
    "EXPERIMENT_AMCL",
    "GLOBAL_AMCL",
    "GLOBAL_SCENES",
    "MODEL_TYPES",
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
                drive_on: str = "truth", speed_mps: float = 0.5,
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
    max_ticks = int(math.ceil(3.0 * max_distance_m / speed_mps / 0.05)) + 200
    for _ in range(max_ticks):
        cmd = follower.command(steer_pose)
        if follower.done:
            reason = "goal"
            break
        prev = info.true_pose
        obs, info = sim.step(cmd, 0.05)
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


def experiment_specs(trials: int, max_distance_m: float, global_distance_m: float,
                     models: Sequence[str] = tuple(MODEL_TYPES),
                     amcl: dict[str, Any] | None = None, init_xy_m: float = 0.3,
                     init_yaw_deg: float = 10.0) -> list[dict[str, Any]]:
    """Tracking trials (routes 1-4 x ``trials``, every model on each) and global trials
    (``trials`` per global scene, its routes alternating)."""
    if trials < 1:
        raise ConfigError(f"trials: {trials} must be >= 1")
    if not (max_distance_m > 0.0 and global_distance_m > 0.0):
        raise ConfigError("max_distance_m and global_distance_m must be > 0")
    unknown = [m for m in models if m not in MODEL_TYPES]
    if unknown:
        raise ConfigError(f"models: unknown {unknown}; allowed: {', '.join(MODEL_TYPES)}")
    a = dict(EXPERIMENT_AMCL if amcl is None else amcl)
    # A different filter configuration or distance must not reuse old records.
    h = hashlib.sha1(json.dumps(a, sort_keys=True).encode()).hexdigest()[:8]
    tag = f"d{max_distance_m:g}-a{h}"
    specs: list[dict[str, Any]] = []
    for route, scene in ROUTE_SCENES.items():
        for k in range(trials):
            specs.append({"trial_id": f"tracking-{route}-{k}-{tag}", "kind": "tracking",
                          "scene": scene, "route": route, "seed": 1000 + k,
                          "models": list(models), "amcl": a, "max_distance_m": max_distance_m,
                          "init_xy_m": init_xy_m, "init_yaw_deg": init_yaw_deg})
    for scene, routes in GLOBAL_SCENES.items():
        for k in range(trials):
            specs.append({"trial_id": f"global-{scene}-{k}-d{global_distance_m:g}-a{h}",
                          "kind": "global", "scene": scene, "route": routes[k % len(routes)],
                          "seed": 5000 + k, "models": ["ackermann"],
                          "amcl": {**a, **GLOBAL_AMCL},
                          "max_distance_m": global_distance_m})
    return specs


def _mean(values: Sequence[float | None]) -> float | None:
    v = [x for x in values if x is not None]
    return float(np.mean(v)) if v else None


def summarize(records: Sequence[dict[str, Any]], models: Sequence[str] = tuple(MODEL_TYPES)
              ) -> dict[str, Any]:
    """The suite's summary: per model the means over trials (of the per-trial means after
    convergence), diverged counts, and the global convergence rate."""
    errors = [r for r in records if "error" in r]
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
    g = [r["models"]["ackermann"] for r in gl]
    by_scene = {s: [r["models"]["ackermann"] for r in gl if r["scene"] == s]
                for s in sorted({r["scene"] for r in gl})}
    conv_d = [x["convergence_distance_m"] for x in g if x["converged"]]
    glob = {
        "converged_rate": float(np.mean([bool(x["converged"]) for x in g])) if g else None,
        "median_convergence_distance_m": float(np.median(conv_d)) if conv_d else None,
        "mean_pos_err_m": _mean([x["mean_pos_err_m"] for x in g if x["converged"]]),
        "trials": len(g),
        "per_scene": {s: float(np.mean([bool(x["converged"]) for x in v])) for s, v in
                      by_scene.items()},
    }
    return {"tracking": tracking, "global": glob, "pose_source": "amcl",
            "trials": len(tr) + len(gl), "failed_trials": len(errors),
            "contacts": int(sum(r.get("contacts", 0) for r in tr + gl))}


def run_experiment(out_dir: str | Path, trials: int = 20, max_distance_m: float = 40.0,
                   global_distance_m: float = 20.0, workers: int | None = None,
                   amcl: dict[str, Any] | None = None, progress: bool = True,
                   models: Sequence[str] = tuple(MODEL_TYPES)) -> dict[str, Any]:
    """Run (or resume) the suite into ``out_dir/results.jsonl`` and return its summary."""
    from ackernav.experiments.batch import run_batch

    specs = experiment_specs(trials, max_distance_m, global_distance_m, models, amcl)
    records = run_batch(trial, specs, out_dir, workers=workers, progress=progress)
    summary = summarize(records, models)
    summary["inputs"] = {
        "routes": dict(ROUTE_SCENES), "global_scenes": {k: list(v) for k, v in
                                                        GLOBAL_SCENES.items()},
        "trials_per_route": trials, "max_distance_m": max_distance_m,
        "global_distance_m": global_distance_m, "noise": "default", "laser": "utm30lx",
        "amcl": dict(EXPERIMENT_AMCL if amcl is None else amcl), "global_amcl": GLOBAL_AMCL,
        "initial_pose_perturbation": "uniform +-0.3 m in x and y, +-10 deg; covariance "
                                     "diag(0.25, 0.25, (pi/12)^2) as Nav2's RViz default",
        "scan_match": "AmclOptions defaults: initial_pose_scan_match and "
                      "global_localization_scan_match on (correlative seeding, "
                      "ackernav.localization.scan_seed)",
        "drive_on": "truth", "speed_mps": 0.5, "control_rate_hz": 20,
        "eval": {k: getattr(EvalOptions(), k) for k in EvalOptions.__dataclass_fields__},
        "out_dir": str(out_dir)}
    return summary
