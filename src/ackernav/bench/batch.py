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
