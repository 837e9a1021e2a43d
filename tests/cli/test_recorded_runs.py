"""Bags that ackernav's missions record, read back: a navigate run on AMCL along the
public_parking aisle has /amcl_pose (mean, covariance), /local_plan and /events; a park run
has the slot markers and a slot event; ``detect-slots --bag`` replays the navigate bag and
finds the scene's free slots where they are; bad bags and topics are named."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from ackernav.cli import main
from ackernav.datasets import dataset
from ackernav.interop.bag import open_bag

_REAL = dataset("bags/pioneer3dx_bham_lgfloor2/lgfloor2.bag")


@pytest.fixture(scope="module")
def aisle_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """An AMCL navigate run to the aisle end at the parking search's 0.4 m/s (default noise)."""
    out = tmp_path_factory.mktemp("aisle") / "run"
    rc = main(["navigate", "public_parking", "--goal", "22.6,4.3,0", "--pose-source", "amcl",
               "--set", "desired_linear_vel=0.4", "-o", str(out)])
    assert rc == 0
    return out / "run"


def _json(capsys: pytest.CaptureFixture[str]) -> Any:
    return json.loads(capsys.readouterr().out.strip().splitlines()[-1])


def test_navigate_bag_has_amcl_pose_local_plan_and_events(aisle_bag: Path) -> None:
    with open_bag(aisle_bag) as bag:
        counts = {t.name: t.count for t in bag.info().topics}
        assert bag.topics["/amcl_pose"] == "geometry_msgs/msg/PoseWithCovarianceStamped"
        assert bag.topics["/local_plan"] == "nav_msgs/msg/Path"
        # AMCL updates every 0.25 m (update_min_d) over an 18.4 m drive, plus the initial pose
        assert 50 <= counts["/amcl_pose"] <= 90
        assert counts["/local_plan"] == counts["/cmd_vel"]
        amcl = list(bag.messages("/amcl_pose"))
        stamps = [t for t, _ in amcl]
        assert stamps == sorted(stamps) and len(set(stamps)) == len(stamps)
        for _, m in amcl:
            cov = np.asarray(m.pose.covariance).reshape(6, 6)
            np.testing.assert_allclose(cov, cov.T)
            assert m.header.frame_id == "map"
            assert cov[0, 0] > 0 and cov[1, 1] > 0 and cov[5, 5] > 0
            assert abs(m.pose.pose.position.y - 4.3) < 0.4   # along the aisle
        assert 21.9 <= amcl[-1][1].pose.pose.position.x <= 23.0  # last update near the goal
        feet = {t: m for t, m in bag.messages("/footprint")}
        lengths = []
        for t, path in list(bag.messages("/local_plan"))[::50]:
            xy = np.array([(p.pose.position.x, p.pose.position.y) for p in path.poses])
            assert path.header.frame_id == "map" and len(xy) >= 2
            lengths.append(float(np.hypot(*np.diff(xy, axis=0).T).sum()))
            assert lengths[-1] <= 1.0  # at most the lookahead (shorter near the goal)
            outline = np.array([(p.x, p.y) for p in feet[t].polygon.points])
            assert np.hypot(*(xy[0] - outline.mean(axis=0))) < 1.5
        assert float(np.median(lengths)) >= 0.5  # a lookahead's worth while under way
        _, events = list(bag.messages("/events"))[-1]
        assert [m.text for m in events.markers][:1] == ["start"]


def test_park_bag_has_slot_markers_and_a_slot_event(tmp_path: Path) -> None:
    out = tmp_path / "park"
    assert main(["park", "public_parking", "--side", "right", "--noise", "none",
                 "--pose-source", "ground_truth", "--max-time-s", "25", "-o", str(out)]) == 0
    with open_bag(out / "run") as bag:
        assert bag.topics["/parking/slots"] == "visualization_msgs/msg/MarkerArray"
        arrays = [m for _, m in bag.messages("/parking/slots")]
        assert arrays and arrays[-1].markers[0].action == 3  # DELETEALL, then the slot
        outline = np.array([(p.x, p.y) for p in arrays[-1].markers[1].points])
        centre = (outline.min(axis=0) + outline.max(axis=0)) / 2
        assert centre == pytest.approx([8.11, 2.3], abs=0.05)   # right_0, from the scan
        texts = [m.text for m in list(bag.messages("/events"))[-1][1].markers]
        slot_events = [t for t in texts if t.startswith("slot right")]
        assert len(slot_events) == 1 and "at 8.1" in slot_events[0]
        assert "/local_plan" in bag.topics


