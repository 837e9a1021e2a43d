"""Run seeded trials on a backend (local processes or Ray, ``backends.py``), appending each
record to ``results.jsonl`` as it finishes; a rerun in the same folder resumes.

``trial_fn(spec) -> dict`` must be picklable (a module-level function) and a pure function
of its spec. The runner adds to every record its ``trial_id``, its ``seed`` (unless the
trial set one), ``attempts`` and ``spec`` (the spec less its id: the settings that made
it). On resume:

- a trial whose last record has no error is kept, if its recorded spec equals the new
  one; a differing spec is refused, naming the trial and the settings that differ (a run
  folder holds one set of settings, so its summary never claims settings it did not run);
- a trial that raised (``error``) runs again; inside one run a trial that raises, or whose
  Ray worker dies, is retried once and recorded with its error if it fails again;
- a torn last line (a kill mid-write) is cut, and a line that is not JSON is reported with
  its line number and left in place (its trial runs again).

A trial's latest line wins; ``batch.json`` records what ran the batch and its trial
function, so ``ackernav report`` knows the experiment.
"""

from __future__ import annotations

import json
import sys
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from ackernav.errors import ConfigError
from ackernav.experiments.backends import Backend, current_backend
from ackernav.io import append_jsonl, dumps, repair_jsonl, write_json
from ackernav.progress import Progress

__all__ = ["BATCH_FILE", "RESULTS_FILE", "read_results", "run_batch", "spec_settings"]

RESULTS_FILE = "results.jsonl"
BATCH_FILE = "batch.json"
TrialFn = Callable[[dict[str, Any]], dict[str, Any]]
#: Attempts per trial in one run: the first and one retry.
MAX_ATTEMPTS = 2
#: Differing settings named in a refused resume, at most.
_SHOWN_DIFFS = 4


def _call(job: tuple[TrialFn, dict[str, Any]]) -> dict[str, Any]:
    """Run one trial (in a worker), retrying once if it raises."""
    fn, spec = job
    record: dict[str, Any] = {}
    for attempt in range(1, MAX_ATTEMPTS + 1):
        try:
            record = dict(fn(spec))
        except Exception as exc:  # recorded, not raised: one bad trial must not end the batch
            record = {"error": f"{type(exc).__name__}: {exc}",
                      "traceback": traceback.format_exc(limit=5)}
        record["attempts"] = attempt
        if "error" not in record:
            break
    record["trial_id"] = spec["trial_id"]
    return record


def _worker_died(job: tuple[TrialFn, dict[str, Any]], exc: BaseException) -> dict[str, Any]:
    """The record of a trial whose worker died twice (the backend retried it once)."""
    first = str(exc).strip().splitlines()
    return {"error": f"{type(exc).__name__}: {first[0] if first else 'worker died'}",
            "attempts": MAX_ATTEMPTS, "trial_id": job[1]["trial_id"]}


def spec_settings(spec: dict[str, Any]) -> dict[str, Any]:
    """The spec less its ``trial_id``, as it reads back from JSON (tuples as lists)."""
    out: dict[str, Any] = json.loads(dumps({k: v for k, v in spec.items()
                                            if k != "trial_id"}))
    return out


def _finish(record: dict[str, Any], spec: dict[str, Any]) -> dict[str, Any]:
    record["trial_id"] = spec["trial_id"]
    if "seed" in spec:  # every record names its seed, a trial that raised included
        record.setdefault("seed", spec["seed"])
    record["spec"] = spec_settings(spec)
    return record


def _check_specs(specs: list[dict[str, Any]]) -> None:
    seen: set[Any] = set()
    for i, spec in enumerate(specs):
        if "trial_id" not in spec:
            raise ConfigError(f"trial_specs[{i}]: missing key 'trial_id'")
        if spec["trial_id"] in seen:
            raise ConfigError(f"trial_specs[{i}]: duplicate trial_id {spec['trial_id']!r}")
        seen.add(spec["trial_id"])


def read_results(path: str | Path) -> tuple[list[dict[str, Any]], list[str]]:
    """Records of a results file in file order, and one message per line that is not a JSON
    object (``FILE line N: ...``); blank lines are skipped silently."""
    p = Path(path)
    if not p.exists():
        return [], []
    records: list[dict[str, Any]] = []
    bad: list[str] = []
    with p.open("rb") as fh:
        for no, raw in enumerate(fh, start=1):
            if not raw.strip():
                continue
            try:
                value = json.loads(raw)
            except (json.JSONDecodeError, UnicodeDecodeError) as exc:
                bad.append(f"{p} line {no}: not a JSON record ({exc}); skipped, kept in "
                           "the file")
                continue
            if not isinstance(value, dict) or "trial_id" not in value:
                bad.append(f"{p} line {no}: not a trial record (no trial_id); skipped")
                continue
            records.append(value)
    return records, bad


