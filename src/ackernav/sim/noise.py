"""Noise profiles of the simulator (docs/conventions.md "realistic defaults").

``default``: laser range sigma 0.01 m and 1 % dropouts (NaN); odometry per-trial speed scale
N(1, 0.02) and steering bias N(0, 0.005 rad) plus white noise on each speed and steering
feedback sample; trial starts within +-0.2 m and +-5 deg (applied only when a reset asks).
``none`` turns everything off; ``harsh`` doubles everything.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from ackernav.config import opt
from ackernav.errors import ConfigError

__all__ = ["NOISE_PROFILES", "NoiseProfile", "noise_profile"]


@dataclass(frozen=True)
class NoiseProfile:
    """Sensor, odometry and start-pose noise; sigmas are standard deviations."""

    name: str = opt("default")
    laser_range_sigma_m: float = opt(0.01, ge=0.0, le=1.0)
    laser_dropout_rate: float = opt(0.01, ge=0.0, lt=1.0)
    odom_speed_scale_sigma: float = opt(0.02, ge=0.0, le=0.5)
    odom_steer_bias_sigma_rad: float = opt(0.005, ge=0.0, le=0.2)
    odom_speed_sigma_mps: float = opt(0.01, ge=0.0, le=1.0, doc="white, per feedback sample")
    odom_steer_sigma_rad: float = opt(0.002, ge=0.0, le=0.2, doc="white, per feedback sample")
    start_xy_m: float = opt(0.2, ge=0.0, le=10.0, doc="uniform +- on x and y")
    start_yaw_rad: float = opt(math.radians(5.0), ge=0.0, le=math.pi, doc="uniform +-")

    def scaled(self, factor: float, name: str) -> NoiseProfile:
        """Every magnitude multiplied by ``factor`` (dropout rate capped below 1)."""
        changes: dict[str, float | str] = {"name": name}
        for f in fields(self):
            if f.name != "name":
                changes[f.name] = getattr(self, f.name) * factor
        changes["laser_dropout_rate"] = min(float(changes["laser_dropout_rate"]), 0.99)
        return replace(self, **changes)  # type: ignore[arg-type]


_DEFAULT = NoiseProfile()
NOISE_PROFILES = ("default", "none", "harsh")


def noise_profile(name: str = "default") -> NoiseProfile:
    """The built-in profile ``default``, ``none`` or ``harsh``."""
    if name == "default":
        return _DEFAULT
    if name == "none":
        return _DEFAULT.scaled(0.0, "none")
    if name == "harsh":
        return _DEFAULT.scaled(2.0, "harsh")
    raise ConfigError(f"noise: unknown profile {name!r}; allowed: {', '.join(NOISE_PROFILES)}")
