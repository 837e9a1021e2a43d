"""``ackernav map build``: a few metres of a built-in route, or of a scripted keyboard drive
(--teleop), become a Nav2 map and a picture; an interrupted session leaves a valid map or
nothing; unknown routes, keys and poses are named."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ackernav.cli import main


def test_map_build_short_drive(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from ackernav.maps.mapfile import load_map

    out, pic = tmp_path / "m.yaml", tmp_path / "m.png"
    rc = main(["map", "build", "campus_buildings", "--route", "route1", "--distance", "6",
               "-o", str(out), "--picture", str(pic), "--json"])
    assert rc == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert s["route"] == "route1" and s["scene"] == "campus_buildings"
    assert s["distance_m"] == pytest.approx(6.0, abs=0.5)
    assert s["ate_m"] < 0.05
    assert s["map_agreement"] >= 0.95
    assert s["start_pose"] == pytest.approx([4.0, 12.0, 1.5707963], abs=1e-6)
    grid = load_map(out)
    assert grid.geometry.resolution_m == pytest.approx(0.05)
    assert (grid.data == 100).sum() > 100
    assert pic.stat().st_size > 10000


def test_unknown_route_is_named(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["map", "build", "campus_buildings", "--route", "route9",
               "-o", str(tmp_path / "m.yaml")])
    assert rc == 2
    err = capsys.readouterr().err
    assert "route9" in err and "route1" in err
    assert not (tmp_path / "m.yaml").exists()


_KEYS = "up*5 4s left*3 4s right*3 2s space 1s"


def test_teleop_from_a_key_script(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from ackernav.maps.mapfile import load_map

    out, pic = tmp_path / "t.yaml", tmp_path / "t.png"
    rc = main(["map", "build", "campus_buildings", "--teleop", "--keys", _KEYS, "-o", str(out),
               "--picture", str(pic), "--json"])
    assert rc == 0
    s = json.loads(capsys.readouterr().out.strip())
    assert s["mode"] == "teleop" and s["route"] is None and s["key_source"] == "script"
    assert s["ended_by"] == "q" and s["contacts"] == 0
    assert s["sim_time_s"] == pytest.approx(11.0, abs=0.11)
    assert s["distance_m"] == pytest.approx(0.5 * 10.0, abs=0.6)  # 0.5 m/s for 10 s
    assert s["ate_m"] < 0.05 and s["map_agreement"] >= 0.95
    assert s["occupied_precision_1cell"] >= 0.9
    grid = load_map(out)
    assert (grid.data == 100).sum() > 100 and pic.stat().st_size > 10000


def test_teleop_reads_a_script_from_a_pipe(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    import io

    monkeypatch.setattr("sys.stdin", io.StringIO("up*3\n2s\n"))
    out = tmp_path / "p.yaml"
    assert main(["map", "build", "campus_buildings", "--teleop", "-o", str(out), "--json"]) == 0
    s = json.loads(capsys.readouterr().out.strip())
    assert s["ended_by"] == "q" and s["steps"] == 40 and out.exists()
    assert s["distance_m"] == pytest.approx(0.3 * 2.0, abs=0.25)


def test_interrupted_session_still_writes_a_valid_map(tmp_path: Path,
                                                      monkeypatch: pytest.MonkeyPatch,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    from ackernav.evaluation.mapping import TeleopMapping
    from ackernav.maps.mapfile import load_map

    step = TeleopMapping.step

    def ctrl_c_after_60(self: TeleopMapping, cmd: object) -> object:
        if self.steps >= 60:
            raise KeyboardInterrupt
        return step(self, cmd)  # type: ignore[arg-type]

    monkeypatch.setattr(TeleopMapping, "step", ctrl_c_after_60)
    out = tmp_path / "i.yaml"
    assert main(["map", "build", "campus_buildings", "--teleop", "--keys", "up*5 20s",
                 "-o", str(out), "--json"]) == 0
    s = json.loads(capsys.readouterr().out.strip())
    assert s["ended_by"] == "interrupt" and s["sim_time_s"] == pytest.approx(3.0, abs=0.06)
    assert s["map_agreement"] >= 0.95
    assert load_map(out).geometry.resolution_m == pytest.approx(0.05)


def test_interrupt_while_writing_leaves_nothing(tmp_path: Path,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    from ackernav.maps import mapfile

    def ctrl_c(*_: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(mapfile, "_write_image", ctrl_c)
    assert main(["map", "build", "campus_buildings", "--teleop", "--keys", "up*5 1s",
                 "-o", str(tmp_path / "w.yaml")]) == 130
    assert list(tmp_path.iterdir()) == []  # no map, no image, no temporary file


@pytest.mark.parametrize(("argv", "message"), [
    (["--teleop", "--keys", "up jump"], "'jump' is not a key"),
    (["--keys", "up"], "--keys and --start go with --teleop"),
    (["--teleop", "--keys", "up", "--start", "1,2"], "x,y,yaw"),
])
def test_bad_teleop_input(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                          argv: list[str], message: str) -> None:
    out = tmp_path / "b.yaml"
    assert main(["map", "build", "campus_buildings", *argv, "-o", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()
