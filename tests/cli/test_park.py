"""``ackernav park`` / ``unpark`` / ``detect-slots`` / ``experiments parking``: bad input is
a clear ``ackernav: error`` with exit 2; small real runs give the JSON line and the files."""

from __future__ import annotations

import json

import pytest
import yaml

from ackernav.cli import main

_FAST = ["--noise", "none", "--pose-source", "ground_truth"]


def _right_only_scene(path) -> str:
    data = {
        "name": "right_only",
        "bounds": [0, 0, 24, 8],
        "parking_rows": [{"name": "r", "origin": [6, 2.8, 0], "side": "right", "n_slots": 3,
                          "slot_length_m": 2.125, "slot_depth_m": 1.0}],
        "start": [3, 4.3, 0],
        "goals": {"aisle_end": [20, 4.3, 0]},
    }
    f = path / "right_only.yaml"
    f.write_text(yaml.safe_dump(data))
    return str(f)


@pytest.mark.parametrize(("argv", "message"), [
    (["park", "campus_buildings", "--side", "right", "-o", "OUT"], "no parking row"),
    (["park", "SCENE", "--side", "left", "-o", "OUT"], "no slots on the left side"),
    (["park", "public_parking", "--side", "up", "-o", "OUT"], "--side"),
    (["park", "public_parking", "--side", "right", "--method", "greedy", "-o", "OUT"],
     "--method"),
    (["park", "public_parking", "--side", "right", "--slot", "1,2,3", "-o", "OUT"], "--slot"),
    (["park", "public_parking", "--side", "right", "--slot", "9,2.0,0,2.125,1.0", "-o", "OUT"],
     "overlaps separator"),
    (["park", "public_parking", "--side", "right", "--slot", "8.11,2.3,0,0.9,1.0", "-o", "OUT"],
     "smaller than the robot"),
    (["park", "public_parking_first_occupied", "--side", "right", "--slot",
      "8.1125,2.3,0,2.125,1.0", "-o", "OUT"], "overlaps parked 'right_0_car'"),
    (["unpark", "public_parking", "--side", "right", "--slot", "8.11,2.3,0,2.0,0.6"],
     "smaller than the robot"),
    (["park", "public_parking", "--side", "right", "--pose-source", "gps", "-o", "OUT"],
     "--pose-source"),
    (["unpark", "campus_buildings", "--side", "left"], "no parking row"),
    (["unpark", "SCENE", "--side", "left"], "no slots on the left side"),
    (["unpark", "public_parking_random1", "--side", "left", "--slot-name", "left_9"],
     "no slot 'left_9'"),
    (["detect-slots", "campus_buildings"], "no parking row"),
    (["detect-slots", "SCENE", "--side", "left"], "no slots on the left side"),
    (["detect-slots", "public_parking", "--bag", "x.mcap"], "does not exist"),
    (["detect-slots", "public_parking", "--detector", "sonar"], "--detector"),
    (["experiments", "parking", "--method", "greedy", "-o", "OUT"], "--method"),
    (["experiments", "parking", "--trials", "0", "-o", "OUT"], "--trials"),
])
def test_bad_input_is_a_clear_error(argv: list[str], message: str, tmp_path,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    scene = _right_only_scene(tmp_path)
    argv = [scene if a == "SCENE" else str(tmp_path / "out") if a == "OUT" else a
            for a in argv]
    try:
        rc = main(argv)
    except SystemExit as exc:          # argparse's own range check of an option's value
        rc = int(exc.code or 0)
    assert rc == 2
    err = capsys.readouterr().err
    # Our own checks say "ackernav: error: ..."; argparse's own (a count option's type) ends
    # its usage text with "ackernav experiments parking: error: ...".
    assert err.startswith(("ackernav: error: ", "usage: ackernav")) and message in err
    assert err.strip().splitlines()[-1].startswith("ackernav")


def test_slot_arguments_keep_their_messages(tmp_path, capsys: pytest.CaptureFixture[str]
                                            ) -> None:
    out = str(tmp_path / "out")
    for slot, message in (("1,2,0,0,1", "--slot: length and depth must be positive"),
                          ("1,2,x,2,1", "--slot: expected five numbers x,y,yaw,length,depth"),
                          ("1,2,0,inf,1", "--slot: expected five finite numbers"),
                          ("1,2,0,2,1", "overlaps wall 'perimeter_west' of public_parking")):
        assert main(["park", "public_parking", "--side", "right", "--slot", slot,
                     "-o", out]) == 2
        assert message in capsys.readouterr().err


def test_park_writes_the_run_folder(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    rc = main(["park", "public_parking", "--side", "right", "--method", "scripted", *_FAST,
               "-o", str(out), "--json"])
    assert rc == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 1
    s = json.loads(lines[0])
    assert s["method"] == "scripted" and s["detected"] and s["slot"] == "right_0"
    assert s["outcome"] in ("contact", "partly_outside", "very_close", "slightly_deviated",
                            "correct")
    for name in ("summary.json", "trace.npz", "run.png"):
        assert (out / name).stat().st_size > 0


@pytest.mark.parametrize(("scene", "slot", "front_m"), [
    ("public_parking", "right_0", 0.0),
    # right_0 holds the box: the robot starts in right_1; the pillars stand 0.5 m in front.
    ("etsi_corridor_object", "right_1", 0.5),
])
def test_unpark_leaves_the_first_clear_slot(scene: str, slot: str, front_m: float,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["unpark", scene, "--side", "right", "--noise", "none", "--json"])
    s = json.loads(capsys.readouterr().out)
    assert rc == 0 and s["success"] and s["slot"] == slot
    assert s["row_front_m"] == pytest.approx(front_m, abs=1e-6)
    assert not s["contact"] and s["status"] == "done"
    assert abs(s["heading_error_deg"]) <= 5.0
    assert s["front_clearance_m"] > 0.0
    assert 1 <= s["gear_changes"] <= 8


def test_detect_slots_lists_the_first_slot(capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["detect-slots", "public_parking", "--side", "right", *_FAST, "--max-time-s",
               "20", "--json"])
    s = json.loads(capsys.readouterr().out)
    assert rc == 0 and s["detector"] == "scan_gaps" and s["sides"] == ["right"]
    assert s["reported"] >= 1 and s["false_slots"] == 0
    first = s["slots"][0]
    assert first["scene_slot"] == "right_0" and first["scene_free"]
    assert first["map_error_m"] < 0.1 and first["length_m"] > 1.8
