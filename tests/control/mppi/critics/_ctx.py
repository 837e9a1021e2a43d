"""Hand-built MPPI critic inputs: trajectories (7, T, B) and a CriticContext around them."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ackernav.control.mppi.critics import Critic, CriticContext

F = NDArray[np.float64]

def traj(x: ArrayLike, y: ArrayLike, yaw: ArrayLike | float = 0.0, v: ArrayLike | float = 0.0,
         steer: ArrayLike | float = 0.0) -> F:
    """Trajectories from (T, B) channels; cos/sin follow from ``yaw``."""
    xa = np.asarray(x, dtype=float)
    shape = xa.shape
    out = np.empty((7, *shape))
    out[0] = xa
    out[1] = np.broadcast_to(np.asarray(y, dtype=float), shape)
    out[2] = np.broadcast_to(np.asarray(yaw, dtype=float), shape)
    out[3] = np.broadcast_to(np.asarray(v, dtype=float), shape)
    out[4] = np.broadcast_to(np.asarray(steer, dtype=float), shape)
    out[5], out[6] = np.cos(out[2]), np.sin(out[2])
    return out


def straight_path(n: int, step: float = 0.05, y: float = 0.0) -> F:
    """``n`` poses along +x from the origin, ``step`` apart, at height ``y``."""
    p = np.zeros((n, 3))
    p[:, 0] = step * np.arange(n)
    p[:, 1] = y
    return p


def context(tr: F, *, raw: NDArray[np.float32] | None = None, pose: ArrayLike = (0.0, 0.0, 0.0),
            path: F | None = None, valid: NDArray[np.bool_] | None = None,
            goal: ArrayLike = (0.0, 0.0, 0.0), direction: int = 1, dist: float = 10.0,
            furthest: int = 0, dt: float = 0.05, grid: NDArray[np.uint8] | None = None,
            geometry: ArrayLike = (0.0, 0.0, 20.0)) -> CriticContext:
    """A context around ``tr``; the path's arc length follows from its poses."""
    _, T, B = tr.shape
    p = straight_path(2) if path is None else np.asarray(path, dtype=float)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p[:, :2], axis=0).T))])
    return CriticContext(
        traj=tr, raw=np.zeros((2, T, B), np.float32) if raw is None else raw,
        pose=np.asarray(pose, dtype=float), path=p, path_s=s,
        path_valid=np.ones(len(p), bool) if valid is None else valid,
        goal=np.asarray(goal, dtype=float), direction=direction, dist_to_goal_m=dist,
        furthest_index=furthest, dt=dt, grid=grid,
        grid_geometry=np.asarray(geometry, dtype=float))


def scored(critic: Critic, ctx: CriticContext, start: float = 0.0) -> F:
    """The per-sample costs ``critic`` adds to ``start``."""
    costs = np.full(ctx.traj.shape[2], start)
    critic.score(ctx, costs)
    return costs
