"""``ackernav navigate``: the run folder, the JSON line, and bad input before the robot moves."""

from __future__ import annotations

import json

import pytest

from ackernav.cli import main

_FAST = ["--noise", "none", "--pose-source", "ground_truth", "--no-perturb", "--no-record"]


def test_navigate_writes_the_run_folder(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    rc = main(["navigate", "public_parking", "--goal", "8,4.3,0", *_FAST, "-o", str(out),
               "--json"])
    assert rc == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 1
    s = json.loads(lines[0])
    assert s["outcome"] == "reached_clean" and s["collision_count"] == 0
    assert s["true_final_error_m"] <= 0.25 and s["pose_source"] == "ground_truth"
    for name in ("summary.json", "trace.npz", "run.png"):
        assert (out / name).stat().st_size > 0
    assert json.loads((out / "summary.json").read_text())["outcome"] == "reached_clean"


@pytest.mark.parametrize(("args", "message"), [
    (["--goal", "50,4,0"], "outside the map"),
    (["--goal", "7.0,2.3,0"], "touches an obstacle"),
    (["--route", "nope"], "unknown route 'nope'"),
    (["--goal", "8,4.3,0", "--controller", "dwb"], "unknown 'dwb'"),
    (["--goal", "8,4.3,0", "--set", "lookahead_dist=0"], "lookahead_dist"),
    (["--goal", "8,4.3,0", "--set", "desired_linear_vel=3"], "maximum speed"),
    (["--goal", "8,4.3,0", "--set", "oops"], "KEY=VALUE"),
    (["--goal", "8,4.3,0", "--pose-source", "gps"], "pose_source"),
    (["--goal", "8,4.3"], "x,y,yaw"),
])
def test_bad_input_is_a_clear_error(tmp_path, capsys: pytest.CaptureFixture[str],
                                    args: list[str], message: str) -> None:
    out = tmp_path / "bad"
    assert main(["navigate", "public_parking", *args, "--no-record", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ackernav: error:") and message in err
    assert not (out / "summary.json").exists()


def test_navigate_records_the_bag(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "rec"
    rc = main(["navigate", "public_parking", "--goal", "6,4.3,0", "--noise", "none",
               "--pose-source", "ground_truth", "--no-perturb", "-o", str(out), "--json"])
    assert rc == 0
    s = json.loads(capsys.readouterr().out.strip())
    assert s["bag"].endswith("run/run.mcap")
    assert (out / "run" / "run.mcap").stat().st_size > 1000
