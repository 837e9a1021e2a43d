"""Robot profiles: built-ins load; each kind of bad file gives an error naming file and key."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from ackernav.errors import ConfigError
from ackernav.robot import builtin_profiles, load_profile


def _write(tmp_path: Path, **changes: object) -> Path:
    data = yaml.safe_load((Path(__file__).resolve().parents[2] / "src" / "ackernav" / "data"
                           / "robots" / "hunter2.yaml").read_text())
    for key, value in changes.items():
        if value is _DELETE:
            del data[key]
        else:
            data[key] = value
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


_DELETE = object()


def test_builtins() -> None:
    assert {"hunter2", "hunter2_thesis"} <= set(builtin_profiles())
    p = load_profile("hunter2")
    assert p.wheelbase_m == 0.650 and p.track_m == 0.605 and p.max_speed_mps == 1.5
    assert p.footprint.length_m == 0.98 and p.footprint.width_m == 0.745
    assert abs(p.footprint.inscribed_radius_center_m - 0.3725) < 1e-12
    assert abs(p.footprint.circumscribed_radius_center_m - 0.6155) < 1e-4
    assert abs(p.footprint.inscribed_radius_base_m - 0.165) < 1e-12
    assert abs(p.footprint.circumscribed_radius_base_m - 0.896) < 1e-3


def test_user_file_loads(tmp_path: Path) -> None:
    p = load_profile(_write(tmp_path, name="mine"))
    assert p.name == "mine"


def test_unknown_key(tmp_path: Path) -> None:
    path = _write(tmp_path, wheel_base=0.6)
    with pytest.raises(ConfigError, match=r"robot\.yaml: wheel_base: unknown key"):
        load_profile(path)


def test_missing_key(tmp_path: Path) -> None:
    path = _write(tmp_path, track_m=_DELETE)
    with pytest.raises(ConfigError, match=r"robot\.yaml: track_m: missing key"):
        load_profile(path)


def test_negative_wheelbase(tmp_path: Path) -> None:
    path = _write(tmp_path, wheelbase_m=-0.65)
    with pytest.raises(ConfigError, match=r"wheelbase_m: -0.65 is out of range; allowed: > 0.0"):
        load_profile(path)


def test_steering_at_right_angle(tmp_path: Path) -> None:
    path = _write(tmp_path, max_inner_steer_rad=1.6)
    msg = r"max_inner_steer_rad: 1.6 is out of range; allowed: > 0.0 and < 1.57"
    with pytest.raises(ConfigError, match=msg):
        load_profile(path)


def test_contradicting_steering_limits(tmp_path: Path) -> None:
    path = _write(tmp_path, max_central_steer_rad=0.6, max_inner_steer_rad=0.5)
    with pytest.raises(ConfigError, match=r"max_inner_steer_rad: 0.5 contradicts"):
        load_profile(path)


def test_lengths_must_add_up(tmp_path: Path) -> None:
    path = _write(tmp_path, length_m=1.2)
    with pytest.raises(ConfigError, match=r"length_m: 1.2 must equal wheelbase_m"):
        load_profile(path)


def test_wrong_type(tmp_path: Path) -> None:
    path = _write(tmp_path, max_speed_mps="fast")
    with pytest.raises(ConfigError, match=r"max_speed_mps: expected a number"):
        load_profile(path)


def test_nested_unknown_key(tmp_path: Path) -> None:
    path = _write(tmp_path, actuators={"max_steer_rate_radps": 1.0, "steer_time_constant_s": 0.1,
                                       "max_accel_mps2": 1.0, "jerk": 3})
    with pytest.raises(ConfigError, match=r"actuators\.jerk: unknown key"):
        load_profile(path)


def test_unknown_profile_name() -> None:
    with pytest.raises(ConfigError, match="built-in profiles: hunter2, hunter2_thesis"):
        load_profile("hunter3")


def test_tpcap_car_profile() -> None:
    """The TPCAP car: 4.689 m x 1.942 m, steering 0.7 rad -> R_min 3.32 m (central binds)."""
    p = load_profile("tpcap_car")
    assert p.length_m == pytest.approx(4.689)
    assert p.min_turning_radius_m == pytest.approx(2.8 / math.tan(0.7))
    assert round(p.min_turning_radius_m, 2) == 3.32
    assert p.effective_max_central_steer_rad == pytest.approx(0.7)
    assert p.actuators.max_steer_rate_radps == 0.5 and p.max_speed_mps == 2.5
    assert "tpcap_car" in builtin_profiles()
