"""g2o 2D pose-graph files: ``VERTEX_SE2 id x y yaw``, ``EDGE_SE2 i j dx dy dyaw I11 I12 I13
I22 I23 I33`` and ``FIX id``; other tags are counted and skipped."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ackernav.errors import AckernavError
from ackernav.io import atomic_write_text
from ackernav.slam.pose_graph import PoseGraph

__all__ = ["G2oError", "G2oFile", "format_g2o", "parse_g2o", "read_g2o", "write_g2o"]


class G2oError(AckernavError):
    """A g2o file is unreadable, empty, or has a malformed line (named by number)."""


@dataclass(frozen=True)
class G2oFile:
    """The graph (vertices re-indexed 0..N-1 in file order), the original ids and what was
    skipped (tag -> count)."""

    graph: PoseGraph
    vertex_ids: tuple[int, ...]
    skipped: dict[str, int]


def _floats(parts: list[str], count: int, where: str) -> list[float]:
    if len(parts) < count:
        raise G2oError(f"{where}: expected {count} values, got {len(parts)}")
    try:
        vals = [float(p) for p in parts[:count]]
    except ValueError:
        raise G2oError(f"{where}: not a number in {' '.join(parts[:count])!r}") from None
    if not all(math.isfinite(v) for v in vals):
        raise G2oError(f"{where}: non-finite value")
    return vals


def parse_g2o(text: str, source: str = "<g2o>") -> G2oFile:
    """Parse g2o text; malformed VERTEX_SE2/EDGE_SE2 lines raise :class:`G2oError` naming
    the line."""
    ids: dict[int, int] = {}
    poses: list[list[float]] = []
    edges: list[tuple[int, int, list[float], list[float]]] = []
    edge_lines: list[int] = []
    vertex_lines: list[int] = []
    fixed: list[int] = []
    skipped: dict[str, int] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        parts = line.split()
        if not parts or parts[0].startswith("#"):
            continue
        tag, rest = parts[0], parts[1:]
        where = f"{source}:{number}"
        if tag == "VERTEX_SE2":
            vals = _floats(rest, 4, where)
            vid = int(vals[0])
            if vid in ids:
                raise G2oError(f"{where}: vertex {vid} defined twice")
            ids[vid] = len(poses)
            poses.append(vals[1:4])
            vertex_lines.append(number)
        elif tag == "EDGE_SE2":
            vals = _floats(rest, 11, where)
            edges.append((int(vals[0]), int(vals[1]), vals[2:5], vals[5:11]))
            edge_lines.append(number)
        elif tag == "FIX":
            fixed.extend(int(_floats(rest, 1, where)[0]) for _ in range(1))
        else:
            skipped[tag] = skipped.get(tag, 0) + 1
    if not poses:
        raise G2oError(f"{source}: no VERTEX_SE2 lines (empty or not a 2D g2o file)")
    m = len(edges)
    ei = np.zeros(m, np.int64)
    ej = np.zeros(m, np.int64)
    z = np.zeros((m, 3))
    info = np.zeros((m, 3, 3))
    for k, (a, b, meas, up) in enumerate(edges):
        if a not in ids or b not in ids:
            raise G2oError(f"{source}:{edge_lines[k]}: edge {a} -> {b} refers to an undefined "
                           "vertex")
        ei[k], ej[k] = ids[a], ids[b]
        z[k] = meas
        i11, i12, i13, i22, i23, i33 = up
        info[k] = [[i11, i12, i13], [i12, i22, i23], [i13, i23, i33]]
    _check_information(info, edge_lines, ei, ej, tuple(ids), source)
    fixed_idx = tuple(ids[f] for f in fixed if f in ids) or (0,)
    _check_connected(len(poses), ei, ej, fixed_idx, tuple(ids), vertex_lines, source)
    graph = PoseGraph(np.asarray(poses, float), ei, ej, z, info, np.zeros(m, bool), fixed_idx)
    return G2oFile(graph, tuple(ids), skipped)


def _check_information(info: np.ndarray, lines: list[int], ei: np.ndarray, ej: np.ndarray,
                       ids: tuple[int, ...], source: str) -> None:
    """Every information matrix must be symmetric positive definite (else the least-squares
    problem has no unique answer): the first that is not is named by its line."""
    if not len(lines):
        return
    eig = np.linalg.eigvalsh(info)
    scale = np.maximum(np.abs(eig).max(axis=1), 1e-300)
    bad = np.flatnonzero(eig.min(axis=1) <= 1e-12 * scale)
    if bad.size:
        k = int(bad[0])
        what = ("all zero" if not np.any(info[k]) else
                f"not positive definite (eigenvalues {', '.join(f'{v:.3g}' for v in eig[k])})")
        raise G2oError(f"{source}:{lines[k]}: EDGE_SE2 {ids[ei[k]]} -> {ids[ej[k]]}: "
                       f"information matrix is {what}; it must be positive definite"
                       + (f" ({bad.size} such edges)" if bad.size > 1 else ""))


def _check_connected(n: int, ei: np.ndarray, ej: np.ndarray, fixed: tuple[int, ...],
                     ids: tuple[int, ...], lines: list[int], source: str) -> None:
    """Every vertex must be joined to the fixed one by edges, or its pose is undetermined:
    the first vertex that is not is named by its line."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    adj = sp.coo_matrix((np.ones(ei.size), (ei, ej)), shape=(n, n))
    count, label = connected_components(adj, directed=False)
    if count <= 1:
        return
    loose = np.flatnonzero(label != label[fixed[0]])
    v = int(loose[0])
    raise G2oError(f"{source}:{lines[v]}: VERTEX_SE2 {ids[v]} is not connected by edges to "
                   f"vertex {ids[fixed[0]]} (the graph has {count} disconnected parts, "
                   f"{loose.size} vertices apart); its pose is undetermined")


def read_g2o(path: str | Path) -> G2oFile:
    """Read a g2o 2D file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise G2oError(f"{p}: cannot read ({exc.strerror})") from None
    return parse_g2o(text, str(p))


def format_g2o(graph: PoseGraph, vertex_ids: tuple[int, ...] | None = None) -> str:
    """The g2o text of a graph (17 significant digits, so a round trip is exact)."""
    ids = vertex_ids or tuple(range(graph.num_vertices))
    lines = [f"VERTEX_SE2 {ids[k]} {x!r} {y!r} {t!r}"
             for k, (x, y, t) in enumerate(graph.poses.tolist())]
    for k in range(graph.num_edges):
        o = graph.information[k]
        vals = [*graph.measurements[k].tolist(), o[0, 0], o[0, 1], o[0, 2], o[1, 1], o[1, 2],
                o[2, 2]]
        lines.append(f"EDGE_SE2 {ids[graph.edge_i[k]]} {ids[graph.edge_j[k]]} "
                     + " ".join(repr(float(v)) for v in vals))
    lines.extend(f"FIX {ids[f]}" for f in graph.fixed)
    return "\n".join(lines) + "\n"


def write_g2o(path: str | Path, graph: PoseGraph, vertex_ids: tuple[int, ...] | None = None
              ) -> None:
    """Write a g2o 2D file atomically."""
    atomic_write_text(path, format_g2o(graph, vertex_ids))
