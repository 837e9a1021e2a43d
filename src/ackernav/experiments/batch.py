"""Run seeded trials over local processes, appending each record to ``results.jsonl`` as it
finishes; specs already there (by ``trial_id``) are skipped, so an interrupted batch resumes.

``trial_fn(spec) -> dict`` must be picklable (a module-level function). A trial that raises
is recorded with ``error`` (its type and message) rather than stopping the batch. A spec's
``seed`` is copied into its record (unless the trial set one), so every line names its seed.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import traceback
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from ackernav.errors import ConfigError
from ackernav.io import append_jsonl, read_jsonl, repair_jsonl
from ackernav.progress import Progress

__all__ = ["RESULTS_FILE", "run_batch"]

RESULTS_FILE = "results.jsonl"
TrialFn = Callable[[dict[str, Any]], dict[str, Any]]


def _call(job: tuple[TrialFn, dict[str, Any]]) -> dict[str, Any]:
    fn, spec = job
    try:
        record = dict(fn(spec))
    except Exception as exc:  # recorded, not raised: one bad trial must not end the batch
        record = {"error": f"{type(exc).__name__}: {exc}",
                  "traceback": traceback.format_exc(limit=5)}
    record["trial_id"] = spec["trial_id"]
    if "seed" in spec:  # every record names its seed, a trial that raised included
        record.setdefault("seed", spec["seed"])
    return record


def _check_specs(specs: list[dict[str, Any]]) -> None:
    seen: set[Any] = set()
    for i, spec in enumerate(specs):
        if "trial_id" not in spec:
            raise ConfigError(f"trial_specs[{i}]: missing key 'trial_id'")
        if spec["trial_id"] in seen:
            raise ConfigError(f"trial_specs[{i}]: duplicate trial_id {spec['trial_id']!r}")
        seen.add(spec["trial_id"])


def _context() -> mp.context.BaseContext:
    methods = mp.get_all_start_methods()
    return mp.get_context("fork" if "fork" in methods else "spawn")


def run_batch(trial_fn: TrialFn, trial_specs: list[dict[str, Any]], out_dir: str | Path,
              workers: int | None = None, progress: bool = True) -> list[dict[str, Any]]:
    """Run every spec not yet in ``out_dir/results.jsonl``; return all records in spec order.

    ``workers`` defaults to all cores; 1 runs in this process. Ctrl-C stops the workers and
    leaves a valid results file (each record is a whole, flushed line).
    """
    if workers is not None and workers < 1:
        raise ConfigError(f"--workers: must be a whole number >= 1 (processes), got {workers}")
    _check_specs(trial_specs)
    path = Path(out_dir) / RESULTS_FILE
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    # A kill mid-write leaves a torn last line: cut it (its trial runs again), so the next
    # record does not land on the same line and make both unreadable.
    repair_jsonl(path)
    done = {r["trial_id"]: r for r in read_jsonl(path) if isinstance(r, dict) and
            "trial_id" in r}
    todo = [s for s in trial_specs if s["trial_id"] not in done]
    n = workers if workers is not None else (os.cpu_count() or 1)
    n = max(1, min(n, len(todo))) if todo else 1
    with Progress(len(trial_specs), "trials", enabled=None if progress else False) as bar:
        bar.update(len(trial_specs) - len(todo))
        for record in _results(trial_fn, todo, n):
            append_jsonl(path, record)
            done[record["trial_id"]] = record
            bar.update(note=str(record["trial_id"]))
    return [done[s["trial_id"]] for s in trial_specs if s["trial_id"] in done]


def _results(trial_fn: TrialFn, todo: list[dict[str, Any]],
             workers: int) -> Iterator[dict[str, Any]]:
    if workers == 1:
        for spec in todo:
            yield _call((trial_fn, spec))
        return
    pool = _context().Pool(workers)
    try:
        yield from pool.imap_unordered(_call, [(trial_fn, s) for s in todo])
        pool.close()
    except BaseException:
        pool.terminate()
        raise
    finally:
        pool.join()
