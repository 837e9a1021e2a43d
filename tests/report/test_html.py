"""The report page: built from two run folders, opened in headless Chromium, screenshot not
blank, the expected titles on the rendered page, a cached trajectory thumbnail drawn."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from ackernav.report import build_report, load_runs
from ackernav.report.stats import worst
from ackernav.report.traces import TRACES_DIR

_BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
_TITLES = ("ackernav report: parking", "Outcome classes",
           "Success rates with 95 % confidence intervals", "Breakdown by factor",
           "Final errors and manoeuvre times", "Worst trials", "Comparison: before and after")


def _browser() -> str | None:
    return next((p for p in map(shutil.which, _BROWSERS) if p), None)


def _cache_trace(run_dir: Path, trial_id: str, outcome: str) -> None:
    """A re-run folder as ``ackernav report`` leaves it (a red square for its picture)."""
    from PIL import Image

    folder = run_dir / TRACES_DIR / trial_id.replace(":", "_")
    folder.mkdir(parents=True)
    Image.new("RGB", (200, 100), (220, 0, 0)).save(folder / "run.png")
    (folder / "summary.json").write_text(json.dumps({"outcome": outcome}))


def _chromium(browser: str, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([browser, "--headless=new", "--no-sandbox", "--disable-gpu",
                           "--hide-scrollbars", *args], capture_output=True, text=True,
                          timeout=120, check=False)


def test_the_report_renders_in_headless_chromium(two_runs: tuple[Path, Path],
                                                 tmp_path: Path) -> None:
    browser = _browser()
    if browser is None:
        pytest.skip("no headless browser: apt-get install chromium (Debian package)")
    before, after = two_runs
    runs = load_runs([before, after])
    worst_after = worst("parking", list(runs[1].records), 1)[0]
    _cache_trace(after, worst_after["trial_id"], worst_after["outcome"])
    out = tmp_path / "report.html"
    summary = build_report(runs, out, worst_n=2, rerun=False)
    assert summary["trials"] == [40, 40] and summary["html_bytes"] == out.stat().st_size
    page = out.read_text()
    assert page.count("data:image/png;base64,") >= 6 and "<script" not in page
    assert "ackernav park public_parking --side left --method planned" in page

    dom = _chromium(browser, "--dump-dom", out.as_uri())
    assert dom.returncode == 0, dom.stderr[-500:]
    for title in _TITLES:
        assert title in dom.stdout
    assert f"re-run outcome: {worst_after['outcome']} (same)" in dom.stdout
    shot = tmp_path / "shot.png"
    res = _chromium(browser, "--window-size=1200,2400", f"--screenshot={shot}", out.as_uri())
    assert res.returncode == 0 and shot.is_file(), res.stderr[-500:]
    from PIL import Image

    pixels = np.asarray(Image.open(shot).convert("RGB")).reshape(-1, 3).astype(int)
    not_white = np.mean(pixels.sum(axis=1) < 600)
    assert not_white > 0.02                         # text, bars and pictures drawn
    blue = np.all(np.abs(pixels - (31, 119, 180)) < 30, axis=1).mean()   # matplotlib's C0
    assert blue > 0.001                             # the embedded plots decoded and shown


def test_a_trial_that_cannot_be_rerun_keeps_its_entry(tmp_path: Path) -> None:
    from tests.report.conftest import write_run

    run_dir = tmp_path / "run"
    records = write_run(run_dir, 3, seed=0)
    lines = [{**r, "spec": {**r["spec"], "scene": "no_such_scene"}} for r in records]
    (run_dir / "results.jsonl").write_text("".join(json.dumps(r) + "\n" for r in lines))
    out = tmp_path / "r.html"
    build_report(load_runs([run_dir]), out, worst_n=1, rerun=True)
    page = out.read_text()
    assert "the re-run failed: ConfigError" in page and "no_such_scene" in page
