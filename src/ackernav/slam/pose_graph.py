"""Sparse SE(2) pose-graph least squares: Levenberg-Marquardt over ``(x, y, yaw)`` with
g2o's EDGE_SE2 error ``e = t2v(Z^-1 (X_i^-1 X_j))``, a sparse direct solve per step,
iteratively reweighted robust kernels, and a chordal initialisation."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import ArrayLike, NDArray

from ackernav.config import opt
from ackernav.errors import AckernavError

__all__ = [
    "OptimizeResult",
    "PoseGraph",
    "PoseGraphError",
    "PoseGraphOptions",
    "chi2",
    "chordal_initialization",
    "edge_errors",
    "kernel_weight",
    "optimize",
    "sesync_objective",
]

FloatArray = NDArray[np.float64]


class PoseGraphError(AckernavError):
    """A pose graph is malformed (unknown vertex, bad information matrix) or singular."""


@dataclass(frozen=True)
class PoseGraphOptions:
    """Levenberg-Marquardt and robust-kernel settings."""

    max_iterations: int = opt(100, ge=1, le=10_000)
    robust_kernel: str = opt("none", choices=("none", "huber", "cauchy", "dcs"))
    robust_kernel_width: float = opt(1.0, gt=0.0, doc="kernel width in sqrt(chi2) units")
    initial_lambda: float = opt(1e-6, ge=0.0)
    relative_tolerance: float = opt(1e-10, gt=0.0, doc="stop when the cost drops less")
    initialization: str = opt("given", choices=("given", "chordal"))


@dataclass
class PoseGraph:
    """Vertices (poses) and relative-pose edges with 3x3 information matrices."""

    poses: FloatArray = field(default_factory=lambda: np.zeros((0, 3)))
    edge_i: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, np.int64))
    edge_j: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, np.int64))
    measurements: FloatArray = field(default_factory=lambda: np.zeros((0, 3)))
    information: FloatArray = field(default_factory=lambda: np.zeros((0, 3, 3)))
    robust: NDArray[np.bool_] = field(default_factory=lambda: np.zeros(0, bool))
    fixed: tuple[int, ...] = (0,)

    @property
    def num_vertices(self) -> int:
        """Number of poses."""
        return int(self.poses.shape[0])

    @property
    def num_edges(self) -> int:
        """Number of edges."""
        return int(self.edge_i.shape[0])

    def add_vertex(self, pose: ArrayLike) -> int:
        """Append a pose; returns its index."""
        self.poses = np.vstack([self.poses, np.asarray(pose, dtype=float).reshape(1, 3)])
        return self.num_vertices - 1

    def add_edge(self, i: int, j: int, measurement: ArrayLike, information: ArrayLike,
                 robust: bool = False) -> None:
        """Append an edge ``i -> j`` measuring ``X_i^-1 X_j``; ``robust`` applies the kernel."""
        if not (0 <= i < self.num_vertices and 0 <= j < self.num_vertices):
            raise PoseGraphError(f"edge {i} -> {j}: unknown vertex (have {self.num_vertices})")
        info = np.asarray(information, dtype=float).reshape(1, 3, 3)
        self.edge_i = np.append(self.edge_i, i)
        self.edge_j = np.append(self.edge_j, j)
        self.measurements = np.vstack([self.measurements,
                                       np.asarray(measurement, float).reshape(1, 3)])
        self.information = np.concatenate([self.information, info])
        self.robust = np.append(self.robust, robust)

    def remove_last_edge(self) -> None:
        """Drop the most recent edge (a rejected loop closure)."""
        if self.num_edges == 0:
            raise PoseGraphError("no edge to remove")
        self.edge_i, self.edge_j = self.edge_i[:-1], self.edge_j[:-1]
        self.measurements, self.information = self.measurements[:-1], self.information[:-1]
        self.robust = self.robust[:-1]

    def validate(self) -> None:
        """Raise :class:`PoseGraphError` on out-of-range indices or non-finite values."""
        n = self.num_vertices
        if self.num_edges and (self.edge_i.min() < 0 or self.edge_j.min() < 0
                               or self.edge_i.max() >= n or self.edge_j.max() >= n):
            raise PoseGraphError(f"an edge refers to a vertex outside 0..{n - 1}")
        if not (np.all(np.isfinite(self.poses)) and np.all(np.isfinite(self.measurements))
                and np.all(np.isfinite(self.information))):
            raise PoseGraphError("poses, measurements and information must be finite")


@dataclass(frozen=True)
class OptimizeResult:
    """Optimised poses, final chi2 (sum e^T Omega e, no kernel), robust cost, iterations."""

    poses: FloatArray
    chi2: float
    initial_chi2: float
    robust_cost: float
    iterations: int
    time_s: float
    converged: bool


def _wrap(a: FloatArray) -> FloatArray:
    return np.asarray((a + np.pi) % (2.0 * np.pi) - np.pi)


def edge_errors(poses: FloatArray, graph: PoseGraph) -> FloatArray:
    """``(M, 3)`` errors ``t2v(Z^-1 (X_i^-1 X_j))`` of every edge."""
    xi, xj, z = poses[graph.edge_i], poses[graph.edge_j], graph.measurements
    d = xj[:, :2] - xi[:, :2]
    ci, si = np.cos(xi[:, 2]), np.sin(xi[:, 2])
    lx = ci * d[:, 0] + si * d[:, 1]
    ly = -si * d[:, 0] + ci * d[:, 1]
    cz, sz = np.cos(z[:, 2]), np.sin(z[:, 2])
    tx, ty = lx - z[:, 0], ly - z[:, 1]
    return np.stack([cz * tx + sz * ty, -sz * tx + cz * ty,
                     _wrap(xj[:, 2] - xi[:, 2] - z[:, 2])], axis=1)


def chi2(poses: ArrayLike, graph: PoseGraph) -> float:
    """The standard objective ``sum e^T Omega e`` (g2o's chi2)."""
    e = edge_errors(np.asarray(poses, dtype=float), graph)
    return float(np.einsum("mi,mij,mj->", e, graph.information, e))


def sesync_objective(poses: ArrayLike, graph: PoseGraph) -> float:
    """SE-Sync's objective ``sum kappa ||R_j - R_i R_ij||_F^2 + tau ||t_j - t_i - R_i t_ij||^2``
    with SE-Sync's g2o reading: ``kappa = I33``, ``tau = 2 / trace(I_t^-1)``."""
    x = np.asarray(poses, dtype=float)
    xi, xj, z = x[graph.edge_i], x[graph.edge_j], graph.measurements
    info_t = graph.information[:, :2, :2]
    tau = 2.0 / np.trace(np.linalg.inv(info_t), axis1=1, axis2=2)
    kappa = graph.information[:, 2, 2]
    dth = _wrap(xj[:, 2] - xi[:, 2] - z[:, 2])
    rot = 4.0 * (1.0 - np.cos(dth))
    ci, si = np.cos(xi[:, 2]), np.sin(xi[:, 2])
    rtx = ci * z[:, 0] - si * z[:, 1]
    rty = si * z[:, 0] + ci * z[:, 1]
    dt = (xj[:, 0] - xi[:, 0] - rtx) ** 2 + (xj[:, 1] - xi[:, 1] - rty) ** 2
    return float(np.sum(kappa * rot + tau * dt))


def _jacobians(poses: FloatArray, graph: PoseGraph) -> tuple[FloatArray, FloatArray]:
    xi, xj, z = poses[graph.edge_i], poses[graph.edge_j], graph.measurements
    m = xi.shape[0]
    ci, si = np.cos(xi[:, 2]), np.sin(xi[:, 2])
    cz, sz = np.cos(z[:, 2]), np.sin(z[:, 2])
    # R = Rz^T Ri^T
    r00 = cz * ci - sz * si
    r01 = cz * si + sz * ci
    r10 = -sz * ci - cz * si
    r11 = -sz * si + cz * ci
    d = xj[:, :2] - xi[:, :2]
    # d(Rz^T Ri^T)/d theta_i applied to d: derivative of rotation by -(theta_i + theta_z)
    dr0 = r10 * d[:, 0] + r11 * d[:, 1]
    dr1 = -r00 * d[:, 0] - r01 * d[:, 1]
    A = np.zeros((m, 3, 3))
    B = np.zeros((m, 3, 3))
    A[:, 0, 0], A[:, 0, 1], A[:, 1, 0], A[:, 1, 1] = -r00, -r01, -r10, -r11
    A[:, 0, 2], A[:, 1, 2], A[:, 2, 2] = dr0, dr1, -1.0
    B[:, 0, 0], B[:, 0, 1], B[:, 1, 0], B[:, 1, 1] = r00, r01, r10, r11
    B[:, 2, 2] = 1.0
    return A, B


def _kernel_weights(c2: FloatArray, kind: str, width: float) -> tuple[FloatArray, FloatArray]:
    """IRLS weights and robust costs rho(chi2) for squared errors ``c2``."""
    b2 = width * width
    if kind == "huber":
        e = np.sqrt(c2)
        w = np.where(e <= width, 1.0, width / np.maximum(e, 1e-300))
        rho = np.where(e <= width, c2, 2.0 * width * e - b2)
    elif kind == "cauchy":
        w = 1.0 / (1.0 + c2 / b2)
        rho = b2 * np.log1p(c2 / b2)
    elif kind == "dcs":
        s = np.minimum(1.0, 2.0 * b2 / (b2 + c2))
        w = s * s
        rho = w * c2
    else:
        w = np.ones_like(c2)
        rho = c2
    return w, rho


def kernel_weight(c2: ArrayLike, kind: str, width: float) -> FloatArray:
    """The robust kernel's weight in [0, 1] of edges with squared errors ``c2`` (DCS: the
    switch variable squared of a switchable constraint in closed form)."""
    return _kernel_weights(np.asarray(c2, dtype=float), kind, width)[0]


def _cost(poses: FloatArray, graph: PoseGraph, o: PoseGraphOptions) -> tuple[float, float]:
    e = edge_errors(poses, graph)
    c2 = np.einsum("mi,mij,mj->m", e, graph.information, e)
    _, rho = _kernel_weights(c2, o.robust_kernel, o.robust_kernel_width)
    robust_cost = np.where(graph.robust, rho, c2)
    return float(c2.sum()), float(robust_cost.sum())


def _normal_equations(poses: FloatArray, graph: PoseGraph, o: PoseGraphOptions
                      ) -> tuple[sp.csr_matrix, FloatArray]:
    n = poses.shape[0]
    e = edge_errors(poses, graph)
    A, B = _jacobians(poses, graph)
    c2 = np.einsum("mi,mij,mj->m", e, graph.information, e)
    w, _ = _kernel_weights(c2, o.robust_kernel, o.robust_kernel_width)
    w = np.where(graph.robust, w, 1.0)
    om = graph.information * w[:, None, None]
    At_om = np.einsum("mki,mkl->mil", A, om)
    Bt_om = np.einsum("mki,mkl->mil", B, om)
    blocks = [np.einsum("mil,mlj->mij", At_om, A), np.einsum("mil,mlj->mij", At_om, B),
              np.einsum("mil,mlj->mij", Bt_om, A), np.einsum("mil,mlj->mij", Bt_om, B)]
    rows_v = [graph.edge_i, graph.edge_i, graph.edge_j, graph.edge_j]
    cols_v = [graph.edge_i, graph.edge_j, graph.edge_i, graph.edge_j]
    k = np.arange(3)
    rr, cc, vv = [], [], []
    for blk, rv, cv in zip(blocks, rows_v, cols_v, strict=True):
        rr.append((3 * rv[:, None, None] + k[None, :, None]).repeat(3, axis=2).ravel())
        cc.append((3 * cv[:, None, None] + k[None, None, :]).repeat(3, axis=1).ravel())
        vv.append(blk.ravel())
    H = sp.csr_matrix((np.concatenate(vv), (np.concatenate(rr), np.concatenate(cc))),
                      shape=(3 * n, 3 * n))
    b = np.zeros(3 * n)
    np.add.at(b, (3 * graph.edge_i[:, None] + k).ravel(),
              np.einsum("mij,mj->mi", At_om, e).ravel())
    np.add.at(b, (3 * graph.edge_j[:, None] + k).ravel(),
              np.einsum("mij,mj->mi", Bt_om, e).ravel())
    return H, b


def chordal_initialization(graph: PoseGraph) -> FloatArray:
    """Poses from linear least squares: rotations as unit complex numbers, then positions."""
    graph.validate()
    n, m = graph.num_vertices, graph.num_edges
    if m == 0:
        return graph.poses.copy()
    i, j, z = graph.edge_i, graph.edge_j, graph.measurements
    kappa = np.sqrt(np.maximum(graph.information[:, 2, 2], 1e-12))
    cz, sz = np.cos(z[:, 2]), np.sin(z[:, 2])
    # unknown u = (c_0, s_0, ..., c_n, s_n); constraint u_j - Rot(theta_z) u_i = 0
    rows, cols, vals = [], [], []
    for comp in range(2):
        r = 2 * np.arange(m) + comp
        rows.append(r)
        cols.append(2 * j + comp)
        vals.append(kappa)
    for comp, (a0, a1) in enumerate(((cz, -sz), (sz, cz))):
        r = 2 * np.arange(m) + comp
        rows += [r, r]
        cols += [2 * i, 2 * i + 1]
        vals += [-kappa * a0, -kappa * a1]
    M = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(2 * m, 2 * n))
    f = graph.fixed[0] if graph.fixed else 0
    c0, s0 = math.cos(graph.poses[f, 2]), math.sin(graph.poses[f, 2])
    keep = np.ones(2 * n, bool)
    keep[[2 * f, 2 * f + 1]] = False
    rhs = -(M[:, 2 * f] * c0 + M[:, 2 * f + 1] * s0).toarray().ravel()
    Mk = M[:, keep]
    u = np.zeros(2 * n)
    u[keep] = spla.spsolve((Mk.T @ Mk).tocsc(), Mk.T @ rhs)
    u[2 * f], u[2 * f + 1] = c0, s0
    yaw = np.arctan2(u[1::2], u[0::2])
    # positions: t_j - t_i = R_i t_z, weighted by the translational information
    w = np.sqrt(np.maximum(np.trace(graph.information[:, :2, :2], axis1=1, axis2=2) / 2, 1e-12))
    ci, si = np.cos(yaw[i]), np.sin(yaw[i])
    rhs_t = np.stack([ci * z[:, 0] - si * z[:, 1], si * z[:, 0] + ci * z[:, 1]], axis=1)
    D = sp.csr_matrix((np.concatenate([w, -w]), (np.tile(np.arange(m), 2),
                                                  np.concatenate([j, i]))), shape=(m, n))
    keep_v = np.ones(n, bool)
    keep_v[f] = False
    Dk = D[:, keep_v]
    N = (Dk.T @ Dk).tocsc()
    xy = np.zeros((n, 2))
    xy[f] = graph.poses[f, :2]
    for comp in range(2):
        r = w * rhs_t[:, comp] - (D[:, f].toarray().ravel() * xy[f, comp])
        xy[keep_v, comp] = spla.spsolve(N, Dk.T @ r)
    return np.column_stack([xy, yaw])


