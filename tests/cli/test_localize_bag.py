"""``ackernav localize --bag``: the laser mount from the bag's tf, --laser-pose overriding it
with a warning, --odom TOPIC errors, the convergence warning and the map-agreement score."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ackernav.cli import main
from ackernav.datasets import dataset

BAG = dataset("bags/pioneer3dx_bham_lgfloor2/lgfloor2.bag")
START = "--initial=-1.577,-7.415,3.0718"  # the odometry pose at the first scan


@pytest.fixture(scope="module")
def bag_map(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("map") / "map.yaml"
    assert main(["slam", "bag", str(BAG), "--scan", "/base_scan", "--duration", "20",
                 "-o", str(out)]) == 0
    return out


def _run(tmp_path: Path, bag_map: Path, *extra: str) -> list[str]:
    return ["localize", "--bag", str(BAG), "--map", str(bag_map), "--scan-topic", "/base_scan",
            "--max-scans", "150", "-o", str(tmp_path / "run"), "--json", *extra]


def test_laser_mount_from_tf_and_override_warning(tmp_path: Path, bag_map: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    assert main(_run(tmp_path, bag_map, START)) == 0
    cap = capsys.readouterr()
    s = json.loads(cap.out.strip().splitlines()[-1])
    assert s["laser_pose"] == pytest.approx([0.135, 0.0, 0.0])
    assert s["laser_pose_source"] == "tf base_link->laser"
    assert s["model"] == "differential" and s["converged"] is True
    assert s["estimate_minus_odometry_final_m"] < 0.5
    assert s["map_agreement_median_m"] is not None and s["map_agreement_median_m"] < 0.1
    assert main(_run(tmp_path, bag_map, START, "--laser-pose", "0,0,0",
                     "--motion-model", "omni")) == 0
    cap = capsys.readouterr()
    assert "--laser-pose 0,0,0 differs from the bag's base_link -> laser transform" in cap.err
    s = json.loads(cap.out.strip().splitlines()[-1])
    assert s["laser_pose_source"] == "--laser-pose" and s["model"] == "omnidirectional"


def test_unconverged_filter_is_a_warning(tmp_path: Path, bag_map: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    assert main(_run(tmp_path, bag_map, START, "--converged-std-m", "0.001")) == 0
    cap = capsys.readouterr()
    assert "warning: AMCL has not converged" in cap.err
    assert json.loads(cap.out.strip().splitlines()[-1])["converged"] is False


def test_missing_odometry_topic_names_it(tmp_path: Path, bag_map: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    assert main(_run(tmp_path, bag_map, START, "--odom", "/odom")) != 0
    err = capsys.readouterr().err
    assert "odometry topic '/odom' is not in bag" in err and "/base_scan" in err
