"""A short navigation trial in the simulator: reached, measured, written to a run folder."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ackernav.evaluation.navigation import NavigationRequest, run_navigation
from ackernav.geometry.se2 import Pose2D
from ackernav.missions.stack import StackOptions
from ackernav.navigation.navigator import NavigatorOptions
from ackernav.robot import load_profile
from ackernav.world import load_world


def test_short_goal_is_reached_and_written(tmp_path: Path) -> None:
    world = load_world("public_parking")
    req = NavigationRequest(world, load_profile("hunter2"),
                            StackOptions(pose_source="ground_truth", noise="none"),
                            seed=0, goal=Pose2D(9.0, 4.3, 0.0), perturb_start=False)
    s = run_navigation(req, tmp_path / "run")
    assert s["outcome"] == "reached_clean"
    assert s["collision_count"] == 0 and s["recovery_count"] == 0
    assert "final_error_m" not in s
    assert s["true_final_error_m"] <= 0.25
    # On the true pose the navigator stops within its own goal tolerance.
    assert s["true_final_error_m"] <= NavigatorOptions().xy_goal_tolerance + 1e-6
    assert s["true_final_yaw_error_deg"] <= 15.0
    assert s["mission_status"] == "succeeded" and s["end_reason"] == "mission done"
    assert s["longest_stop_s"] <= 1.0
    assert 0.0 < s["min_clearance_m"] < 5.0
    assert s["actual_start"] == [world.start_pose.x, world.start_pose.y, world.start_pose.yaw]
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
    assert s["actual_start"] != s["start"]     # perturbed; the robot is told the nominal one
    assert s["pose_refinement"] == {"scan_match": True, "smoothed_map_to_odom": True}
    assert s["navigation_pose_rms_m"] < 0.03
    assert s["navigation_pose_rms_m"] < s["localization_rms_m"]
    assert s["cross_track_rms_true_m"] < 0.05


def test_over_the_time_budget_the_trial_fails() -> None:
    # The budget: time_factor x the planned route's time at the nominal speed (at least
    # min_time_s); the evaluator's TimeBudget ends the run, the outcome is failed.
    world = load_world("public_parking")
    req = NavigationRequest(world, load_profile("hunter2"),
                            StackOptions(pose_source="ground_truth", noise="none"),
                            seed=0, goal=Pose2D(9.0, 4.3, 0.0), perturb_start=False,
                            time_factor=0.3, min_time_s=1.0)
    s = run_navigation(req)
    assert s["outcome"] == "failed" and not s["reached"]
    assert s["mission_status"] == "active"
    assert s["failure_reason"].startswith("timeout after")
    assert "budget" in s["failure_reason"]
    assert s["time_to_goal_s"] is None
    # 0.3 x about 4.7 m at 0.5 m/s: under 3 s of robot time.
    assert 1.0 < s["sim_time_s"] < 3.5


def _walled_corridor(width: float) -> Any:
    from ackernav.world import scene_from_mapping

    wall = {"type": "wall", "width_m": 0.2}
    top = 1.0 + width
    return scene_from_mapping({
        "name": "corridor", "bounds": [-1, -1, 19, top + 2],
        "obstacles": [
            {**wall, "name": "s", "points": [[0, 0.9], [18, 0.9]]},
            {**wall, "name": "n", "points": [[0, top + 0.1], [18, top + 0.1]]},
            {**wall, "name": "w", "points": [[0.1, 0.8], [0.1, top + 0.2]]},
            {**wall, "name": "e", "points": [[17.9, 0.8], [17.9, top + 0.2]]}],
        "routes": {"along": {"start": [1.5, 1.0 + width / 2, 0.0],
                             "goal": [16.0, 1.0 + width / 2, 0.0]}}})


def test_a_closed_corridor_ends_blocked_standing_with_no_contact() -> None:
    from shapely.geometry import box as sbox

    from ackernav.world.model import Obstacle

    world = _walled_corridor(2.6)
    barrier = Obstacle("unmapped_barrier", "box", sbox(8.0, 0.95, 8.4, 3.65))
    req = NavigationRequest(world, load_profile("hunter2"),
                            StackOptions(pose_source="odometry", noise="none"), seed=0,
                            route="along", perturb_start=False, objects=(barrier,))
    s = run_navigation(req)
    assert s["outcome"] == "blocked", s["failure_reason"]
    assert s["collision_count"] == 0 and s["way_exists"] is False
    assert s["unmapped_objects"] == ["unmapped_barrier"] and s["map_source"] == "exact"
    blocked_at = next(e["t_s"] for e in s["events"] if e["kind"] == "failed")
    first_no_path = next(e["t_s"] for e in s["events"] if e["kind"] == "no_path")
    assert blocked_at - first_no_path <= 6.5 and blocked_at < 40.0
    assert s["brake_time_s"] is not None


def test_a_walker_coming_head_on_is_given_way_not_waited_for() -> None:
    from ackernav.world.model import Agent

    world = _walled_corridor(3.2)
    walker = Agent("head_on", ((14.0, 2.75), (3.0, 2.75), (3.0, 1.6)), 1.0, 0.3,
                   start_delay_s=2.0, repeat=False)
    req = NavigationRequest(world, load_profile("hunter2"),
                            StackOptions(pose_source="odometry", noise="none"), seed=0,
                            route="along", perturb_start=False, extra_agents=(walker,))
    s = run_navigation(req)
    assert s["collision_count"] == 0 and s["min_agent_distance_m"] > 0.0
    assert s["give_way_count"] >= 1 and s["reached"], s["failure_reason"]
