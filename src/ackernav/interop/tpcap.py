"""TPCAP case files (Trajectory Planning Competition for Automated Parking, IEEE ITSC 2022):
read, check, scale and write them, and turn them into scenes.

A case file is one flat numeric vector (comma separated, one line)::

    x0, y0, yaw0, xf, yf, yawf, m, n1 .. nm, then the x, y vertex pairs of each polygon

Poses are of the rear-axle midpoint (ackernav's ``base_link``); polygons are obstacles and may
be non-convex. The competition's planning region is the box of the start and goal grown by
8 m (:data:`REGION_MARGIN_M`); the vehicle must stay inside it.

Example::

    case = read_case("Case7.csv").scaled(0.394)
    world = case_to_world(case)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from shapely.geometry import Point, Polygon

from ackernav.errors import ConfigError
from ackernav.geometry.se2 import Pose2D
from ackernav.io import atomic_write_text
from ackernav.world.model import Obstacle, Route, World

__all__ = ["REGION_MARGIN_M", "TpcapCase", "case_to_world", "format_case", "parse_case",
           "read_case", "write_case"]

#: The competition's planning region: the start/goal box grown by this much on every side.
REGION_MARGIN_M = 8.0
_HEADER = 7  # x0, y0, yaw0, xf, yf, yawf, m


@dataclass(frozen=True)
class TpcapCase:
    """One TPCAP case: start and goal ``(3,)`` rear-axle poses, obstacle polygons ``(K, 2)``,
    the region margin (scaled with the case) and where it came from."""

    name: str
    start: NDArray[np.float64]
    goal: NDArray[np.float64]
    polygons: tuple[NDArray[np.float64], ...]
    region_margin_m: float = REGION_MARGIN_M
    scale: float = 1.0
    source: str = "<memory>"

    @property
    def region(self) -> tuple[float, float, float, float]:
        """The planning region ``(xmin, ymin, xmax, ymax)``."""
        m = self.region_margin_m
        return (min(self.start[0], self.goal[0]) - m, min(self.start[1], self.goal[1]) - m,
                max(self.start[0], self.goal[0]) + m, max(self.start[1], self.goal[1]) + m)

    def scaled(self, factor: float) -> TpcapCase:
        """Every length times ``factor`` (about the origin): a case for a smaller robot."""
        if not (math.isfinite(factor) and factor > 0.0):
            raise ConfigError(f"--scale: must be a finite number > 0, got {factor}")
        f = float(factor)
        s = self.start.copy()
        g = self.goal.copy()
        s[:2] *= f
        g[:2] *= f
        return TpcapCase(self.name, s, g, tuple(p * f for p in self.polygons),
                         self.region_margin_m * f, self.scale * f, self.source)


def _number(tok: str, k: int, source: str) -> float:
    try:
        v = float(tok)
    except ValueError:
        raise ConfigError(f"{source}: value #{k + 1} {tok.strip()!r} is not a number") from None
    if not math.isfinite(v):
        raise ConfigError(f"{source}: value #{k + 1} is {tok.strip()}; every value must be "
                          "finite")
    return v


def parse_case(text: str, source: str = "<text>", name: str | None = None) -> TpcapCase:
    """The case in ``text``; a :class:`ConfigError` names ``source`` and the value's position
    (1-based, in the flat vector) for a wrong count, an odd number of coordinates, a polygon
    of fewer than 3 vertices, a non-finite value or a start inside an obstacle."""
    toks = [t for t in text.replace("\n", ",").replace("\r", ",").split(",") if t.strip()]
    if len(toks) < _HEADER:
        raise ConfigError(f"{source}: {len(toks)} values; a case needs at least {_HEADER} "
                          "(x0, y0, yaw0, xf, yf, yawf, m)")
    v = [_number(t, k, source) for k, t in enumerate(toks)]
    m_val = v[6]
    if m_val != int(m_val) or m_val < 0:
        raise ConfigError(f"{source}: value #7 (m, the number of obstacles) is {toks[6].strip()}; "
                          "it must be a whole number >= 0")
    m = int(m_val)
    if len(v) < _HEADER + m:
        raise ConfigError(f"{source}: value #7 says {m} obstacles but only {len(v) - _HEADER} "
                          "values follow (one vertex count per obstacle, then the vertices)")
    counts = []
    for i in range(m):
        n = v[_HEADER + i]
        pos = _HEADER + i + 1
        if n != int(n) or n < 3:
            raise ConfigError(f"{source}: value #{pos} (vertex count of obstacle {i + 1}) is "
                              f"{toks[pos - 1].strip()}; a polygon needs a whole number >= 3")
        counts.append(int(n))
    coords = v[_HEADER + m:]
    if len(coords) % 2:
        raise ConfigError(f"{source}: {len(coords)} coordinates after the vertex counts (values "
                          f"#{_HEADER + m + 1}..#{len(v)}); x, y pairs need an even number")
    need = 2 * sum(counts)
    if len(coords) != need:
        raise ConfigError(f"{source}: the vertex counts (values #{_HEADER + 1}..#{_HEADER + m}) "
                          f"add up to {need // 2} vertices = {need} coordinates, but the file "
                          f"has {len(coords)}")
    polys = []
    at = 0
    for n in counts:
        polys.append(np.asarray(coords[at:at + 2 * n], dtype=float).reshape(n, 2))
        at += 2 * n
    start = np.asarray(v[0:3], dtype=float)
    goal = np.asarray(v[3:6], dtype=float)
    first = _HEADER + m + 1
    for i, poly in enumerate(polys):
        shape = Polygon(poly)
        if not shape.is_valid:
            shape = shape.buffer(0)
        for what, pose, pos in (("start", start, 1), ("goal", goal, 4)):
            if shape.contains(Point(pose[0], pose[1])):
                lo = first + 2 * sum(counts[:i])
                raise ConfigError(
                    f"{source}: the {what} (values #{pos}-#{pos + 1}: {pose[0]:.3f}, "
                    f"{pose[1]:.3f}) lies inside obstacle {i + 1} (values "
                    f"#{lo}..#{lo + 2 * counts[i] - 1})")
    label = name if name is not None else Path(source).stem
    return TpcapCase(label, start, goal, tuple(polys), source=source)


def read_case(path: str | Path) -> TpcapCase:
    """The case in the file ``path`` (see :func:`parse_case`)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{p}: no such TPCAP case file") from None
    except (IsADirectoryError, UnicodeDecodeError, PermissionError) as exc:
        raise ConfigError(f"{p}: cannot read it as a TPCAP case file ({exc})") from None
    return parse_case(text, str(p))


