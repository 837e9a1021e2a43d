"""Batch backends: a real local Ray (2 CPUs) gives the local backend's records; a worker
that dies is retried once; bad addresses and a missing Ray are one-line errors."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

from ackernav.errors import ConfigError
from ackernav.experiments.backends import (
    LocalBackend,
    RayBackend,
    current_backend,
    make_backend,
    use_backend,
)
from ackernav.experiments.batch import run_batch
from ackernav.io import read_jsonl


def crashy(spec: dict) -> dict:
    """Squares ``x``; ``die`` kills the worker process: always, or (``once``) only the first
    time, remembered by a marker file."""
    marker = Path(spec.get("marker", ""))
    if spec.get("die") == "always" or (spec.get("die") == "once" and not marker.exists()):
        if spec.get("die") == "once":
            marker.write_text("died")
        os._exit(3)
    if spec.get("raise"):
        raise ValueError("bad trial")
    return {"value": spec["x"] ** 2}


def test_ray_gives_the_local_records_and_retries_a_dead_worker_once(tmp_path: Path) -> None:
    pytest.importorskip("ray")
    specs = [{"trial_id": f"t{i}", "x": i, "seed": i} for i in range(4)]
    local = run_batch(crashy, specs, tmp_path / "local", workers=2, progress=False)
    marker = tmp_path / "died_once"
    extra = [{"trial_id": "once", "x": 5, "die": "once", "marker": str(marker)},
             {"trial_id": "always", "x": 6, "die": "always"},
             {"trial_id": "raises", "x": 7, "raise": True}]
    with use_backend(RayBackend()):
        ray_records = run_batch(crashy, specs + extra, tmp_path / "ray", workers=2,
                                progress=False)
    assert ray_records[:4] == local
    by_id = {r["trial_id"]: r for r in ray_records}
    assert marker.read_text() == "died" and by_id["once"]["value"] == 25
    assert "error" not in by_id["once"]
    assert by_id["always"]["attempts"] == 2 and "WorkerCrashedError" in by_id["always"]["error"]
    assert by_id["raises"]["attempts"] == 2 and by_id["raises"]["error"] == "ValueError: bad trial"
    lines = read_jsonl(tmp_path / "ray" / "results.jsonl")
    assert sorted(r["trial_id"] for r in lines) == sorted(s["trial_id"] for s in specs + extra)
    assert current_backend() == LocalBackend()   # the with-block's backend is gone


def test_an_unreachable_address_is_a_one_line_error(tmp_path: Path) -> None:
    pytest.importorskip("ray")
    with pytest.raises(ConfigError, match=r"--address 127.0.0.1:1: no Ray cluster answers"):
        make_backend("ray", "127.0.0.1:1")
    with pytest.raises(ConfigError, match=r"--address 127.0.0.1:1: no Ray cluster answers"):
        run_batch(crashy, [{"trial_id": 0, "x": 1}], tmp_path, workers=1, progress=False,
                  backend=RayBackend("127.0.0.1:1"))
    with pytest.raises(ConfigError, match="expected HOST:PORT"):
        make_backend("ray", "nohost")
    with pytest.raises(ConfigError, match="unknown 'dask'; one of local, ray"):
        make_backend("dask")
    with pytest.raises(ConfigError, match="only with --backend ray"):
        make_backend("local", "10.0.0.1:6379")


def test_ray_not_installed_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)     # import ray -> ImportError
    with pytest.raises(ConfigError, match=r"pip install 'ackernav\[cluster\]'"):
        make_backend("ray")


_SIGINT_CHILD = """
import sys, time
from ackernav.experiments.backends import RayBackend
from ackernav.experiments.batch import run_batch

def trial(spec):
    time.sleep(1.0)        # 500 trials on 2 workers: minutes, far past the signal
    return {"v": spec["x"]}

try:
    run_batch(trial, [{"trial_id": i, "x": i} for i in range(500)], sys.argv[1], workers=2,
              progress=False, backend=RayBackend())
except KeyboardInterrupt:
    sys.exit(130)
"""


def test_ctrl_c_on_ray_stops_at_once_and_leaves_whole_lines(tmp_path: Path) -> None:
    pytest.importorskip("ray")
    import json
    import signal
    import subprocess
    import time

    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
    proc = subprocess.Popen([sys.executable, "-c", _SIGINT_CHILD, str(tmp_path)], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    path = tmp_path / "results.jsonl"
    for _ in range(600):                      # up to 5 min for Ray to start on a busy box
        if path.exists() and path.read_text().count("\n") >= 3:
            break
        time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=120) == 130
    lines = path.read_text().splitlines()
    assert 3 <= len(lines) < 500 and all(json.loads(line)["v"] >= 0 for line in lines)