def _diff(old: Any, new: dict[str, Any]) -> list[str]:
    if not isinstance(old, dict):
        return ["(no settings recorded: written by an older ackernav)"]
    keys = sorted(set(old) | set(new))
    return [f"{k}: {old.get(k, '(unset)')!r} -> {new.get(k, '(unset)')!r}" for k in keys
            if old.get(k) != new.get(k) or (k in old) != (k in new)]


def _check_settings(path: Path, done: dict[Any, dict[str, Any]],
                    specs: Sequence[dict[str, Any]]) -> None:
    """Refuse a resume whose specs differ from those the folder's records were run with."""
    clashes = []
    for spec in specs:
        old = done.get(spec["trial_id"])
        if old is None:
            continue
        diffs = _diff(old.get("spec"), spec_settings(spec))
        if diffs:
            clashes.append((spec["trial_id"], diffs))
    if clashes:
        tid, diffs = clashes[0]
        more = f" (and {len(clashes) - 1} more trials)" if len(clashes) > 1 else ""
        raise ConfigError(f"{path}: trial {tid!r} was run with other settings{more}: "
                          f"{'; '.join(diffs[:_SHOWN_DIFFS])}; use another -o folder, or the "
                          "settings the folder was run with")


def _fn_name(fn: TrialFn) -> str:
    return f"{getattr(fn, '__module__', '?')}:{getattr(fn, '__qualname__', repr(fn))}"


def check_workers(workers: int | None) -> None:
    """A clear error for fewer than one worker (before any map is built or trial run)."""
    if workers is not None and workers < 1:
        raise ConfigError(f"--workers: must be a whole number >= 1 (processes), got {workers}")


def run_batch(trial_fn: TrialFn, trial_specs: list[dict[str, Any]], out_dir: str | Path,
              workers: int | None = None, progress: bool = True,
              backend: Backend | None = None) -> list[dict[str, Any]]:
    """Run every spec not yet done in ``out_dir/results.jsonl``; return all records in spec
    order.

    ``workers``: processes (local) or CPUs (Ray); default all cores of this machine, or of
    the cluster. ``backend`` defaults to the current one (``backends.use_backend``; local
    processes outside any). Ctrl-C stops the workers and leaves a valid results file (each
    record is a whole, flushed line).
    """
    check_workers(workers)
    _check_specs(trial_specs)
    chosen = backend if backend is not None else current_backend()
    out = Path(out_dir)
    path = out / RESULTS_FILE
    out.mkdir(parents=True, exist_ok=True)
    # A kill mid-write leaves a torn last line: cut it (its trial runs again), so the next
    # record does not land on the same line and make both unreadable.
    torn = repair_jsonl(path)
    if torn:
        print(f"ackernav: {path}: cut a torn last line ({torn} bytes, an interrupted write); "
              "its trial runs again", file=sys.stderr)
    records, bad = read_results(path)
    for message in bad:
        print(f"ackernav: {message}", file=sys.stderr)
    done = {r["trial_id"]: r for r in records}  # the latest line of a trial wins
    _check_settings(path, done, trial_specs)
    todo = [s for s in trial_specs if s["trial_id"] not in done or "error" in done[s["trial_id"]]]
    n = chosen.workers(workers, len(todo)) if todo else 1
    write_json(out / BATCH_FILE, {"trial_fn": _fn_name(trial_fn), **chosen.describe(),
                                  "workers": n, "trials": len(trial_specs),
                                  "results": RESULTS_FILE})
    by_id = {s["trial_id"]: s for s in todo}
    with Progress(len(trial_specs), "trials", enabled=None if progress else False) as bar:
        bar.update(len(trial_specs) - len(todo))
        jobs = [(trial_fn, s) for s in todo]
        for result in chosen.map_unordered(_call, jobs, n, _worker_died):
            record = _finish(result, by_id[result["trial_id"]])
            append_jsonl(path, record)
            done[record["trial_id"]] = record
            bar.update(note=str(record["trial_id"]))
    return [done[s["trial_id"]] for s in trial_specs if s["trial_id"] in done]
