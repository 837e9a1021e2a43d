"""MPPI for an Ackermann robot (Nav2's ``nav2_mppi_controller`` semantics, numba kernels).

Deviations from Nav2: the control is (speed, central steering angle) with steering lag,
steering-rate and acceleration limits in the rollouts; noise comes from a 65536-quantile
normal table indexed by xorshift64* seeded from the caller's Generator; paths with cusps are
followed segment by segment (the cusp is the segment's goal; stop, re-steer, go on);
PreferForward prefers the segment's direction; "distance to goal" is remaining arc length;
pieces shorter than ``min_segment_length_m`` (the planner's tiny cusps) are dropped;
``feedforward_share`` of the samples are drawn around the warm start with the path's smoothed
curvature as steering (an anchor against the random walk of the weighted mean, so the
steering noise can be small); gamma's control cost is scaled to the AR(1) noise.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.signal import savgol_coeffs
from scipy.special import ndtri

from ackernav.config import from_mapping
from ackernav.control._plan import Segment, SegmentCursor, resteer_ticks
from ackernav.control.interface import NoValidControlError, register_controller
from ackernav.control.mppi import _kernels as kern
from ackernav.control.mppi._prune import drop_short_segments
from ackernav.control.mppi.critics import (
    ConstraintCritic,
    CostCritic,
    Critic,
    CriticContext,
    GoalAngleCritic,
    GoalCritic,
    PathAlignCritic,
    PathAngleCritic,
    PathFollowCritic,
    PreferForwardCritic,
)
from ackernav.control.mppi.options import MPPIOptions
from ackernav.errors import ConfigError
from ackernav.maps.grid import INSCRIBED_INFLATED_OBSTACLE, NO_INFORMATION, Costmap2D
from ackernav.planning.path import Path
from ackernav.robot.interface import Twist
from ackernav.robot.kinematics import clamp_twist
from ackernav.robot.profile import RobotProfile

__all__ = ["MPPIController"]

F = NDArray[np.float64]
_CREEP_MPS = 1e-3
_SG_WINDOW = 9


class MPPIController:
    """Model Predictive Path Integral control over (speed, steering) sequences."""

    def __init__(self, profile: RobotProfile, options: MPPIOptions | None = None,
                 rng: np.random.Generator | None = None) -> None:
        self.profile = profile
        self.options = o = options or MPPIOptions()
        if o.vx_max > profile.max_speed_mps or -o.vx_min > profile.max_speed_mps:
            raise ConfigError(f"vx_max / vx_min: speeds beyond the {profile.name} maximum "
                              f"{profile.max_speed_mps} m/s")
        r_min = profile.min_turning_radius_m
        if 0.0 < o.min_turning_r < r_min - 1e-9:
            raise ConfigError(f"min_turning_r: {o.min_turning_r} m is tighter than the "
                              f"{profile.name} minimum turning radius {r_min:.4f} m")
        radius = max(o.min_turning_r, r_min)
        self.steer_max_rad = math.atan(profile.wheelbase_m / radius)
        self.rng = rng if rng is not None else np.random.default_rng(0)
        a = profile.actuators
        lag = 1.0 - math.exp(-o.model_dt / a.steer_time_constant_s) if (
            a.steer_time_constant_s > 0.0) else 1.0
        # gamma's u . noise / sigma^2 cost, scaled to the AR(1) noise's precision for a
        # smooth sequence ((1 - rho) / (1 + rho)); unscaled it outweighs every critic.
        rho = o.noise_correlation
        gamma = o.gamma * (1.0 - rho) / (1.0 + rho)
        self._params = np.array([o.vx_min, o.vx_max, self.steer_max_rad, a.max_accel_mps2,
                                 a.max_steer_rate_radps, lag, o.model_dt, profile.wheelbase_m,
                                 o.wz_max, o.vx_std, o.steer_std_rad, gamma])
        self._std = np.array([o.vx_std, o.steer_std_rad])
        q = (np.arange(65536) + 0.5) / 65536.0
        self._table = ndtri(q).astype(np.float32)
        self._sg = savgol_coeffs(_SG_WINDOW, 2)
        T, B = o.time_steps, o.batch_size
        self._raw = np.empty((2, T, B), np.float32)
        self._ctrl = np.empty((2, T, B), np.float32)
        self._traj = np.empty((7, T, B))
        self._costs = np.empty(B)
        self.critics = self._make_critics()
        self._cursor: SegmentCursor | None = None
        self.reset()

    def _make_critics(self) -> list[tuple[str, Critic]]:
        o, p = self.options, self.profile
        built: dict[str, Critic] = {
            "ConstraintCritic": ConstraintCritic(o.ConstraintCritic, o.vx_min, o.vx_max,
                                                 self.steer_max_rad, p.wheelbase_m),
            "CostCritic": CostCritic(o.CostCritic, p.footprint),
            "GoalCritic": GoalCritic(o.GoalCritic),
            "GoalAngleCritic": GoalAngleCritic(o.GoalAngleCritic),
            "PathAlignCritic": PathAlignCritic(o.PathAlignCritic),
            "PathFollowCritic": PathFollowCritic(o.PathFollowCritic),
            "PathAngleCritic": PathAngleCritic(o.PathAngleCritic),
            "PreferForwardCritic": PreferForwardCritic(o.PreferForwardCritic),
        }
        return [(n, built[n]) for n in o.critics if getattr(o, n).enabled]

    # ------------------------------------------------------------------ plan and state
    def set_plan(self, path: Path) -> None:
        """Follow ``path``; cusps split it into segments followed one after the other."""
        if len(path) < 2:
            raise ConfigError("path: a controller needs at least two poses")
        if path.cusps and not self.options.enforce_path_inversion:
            raise ConfigError("path has cusps but enforce_path_inversion is false")
        path = drop_short_segments(path, self.options.min_segment_length_m)
        self._cursor = SegmentCursor(path, self.options.path_resolution_m)
        self._kappa_ff = [_smooth_kappa(seg, self.options.feedforward_window_m)
                          for seg in self._cursor.segments]
        self._dwell = 0

    def reset(self) -> None:
        """Zero the control sequence, the history and the steering estimate."""
        T = self.options.time_steps
        self.u = np.zeros((T, 2))
        self._history = np.zeros((_SG_WINDOW // 2, 2))
        self._steer_est = 0.0
        self._dwell = 0
        self.last_ess = 0.0
        self.last_collisions = 0

    @property
    def trajectories(self) -> F:
        """The last rollouts (7, T, B): x, y, yaw, v, steer, cos, sin."""
        return self._traj

    @property
    def local_plan(self) -> Path | None:
        """Read-only: the stretch of the active segment the rollouts are scored against
        (this cycle's pruned plan, what ``/local_plan`` shows); None without a path."""
        if self._cursor is None:
            return None
        seg, i = self._cursor.segment, self._cursor.index
        poses = self._window(i, None)[0].copy()
        n = len(poses)
        return Path(poses, np.full(n, seg.direction, np.int8), seg.kappa[i:i + n].copy())

    # ------------------------------------------------------------------ one cycle
    def _window(self, index: int, costmap: Costmap2D | None
                ) -> tuple[F, F, NDArray[np.bool_]]:
        assert self._cursor is not None
        seg = self._cursor.segment
        o = self.options
        reach = max(o.vx_max, -o.vx_min) * o.model_dt * o.time_steps + 0.5
        s0 = float(seg.s[index])
        hi = int(np.searchsorted(seg.s, s0 + max(o.prune_distance, reach), side="right"))
        path = seg.poses[index:max(hi, index + 2)]
        s = seg.s[index:index + len(path)] - s0
        if costmap is None:
            valid = np.ones(len(path), bool)
        else:
            c = costmap.cost_at(self.profile.footprint.center_at(path)[:, :2])
            valid = (c < INSCRIBED_INFLATED_OBSTACLE) | (c == NO_INFORMATION)
        return path, s, valid

    def _smooth(self) -> None:
        """Savitzky-Golay (9 points, quadratic) over history + sequence, Nav2 style."""
        h = _SG_WINDOW // 2
        padded = np.concatenate([self._history, self.u, np.repeat(self.u[-1:], h, axis=0)])
        for k in range(2):
            self.u[:, k] = np.convolve(padded[:, k], self._sg[::-1], mode="valid")
        np.clip(self.u[:, 0], self.options.vx_min, self.options.vx_max, out=self.u[:, 0])
        np.clip(self.u[:, 1], -self.steer_max_rad, self.steer_max_rad, out=self.u[:, 1])

    def _feedforward(self, s0: float) -> F:
        """The warm start with its steering replaced by the path's: the steering angle of
        the segment's curvature where the rollout will be one steering lag later."""
        assert self._cursor is not None
        seg, o, prof = self._cursor.segment, self.options, self.profile
        ff = self.u.copy()
        speed = np.abs(ff[:, 0])
        s = s0 + np.cumsum(speed) * o.model_dt + speed * prof.actuators.steer_time_constant_s
        kappa = np.interp(s, seg.s, self._kappa_ff[self._cursor.active])
        ff[:, 1] = np.clip(np.arctan(prof.wheelbase_m * kappa), -self.steer_max_rad,
                           self.steer_max_rad)
        return ff

    def _optimise(self, state0: F, ctx: CriticContext, ff: F | None) -> None:
        o = self.options
        seg_path = ctx.path
        first = o.batch_size - int(round(o.feedforward_share * o.batch_size))
        for attempt in range(o.retry_attempt_limit + 1):
            for _ in range(o.iteration_count):
                seed = np.uint64(self.rng.integers(1, 2**63 - 1))
                kern.sample_controls(self.u, seed, self._table, self._std, o.noise_correlation,
                                  self._raw)
                if ff is not None and first < o.batch_size:
                    kern.rebase_samples(self._raw, self.u, ff, first)
                kern.rollout(state0, self._raw, self.u, self._params, self._traj, self._ctrl,
                          self._costs)
                ctx.furthest_index = kern.furthest_reached(self._traj, seg_path)
                self.last_collisions = 0
                for name, critic in self.critics:
                    critic.score(ctx, self._costs)
                    if name == "CostCritic":
                        self.last_collisions = int(getattr(critic, "last_collisions", 0))
                self.last_ess = kern.weighted_mean(self._costs, self._ctrl, o.temperature,
                                                self.u)
            if self.last_collisions < o.batch_size:
                return
            if attempt < o.retry_attempt_limit:
                self.u[:] = 0.0
        raise NoValidControlError(
            f"MPPI: all {o.batch_size} sampled trajectories collide; the robot is boxed in "
            "or the path is blocked, recover or replan")

    def compute_velocity_commands(self, pose: F, velocity: tuple[float, float],
                                  costmap: Costmap2D | None) -> Twist:
        """One MPPI cycle: sample, roll out, score, average, smooth, shift."""
        if self._cursor is None:
            return Twist(0.0, 0.0)
        o, cur, prof = self.options, self._cursor, self.profile
        pose = np.asarray(pose, dtype=float)
        v_meas, w_meas = float(velocity[0]), float(velocity[1])
        if abs(v_meas) > 0.05:
            self._steer_est = math.atan(prof.wheelbase_m * w_meas / v_meas)
        proj = cur.project(pose, o.max_robot_pose_search_dist)
        if proj.remaining_m <= o.inversion_xy_tolerance:
            if cur.is_last:
                self.u[:] = 0.0
                return Twist(0.0, 0.0)
            cur.advance()
            steer_to = math.atan(prof.wheelbase_m * float(cur.segment.kappa[0]))
            self._dwell = resteer_ticks(self._steer_est, steer_to, prof, o.model_dt)
            self.u[:] = 0.0
            self.u[:, 1] = steer_to
            self._history[:] = self.u[0]
            proj = cur.project(pose, o.max_robot_pose_search_dist)
        seg = cur.segment
        if self._dwell > 0:
            self._dwell -= 1
            self._steer_est = float(self.u[0, 1])
            return self._twist(seg.direction * _CREEP_MPS, float(self.u[0, 1]))

        path, s, valid = self._window(proj.index, costmap)
        ctx = CriticContext(
            traj=self._traj, raw=self._raw, pose=pose, path=path, path_s=s, path_valid=valid,
            goal=seg.poses[-1], direction=seg.direction, dist_to_goal_m=proj.remaining_m,
            furthest_index=0, dt=o.model_dt,
            grid=None if costmap is None else costmap.data,
            grid_geometry=np.zeros(3) if costmap is None else np.array(
                [costmap.geometry.origin_x_m, costmap.geometry.origin_y_m,
                 1.0 / costmap.geometry.resolution_m]))
        state0 = np.array([pose[0], pose[1], pose[2], v_meas, self._steer_est])
        ff = self._feedforward(float(seg.s[proj.index])) if o.feedforward_share > 0 else None
        self._optimise(state0, ctx, ff)
        self._smooth()
        v_cmd, steer_cmd = float(self.u[0, 0]), float(self.u[0, 1])
        self._history = np.concatenate([self._history[1:], self.u[:1]])
        self.u = np.concatenate([self.u[1:], self.u[-1:]])
        self._steer_est = steer_cmd
        if abs(v_cmd) < _CREEP_MPS:
            v_cmd = seg.direction * _CREEP_MPS
        return self._twist(v_cmd, steer_cmd)

    def _twist(self, v: float, steer: float) -> Twist:
        cmd = clamp_twist(v, v * math.tan(steer) / self.profile.wheelbase_m, self.profile)
        return Twist(cmd.v, cmd.omega)


def _smooth_kappa(seg: Segment, window_m: float) -> F:
    """The segment's steering curvature averaged over ``window_m`` of arc length (planner
    paths alternate straight and full-lock primitives)."""
    if len(seg.s) < 3 or window_m <= 0.0:
        return seg.kappa
    step = max(float(seg.s[1] - seg.s[0]), 1e-9)
    n = min(max(int(round(window_m / step)) | 1, 1), len(seg.s) - (1 - len(seg.s) % 2))
    if n < 3:
        return seg.kappa
    h = n // 2
    padded = np.concatenate([np.repeat(seg.kappa[:1], h), seg.kappa, np.repeat(seg.kappa[-1:], h)])
    return np.convolve(padded, np.ones(n) / n, mode="valid")


def _factory(profile: RobotProfile, options: Mapping[str, Any],
             rng: np.random.Generator | None) -> MPPIController:
    return MPPIController(profile, from_mapping(MPPIOptions, options, source="mppi"), rng)


register_controller("mppi", _factory)
