"""Numba kernels of MPPI: noise, bicycle rollouts, critics and the weighted update.

Arrays are laid out (channel, time, sample) so the inner loops run over contiguous samples.
Trajectory channels: x, y, yaw, v, steer, cos(yaw), sin(yaw), each after step t.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

__all__ = [
    "constraint_cost",
    "cost_cost",
    "furthest_reached",
    "goal_angle_cost",
    "goal_cost",
    "path_align_cost",
    "path_angle_cost",
    "path_follow_cost",
    "prefer_direction_cost",
    "rebase_samples",
    "rollout",
    "sample_controls",
    "weighted_mean",
]

X, Y, YAW, V, STEER, COS, SIN = 0, 1, 2, 3, 4, 5, 6

_M1 = np.uint64(0x2545F4914F6CDD1D)
_S12, _S25, _S27 = np.uint64(12), np.uint64(25), np.uint64(27)
_S16, _S32, _S48 = np.uint64(16), np.uint64(32), np.uint64(48)
_MASK16 = np.uint64(0xFFFF)


@njit(cache=True)
def sample_controls(u: NDArray[np.float64], seed: np.uint64, table: NDArray[np.float32],
                    std: NDArray[np.float64], rho: float, out: NDArray[np.float32]) -> None:
    """out[c, t, b] = u[t, c] + e, e an AR(1) sequence (coefficient ``rho``, stationary std
    ``std[c]``) driven by a 65536-quantile normal table indexed by xorshift64*."""
    s = np.uint64(seed) | np.uint64(1)
    C, T, B = out.shape
    keep = math.sqrt(max(1.0 - rho * rho, 0.0))
    for c in range(C):
        sd = std[c]
        for t in range(T):
            base = u[t, c]
            prev = u[t - 1, c] if t > 0 else 0.0
            a = rho if t > 0 else 0.0
            g = sd * keep if t > 0 else sd
            for b in range(0, B, 4):
                s ^= s >> _S12
                s ^= s << _S25
                s ^= s >> _S27
                r = s * _M1
                for k in range(4):
                    if b + k < B:
                        n = table[(r >> np.uint64(16 * k)) & _MASK16]
                        e = a * (out[c, t - 1, b + k] - prev) if t > 0 else 0.0
                        out[c, t, b + k] = base + e + g * n


@njit(cache=True)
def rebase_samples(out: NDArray[np.float32], u: NDArray[np.float64], u_alt: NDArray[np.float64],
                   first: int) -> None:
    """Move samples ``first..B-1`` from around ``u`` to around ``u_alt`` (same noise)."""
    C, T, B = out.shape
    for c in range(C):
        for t in range(T):
            d = u_alt[t, c] - u[t, c]
            for b in range(first, B):
                out[c, t, b] += d


@njit(cache=True, fastmath=True)
def _tan_small(a: float) -> float:
    """tan(a) for |a| <= 0.8 (series; 2e-5 relative at 0.6)."""
    a2 = a * a
    return a * (1.0 + a2 * (1.0 / 3.0 + a2 * (2.0 / 15.0 + a2 * (17.0 / 315.0
                + a2 * (62.0 / 2835.0)))))


@njit(cache=True, fastmath=True)
def rollout(state0: NDArray[np.float64], raw: NDArray[np.float32], u: NDArray[np.float64],
            p: NDArray[np.float64], traj: NDArray[np.float64], ctrl: NDArray[np.float32],
            costs: NDArray[np.float64]) -> None:
    """Clamp the sampled controls and integrate the bicycle with speed and steering dynamics.

    ``state0`` = (x, y, yaw, v, steer); ``p`` = (vx_min, vx_max, steer_max, accel_max,
    steer_rate_max, steer_lag_gain, dt, wheelbase, wz_max, vx_std, steer_std, gamma).
    ``costs`` receives gamma's control cost per sample.
    """
    _, T, B = raw.shape
    vmin, vmax, dmax, acc, rate, lag = p[0], p[1], p[2], p[3], p[4], p[5]
    dt, L, wzmax, sv, sd, gamma = p[6], p[7], p[8], p[9], p[10], p[11]
    dvm, dsm = acc * dt, rate * dt
    gv, gd = gamma / (sv * sv), gamma / (sd * sd)
    c0, s0 = math.cos(state0[2]), math.sin(state0[2])
    for b in range(B):
        costs[b] = 0.0
    for t in range(T):
        ut0, ut1 = u[t, 0], u[t, 1]
        for b in range(B):
            if t == 0:
                x, y, th, v, st, c, s = (state0[0], state0[1], state0[2], state0[3],
                                         state0[4], c0, s0)
            else:
                x, y, th = traj[X, t - 1, b], traj[Y, t - 1, b], traj[YAW, t - 1, b]
                v, st = traj[V, t - 1, b], traj[STEER, t - 1, b]
                c, s = traj[COS, t - 1, b], traj[SIN, t - 1, b]
            vc = min(max(raw[0, t, b], vmin), vmax)
            dlim = dmax
            av = abs(vc)
            if av * _tan_small(dmax) > wzmax * L:
                dlim = math.atan(wzmax * L / av)
            dc = min(max(raw[1, t, b], -dlim), dlim)
            ctrl[0, t, b] = vc
            ctrl[1, t, b] = dc
            costs[b] += gv * ut0 * (vc - ut0) + gd * ut1 * (dc - ut1)
            v += min(max(vc - v, -dvm), dvm)
            st += min(max((dc - st) * lag, -dsm), dsm)
            w = v * _tan_small(st) / L
            h = 0.5 * w * dt
            h2 = h * h
            ch = 1.0 - 0.5 * h2 + h2 * h2 / 24.0
            sh = h * (1.0 - h2 / 6.0)
            cm, sm = c * ch - s * sh, s * ch + c * sh
            x += v * dt * cm
            y += v * dt * sm
            c, s = cm * ch - sm * sh, sm * ch + cm * sh
            traj[X, t, b], traj[Y, t, b], traj[YAW, t, b] = x, y, th + 2.0 * h
            traj[V, t, b], traj[STEER, t, b] = v, st
            traj[COS, t, b], traj[SIN, t, b] = c, s


@njit(cache=True, fastmath=True)
def weighted_mean(costs: NDArray[np.float64], ctrl: NDArray[np.float32], temperature: float,
                  out: NDArray[np.float64]) -> float:
    """Softmax weights exp(-(c - min) / temperature); out[t, k] = sum_b w_b ctrl[k, t, b].

    Returns the weight entropy's effective sample count (1 / sum w^2)."""
    C, T, B = ctrl.shape
    cmin = costs.min()
    w = np.empty(B)
    total = 0.0
    for b in range(B):
        w[b] = math.exp(-(costs[b] - cmin) / temperature)
        total += w[b]
    ess = 0.0
    for b in range(B):
        w[b] /= total
        ess += w[b] * w[b]
    for k in range(C):
        for t in range(T):
            acc = 0.0
            for b in range(B):
                acc += w[b] * ctrl[k, t, b]
            out[t, k] = acc
    return 1.0 / ess


