"""Regulated Pure Pursuit for a car (Nav2's RPP semantics, with curvature feed-forward).

Deviations from Nav2, all for an Ackermann robot with steering lag:
- the command curvature is the path curvature ``curvature_feedforward_preview_s`` ahead plus
  a cross-track / heading correction with pure pursuit's own linearised gains
  (2 / L_d^2, 2 / L_d); ``use_curvature_feedforward: false`` gives Nav2's 2 y / L_d^2;
- paths with cusps are followed segment by segment: slow down to the cusp, stop, re-steer
  while standing (a creeping 1 mm/s command), then drive the next segment;
- the proximity cost is read under the footprint centre (docs/conventions.md);
- ``use_rotate_to_heading`` must be false and ``desired_linear_vel`` within the profile.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ackernav.config import from_mapping, opt
from ackernav.control._collision import center_cost, footprint_in_collision, outline_points
from ackernav.control._plan import SegmentCursor, resteer_ticks
from ackernav.control.interface import CollisionAheadError, register_controller
from ackernav.control.rpp_regulation import (
    approach_scaled_speed,
    carrot_point,
    cost_scaled_speed,
    curvature_scaled_speed,
    lookahead_distance,
)
from ackernav.errors import ConfigError
from ackernav.maps.grid import Costmap2D
from ackernav.planning.path import Path
from ackernav.robot.interface import Twist
from ackernav.robot.kinematics import clamp_twist
from ackernav.robot.profile import RobotProfile

__all__ = ["THESIS_PRESET", "RPPOptions", "RegulatedPurePursuit"]

_CREEP_MPS = 1e-3


@dataclass(frozen=True)
class RPPOptions:
    """Nav2 RPP parameters (same names and meaning) plus the car-specific extras."""

    desired_linear_vel: float = opt(0.5, gt=0.0, le=50.0)
    # With curvature feed-forward the lookahead sets only the feedback gains (2 / L_d^2 on
    # the lateral error, 2 / L_d on the heading error). Nav2's 0.6 m gives a loop that
    # turns centimetre localisation noise into steering swings; 0.8 m (damping about 0.7)
    # keeps the tracking error under 1 cm with fewer steering reversals.
    lookahead_dist: float = opt(0.8, gt=0.0, le=20.0)
    min_lookahead_dist: float = opt(0.3, gt=0.0, le=20.0)
    max_lookahead_dist: float = opt(0.9, gt=0.0, le=20.0)
    lookahead_time: float = opt(1.5, gt=0.0, le=20.0)
    use_velocity_scaled_lookahead_dist: bool = opt(False)
    min_approach_linear_velocity: float = opt(0.05, gt=0.0, le=5.0)
    approach_velocity_scaling_dist: float = opt(0.6, ge=0.0, le=20.0)
    use_collision_detection: bool = opt(True)
    max_allowed_time_to_collision_up_to_carrot: float = opt(1.0, gt=0.0, le=20.0)
    use_regulated_linear_velocity_scaling: bool = opt(True)
    use_cost_regulated_linear_velocity_scaling: bool = opt(True)
    # Twice the Hunter's 1.309 m minimum radius: a turn tighter than 2.6 m (more than about
    # 14 deg of steering) is driven slower, down to half speed at full lock, which gives the
    # 1 rad/s steering time to follow. Nav2's 0.9 m never triggers on a car with R_min 1.31 m.
    regulated_linear_scaling_min_radius: float = opt(2.6, gt=0.0, le=100.0)
    regulated_linear_scaling_min_speed: float = opt(0.25, gt=0.0, le=5.0)
    # Distance from the footprint centre (inscribed radius 0.3725 m) at which proximity
    # scaling starts; Nav2's 0.3 m is inside the Hunter's inscribed radius and never acts.
    cost_scaling_dist: float = opt(0.55, gt=0.0, le=10.0)
    cost_scaling_gain: float = opt(1.0, gt=0.0, le=1.0)
    inflation_cost_scaling_factor: float = opt(10.0, gt=0.0, le=100.0)
    allow_reversing: bool = opt(True)
    max_robot_pose_search_dist: float = opt(2.0, gt=0.0, le=100.0)
    use_interpolation: bool = opt(True)
    use_rotate_to_heading: bool = opt(False)
    # Not in Nav2:
    use_curvature_feedforward: bool = opt(True)
    curvature_feedforward_preview_s: float = opt(0.15, ge=0.0, le=2.0)
    curvature_feedforward_window_m: float = opt(0.0, ge=0.0, le=5.0)
    # Slow down where the path's steering changes faster than the actuator's rate limit can
    # follow at speed (an S-bend of full-lock primitives before a door): over the next
    # ``steer_rate_horizon_m`` the speed keeps the needed steering rate within
    # ``steer_rate_margin`` of the profile's limit, not below ``steer_rate_min_speed``.
    use_steer_rate_regulation: bool = opt(True)
    steer_rate_horizon_m: float = opt(1.0, gt=0.0, le=10.0)
    steer_rate_margin: float = opt(0.7, gt=0.0, le=1.0)
    steer_rate_min_speed: float = opt(0.1, gt=0.0, le=5.0)
    cusp_tolerance_m: float = opt(0.05, gt=0.0, le=1.0)
    controller_period_s: float = opt(0.05, gt=0.0, le=1.0)
    path_resolution_m: float = opt(0.05, gt=0.0, le=1.0)

    def __post_init__(self) -> None:
        if self.use_rotate_to_heading:
            raise ConfigError("use_rotate_to_heading: must be false for a car-like robot "
                              "(it cannot rotate in place)")
        if not self.min_lookahead_dist <= self.max_lookahead_dist:
            raise ConfigError(f"min_lookahead_dist ({self.min_lookahead_dist}) must be <= "
                              f"max_lookahead_dist ({self.max_lookahead_dist})")


THESIS_PRESET: Mapping[str, Any] = {
    # The thesis ran stock Nav2 RPP at 0.6 m/s with a 0.6 m lookahead (inflation 0.5 m is
    # the costmap's setting); Nav2's defaults elsewhere, no feed-forward.
    "desired_linear_vel": 0.6,
    "lookahead_dist": 0.6,
    "regulated_linear_scaling_min_radius": 0.9,
    "use_cost_regulated_linear_velocity_scaling": False,
    "cost_scaling_dist": 0.3,
    "inflation_cost_scaling_factor": 3.0,
    "use_curvature_feedforward": False,
    "use_steer_rate_regulation": False,
}


class RegulatedPurePursuit:
    """Nav2-style RPP following one path segment at a time (see the module notes)."""

    def __init__(self, profile: RobotProfile, options: RPPOptions | None = None) -> None:
        self.profile = profile
        self.options = options or RPPOptions()
        o = self.options
        if o.desired_linear_vel > profile.max_speed_mps:
            raise ConfigError(f"desired_linear_vel: {o.desired_linear_vel} exceeds the "
                              f"{profile.name} maximum speed {profile.max_speed_mps} m/s")
        self._outline = outline_points(profile.footprint, 0.05)
        self._cursor: SegmentCursor | None = None
        self._dwell = 0
        self._last_steer = 0.0
        self.last_carrot: NDArray[np.float64] | None = None

    def set_plan(self, path: Path) -> None:
        """Follow ``path`` from its start (cusps split it into segments)."""
        if len(path) < 2:
            raise ConfigError("path: a controller needs at least two poses")
        if path.cusps and not self.options.allow_reversing:
            raise ConfigError("path has cusps but allow_reversing is false")
        if not self.options.allow_reversing and int(path.direction[0]) < 0:
            raise ConfigError("path drives in reverse but allow_reversing is false")
        self._cursor = SegmentCursor(path, self.options.path_resolution_m)
        self._dwell = 0

    def reset(self) -> None:
        """Forget the path and the standing re-steer."""
        self._cursor = None
        self._dwell = 0
        self._last_steer = 0.0

    @property
    def local_plan(self) -> Path | None:
        """Read-only: the active segment from the robot's projection to
        ``max_lookahead_dist`` ahead (what ``/local_plan`` shows); None without a path."""
        cur = self._cursor
        if cur is None:
            return None
        seg, i = cur.segment, cur.index
        hi = int(np.searchsorted(seg.s, seg.s[i] + self.options.max_lookahead_dist, "right"))
        sl = slice(i, max(hi, i + 2))
        poses = seg.poses[sl].copy()
        return Path(poses, np.full(len(poses), seg.direction, np.int8), seg.kappa[sl].copy())

    def _twist(self, v: float, omega: float) -> Twist:
        cmd = clamp_twist(v, omega, self.profile)
        if cmd.v != 0.0:
            self._last_steer = cmd.steer_rad
        return Twist(cmd.v, cmd.omega)

    def _resteer(self, direction: int) -> Twist:
        kappa = self._cursor.segment.kappa[0] if self._cursor else 0.0
        v = direction * _CREEP_MPS
        return self._twist(v, v * kappa)

    def compute_velocity_commands(self, pose: NDArray[np.float64], velocity: tuple[float, float],
                                  costmap: Costmap2D | None) -> Twist:
        """One command: regulated pursuit of the carrot on the active segment."""
        if self._cursor is None:
            return Twist(0.0, 0.0)
        o, cur = self.options, self._cursor
        pose = np.asarray(pose, dtype=float)
        proj = cur.project(pose, o.max_robot_pose_search_dist)
        if proj.remaining_m <= o.cusp_tolerance_m:
            if cur.is_last:
                return Twist(0.0, 0.0)
            cur.advance()
            steer_to = math.atan(self.profile.wheelbase_m * float(cur.segment.kappa[0]))
            self._dwell = resteer_ticks(self._last_steer, steer_to, self.profile,
                                        o.controller_period_s)
            proj = cur.project(pose, o.max_robot_pose_search_dist)
        seg = cur.segment
        if self._dwell > 0:
            self._dwell -= 1
            return self._resteer(seg.direction)

        speed = abs(float(velocity[0]))
        ld = lookahead_distance(speed, o.lookahead_dist, o.lookahead_time,
                                o.min_lookahead_dist, o.max_lookahead_dist,
                                o.use_velocity_scaled_lookahead_dist)
        cx, cy, _ = carrot_point(seg.poses, proj.index, pose, ld, o.use_interpolation)
        self.last_carrot = np.array([cx, cy])
        myaw = pose[2] + (0.0 if seg.direction > 0 else math.pi)
        dx, dy = cx - pose[0], cy - pose[1]
        yc = -math.sin(myaw) * dx + math.cos(myaw) * dy
        d2 = dx * dx + dy * dy
        k_pp = 2.0 * yc / d2 if d2 > 1e-9 else 0.0        # trace curvature, motion frame

        v = o.desired_linear_vel
        if o.use_curvature_feedforward:
            s_prev = float(seg.s[proj.index]) + max(speed, v) * o.curvature_feedforward_preview_s
            k_ff = seg.direction * cur.kappa_at(s_prev, o.curvature_feedforward_window_m)
            k_cmd = (k_ff - 2.0 / ld**2 * proj.lateral_m
                     - 2.0 / ld * math.sin(proj.heading_rad))
            k_reg = max(abs(k_pp), abs(k_ff))
        else:
            k_cmd = k_pp
            k_reg = abs(k_pp)

        if o.use_regulated_linear_velocity_scaling:
            v_curv = curvature_scaled_speed(v, k_reg, o.regulated_linear_scaling_min_radius)
        else:
            v_curv = v
        v_cost = v
        if o.use_cost_regulated_linear_velocity_scaling and costmap is not None:
            v_cost = cost_scaled_speed(
                v, center_cost(costmap, pose, self.profile.footprint),
                self.profile.footprint.inscribed_radius_center_m,
                o.inflation_cost_scaling_factor, o.cost_scaling_dist, o.cost_scaling_gain)
        if (o.use_regulated_linear_velocity_scaling
                or o.use_cost_regulated_linear_velocity_scaling):
            v = max(min(v_curv, v_cost), o.regulated_linear_scaling_min_speed)
        v = approach_scaled_speed(v, proj.remaining_m, o.approach_velocity_scaling_dist,
                                  o.min_approach_linear_velocity)
        if o.use_steer_rate_regulation:
            v = min(v, max(self._steer_rate_speed(float(seg.s[proj.index])),
                           min(o.steer_rate_min_speed, v)))
        v = min(v, o.desired_linear_vel)
        v_signed = seg.direction * v
        omega = k_cmd * v
        if o.use_collision_detection and costmap is not None:
            self._check_collision(pose, v_signed, omega, math.sqrt(d2), costmap)
        return self._twist(v_signed, omega)

    def _steer_rate_speed(self, s0: float) -> float:
        """The highest speed at which the steering, rate-limited, follows the path's steering
        angle over the horizon ahead (from the steering last commanded)."""
        o, cur = self.options, self._cursor
        assert cur is not None
        rate = self.profile.actuators.max_steer_rate_radps * o.steer_rate_margin
        lag = self.profile.actuators.steer_time_constant_s
        seg = cur.segment
        ds = np.arange(0.2, o.steer_rate_horizon_m + 1e-9, 0.1)
        kap = np.interp(s0 + ds, seg.s, seg.kappa)
        steer = np.arctan(self.profile.wheelbase_m * kap)
        need = np.abs(steer - self._last_steer)
        # Time available to re-steer at speed v: ds / v - lag >= need / rate.
        ok = need > 0.02
        if not np.any(ok):
            return math.inf
        v_max = ds[ok] / (need[ok] / rate + lag)
        return float(np.min(v_max))

    def _check_collision(self, pose: NDArray[np.float64], v: float, omega: float,
                         carrot_dist: float, costmap: Costmap2D) -> None:
        """Project the command ahead (up to the time limit or the carrot) like Nav2."""
        if abs(v) < 1e-6:
            return
        cmd = clamp_twist(v, omega, self.profile)
        dt = costmap.geometry.resolution_m / abs(cmd.v)
        n = max(int(self.options.max_allowed_time_to_collision_up_to_carrot / dt), 1)
        n = min(n, max(int(carrot_dist / costmap.geometry.resolution_m), 1))
        t = dt * np.arange(1, n + 1)
        yaw = pose[2] + cmd.omega * t
        if abs(cmd.omega) > 1e-9:
            r = cmd.v / cmd.omega
            x = pose[0] + r * (np.sin(yaw) - math.sin(pose[2]))
            y = pose[1] - r * (np.cos(yaw) - math.cos(pose[2]))
        else:
            x = pose[0] + cmd.v * t * math.cos(pose[2])
            y = pose[1] + cmd.v * t * math.sin(pose[2])
        poses = np.stack([x, y, yaw], axis=1)
        hit = footprint_in_collision(costmap, poses, self._outline)
        if hit.any():
            i = int(np.argmax(hit))
            raise CollisionAheadError(
                f"RPP: collision ahead in {t[i]:.2f} s at ({x[i]:.2f}, {y[i]:.2f}); "
                "the path is blocked, replan or recover")


def _factory(profile: RobotProfile, options: Mapping[str, Any],
             rng: np.random.Generator | None) -> RegulatedPurePursuit:
    return RegulatedPurePursuit(profile, from_mapping(RPPOptions, options, source="rpp"))


register_controller(
    "rpp", _factory, presets={"thesis": THESIS_PRESET},
    preset_notes={"thesis": "thesis settings: 0.6 m/s, 0.6 m lookahead, stock Nav2 otherwise; "
                            "the thesis's 0.5 m inflation radius belongs to the costmap"})
