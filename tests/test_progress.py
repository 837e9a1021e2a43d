"""Progress bars: tqdm's count, rate and ETA on stderr when forced on; silent when off."""

from __future__ import annotations

import sys

import pytest

from ackernav.progress import Progress, forced_progress, format_eta


def test_a_forced_bar_shows_count_rate_and_eta(capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("tqdm")
    with forced_progress(True), Progress(4, "trials") as bar:
        for k in range(4):
            bar.update(note=f"t{k}")
    err = capsys.readouterr().err
    assert "trials" in err and "4/4" in err and "/s" in err and "<" in err   # tqdm's ETA
    assert "t3" in err


def test_off_means_silent_and_the_fallback_line(capsys: pytest.CaptureFixture[str],
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    with forced_progress(False), Progress(3, "x") as bar:
        bar.update(3)
    assert capsys.readouterr().err == ""
    monkeypatch.setitem(sys.modules, "tqdm", None)        # tqdm not installed
    with Progress(2, "scans", enabled=True) as bar:
        bar.update(2)
    err = capsys.readouterr().err
    assert err.startswith("scans 2/2 ") and "ETA 0:00" in err
    assert format_eta(1, 3, 10.0) == "0:20" and format_eta(0, 3, 1.0) == "?"
