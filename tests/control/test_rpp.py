"""Closed-loop Regulated Pure Pursuit: tracking, reversing, regulation, limits, collisions."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ackernav.control import CollisionAheadError, make_controller
from ackernav.robot.profile import load_profile

from ._loop import arc_path, cross_track, run_loop
from ._scenes import costmap_with_discs, path

PROFILE = load_profile("hunter2")


@pytest.mark.parametrize("speed", [0.5, 1.0])
@pytest.mark.parametrize("name", ["straight", "circle_r3", "s_curve", "cusp"])
def test_tracks_paths(name: str, speed: float) -> None:
    p = path(name)
    c = make_controller("rpp", PROFILE, overrides={"desired_linear_vel": speed})
    tr = run_loop(c, p, PROFILE, p.poses[0], 60.0)
    e = cross_track(tr.poses, p)
    assert np.sqrt(np.mean(e**2)) < 0.01
    assert e.max() < 0.03
    assert np.hypot(*(tr.poses[-1, :2] - p.poses[-1, :2])) < 0.1
    if name == "cusp":
        assert tr.speed.min() < -0.3 and tr.speed.max() > 0.3   # drove both ways


def test_converges_from_an_offset_start() -> None:
    p = path("straight")
    c = make_controller("rpp", PROFILE)
    tr = run_loop(c, p, PROFILE, np.array([0.0, 0.2, math.radians(5)]), 30.0)
    e = cross_track(tr.poses, p)
    assert e[0] == pytest.approx(0.2)
    assert e[len(e) // 2:].max() < 0.01


def test_thesis_preset_tracks_worse_than_default() -> None:
    p = path("s_curve")
    errs = {}
    for preset in (None, "thesis"):
        c = make_controller("rpp", PROFILE, preset=preset)
        tr = run_loop(c, p, PROFILE, p.poses[0], 60.0)
        errs[preset] = float(np.sqrt(np.mean(cross_track(tr.poses, p) ** 2)))
    assert errs[None] < errs["thesis"]


def test_slows_down_on_tight_curves() -> None:
    p = path("circle_r3")
    tight = make_controller("rpp", PROFILE, overrides={"desired_linear_vel": 1.0,
                                                       "regulated_linear_scaling_min_radius": 6.0})
    tr = run_loop(tight, p, PROFILE, p.poses[0], 60.0)
    on_circle = tr.speed[150:250]
    assert on_circle.max() == pytest.approx(0.5, abs=0.03)   # 1.0 * 3 / 6
    tr_free = run_loop(make_controller("rpp", PROFILE, overrides={"desired_linear_vel": 1.0}),
                       p, PROFILE, p.poses[0], 60.0)
    assert tr_free.speed[100:200].min() > 0.95


def test_slows_down_near_obstacles() -> None:
    p = path("straight")
    # A disc beside the path: centre clearance about 0.45 m from the footprint centre line.
    cm = costmap_with_discs([(3.0, 0.6, 0.15)])
    c = make_controller("rpp", PROFILE)
    c.set_plan(p)
    near = c.compute_velocity_commands(np.array([2.7, 0.0, 0.0]), (0.5, 0.0), cm)
    c.set_plan(p)
    far = c.compute_velocity_commands(np.array([1.0, 0.0, 0.0]), (0.5, 0.0), cm)
    assert far.v_mps == pytest.approx(0.5)
    assert 0.25 <= near.v_mps < 0.45


def test_collision_ahead_raises() -> None:
    p = path("straight")
    cm = costmap_with_discs([(2.0, 0.0, 0.2)])
    c = make_controller("rpp", PROFILE)
    c.set_plan(p)
    with pytest.raises(CollisionAheadError, match="collision ahead"):
        c.compute_velocity_commands(np.array([0.5, 0.0, 0.0]), (0.5, 0.0), cm)
    c.set_plan(p)
    ok = c.compute_velocity_commands(np.array([0.0, 0.0, 0.0]), (0.5, 0.0), cm)
    assert ok.v_mps > 0.0


@settings(max_examples=60, deadline=None)
@given(x=st.floats(-1.0, 7.0), y=st.floats(-1.5, 1.5), yaw=st.floats(-math.pi, math.pi),
       v=st.floats(-1.5, 1.5), w=st.floats(-2.0, 2.0), speed=st.floats(0.1, 1.5),
       name=st.sampled_from(["straight", "s_curve", "cusp"]))
def test_never_exceeds_limits(x, y, yaw, v, w, speed, name) -> None:
    c = make_controller("rpp", PROFILE, overrides={"desired_linear_vel": speed})
    c.set_plan(path(name))
    tw = c.compute_velocity_commands(np.array([x, y, yaw]), (v, w), None)
    assert abs(tw.v_mps) <= PROFILE.max_speed_mps + 1e-12
    assert abs(tw.v_mps) <= speed + 1e-12
    assert abs(tw.omega_radps) <= abs(tw.v_mps) / PROFILE.min_turning_radius_m + 1e-9


def test_steer_rate_regulation_slows_into_an_s_bend() -> None:
    # Full lock left then full lock right: the steering needs time to swing across.
    lock = math.tan(PROFILE.effective_max_central_steer_rad) / PROFILE.wheelbase_m
    p = arc_path([(2.0, 0.0, 0.0, 1), (0.8, lock, lock, 1), (0.8, -lock, -lock, 1),
                  (2.0, 0.0, 0.0, 1)])
    speeds = {}
    for on in (True, False):
        c = make_controller("rpp", PROFILE, overrides={"use_steer_rate_regulation": on,
                                                       "use_regulated_linear_velocity_scaling":
                                                       False})
        tr = run_loop(c, p, PROFILE, p.poses[0], 40.0)
        speeds[on] = tr.speed
    assert speeds[False].max() == pytest.approx(0.5, abs=0.02)
    # Regulated: slower before and through the bend (never below its minimum speed) ...
    assert speeds[True][40:120].min() < 0.3
    assert speeds[True][40:].min() >= 0.1 - 1e-6 or speeds[True][-1] < 0.1
    # ... and off the thesis preset (stock Nav2 has no such regulation).
    assert make_controller("rpp", PROFILE, preset="thesis").options.use_steer_rate_regulation \
        is False
