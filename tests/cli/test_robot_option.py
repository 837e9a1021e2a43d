"""``--robot`` on teleop and navigate: bad specs and missing pieces are clear errors before
anything moves; ``sim`` (the default) keeps the simulator."""

from __future__ import annotations

from typing import Any

import pytest

from ackernav.cli import main


@pytest.mark.parametrize(("argv", "message"), [
    (["navigate", "public_parking", "--goal", "8,4.3,0", "--robot", "can:virtual:nobody"],
     "navigation needs a laser"),
    (["navigate", "public_parking", "--goal", "8,4.3,0", "--robot", "hunter"],
     "expected sim, can:CHANNEL"),
    (["navigate", "public_parking", "--goal", "8,4.3,0", "--robot", "can:usb:x"],
     "interface 'usb'"),
    (["navigate", "public_parking", "--goal", "8,4.3,0", "--robot", "can:can0", "--laser",
      "hokuyo"], "--laser 'hokuyo'"),
    (["navigate", "public_parking", "--goal", "8,4.3,0", "--robot", "can:virtual:x",
      "--laser", "ros2"], "--start x,y,yaw"),
    (["navigate", "public_parking", "--goal", "8,4.3,0", "--robot", "can:virtual:x",
      "--laser", "ros2", "--start", "4,4.3,0", "--pose-source", "ground_truth"],
     "only in the simulator"),
    (["navigate", "--goal", "8,4.3,0", "--robot", "can:virtual:x", "--laser", "ros2",
      "--start", "4,4.3,0"], "either a scene or --map"),
    (["navigate", "public_parking", "--goal", "8,4.3,0", "--map", "m.yaml"],
     "--map is for --robot"),
    (["navigate", "--goal", "8,4.3,0"], "name a scene"),
    (["teleop", "--robot", "can:virtual:x", "--max-speed", "9"], "--max-speed"),
    (["teleop"], "name a scenario"),
    (["teleop", "--robot", "can:virtual:x"], "terminal"),
])
def test_bad_robot_input(tmp_path: Any, capsys: pytest.CaptureFixture[str], argv: list[str],
                         message: str) -> None:
    rc = main([*argv, *(["-o", str(tmp_path / "run")] if argv[0] == "navigate" else [])])
    assert rc != 0
    err = capsys.readouterr().err
    assert err.startswith("ackernav: error:") and message in err
    assert not (tmp_path / "run" / "summary.json").exists()


def test_ros2_laser_without_rclpy_names_the_missing_package(
        tmp_path: Any, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("can")
    import sys

    monkeypatch.setitem(sys.modules, "rclpy", None)   # as without the ros2 extra
    rc = main(["navigate", "public_parking", "--goal", "8,4.3,0", "--robot", "can:virtual:x",
               "--laser", "ros2", "--start", "4,4.3,0", "-o", str(tmp_path / "run")])
    assert rc != 0
    err = capsys.readouterr().err
    assert "rclpy" in err and "ackernav[ros2]" in err
