"""``ackernav tpcap import``: a TPCAP case file as a scene file, scaled."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ackernav.cli import main
from ackernav.interop.tpcap import TpcapCase, write_case


def _cases(folder: Path) -> None:
    box = np.array([[2.0, -0.6], [2.6, -0.6], [2.6, 0.6], [2.0, 0.6]])
    write_case(TpcapCase("Case2", np.array([0.0, 0.0, 0.0]), np.array([5.0, 0.0, 0.0]),
                         (box,)), folder / "Case2.csv")


def test_import_writes_a_scene(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from ackernav.world.scene_file import load_scene

    _cases(tmp_path)
    out = tmp_path / "scene.yaml"
    assert main(["tpcap", "import", str(tmp_path / "Case2.csv"), "-o", str(out),
                 "--scale", "0.5", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["obstacles"] == 1 and s["goal"] == [2.5, 0.0, 0.0]
    w = load_scene(out)
    assert w.goals["goal"].x == pytest.approx(2.5)
    assert w.obstacles[0].geometry.area == pytest.approx(0.6 * 1.2 * 0.25)
