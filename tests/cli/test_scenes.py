"""``ackernav scenes generate | families | check`` and the ``--family`` options of the
experiment commands."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ackernav.cli import build_parser, main
from ackernav.world import load_world
from ackernav.world.generate import family_names, generate_scene


def test_generate_writes_the_scene(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "scene.yaml"
    assert main(["scenes", "generate", "street", "--seed", "7", "-o", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["reference"] == "family:street:7" and summary["seed"] == 7
    world = load_world(out)
    assert world == generate_scene("street", 7)
    assert summary["factors"] == world.metadata["factors"]
    assert summary["free_slots"] == len(world.slots)


def test_families_lists_the_built_ins(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenes", "families", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [f["name"] for f in data["families"]] == family_names()


def test_check_reports_validity_and_time(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenes", "check", "office", "--seeds", "0:3", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    row = data["families"][0]
    assert row["family"] == "office" and row["valid"] == 3 and row["valid_rate"] == 1.0
    assert row["median_ms"] > 0 and row["max_ms"] >= row["median_ms"]
    assert row["cpu_max_ms"] >= row["cpu_median_ms"] >= 0
    assert data["calib_ms"] > 0 and data["inputs"]["seeds"] == [0, 3]


@pytest.mark.parametrize(("text", "needle"), [
    ("generator: parallel\nslot_length_m: [2.6, 1.45]\n", "slot_length_m: min 2.6 is above"),
    ("generator: parallel\nbogus: 1\n", "bogus: unknown key"),
    ("generator: parallel\nslot_depth_m: -0.5\n", "slot_depth_m: -0.5 is out of range"),
    ("generator: parallel\naisle_width_m: 1.0\n", "aisle_width_m: no valid scene after 100"),
])
def test_bad_family_files_are_one_line_errors(text: str, needle: str, tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    fam = tmp_path / "fam.yaml"
    fam.write_text(text)
    assert main(["scenes", "generate", str(fam), "-o", str(tmp_path / "s.yaml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(fam) in err and needle in err
    assert not (tmp_path / "s.yaml").exists()


def test_experiment_commands_take_a_family() -> None:
    p = build_parser()
    a = p.parse_args(["experiments", "parking", "--family", "street", "--trials", "3"])
    assert a.family == "street" and a.method is None and a.trials == 3
    b = p.parse_args(["experiments", "avoidance", "--family", "office", "--noise",
                      "default,harsh"])
    assert b.family == "office" and b.noise == "default,harsh"


def test_parking_family_refuses_the_sweep(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["experiments", "parking", "--family", "street", "--sweep"]) == 2
    assert "--family and --sweep" in capsys.readouterr().err


def test_without_a_family_parking_runs_both_methods_as_before(
        monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    import ackernav.experiments.parking as pk

    seen: dict[str, object] = {}

    def fake(out: str, **kw: object) -> dict[str, object]:
        seen.update(kw)
        raise SystemExit(0)

    monkeypatch.setattr(pk, "run_parking_experiments", fake)
    with pytest.raises(SystemExit):
        main(["experiments", "parking", "--trials", "1", "-o", str(tmp_path)])
    assert seen["method"] == "both"