def test_detect_slots_replays_the_bag(aisle_bag: Path, capsys: pytest.CaptureFixture[str]
                                      ) -> None:
    assert main(["detect-slots", "public_parking", "--bag", str(aisle_bag), "--json"]) == 0
    s = _json(capsys)
    assert s["odometry"] == "/odom" and s["laser_mount"] == pytest.approx([0.541, 0.0, 0.0])
    assert s["reported"] == 12 and s["false_slots"] == 0 and s["missed_slots"] == []
    assert s["matched_free_slots"] == 12
    # map poses go through AMCL's map -> odom, whose own error (~0.1 m) dominates
    assert np.mean([r["centre_error_m"] for r in s["slots"]]) < 0.12
    for r in s["slots"]:
        assert r["centre_error_m"] < 0.2 and r["scene_free"]
        assert r["length_m"] == pytest.approx(2.125, abs=0.15)
        assert r["depth_m"] == pytest.approx(1.0, abs=0.1)
        assert r["sigma_xy_yaw"] is not None and max(r["sigma_xy_yaw"][:2]) < 0.05
        assert r["scene_slot"].startswith(r["side"])
    # the odom-frame pose is the map pose seen through the bag's map -> odom
    with open_bag(aisle_bag) as bag:
        m2o = [t for t in bag.transforms() if t.frame_id == "map"]
    first = s["slots"][0]
    e = min(m2o, key=lambda t: abs(t.stamp_ns - first["stamp_ns"]))
    x, y, _ = first["pose_odom"]
    c, sn = math.cos(e.yaw), math.sin(e.yaw)
    assert [e.x + c * x - sn * y, e.y + sn * x + c * y] == pytest.approx(
        first["pose_map"][:2], abs=0.02)


@pytest.mark.parametrize("period_s", ["0.1", "0.025"])
def test_detect_slots_on_the_bag_does_not_depend_on_the_scan_rate(
        aisle_bag: Path, period_s: str, capsys: pytest.CaptureFixture[str]) -> None:
    # Every 40 Hz scan (0.025 s) or one in four: the same 12 free slots, none false.
    assert main(["detect-slots", "public_parking", "--bag", str(aisle_bag), "--scan-period-s",
                 period_s, "--json"]) == 0
    s = _json(capsys)
    assert s["reported"] == 12 and s["matched_free_slots"] == 12
    assert s["false_slots"] == 0 and s["missed_slots"] == []
    for r in s["slots"]:
        assert r["length_m"] == pytest.approx(2.125, abs=0.15)


def test_detect_slots_thesis_detector_on_the_bag(aisle_bag: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["detect-slots", "public_parking", "--bag", str(aisle_bag), "--side", "right",
                 "--detector", "side_beams", "--json"]) == 0
    s = _json(capsys)
    assert s["sides"] == ["right"] and s["false_slots"] == 0 and s["reported"] >= 4
    assert all(r["side"] == "right" and r["sigma_xy_yaw"] is None for r in s["slots"])


@pytest.mark.parametrize(("args", "message"), [
    (["--scan", "/front_scan"], "scan topic '/front_scan' is not in bag"),
    (["--odom", "/wheels", "--tf", "/no_tf"], "odometry topic '/wheels' is not in bag"),
    (["--detector", "sonar"], "--detector"),
    (["--side", "up"], "--side"),
    (["--scan-period-s", "-1"], "--scan-period-s"),
])
def test_bad_bag_input_names_the_topic(aisle_bag: Path, capsys: pytest.CaptureFixture[str],
                                       args: list[str], message: str) -> None:
    try:
        rc = main(["detect-slots", "--bag", str(aisle_bag), *args])
    except SystemExit as exc:          # argparse's own range check of an option's value
        rc = int(exc.code or 0)
    assert rc == 2
    err = capsys.readouterr().err
    assert message in err
    if "topic" in message:
        assert "/scan (sensor_msgs/msg/LaserScan)" in err and "/amcl_pose" in err


def test_detect_slots_needs_a_scene_or_a_bag(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["detect-slots"]) == 2
    assert "--bag FILE" in capsys.readouterr().err
    assert main(["detect-slots", "--bag", str(tmp_path / "none.mcap")]) == 2
    assert "does not exist" in capsys.readouterr().err


@pytest.mark.parametrize("detector", ["scan_gaps", "side_beams"])
def test_detect_slots_on_the_real_ros1_bag(detector: str,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["detect-slots", "--bag", str(_REAL), "--scan", "/base_scan", "--detector",
                 detector, "--json"]) == 0
    s = _json(capsys)
    assert s["odometry"] == "/tf odom->base_link" and s["map_to_odom"] is False
    assert s["scans_used"] == 1638 and s["distance_m"] > 50
    for r in s["slots"]:
        assert r["pose_map"] is None and r["length_m"] > 0.9