def format_case(case: TpcapCase) -> str:
    """The case as one line of the TPCAP format (round-trips through :func:`parse_case`)."""
    vals: list[float] = [*case.start.tolist(), *case.goal.tolist(), float(len(case.polygons))]
    vals += [float(len(p)) for p in case.polygons]
    for p in case.polygons:
        vals += p.reshape(-1).tolist()
    return ",".join(repr(float(x)) if x != int(x) else str(int(x)) for x in vals) + "\n"


def write_case(case: TpcapCase, path: str | Path) -> None:
    """Write ``case`` in the TPCAP format (atomically)."""
    atomic_write_text(path, format_case(case))


def case_to_world(case: TpcapCase) -> World:
    """A scene: the obstacles (exact polygons), ``start``, the goal ``goal`` and the route
    ``tpcap`` between them; its bounds are the planning region (with every obstacle)."""
    obstacles = []
    xs = [case.region[0], case.region[2]]
    ys = [case.region[1], case.region[3]]
    for i, poly in enumerate(case.polygons):
        shape = Polygon(poly)
        if not shape.is_valid:
            shape = shape.buffer(0)
        obstacles.append(Obstacle(f"obstacle{i + 1}", "polygon", shape))
        x0, y0, x1, y1 = shape.bounds
        xs += [x0, x1]
        ys += [y0, y1]
    start = Pose2D(*case.start.tolist())
    goal = Pose2D(*case.goal.tolist())
    desc = f"TPCAP {case.name} ({case.source}), scale {case.scale:g}"
    return World(f"tpcap_{case.name}", desc, (min(xs), min(ys), max(xs), max(ys)),
                 tuple(obstacles), routes={"tpcap": Route("tpcap", start, goal, (), desc)},
                 goals={"goal": goal}, start=start, source=case.source)