@njit(cache=True, fastmath=True)
def constraint_cost(raw: NDArray[np.float32], lim: NDArray[np.float64],
                    costs: NDArray[np.float64]) -> None:
    """Penalise sampled steering beyond the Ackermann limit, as the yaw rate it would add at
    the (clamped) sampled speed: ``lim`` = (vx_min, vx_max, steer_max, wheelbase, dt,
    weight, power). Speeds are clamped into [vx_min, vx_max] before scoring, as in Nav2."""
    _, T, B = raw.shape
    vmin, vmax, dmax, L, dt, weight, power = lim[0], lim[1], lim[2], lim[3], lim[4], lim[5], lim[6]
    acc = np.zeros(B)
    for t in range(T):
        for b in range(B):
            v = min(max(raw[0, t, b], vmin), vmax)
            d = abs(raw[1, t, b])
            if d > dmax:
                acc[b] += abs(v) * (d - dmax) / L * dt
    for b in range(B):
        costs[b] += (weight * acc[b]) ** power


@njit(cache=True, inline="always")
def _cell_cost(grid: NDArray[np.uint8], g: NDArray[np.float64], x: float, y: float) -> int:
    """Cost at (x, y); -1 outside the grid. ``g`` = (origin_x, origin_y, 1 / resolution)."""
    col = int(math.floor((x - g[0]) * g[2]))
    row = int(math.floor((y - g[1]) * g[2]))
    if row < 0 or col < 0 or row >= grid.shape[0] or col >= grid.shape[1]:
        return -1
    return int(grid[row, col])


@njit(cache=True, inline="always")
def _outline_hits(grid: NDArray[np.uint8], g: NDArray[np.float64], outline: NDArray[np.float64],
                  x: float, y: float, c: float, s: float) -> bool:
    """True if an outline point of the footprint at (x, y, heading c, s) is lethal."""
    for k in range(outline.shape[0]):
        ox, oy = outline[k, 0], outline[k, 1]
        if _cell_cost(grid, g, x + c * ox - s * oy, y + s * ox + c * oy) == 254:
            return True
    return False


