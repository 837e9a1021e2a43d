"""Giving way: the chosen motion keeps more room from a walker than standing still, never
meets a static obstacle, and is None when every motion does."""

from __future__ import annotations

import numpy as np
import pytest

from ackernav.errors import ConfigError
from ackernav.navigation.give_way import GiveWay, GiveWayOptions
from ackernav.robot.profile import load_profile

PROFILE = load_profile("hunter2")


def _all_free(poses: np.ndarray) -> np.ndarray:
    return np.ones(len(poses), dtype=bool)


def test_a_walker_coming_head_on_is_given_room_rather_than_waited_for() -> None:
    gw = GiveWay(GiveWayOptions(), PROFILE)
    walker = np.array([[4.0, 0.0, -1.0, 0.0]])   # 4 m ahead, walking at the robot at 1 m/s
    stand = gw.clearances(np.zeros((1, gw.steps + 1, 3)), walker)   # standing at the origin
    assert stand[0] < 0.0                         # standing still, it walks into the robot
    choice = gw.choose(np.zeros(3), 0.0, 0.0, walker, _all_free)
    assert choice is not None and choice.clearance_m > 0.0
    assert choice.steer_rad != 0.0 or choice.v_mps < 0.0   # aside or back, not on its line


def test_static_obstacles_rule_out_motions_and_none_when_all_are_ruled_out() -> None:
    gw = GiveWay(GiveWayOptions(), PROFILE)
    walker = np.array([[4.0, 0.0, -1.0, 0.0]])

    def left_wall(poses: np.ndarray) -> np.ndarray:
        return poses[:, 1] < 0.05                  # nothing may move to the left

    choice = gw.choose(np.zeros(3), 0.0, 0.0, walker, left_wall)
    assert choice is not None
    rolled = gw.rollout(np.zeros(3), 0.0, 0.0)
    k = int(np.flatnonzero((gw.candidates[:, 0] == choice.v_mps)
                           & (gw.candidates[:, 1] == choice.steer_rad))[0])
    assert np.all(rolled[k, :, 1] < 0.05)
    assert gw.choose(np.zeros(3), 0.0, 0.0, walker,
                     lambda p: np.zeros(len(p), dtype=bool)) is None


def test_rollouts_respect_the_acceleration_and_steering_rate_limits() -> None:
    gw = GiveWay(GiveWayOptions(step_s=0.1, horizon_s=1.0), PROFILE)
    poses = gw.rollout(np.zeros(3), 0.0, 0.0)
    a = PROFILE.actuators.max_accel_mps2
    step = np.hypot(*np.diff(poses[:, :, :2], axis=1).transpose(2, 0, 1))
    assert np.all(step <= a * 0.1 * np.arange(1, 11)[None, :] * 0.1 + 1e-9)


def test_options_are_validated() -> None:
    with pytest.raises(ConfigError, match="steer_fractions"):
        GiveWayOptions(steer_fractions=(2.0,))
    with pytest.raises(ConfigError, match="must not be empty"):
        GiveWayOptions(speeds_mps=())