def optimize(graph: PoseGraph, options: PoseGraphOptions | None = None) -> OptimizeResult:
    """Levenberg-Marquardt on the graph (vertices in ``graph.fixed`` held); pure function."""
    o = options or PoseGraphOptions()
    graph.validate()
    t0 = time.perf_counter()
    x = chordal_initialization(graph) if o.initialization == "chordal" else graph.poses.copy()
    n = x.shape[0]
    initial_chi2, cost = _cost(x, graph, o)
    if graph.num_edges == 0 or n <= len(graph.fixed):
        return OptimizeResult(x, initial_chi2, initial_chi2, cost, 0,
                              time.perf_counter() - t0, True)
    free = np.ones(3 * n, bool)
    for f in graph.fixed:
        free[3 * f:3 * f + 3] = False
    lam = o.initial_lambda
    converged = False
    it = 0
    for it in range(1, o.max_iterations + 1):
        H, b = _normal_equations(x, graph, o)
        Hf = H[free][:, free].tocsc()
        bf = b[free]
        diag = Hf.diagonal()
        accepted = False
        for _ in range(12):
            A = Hf + sp.diags(lam * np.maximum(diag, 1e-9) + 1e-12, format="csc")
            try:
                dx = spla.spsolve(A, -bf)
            except RuntimeError as exc:
                raise PoseGraphError(f"singular system at iteration {it}: {exc}") from None
            if not np.all(np.isfinite(dx)):
                lam = max(lam * 10.0, 1e-6)
                continue
            step = np.zeros(3 * n)
            step[free] = dx
            xn = x + step.reshape(n, 3)
            xn[:, 2] = _wrap(xn[:, 2])
            _, new_cost = _cost(xn, graph, o)
            if new_cost <= cost:
                rel = (cost - new_cost) / max(cost, 1e-300)
                x, cost = xn, new_cost
                lam = max(lam / 3.0, 1e-12)
                accepted = True
                break
            lam = max(lam * 10.0, 1e-6)
        if not accepted or rel < o.relative_tolerance:
            converged = True
            break
    final_chi2, cost = _cost(x, graph, o)
    return OptimizeResult(x, final_chi2, initial_chi2, cost, it, time.perf_counter() - t0,
                          converged)
