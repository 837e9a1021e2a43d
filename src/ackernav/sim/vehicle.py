"""Vehicle model: a kinematic bicycle at the rear axle driven through the actuator model
(steering rate limit, first-order steering lag, acceleration limit; docs/conventions.md).

Scalar ``math`` code: one physics step costs a few microseconds.
"""

from __future__ import annotations

import math

from ackernav.robot.profile import ActuatorLimits

__all__ = ["actuate", "arc"]


def actuate(steer_rad: float, v_mps: float, steer_target_rad: float, v_target_mps: float,
            dt: float, limits: ActuatorLimits, decel_mps2: float) -> tuple[float, float]:
    """Steering and speed after ``dt``: exact first-order lag towards the target steering,
    clipped to the rate limit; speed slewed at the acceleration (or braking) limit."""
    tau = limits.steer_time_constant_s
    if tau > 0.0:
        lagged = steer_target_rad + (steer_rad - steer_target_rad) * math.exp(-dt / tau)
    else:
        lagged = steer_target_rad
    max_ds = limits.max_steer_rate_radps * dt
    steer = steer_rad + min(max(lagged - steer_rad, -max_ds), max_ds)
    braking = v_target_mps == 0.0 or (v_target_mps * v_mps < 0.0) or (
        abs(v_target_mps) < abs(v_mps))
    max_dv = (decel_mps2 if braking else limits.max_accel_mps2) * dt
    v = v_mps + min(max(v_target_mps - v_mps, -max_dv), max_dv)
    return steer, v


def arc(x: float, y: float, yaw: float, ds: float, dyaw: float) -> tuple[float, float, float]:
    """Exact motion along a circular arc of length ``ds`` turning by ``dyaw``."""
    if abs(dyaw) < 1e-9:
        sinc, cosc = 1.0 - dyaw * dyaw / 6.0, dyaw / 2.0
    else:
        sinc, cosc = math.sin(dyaw) / dyaw, (1.0 - math.cos(dyaw)) / dyaw
    c, s = math.cos(yaw), math.sin(yaw)
    nx = x + ds * (c * sinc - s * cosc)
    ny = y + ds * (s * sinc + c * cosc)
    nyaw = (yaw + dyaw + math.pi) % (2.0 * math.pi) - math.pi
    return nx, ny, nyaw
