"""The teleop key state machine (the thesis's keyboard script): up/down change the speed by
0.1 m/s, left/right the yaw rate by 0.1 rad/s, space stops, q quits; limits from the profile.
``key_script`` turns a written key sequence into per-tick keys (a terminal-free key source)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ackernav.errors import ConfigError
from ackernav.robot.interface import Twist
from ackernav.robot.profile import RobotProfile

__all__ = ["KEYS", "TeleopState", "key_script"]

KEYS = ("up", "down", "left", "right", "space", "q")


@dataclass(frozen=True)
class TeleopState:
    """The command the keys have set so far; ``press`` returns the next state."""

    v_mps: float = 0.0
    omega_radps: float = 0.0
    max_v_mps: float = 1.5
    max_omega_radps: float = 1.146
    dv_mps: float = 0.1
    domega_radps: float = 0.1
    quit: bool = False

    @classmethod
    def for_profile(cls, profile: RobotProfile) -> TeleopState:
        """Limits: the profile's max speed, and the yaw rate at max speed on the tightest turn."""
        return cls(max_v_mps=profile.max_speed_mps,
                   max_omega_radps=profile.max_speed_mps / profile.min_turning_radius_m)

    def press(self, key: str) -> TeleopState:
        """The state after one key (unknown keys change nothing)."""
        def clip(x: float, m: float) -> float:
            return round(min(max(x, -m), m), 6)

        if key == "up":
            return replace(self, v_mps=clip(self.v_mps + self.dv_mps, self.max_v_mps))
        if key == "down":
            return replace(self, v_mps=clip(self.v_mps - self.dv_mps, self.max_v_mps))
        if key == "left":
            return replace(self, omega_radps=clip(self.omega_radps + self.domega_radps,
                                                  self.max_omega_radps))
        if key == "right":
            return replace(self, omega_radps=clip(self.omega_radps - self.domega_radps,
                                                  self.max_omega_radps))
        if key == "space":
            return replace(self, v_mps=0.0, omega_radps=0.0)
        if key == "q":
            return replace(self, v_mps=0.0, omega_radps=0.0, quit=True)
        return self

    @property
    def command(self) -> Twist:
        """The cmd_vel to send (the simulator clamps it to the turning limit)."""
        return Twist(self.v_mps, self.omega_radps)


def key_script(text: str, period_s: float) -> list[tuple[str, ...]]:
    """The keys pressed in each control tick of ``period_s``, from whitespace-separated tokens:
    a key (``up``, ``down``, ``left``, ``right``, ``space``, ``q``), optionally repeated
    (``up*3``), or a wait (``2.5s``: that many seconds of ticks). Keys go into the next
    tick; the script ends with ``q`` (added if missing). A bad token is a ConfigError."""
    if not (math.isfinite(period_s) and period_s > 0):
        raise ConfigError(f"key script: the control period must be > 0 s, got {period_s}")
    ticks: list[tuple[str, ...]] = []
    pending: list[str] = []
    for token in text.replace(",", " ").split():
        word = token.lower()
        if word.endswith("s") and word[:-1].replace(".", "", 1).isdigit():
            n = max(1, math.ceil(float(word[:-1]) / period_s - 1e-9))
            ticks.append(tuple(pending))
            ticks.extend(() for _ in range(n - 1))
            pending = []
            continue
        key, _, times = word.partition("*")
        if key not in KEYS or (times and not times.isdigit()):
            raise ConfigError(f"key script: {token!r} is not a key ({', '.join(KEYS)}, "
                              "optionally KEY*N) or a wait like 2.5s")
        pending.extend([key] * (int(times) if times else 1))
    if "q" not in pending and not any("q" in t for t in ticks):
        pending.append("q")
    if pending:
        ticks.append(tuple(pending))
    return ticks
