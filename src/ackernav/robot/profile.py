"""Robot profiles: frozen, validated records loaded from YAML (built-in name or file path)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from ackernav.config import from_mapping, load_yaml, opt
from ackernav.errors import ConfigError
from ackernav.geometry.footprint import Footprint

__all__ = ["ActuatorLimits", "LaserMount", "RobotProfile", "builtin_profiles", "load_profile"]

_HALF_PI = math.pi / 2.0


@dataclass(frozen=True)
class LaserMount:
    """Laser pose in ``base_link`` (metres, radians)."""

    x_m: float = opt(gt=-5.0, lt=5.0)
    y_m: float = opt(gt=-5.0, lt=5.0)
    z_m: float = opt(ge=0.0, lt=5.0)
    yaw_rad: float = opt(ge=-math.pi, le=math.pi)


@dataclass(frozen=True)
class ActuatorLimits:
    """Steering and drive actuator model (docs/conventions.md defaults where AgileX is silent)."""

    max_steer_rate_radps: float = opt(gt=0.0, le=20.0)
    steer_time_constant_s: float = opt(ge=0.0, le=2.0)
    max_accel_mps2: float = opt(gt=0.0, le=20.0)


@dataclass(frozen=True)
class RobotProfile:
    """Geometry and limits of one Ackermann robot; ``base_link`` is the rear-axle midpoint."""

    name: str = opt()
    description: str = opt()
    wheelbase_m: float = opt(gt=0.0, le=10.0)
    track_m: float = opt(gt=0.0, le=10.0)
    wheel_radius_m: float = opt(gt=0.0, le=2.0)
    tyre_width_m: float = opt(gt=0.0, le=1.0)
    front_overhang_m: float = opt(ge=0.0, le=5.0)
    rear_overhang_m: float = opt(ge=0.0, le=5.0)
    length_m: float = opt(gt=0.0, le=20.0)
    width_m: float = opt(gt=0.0, le=10.0)
    height_m: float = opt(gt=0.0, le=10.0)
    mass_kg: float = opt(gt=0.0, le=100_000.0)
    max_central_steer_rad: float | None = opt(gt=0.0, lt=_HALF_PI)
    max_inner_steer_rad: float = opt(gt=0.0, lt=_HALF_PI)
    max_speed_mps: float = opt(gt=0.0, le=50.0)
    command_timeout_s: float = opt(gt=0.0, le=10.0)
    laser_mount: LaserMount = opt()
    actuators: ActuatorLimits = opt()

    def __post_init__(self) -> None:
        body = self.wheelbase_m + self.front_overhang_m + self.rear_overhang_m
        if abs(body - self.length_m) > 1e-3:
            raise ConfigError(
                f"length_m: {self.length_m} must equal wheelbase_m + front_overhang_m + "
                f"rear_overhang_m = {body:.4f} (within 1 mm)")
        if self.track_m > self.width_m:
            raise ConfigError(f"track_m: {self.track_m} must be <= width_m ({self.width_m})")
        if self.max_central_steer_rad is not None and (
                self.max_inner_steer_rad < self.max_central_steer_rad):
            raise ConfigError(
                f"max_inner_steer_rad: {self.max_inner_steer_rad} contradicts "
                f"max_central_steer_rad {self.max_central_steer_rad}: the inner wheel always "
                "turns more than the central (bicycle) angle, so it must be >= the central limit")
        # The inner wheel must still point inwards at the tightest turn: R - d/2 > 0.
        if self.min_turning_radius_m <= self.track_m / 2.0:
            raise ConfigError(
                f"max_inner_steer_rad / max_central_steer_rad: the tightest turn "
                f"(R = {self.min_turning_radius_m:.3f} m) must exceed half the track "
                f"({self.track_m / 2:.3f} m)")

    # Derived limits -------------------------------------------------------------------
    @property
    def effective_max_central_steer_rad(self) -> float:
        """The central (bicycle) steering limit that binds, from both limits."""
        from ackernav.robot.kinematics import central_from_inner

        inner_as_central = float(central_from_inner(
            self.max_inner_steer_rad, self.wheelbase_m, self.track_m))
        if self.max_central_steer_rad is None:
            return inner_as_central
        return min(self.max_central_steer_rad, inner_as_central)

    @property
    def min_turning_radius_m(self) -> float:
        """Minimum turning radius of ``base_link`` (rear-axle midpoint)."""
        return self.wheelbase_m / math.tan(self.effective_max_central_steer_rad)

    @property
    def max_curvature_per_m(self) -> float:
        """Largest path curvature the robot can follow (1 / minimum radius)."""
        return 1.0 / self.min_turning_radius_m

    @property
    def max_outer_steer_rad(self) -> float:
        """Outer-wheel angle at the tightest turn."""
        r = self.min_turning_radius_m
        return math.atan(self.wheelbase_m / (r + self.track_m / 2.0))

    @property
    def max_inner_steer_used_rad(self) -> float:
        """Inner-wheel angle at the tightest turn (<= ``max_inner_steer_rad``)."""
        r = self.min_turning_radius_m
        return math.atan(self.wheelbase_m / (r - self.track_m / 2.0))

    @property
    def unreachable_radius_m(self) -> float:
        """r_m = L / tan(delta_m) (thesis eq. 17): no base_link circle tighter than this."""
        return self.min_turning_radius_m

    @property
    def unreachable_radius_outer_m(self) -> float:
        """r_1m = L / sin(delta_m) (thesis eq. 17): front-axle-midpoint radius at full lock."""
        return self.wheelbase_m / math.sin(self.effective_max_central_steer_rad)

    @property
    def footprint(self) -> Footprint:
        """The body rectangle in ``base_link``."""
        return Footprint(self.length_m, self.width_m, self.rear_overhang_m)

    def summary(self) -> dict[str, Any]:
        """Derived limits as a JSON-ready mapping."""
        fp = self.footprint
        return {
            "min_turning_radius_m": self.min_turning_radius_m,
            "max_inner_steer_rad": self.max_inner_steer_used_rad,
            "max_outer_steer_rad": self.max_outer_steer_rad,
            "max_central_steer_rad": self.effective_max_central_steer_rad,
            "unreachable_radius_m": self.unreachable_radius_m,
            "unreachable_radius_outer_m": self.unreachable_radius_outer_m,
            "inscribed_radius_center_m": fp.inscribed_radius_center_m,
            "circumscribed_radius_center_m": fp.circumscribed_radius_center_m,
            "inscribed_radius_base_m": fp.inscribed_radius_base_m,
            "circumscribed_radius_base_m": fp.circumscribed_radius_base_m,
        }


def builtin_profiles() -> list[str]:
    """Names of the profiles shipped with ackernav."""
    root = resources.files("ackernav") / "data" / "robots"
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".yaml"))


def load_profile(name_or_path: str | Path = "hunter2") -> RobotProfile:
    """Load a built-in profile by name (``hunter2``, ``hunter2_thesis``, ``tpcap_car``) or a
    YAML file."""
    text = str(name_or_path)
    if text in builtin_profiles():
        ref = resources.files("ackernav") / "data" / "robots" / f"{text}.yaml"
        with resources.as_file(ref) as path:
            data = load_yaml(path)
        source = f"{text} (built-in profile)"
    else:
        path = Path(text)
        if not path.exists():
            raise ConfigError(
                f"{text}: no such robot profile file; built-in profiles: "
                + ", ".join(builtin_profiles()))
        data = load_yaml(path)
        source = str(path)
    return from_mapping(RobotProfile, data, source=source)
