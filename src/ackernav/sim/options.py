"""The simulator's options record."""

from __future__ import annotations

from dataclasses import dataclass

from ackernav.config import opt
from ackernav.sim.noise import NOISE_PROFILES

__all__ = ["SimOptions"]


@dataclass(frozen=True)
class SimOptions:
    """Physics step, noise and laser of one Simulator; the robot profile is passed apart.

    ``wheel_slip_ratio`` makes the ground speed ``(1 - ratio)`` times the wheel speed and
    ``understeer_ratio`` the yaw rate ``(1 - ratio)`` times the kinematic one; odometry still
    integrates the wheel feedback, so both show up as odometry drift.
    """

    physics_dt_s: float = opt(0.01, gt=0.0, le=0.01)
    noise: str = opt("default", choices=NOISE_PROFILES)
    laser: str = opt("utm30lx")
    wheel_slip_ratio: float = opt(0.0, ge=0.0, lt=0.5)
    understeer_ratio: float = opt(0.0, ge=0.0, lt=0.5)
    brake_decel_mps2: float | None = opt(None, gt=0.0, le=20.0,
                                         doc="timeout braking; None: profile max_accel_mps2")
    contact_bisections: int = opt(10, ge=0, le=30, doc="refine the stop before a contact")
    agent_sweep_tol_m: float = opt(1e-3, gt=0.0, le=0.05,
                                   doc="swept test: agents may touch from this gap on")
    grid_cell_m: float = opt(2.0, gt=0.1, le=50.0)
    agents_yield: bool = opt(True, doc="pedestrians wait instead of walking into the robot")
    agent_yield_margin_m: float = opt(0.3, ge=0.0, le=5.0)
