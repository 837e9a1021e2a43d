"""Thumbnails of the worst trials: each is re-run from the settings its record keeps (a
trial is a pure function of its spec), writing a run folder (``summary.json``,
``trace.npz``, ``run.png``) under ``RUN_DIR/traces/``, reused by later reports; and the
command line that re-runs it."""

from __future__ import annotations

import json
import re
import shlex
from collections.abc import Mapping
from pathlib import Path
from typing import Any

__all__ = ["TRACES_DIR", "rerun_command", "rerun_outcome", "trace_folder"]

TRACES_DIR = "traces"


def _slug(trial_id: Any) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", str(trial_id))[:120]


def _seeds(seed: Any) -> str:
    return f"{int(seed)}:{int(seed) + 1}"


def rerun_command(kind: str, record: Mapping[str, Any]) -> str | None:
    """The ``ackernav`` command that re-runs this one trial (same spec, so the same
    outcome), or None where the record does not keep its settings."""
    spec = record.get("spec")
    if not isinstance(spec, Mapping) or "seed" not in spec:
        return None
    out = f"runs/rerun/{_slug(record['trial_id'])}"
    args: list[str]
    if kind == "parking":
        args = ["ackernav", "park", str(spec["scene"]), "--side", str(spec["side"]),
                "--method", str(spec["method"]), "--pose-source", str(spec["pose_source"]),
                "--noise", str(spec["noise"]), "--profile", str(spec.get("profile", "hunter2")),
                "--seed", str(spec["seed"])]
        if spec.get("max_time_s") is not None:
            args += ["--max-time-s", str(spec["max_time_s"])]
    elif kind == "parking_sweep":
        args = ["ackernav", "experiments", "parking", "--sweep", "--seeds",
                _seeds(spec["seed"]), "--pose-source", str(spec["pose_source"]),
                "--noise", str(spec["noise"])]
        if spec.get("max_time_s") is not None:
            args += ["--max-time-s", str(spec["max_time_s"])]
    elif kind in ("avoidance", "lab"):
        raw = spec.get("stack")
        stack: Mapping[str, Any] = raw if isinstance(raw, Mapping) else {}
        config = str(spec.get("config", "rpp"))
        # The thesis's rpp_thesis is no --controller choice: avoidance always runs it
        # beside rpp, lab with --baseline.
        args = ["ackernav", "experiments", kind, "--seeds", _seeds(spec["seed"]),
                "--controller", "rpp" if config == "rpp_thesis" else config,
                "--pose-source", str(stack.get("pose_source", "amcl")),
                "--noise", str(stack.get("noise", "default"))]
        if kind == "avoidance":
            args += ["--routes", str(spec.get("route"))]
        elif config == "rpp_thesis":
            args.append("--baseline")
        if spec.get("max_time_s") is not None:
            args += ["--max-time-s", str(spec["max_time_s"])]
    else:
        args = ["ackernav", "experiments", "localization", "--seeds", _seeds(spec["seed"])]
    return shlex.join([*args, "-o", out])


def trace_folder(run_dir: Path, kind: str, record: Mapping[str, Any],
                 rerun: bool) -> Path | None:
    """The run folder of this trial's re-run (with ``run.png``): the cached one, or (with
    ``rerun``) a new one; None where the experiment has no trajectory or no settings."""
    spec = record.get("spec")
    if kind not in ("parking", "parking_sweep", "avoidance", "lab") or \
            not isinstance(spec, Mapping):
        return None
    folder = run_dir / TRACES_DIR / _slug(record["trial_id"])
    if (folder / "run.png").is_file() and (folder / "summary.json").is_file():
        return folder
    if not rerun:
        return None
    full = {**spec, "trial_id": record["trial_id"]}
    if kind in ("parking", "parking_sweep"):
        from ackernav.evaluation.parking import run_parking
        from ackernav.experiments.parking import parking_request

        run_parking(parking_request(full), out_dir=folder)
    else:
        from ackernav.evaluation.navigation import run_navigation
        from ackernav.experiments.avoidance import navigation_request

        run_navigation(navigation_request(full), out_dir=folder)
    return folder


def rerun_outcome(folder: Path) -> str | None:
    """The outcome class a re-run folder's ``summary.json`` names."""
    try:
        value = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError):
        return None
    out = value.get("outcome") if isinstance(value, dict) else None
    return str(out) if out is not None else None
