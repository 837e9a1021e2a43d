"""``ackernav bench scene-load``: the generated scene is valid and every stage is reported."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ackernav.bench.scene_load import write_scene
from ackernav.cli import main
from ackernav.world import load_scene


def test_the_generated_scene_is_valid(tmp_path: Path) -> None:
    path = tmp_path / "s.yaml"
    write_scene(path, 50)
    world = load_scene(path)
    assert len(world.obstacles) == 50
    assert sum(o.is_circle for o in world.obstacles) == 17


def test_the_summary_names_its_inputs_and_stages(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "scene-load", "--obstacles", "30", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["inputs"]["obstacles"] == summary["obstacles_loaded"] == 30
    for stage in ("yaml", "build", "total"):
        assert summary[f"{stage}_cpu_s"] >= 0.0 and summary[f"{stage}_wall_s"] >= 0.0
    assert summary["total_cpu_s"] >= summary["yaml_cpu_s"]
    assert summary["calib_ms"] > 0
