"""``ackernav map export|show`` and ``ackernav osm import`` end to end."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ackernav.cli import main
from ackernav.datasets import dataset
from ackernav.maps import load_map

PBF = dataset("osm/liechtenstein/liechtenstein-2013-08-03.osm.pbf")


def test_export_and_show(tmp_path, capsys):
    assert main(["map", "export", "tourism_car_park", "-o", str(tmp_path / "m.yaml"),
                 "--resolution", "0.1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    grid = load_map(tmp_path / "m.yaml")
    assert (grid.geometry.width, grid.geometry.height) == (out["width"], out["height"])
    assert 0 < float(np.mean(grid.data == 100)) == pytest.approx(out["occupied_rate"])
    assert main(["map", "show", str(tmp_path / "m.yaml"), "-o", str(tmp_path / "m.png"),
                 "--costmap", "--json"]) == 0
    assert (tmp_path / "m.png").stat().st_size > 1000


def test_show_missing_map_is_an_error(tmp_path, capsys):
    assert main(["map", "show", str(tmp_path / "x.yaml"), "-o", str(tmp_path / "x.png")]) == 2
    assert "map YAML not found" in capsys.readouterr().err


def test_osm_import_normalises_bbox(tmp_path, capsys):
    rc = main(["osm", "import", str(PBF), "-o", str(tmp_path / "v.yaml"), "--bbox",
               "47.136,9.518,47.130,9.526", "--scale", "0.5", "--json"])
    captured = capsys.readouterr()
    assert rc == 0
    assert "normalised" in captured.err or "minimum above its maximum" in captured.err
    summary = json.loads(captured.out)
    assert summary["bbox_normalised"] and summary["buildings"] >= 40
    assert (tmp_path / "v.yaml").exists()
