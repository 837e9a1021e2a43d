"""Read experiment run folders (``results.jsonl``, ``batch.json``, ``summary.json``) and
name their experiment: ``parking``, ``parking_sweep``, ``avoidance``, ``lab`` or
``localization``; each has its outcome classes, success rule, factors and re-run command."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ackernav.errors import ConfigError
from ackernav.evaluation.outcome import OUTCOME_CLASSES
from ackernav.experiments.batch import BATCH_FILE, RESULTS_FILE, read_results
from ackernav.experiments.thesis import AVOIDANCE_CLASSES

__all__ = ["KINDS", "Run", "classes_of", "load_run", "load_runs", "outcome_of", "spec_of"]

#: Per experiment: its outcome classes (best last for parking, best first for navigation).
KINDS: dict[str, tuple[str, ...]] = {
    "parking": OUTCOME_CLASSES,
    "parking_sweep": OUTCOME_CLASSES,
    "avoidance": AVOIDANCE_CLASSES,
    "lab": AVOIDANCE_CLASSES,
    "localization": ("ok", "diverged", "error"),
}
#: The classes counted as a success (a ``none_found_ok`` parking trial is one).
SUCCESS: dict[str, frozenset[str]] = {
    "parking": frozenset({"correct", "none_found_ok"}),
    "parking_sweep": frozenset({"correct", "none_found_ok"}),
    "avoidance": frozenset({"reached_clean", "reached_after_stop", "reached_after_recovery"}),
    "lab": frozenset({"reached_clean", "reached_after_stop", "reached_after_recovery"}),
    "localization": frozenset({"ok"}),
}


@dataclass(frozen=True)
class Run:
    """One run folder: its experiment, its records (the latest line of each trial, in file
    order), its summary and the lines that could not be read."""

    path: Path
    kind: str
    records: tuple[dict[str, Any], ...]
    summary: Mapping[str, Any] = field(default_factory=dict)
    skipped: tuple[str, ...] = ()

    @property
    def name(self) -> str:
        """The folder's name."""
        return self.path.name or str(self.path)


def spec_of(record: Mapping[str, Any]) -> dict[str, Any]:
    """The settings a record keeps (``spec``; empty for records of older versions)."""
    spec = record.get("spec")
    return dict(spec) if isinstance(spec, Mapping) else {}


def _kind_of(fn: str, records: Sequence[Mapping[str, Any]]) -> str | None:
    spec = next((spec_of(r) for r in records if spec_of(r)), {})
    first = records[0] if records else {}
    if fn.endswith(":suite_trial") or "kind" in spec or "kind" in first:
        return "localization"
    if fn.endswith(":parking_trial") or "sweep_length_m" in spec or "method" in first:
        return "parking_sweep" if spec.get("sweep_length_m") is not None or \
            first.get("sweep_length_m") is not None else "parking"
    if fn.endswith(":navigation_trial") or "stack" in spec or "reached" in first:
        scene = spec.get("scene", first.get("scene", first.get("scenario")))
        return "lab" if scene == "lab_236" else "avoidance"
    return None


def load_run(path: str | Path) -> Run:
    """A run folder; a line that is not a record is skipped and named in ``skipped``."""
    p = Path(path)
    results = p / RESULTS_FILE
    if not p.is_dir():
        raise ConfigError(f"{p}: not a run folder (expected a folder with {RESULTS_FILE})")
    if not results.is_file():
        raise ConfigError(f"{p}: no {RESULTS_FILE}; run an `ackernav experiments ...` "
                          "command with -o there first")
    lines, bad = read_results(results)
    latest = {r["trial_id"]: r for r in lines}
    records = tuple(latest.values())
    if not records:
        raise ConfigError(f"{results}: no trial records" + (f" ({bad[0]})" if bad else ""))
    meta = _json(p / BATCH_FILE)
    kind = _kind_of(str(meta.get("trial_fn", "")), records)
    if kind is None:
        raise ConfigError(f"{p}: cannot tell which experiment made it (no {BATCH_FILE} "
                          f"trial_fn and unknown record keys); known: {', '.join(KINDS)}")
    return Run(p, kind, records, _json(p / "summary.json"), tuple(bad))


def _json(path: Path) -> dict[str, Any]:
    if not path.is_file():
        return {}
    try:
        value = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: not valid JSON ({exc})") from None
    return value if isinstance(value, dict) else {}


def load_runs(paths: Sequence[str | Path]) -> list[Run]:
    """One or more run folders of the same experiment (two: before and after)."""
    if not paths:
        raise ConfigError("report: give at least one run folder")
    runs = [load_run(p) for p in paths]
    kinds = {r.kind for r in runs}
    if len(kinds) > 1:
        named = ", ".join(f"{r.path} is {r.kind}" for r in runs)
        raise ConfigError(f"report: run folders of different experiments ({named}); give "
                          "folders of one experiment")
    return runs


def outcome_of(kind: str, record: Mapping[str, Any]) -> str:
    """A record's class: its ``outcome``; a trial that raised is ``failed`` (navigation) or
    ``error``; localization trials are ``ok`` or ``diverged``."""
    if kind == "localization":
        if "error" in record:
            return "error"
        return "diverged" if any(bool(v) for k, v in record.items()
                                 if k.endswith("diverged")) else "ok"
    out = record.get("outcome")
    if isinstance(out, str) and out in KINDS[kind]:
        return out
    return "failed" if kind in ("avoidance", "lab") else "error"


def classes_of(kind: str) -> tuple[str, ...]:
    """The classes a report counts for ``kind`` (with ``error`` for trials that raised)."""
    base = KINDS[kind]
    return base if "error" in base or "failed" in base else (*base, "error")
