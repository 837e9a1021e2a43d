"""Kill -9 a batch at random points, resume it, and check the folder: every trial present
exactly once and every line of results.jsonl a whole JSON record.

Run as a script for the measurement (``python tests/experiments/test_batch_kill.py
--tries 10``): it prints one JSON line with the figures.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

#: The batch the child runs: padded records (so a kill often lands mid-write) from a trial
#: that sleeps, on two worker processes.
_CHILD = """
import sys, time
from ackernav.experiments.batch import run_batch

def trial(spec):
    time.sleep(spec["sleep_s"])
    return {"value": spec["x"] ** 2, "pad": "x" * spec["pad"]}

n, out = int(sys.argv[1]), sys.argv[2]
specs = [{"trial_id": f"k{i}", "x": i, "seed": i, "sleep_s": 0.02, "pad": 4000}
         for i in range(n)]
run_batch(trial, specs, out, workers=2, progress=False)
"""


def _child(n: int, out: Path) -> subprocess.Popen[bytes]:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    return subprocess.Popen([sys.executable, "-c", _CHILD, str(n), str(out)], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True)


def _check(path: Path, n: int) -> list[str]:
    """What is wrong with a finished folder (empty: nothing)."""
    problems = []
    raw = path.read_bytes()
    if raw and not raw.endswith(b"\n"):
        problems.append("no final newline")
    ids = []
    for no, line in enumerate(raw.decode("utf-8").splitlines(), start=1):
        try:
            record = json.loads(line)
        except json.JSONDecodeError:
            problems.append(f"line {no} is not JSON")
            continue
        ids.append(record["trial_id"])
        if record["value"] != int(record["trial_id"][1:]) ** 2:
            problems.append(f"line {no}: wrong value")
    if sorted(ids) != sorted(f"k{i}" for i in range(n)):
        problems.append(f"{len(ids)} records, {len(set(ids))} distinct, expected {n}")
    return problems


def kill_and_resume(root: Path, tries: int, n: int = 60, seed: int = 0) -> dict[str, Any]:
    """``tries`` times: start a batch, SIGKILL its process group at a random point after
    its first record, resume it to the end, check the folder. Returns the figures."""
    rng = random.Random(seed)
    mid_batch = torn = 0
    problems: list[str] = []
    for k in range(tries):
        out = root / f"try{k}"
        proc = _child(n, out)
        path = out / "results.jsonl"
        deadline = time.monotonic() + 60.0       # start-up on a busy machine
        while not (path.exists() and path.stat().st_size) and time.monotonic() < deadline \
                and proc.poll() is None:
            time.sleep(0.01)
        time.sleep(rng.uniform(0.0, 0.5))        # a random point after the first record
        os.killpg(proc.pid, signal.SIGKILL)      # the child and its pool workers
        proc.wait()
        raw = path.read_bytes() if path.exists() else b""
        torn += bool(raw) and not raw.endswith(b"\n")
        before = raw.count(b"\n")
        mid_batch += 0 < before < n or bool(raw and not raw.endswith(b"\n"))
        resume = _child(n, out)
        _, err = resume.communicate(timeout=120)
        if resume.returncode != 0:
            problems.append(f"try {k}: resume exited {resume.returncode}: {err.decode()[-300:]}")
            continue
        problems += [f"try {k}: {p}" for p in _check(path, n)]
    return {"tries": tries, "trials_per_batch": n, "killed_mid_batch": mid_batch,
            "torn_tails": torn, "problems": problems, "seed": seed}


def test_kill_9_at_random_points_then_resume_leaves_every_trial_once(tmp_path: Path) -> None:
    figures = kill_and_resume(tmp_path, tries=3, seed=1)
    assert figures["problems"] == []
    assert figures["killed_mid_batch"] >= 1     # the kills did land inside batches


if __name__ == "__main__":
    import tempfile

    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--tries", type=int, default=10)
    ap.add_argument("--trials", type=int, default=60)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        print(json.dumps(kill_and_resume(Path(tmp), a.tries, a.trials, a.seed)))
