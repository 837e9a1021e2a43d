"""A CARMEN log whose scans would make a map over the grid-cell limit: one line naming it."""

from __future__ import annotations

from pathlib import Path

import pytest

from ackernav.cli import main


def _flaser(x: float, y: float, stamp: float) -> str:
    ranges = " ".join(f"{2.0 + 0.01 * i:.2f}" for i in range(180))
    return f"FLASER 180 {ranges} {x} {y} 0 {x} {y} 0 {stamp} host {stamp}\n"


def test_a_scan_far_from_the_rest_is_refused_naming_the_log(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    log = tmp_path / "far.log"
    log.write_text("".join(_flaser(0.1 * k, 0.0, 1.0 + 0.1 * k) for k in range(4))
                   + _flaser(1e7, 1e7, 9.0), encoding="utf-8")
    rc = main(["slam", "carmen", str(log), "-o", str(tmp_path / "m.yaml")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1
    assert err.startswith(f"ackernav: error: {log}: the map of its scans: ")
    assert "exceeds the limit of 5e+07 cells" in err
    assert not (tmp_path / "m.yaml").exists()
