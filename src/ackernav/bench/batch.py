"""``ackernav bench batch``: what each batch backend costs per trial on top of the trial
itself: trials that burn a fixed CPU time run through ``run_batch`` (results file, records,
progress off) on each backend; the overhead is the worker time not spent in trials."""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Any

NAME = "batch"
HELP = "overhead per trial of the local and Ray batch backends (fixed-CPU-time trials)"

__all__ = ["HELP", "NAME", "add_arguments", "busy_trial", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Benchmark options."""
    parser.add_argument("--trials", type=int, default=200, help="trials per backend")
    parser.add_argument("--work-ms", type=float, default=50.0,
                        help="CPU time each trial burns (ms)")
    parser.add_argument("--workers", type=int, default=2, help="processes / Ray CPUs")
    parser.add_argument("--backends", default="local,ray", help="comma list of local, ray")
    parser.add_argument("--cost", default="",
                        help="instead: CPU seconds, wall and peak memory of one trial (seed 0) "
                             f"of each listed experiment ({', '.join(COST_EXPERIMENTS)}), "
                             "each in a fresh process")


#: The experiments ``--cost`` knows, each with the trial it times (seed 0).
COST_EXPERIMENTS = ("parking", "parking_sweep", "avoidance", "lab", "localization_tracking",
                    "localization_closed_loop")


def _cost_spec(name: str) -> tuple[Any, dict[str, Any]]:
    """(trial function, spec) of one seed-0 trial of ``name`` with the defaults."""
    if name == "parking":
        from ackernav.experiments.parking import EXPERIMENTS, parking_trial, trial_specs

        return parking_trial, trial_specs({"empty_left": EXPERIMENTS["empty_left"]},
                                          ["planned"], [0], "amcl", "default")[0]
    if name == "parking_sweep":
        from ackernav.experiments.parking import parking_trial

        return parking_trial, {"trial_id": "sweep", "sweep_length_m": 2.125, "depth_m": 1.0,
                               "side": "right", "method": "planned", "pose_source": "amcl",
                               "noise": "default", "seed": 0}
    if name == "avoidance":
        from ackernav.experiments import avoidance
        from ackernav.experiments.thesis import AVOIDANCE_ROUTES

        return avoidance.navigation_trial, avoidance.trial_specs(
            {"route1": AVOIDANCE_ROUTES["route1"]}, ["rpp"], [0], "amcl", "default")[0]
    if name == "lab":
        from ackernav.experiments.avoidance import navigation_trial
        from ackernav.experiments.lab import lab_specs

        return navigation_trial, lab_specs([0], ("rpp",), "amcl", "default")[0]
    from ackernav.experiments.localization import suite_trial

    if name == "localization_tracking":
        from ackernav.experiments.localization import experiment_specs

        return suite_trial, experiment_specs([0], 40.0, 20.0, parts=("motion_models",))[0]
    if name == "localization_closed_loop":
        from ackernav.experiments.localization import ROUTE_SCENES, EvalOptions
        from ackernav.experiments.localization_loop import closed_loop_specs

        return suite_trial, closed_loop_specs("stack", {"route1": ROUTE_SCENES["route1"]},
                                              [0], "default", EvalOptions().diverge_pos_m)[0]
    from ackernav.errors import ConfigError

    raise ConfigError(f"--cost: unknown {name!r}; one of {', '.join(COST_EXPERIMENTS)}")


def _timed(name: str) -> dict[str, Any]:
    """Run one trial of ``name`` here (a fresh worker process) and time it."""
    import resource

    fn, spec = _cost_spec(name)
    c0, t0 = time.process_time(), time.perf_counter()
    record = fn(spec)
    return {"cpu_s": time.process_time() - c0, "wall_s": time.perf_counter() - t0,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
            "outcome": record.get("outcome", record.get("kind")),
            "trials_per_core_hour": 3600.0 / max(time.process_time() - c0, 1e-9)}


def _costs(names: list[str]) -> dict[str, Any]:
    import multiprocessing as mp

    for name in names:
        _cost_spec(name)          # an unknown name fails before anything runs
    out = {}
    for name in names:
        with mp.get_context("spawn").Pool(1) as pool:   # a fresh process: its own peak RSS
            out[name] = pool.apply(_timed, (name,))
    return out


def busy_trial(spec: dict[str, Any]) -> dict[str, Any]:
    """Burn ``work_ms`` of this process's CPU time; return how many loop turns it took."""
    end = time.process_time() + spec["work_ms"] / 1000.0
    turns = 0
    while time.process_time() < end:
        turns += 1
    return {"turns": turns}


def _one(name: str, specs: list[dict[str, Any]], workers: int) -> dict[str, Any]:
    from ackernav.experiments.backends import make_backend
    from ackernav.experiments.batch import run_batch

    backend = make_backend(name)
    startup_s = 0.0
    ray: Any = None
    if name == "ray":   # started apart, so the batch time is the per-trial cost only
        import ray

        t0 = time.perf_counter()
        ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False,
                 object_store_memory=128 * 2**20)
        startup_s = time.perf_counter() - t0
    try:
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            records = run_batch(busy_trial, specs, Path(tmp), workers=workers,
                                progress=False, backend=backend)
            wall = time.perf_counter() - t0
    finally:
        if ray is not None:
            ray.shutdown()
    work_s = sum(s["work_ms"] for s in specs) / 1000.0
    n = len(specs)
    return {"batch_wall_s": wall, "startup_s": startup_s,
            "overhead_per_trial_ms": (wall * workers - work_s) / n * 1000.0,
            "errors": sum(1 for r in records if "error" in r), "trials": len(records)}


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Time each backend; return the summary."""
    from ackernav.bench._calib import calib_ms
    from ackernav.errors import ConfigError

    if args.cost:
        names = [n for n in args.cost.split(",") if n]
        return {"trial_cost": _costs(names),
                "inputs": {"experiments": names, "seed": 0, "options": "the defaults "
                           "(amcl, default noise); parking empty_left planned, sweep 2.125 m, "
                           "avoidance route1 rpp, lab rpp, localization route1",
                           "cpu_s": "process CPU time of the first trial in a fresh "
                           "process (its lazy imports and numba cache loading included: an "
                           "upper bound for later trials)"},
                "calib_ms": calib_ms()}
    if args.trials < 1 or args.workers < 1 or not args.work_ms > 0:
        raise ConfigError("--trials, --workers: >= 1; --work-ms: > 0")
    names = [b for b in args.backends.split(",") if b]
    specs = [{"trial_id": i, "work_ms": args.work_ms} for i in range(args.trials)]
    results = {name: _one(name, specs, args.workers) for name in names}
    return {"backends": results,
            "inputs": {"trials": args.trials, "work_ms": args.work_ms,
                       "workers": args.workers, "trial": "busy loop of work_ms CPU time",
                       "overhead": "(batch wall x workers - trials x work) / trials"},
            "calib_ms": calib_ms()}
