"""An output path that cannot be written is a one-line error, not a traceback."""

from __future__ import annotations

from pathlib import Path

import pytest

from ackernav.cli import main


def test_an_output_under_a_file_is_a_one_line_error(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "afile"
    blocker.write_text("x")
    rc = main(["map", "export", "public_parking", "-o", str(blocker / "map.yaml")])
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert err.startswith("ackernav: error: ") and str(blocker) in err
    assert len(err.splitlines()) == 1 and "Traceback" not in err