@njit(cache=True, fastmath=True)
def cost_cost(traj: NDArray[np.float64], grid: NDArray[np.uint8], g: NDArray[np.float64],
              shape: NDArray[np.float64], q: NDArray[np.float64],
              costs: NDArray[np.float64]) -> int:
    """Nav2 CostCritic on the footprint centre; a footprint test where a collision is possible.

    ``g`` = (origin_x, origin_y, 1 / resolution); ``shape`` rows: first the covering circles'
    x offsets in base_link (``q[8]`` of them), then the outline points (x, y). ``q`` =
    (centre_offset, weight, power, critical_cost, collision_cost, possible_collision_cost,
    step, near_goal, n_circles, circle_cost). A pose may collide when its centre cost reaches
    ``possible_collision_cost``; its covering circles are then free if every circle centre
    costs less than ``circle_cost``, else the exact outline decides. Returns collisions."""
    _, T, B = traj.shape
    off, weight, power, critical = q[0], q[1], q[2], q[3]
    collision, possible, step, near_goal = q[4], q[5], int(q[6]), q[7] > 0.5
    nc, ccost = int(q[8]), q[9]
    outline = shape[nc:]
    acc = np.zeros(B)
    hit = np.zeros(B, np.bool_)
    n_scored = (T - 1) // step + 1  # Nav2: t = 0, step, 2 step, ...; the mean over them
    for t in range(0, T, step):
        for b in range(B):
            if hit[b]:
                continue
            c, s = traj[COS, t, b], traj[SIN, t, b]
            x, y = traj[X, t, b], traj[Y, t, b]
            cost = _cell_cost(grid, g, x + off * c, y + off * s)
            if cost == 254:
                hit[b] = True
                continue
            if cost < 0 or cost == 255:
                acc[b] += critical
                continue
            if cost >= possible:
                maybe = False
                for k in range(nc):
                    ox = shape[k, 0]
                    if _cell_cost(grid, g, x + ox * c, y + ox * s) >= ccost:
                        maybe = True
                        break
                if maybe and _outline_hits(grid, g, outline, x, y, c, s):
                    hit[b] = True
                    continue
                if cost >= 253:
                    acc[b] += critical
                elif not near_goal:
                    acc[b] += float(cost)
            elif not near_goal:
                acc[b] += float(cost)
    ncoll = 0
    for b in range(B):
        if hit[b]:
            costs[b] += collision
            ncoll += 1
        else:
            costs[b] += (weight * acc[b] / n_scored) ** power
    return ncoll


@njit(cache=True, fastmath=True)
def furthest_reached(traj: NDArray[np.float64], path: NDArray[np.float64]) -> int:
    """Largest path index nearest to any sample's final point (Nav2's furthest reached)."""
    _, T, B = traj.shape
    M = path.shape[0]
    best = 0
    for b in range(B):
        x, y = traj[X, T - 1, b], traj[Y, T - 1, b]
        dmin = 1e300
        imin = 0
        for i in range(M):
            d = (path[i, 0] - x) ** 2 + (path[i, 1] - y) ** 2
            if d < dmin:
                dmin = d
                imin = i
        best = max(best, imin)
    return best


@njit(cache=True, fastmath=True)
def path_align_cost(traj: NDArray[np.float64], path: NDArray[np.float64],
                    s: NDArray[np.float64], valid: NDArray[np.bool_], q: NDArray[np.float64],
                    costs: NDArray[np.float64]) -> None:
    """Nav2 PathAlignCritic: distance to the path point at the same travelled distance.

    ``q`` = (weight, power, step, use_path_orientations, x0, y0) with (x0, y0) the start."""
    _, T, B = traj.shape
    weight, power, step, use_yaw = q[0], q[1], int(q[2]), q[3] > 0.5
    M = path.shape[0]
    for b in range(B):
        px, py = q[4], q[5]
        dist = 0.0
        j = 0
        total = 0.0
        n = 0
        for t in range(step - 1, T, step):
            x, y = traj[X, t, b], traj[Y, t, b]
            dist += math.sqrt((x - px) ** 2 + (y - py) ** 2)
            px, py = x, y
            while j + 1 < M and s[j + 1] <= dist:
                j += 1
            if j + 1 < M and s[j + 1] - dist < dist - s[j]:
                jj = j + 1
            else:
                jj = j
            if valid[jj]:
                e = math.sqrt((path[jj, 0] - x) ** 2 + (path[jj, 1] - y) ** 2)
                if use_yaw:  # Nav2: sqrt(dx^2 + dy^2 + dyaw^2)
                    dy = traj[YAW, t, b] - path[jj, 2]
                    e = math.sqrt(e * e + math.atan2(math.sin(dy), math.cos(dy)) ** 2)
                total += e
                n += 1
        if n > 0:
            costs[b] += (weight * total / n) ** power


