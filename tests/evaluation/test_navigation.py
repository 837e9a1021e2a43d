"""A short navigation trial in the simulator: reached, measured, written to a run folder."""

from __future__ import annotations

import json
from pathlib import Path

from ackernav.geometry.se2 import Pose2D
from ackernav.missions.goto import NavigationRequest, run_navigation
from ackernav.missions.stack import StackOptions
from ackernav.robot import load_profile
from ackernav.world import load_world


def test_short_goal_is_reached_and_written(tmp_path: Path) -> None:
    world = load_world("public_parking")
    req = NavigationRequest(world, load_profile("hunter2"),
                            StackOptions(pose_source="ground_truth", noise="none",
                                         perturb_start=False),
                            seed=0, goal=Pose2D(9.0, 4.3, 0.0))
    s = run_navigation(req, tmp_path / "run")
    assert s["outcome"] == "reached_clean"
    assert s["collision_count"] == 0 and s["recovery_count"] == 0
    assert s["final_error_m"] <= 0.25
    assert 4.5 < s["path_length_m"] < 6.0
    assert s["cross_track_rms_m"] < 0.05
    saved = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert saved["outcome"] == "reached_clean"
    assert (tmp_path / "run" / "run.png").stat().st_size > 1000


def test_amcl_pose_is_refined_against_the_map() -> None:
    # AMCL's cloud mean is centimetres to decimetres off; the navigator drives on the
    # scan-matched pose, which the summary measures against the truth beside AMCL's.
    world = load_world("public_parking")
    req = NavigationRequest(world, load_profile("hunter2"), StackOptions(pose_source="amcl"),
                            seed=1, goal=Pose2D(9.0, 4.3, 0.0))
    s = run_navigation(req)
    assert s["reached"] and s["collision_count"] == 0
    assert s["pose_refinement"] == {"scan_match": True, "smoothed_map_to_odom": True}
    assert s["navigation_pose_rms_m"] < 0.03
    assert s["navigation_pose_rms_m"] < s["localization_rms_m"]
    assert s["cross_track_rms_true_m"] < 0.05
