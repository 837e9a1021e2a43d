"""Write an N-trial run folder from the records of a real one (for report timings): the
records are copied round-robin under new trial ids and seeds, each with the settings
(``spec``) a parking trial keeps.

``python tests/report/synthetic_run.py SOURCE_RUN_DIR OUT_DIR --trials 500``
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

_SPEC_KEYS = ("experiment", "scene", "side", "method", "pose_source", "noise", "profile")


def synthesise(source: Path, out: Path, trials: int) -> int:
    """Write ``out/results.jsonl`` with ``trials`` records; returns the source's count."""
    real = [json.loads(line) for line in (source / "results.jsonl").read_text().splitlines()
            if line.strip()]
    out.mkdir(parents=True, exist_ok=True)
    lines = []
    for i in range(trials):
        rec: dict[str, Any] = dict(real[i % len(real)])
        spec = rec.get("spec") or {k: rec[k] for k in _SPEC_KEYS if k in rec}
        spec.setdefault("scene", rec.get("scenario"))
        spec.setdefault("profile", "hunter2" if rec.get("method") == "planned"
                        else "hunter2_thesis")
        seed = int(rec.get("seed", 0)) + 1000 * (i // len(real))
        spec["seed"] = seed
        rec.update(seed=seed, spec=spec, trial_id=f"{rec.get('experiment')}:"
                   f"{rec.get('method')}:{spec.get('pose_source')}:{spec.get('noise')}:{seed}")
        lines.append(json.dumps(rec))
    (out / "results.jsonl").write_text("\n".join(lines) + "\n")
    (out / "batch.json").write_text(json.dumps(
        {"trial_fn": "ackernav.experiments.parking:parking_trial", "backend": "local"}))
    return len(real)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("source", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--trials", type=int, default=500)
    a = ap.parse_args()
    print(json.dumps({"source_records": synthesise(a.source, a.out, a.trials),
                      "trials": a.trials, "out": str(a.out)}))