@njit(cache=True, fastmath=True)
def path_follow_cost(traj: NDArray[np.float64], target: NDArray[np.float64],
                     q: NDArray[np.float64], costs: NDArray[np.float64]) -> None:
    """Nav2 PathFollowCritic: distance of each final point to ``target``; ``q`` = (w, power)."""
    _, T, B = traj.shape
    for b in range(B):
        d = math.sqrt((traj[X, T - 1, b] - target[0]) ** 2 + (traj[Y, T - 1, b] - target[1]) ** 2)
        costs[b] += (q[0] * d) ** q[1]


@njit(cache=True, fastmath=True)
def _atan2_fast(y: float, x: float) -> float:
    """atan2 within 1e-5 rad (odd minimax polynomial on the octant)."""
    ax, ay = abs(x), abs(y)
    mx = max(ax, ay)
    if mx == 0.0:
        return 0.0
    a = min(ax, ay) / mx
    s = a * a
    r = ((((-0.0134804 * s + 0.0574773) * s - 0.1212391) * s + 0.1956359) * s
         - 0.3329945) * s * a + a
    if ay > ax:
        r = 1.5707963267948966 - r
    if x < 0.0:
        r = 3.141592653589793 - r
    return -r if y < 0.0 else r


@njit(cache=True, fastmath=True)
def path_angle_cost(traj: NDArray[np.float64], target: NDArray[np.float64],
                    q: NDArray[np.float64], costs: NDArray[np.float64]) -> None:
    """Nav2 PathAngleCritic: mean |angle| between motion heading and the bearing to ``target``.

    ``q`` = (weight, power, direction): direction -1 measures the reversed heading."""
    _, T, B = traj.shape
    weight, power, sign = q[0], q[1], q[2]
    for b in range(B):
        acc = 0.0
        for t in range(T):
            dx, dy = target[0] - traj[X, t, b], target[1] - traj[Y, t, b]
            c, s = sign * traj[COS, t, b], sign * traj[SIN, t, b]
            acc += abs(_atan2_fast(c * dy - s * dx, c * dx + s * dy))
        costs[b] += (weight * acc / T) ** power


@njit(cache=True, fastmath=True)
def goal_cost(traj: NDArray[np.float64], goal: NDArray[np.float64], q: NDArray[np.float64],
              costs: NDArray[np.float64]) -> None:
    """Nav2 GoalCritic: mean distance of the trajectory to the goal; ``q`` = (w, power)."""
    _, T, B = traj.shape
    for b in range(B):
        acc = 0.0
        for t in range(T):
            acc += math.sqrt((traj[X, t, b] - goal[0]) ** 2 + (traj[Y, t, b] - goal[1]) ** 2)
        costs[b] += (q[0] * acc / T) ** q[1]


@njit(cache=True, fastmath=True)
def goal_angle_cost(traj: NDArray[np.float64], goal: NDArray[np.float64],
                    q: NDArray[np.float64], costs: NDArray[np.float64]) -> None:
    """Nav2 GoalAngleCritic: mean |yaw - goal yaw|; ``q`` = (w, power)."""
    _, T, B = traj.shape
    cg, sg = math.cos(goal[2]), math.sin(goal[2])
    for b in range(B):
        acc = 0.0
        for t in range(T):
            c, s = traj[COS, t, b], traj[SIN, t, b]
            acc += abs(_atan2_fast(s * cg - c * sg, c * cg + s * sg))
        costs[b] += (q[0] * acc / T) ** q[1]


@njit(cache=True, fastmath=True)
def prefer_direction_cost(traj: NDArray[np.float64], q: NDArray[np.float64],
                          costs: NDArray[np.float64]) -> None:
    """Nav2 PreferForwardCritic generalised: penalise distance driven against the path's
    direction. ``q`` = (weight, power, direction, dt)."""
    _, T, B = traj.shape
    weight, power, sign, dt = q[0], q[1], q[2], q[3]
    for b in range(B):
        acc = 0.0
        for t in range(T):
            acc += max(-sign * traj[V, t, b], 0.0) * dt
        costs[b] += (weight * acc) ** power
