"""``ackernav ros2 node|sim`` without ROS 2: one line saying how to install the extra; bad
parameters: one line naming the file and key."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from ackernav.cli import main


@pytest.mark.parametrize("argv", [["ros2", "sim", "public_parking"],
                                  ["ros2", "node", "config/ros2_node.yaml"]])
def test_without_ros2_the_commands_say_how_to_install_it(
        argv: list[str], monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setitem(sys.modules, "rclpy", None)   # import rclpy raises ImportError
    monkeypatch.chdir(Path(__file__).resolve().parents[2])
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pip install 'ackernav[ros2]'" in err[0], err


def test_an_unknown_node_parameter_is_one_line(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "p.yaml"
    p.write_text("ackernav:\n  ros__parameters:\n    scene: public_parking\n    speed: 2\n")
    assert main(["ros2", "node", str(p)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "speed: unknown parameter" in err[0] and str(p) in err[0], err
