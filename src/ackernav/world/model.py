"""The immutable ``World``: exact scene geometry, parking rows, moving agents, routes.

Static obstacles are shapely polygons (boxes, buildings, walls as thick polylines, kerbs,
separators, parked objects) or exact circles (trees, pillars). A scene may also take its walls
from a map file (``raster_walls``, ``world/raster_walls.py``): its occupied cells are exact
squares, seen by shapely as ``map`` obstacles (one per tile) and by the simulator's kernels as
the cells themselves. Moving agents are circles that follow a polyline at a constant speed.
Ray casting and collision checking read the flat arrays ``segments`` and ``circles`` built
once at construction.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import Point, Polygon, box
from shapely.geometry.base import BaseGeometry
from shapely.strtree import STRtree

from ackernav.errors import ConfigError
from ackernav.geometry.se2 import Pose2D

if TYPE_CHECKING:
    from ackernav.world.raster_walls import RasterWalls

__all__ = ["Agent", "Obstacle", "ParkingRow", "Route", "Slot", "World"]

ObstacleKind = Literal["polygon", "box", "circle", "wall", "kerb", "separator", "parked",
                       "map"]
Occupant = Literal["hunter", "car", "pillar"]


@dataclass(frozen=True)
class Obstacle:
    """One static obstacle. Circles keep their exact centre and radius (``geometry`` is the
    centre Point); every other kind is an exact shapely Polygon."""

    name: str
    kind: ObstacleKind
    geometry: BaseGeometry
    radius_m: float = 0.0

    @property
    def is_circle(self) -> bool:
        """True for trees and pillars kept as exact circles."""
        return self.radius_m > 0.0

    def distance(self, geom: BaseGeometry) -> float:
        """Exact distance from ``geom`` to this obstacle's boundary (<= 0 means contact)."""
        return float(self.geometry.distance(geom)) - self.radius_m

    def shape(self, circle_resolution: int = 64) -> BaseGeometry:
        """A polygon for drawing (circles approximated); not for collision checks."""
        if self.is_circle:
            return self.geometry.buffer(self.radius_m, circle_resolution)
        return self.geometry


@dataclass(frozen=True)
class Slot:
    """A parallel parking slot. The slot frame has its origin at the slot centre, x along the
    row (the length) and +y pointing from the back (kerb) towards the aisle (the front)."""

    name: str
    row: str
    index: int
    pose: Pose2D
    length_m: float
    depth_m: float
    occupant: Occupant | None = None

    @property
    def free(self) -> bool:
        """True when nothing is parked in the slot."""
        return self.occupant is None

    def polygon(self) -> Polygon:
        """The slot's rectangle in the world frame."""
        c, s = math.cos(self.pose.yaw), math.sin(self.pose.yaw)
        hl, hd = self.length_m / 2.0, self.depth_m / 2.0
        pts = [(-hl, -hd), (hl, -hd), (hl, hd), (-hl, hd)]
        return Polygon([(self.pose.x + c * x - s * y, self.pose.y + s * x + c * y) for x, y in pts])


@dataclass(frozen=True)
class ParkingRow:
    """A row of parallel slots along one side of an aisle."""

    name: str
    side: Literal["left", "right"]  # side of the aisle, looking along the row's direction
    slots: tuple[Slot, ...]


@dataclass(frozen=True)
class Agent:
    """A moving circular agent (a pedestrian) walking a polyline at constant speed, back and
    forth (``loop`` false) or round (``loop`` true), from ``start_delay_s`` on; with
    ``repeat`` false it walks the polyline once and then stands at its end."""

    name: str
    path: tuple[tuple[float, float], ...]
    speed_mps: float
    radius_m: float = 0.3
    loop: bool = False
    start_delay_s: float = 0.0
    repeat: bool = True

    @cached_property
    def _cumulative(self) -> NDArray[np.float64]:
        p = np.asarray(self.path, dtype=float)
        seg = np.hypot(*np.diff(p, axis=0).T)
        return np.concatenate([[0.0], np.cumsum(seg)])

    def position(self, t_s: float) -> tuple[float, float]:
        """Centre of the agent at simulation time ``t_s``."""
        p = np.asarray(self.path, dtype=float)
        cum = self._cumulative
        total = float(cum[-1])
        if total <= 0.0 or self.speed_mps <= 0.0:
            return float(p[0, 0]), float(p[0, 1])
        s = max(0.0, t_s - self.start_delay_s) * self.speed_mps
        if not self.repeat:
            s = min(s, total)
        elif self.loop:
            s = s % total
        else:
            s = s % (2.0 * total)
            if s > total:
                s = 2.0 * total - s
        i = int(np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(cum) - 2))
        f = (s - cum[i]) / max(cum[i + 1] - cum[i], 1e-12)
        x, y = p[i] + f * (p[i + 1] - p[i])
        return float(x), float(y)


@dataclass(frozen=True)
class Route:
    """A named start and goal, with optional intermediate waypoints."""

    name: str
    start: Pose2D
    goal: Pose2D
    waypoints: tuple[Pose2D, ...] = ()
    description: str = ""


@dataclass(frozen=True)
class World:
    """An immutable scene. ``bounds`` is (xmin, ymin, xmax, ymax) in metres."""

    name: str
    description: str
    bounds: tuple[float, float, float, float]
    obstacles: tuple[Obstacle, ...] = ()
    parking_rows: tuple[ParkingRow, ...] = ()
    agents: tuple[Agent, ...] = ()
    routes: Mapping[str, Route] = field(default_factory=dict)
    goals: Mapping[str, Pose2D] = field(default_factory=dict)
    start: Pose2D | None = None
    source: str = field(default="<built-in>", compare=False)  # where it was loaded from
    #: Free-form facts about the scene (a generated scene's family, seed and factors); plain
    #: YAML data, saved and loaded with the scene, read by experiments for their breakdowns.
    metadata: Mapping[str, Any] = field(default_factory=dict)
    raster_walls: RasterWalls | None = None  # walls from a map file; its tiles in obstacles

    # Lookups ----------------------------------------------------------------------------
    def route(self, name: str) -> Route:
        """The named route, or a ConfigError listing the routes this scene has."""
        if name not in self.routes:
            have = ", ".join(sorted(self.routes)) or "none"
            raise ConfigError(f"{self.name}: unknown route {name!r}; routes: {have}")
        return self.routes[name]

    def goal(self, name: str) -> Pose2D:
        """The named goal, or a ConfigError listing the goals this scene has."""
        if name not in self.goals:
            have = ", ".join(sorted(self.goals)) or "none"
            raise ConfigError(f"{self.name}: unknown goal {name!r}; goals: {have}")
        return self.goals[name]

    @property
    def start_pose(self) -> Pose2D:
        """The robot start pose: ``start`` or else the first route's start."""
        if self.start is not None:
            return self.start
        if self.routes:
            return next(iter(self.routes.values())).start
        raise ConfigError(f"{self.source}: scene {self.name!r} has no start pose and no route")

    @property
    def slots(self) -> tuple[Slot, ...]:
        """Every slot of every row."""
        return tuple(s for row in self.parking_rows for s in row.slots)

    # Flat geometry for kernels ------------------------------------------------------------
    @cached_property
    def segments(self) -> NDArray[np.float64]:
        """All polygon edges as ``(N, 4)`` rows ``x0, y0, x1, y1``."""
        rows: list[NDArray[np.float64]] = []
        for ob in self.obstacles:
            if ob.is_circle:
                continue
            polys = getattr(ob.geometry, "geoms", [ob.geometry])
            for poly in polys:
                for ring in [poly.exterior, *poly.interiors]:
                    c = np.asarray(ring.coords, dtype=float)
                    rows.append(np.hstack([c[:-1], c[1:]]))
        return np.vstack(rows) if rows else np.zeros((0, 4))

    @cached_property
    def segment_owner(self) -> NDArray[np.int64]:
        """Index into ``obstacles`` of each row of ``segments``."""
        owners: list[int] = []
        for k, ob in enumerate(self.obstacles):
            if ob.is_circle:
                continue
            for poly in getattr(ob.geometry, "geoms", [ob.geometry]):
                for ring in [poly.exterior, *poly.interiors]:
                    owners.extend([k] * (len(ring.coords) - 1))
        return np.asarray(owners, dtype=np.int64)

    @cached_property
    def circles(self) -> NDArray[np.float64]:
        """Static circles as ``(M, 3)`` rows ``cx, cy, r``."""
        rows = [(ob.geometry.x, ob.geometry.y, ob.radius_m) for ob in self.obstacles
                if ob.is_circle]
        return np.asarray(rows, dtype=float).reshape(-1, 3)

    @cached_property
    def circle_owner(self) -> NDArray[np.int64]:
        """Index into ``obstacles`` of each row of ``circles``."""
        return np.asarray([k for k, ob in enumerate(self.obstacles) if ob.is_circle],
                          dtype=np.int64)

    def agent_circles_at(self, times_s: NDArray[np.float64]) -> NDArray[np.float64]:
        """Moving agents, each at its own clock ``times_s[i]`` (agents that waited)."""
        rows = [(*a.position(float(t)), a.radius_m) for a, t in zip(self.agents, times_s,
                                                                    strict=True)]
        return np.asarray(rows, dtype=float).reshape(-1, 3)

    def agent_circles(self, t_s: float) -> NDArray[np.float64]:
        """Moving agents at time ``t_s`` as ``(K, 3)`` rows ``cx, cy, r``."""
        rows = [(*a.position(t_s), a.radius_m) for a in self.agents]
        return np.asarray(rows, dtype=float).reshape(-1, 3)

    @cached_property
    def static_shapes(self) -> Any:
        """Union of all static obstacles (circles exact to 128 segments), for drawing and
        free-space sampling; collisions use the exact ``Obstacle.distance``."""
        from shapely.ops import unary_union

        return unary_union([ob.shape(128) for ob in self.obstacles])

    @cached_property
    def obstacle_tree(self) -> STRtree:
        """STRtree of the exact bounding boxes of ``obstacles`` (same order)."""
        env = np.zeros((len(self.obstacles), 4))
        for k, ob in enumerate(self.obstacles):
            if ob.is_circle:
                x, y, r = ob.geometry.x, ob.geometry.y, ob.radius_m
                env[k] = (x - r, y - r, x + r, y + r)
            else:
                env[k] = ob.geometry.bounds
        # one vectorised call: building 10^5 boxes one by one took seconds
        return STRtree(shapely.box(env[:, 0], env[:, 1], env[:, 2], env[:, 3]))

    def obstacles_near(self, geom: BaseGeometry, margin_m: float = 0.0) -> list[int]:
        """Sorted indices of the obstacles whose bounding box comes within ``margin_m`` of
        ``geom``'s bounding box: a superset of those within ``margin_m`` of ``geom``."""
        x0, y0, x1, y1 = geom.bounds
        m = margin_m + 1e-9
        hits = self.obstacle_tree.query(box(x0 - m, y0 - m, x1 + m, y1 + m))
        return sorted(int(i) for i in hits)

    def is_free(self, geom: BaseGeometry, t_s: float = 0.0, clearance_m: float = 0.0) -> bool:
        """True if ``geom`` keeps more than ``clearance_m`` from every obstacle and agent."""
        for k in self.obstacles_near(geom, max(clearance_m, 0.0)):
            if self.obstacles[k].distance(geom) <= clearance_m:
                return False
        for a in self.agents:
            if Point(a.position(t_s)).distance(geom) - a.radius_m <= clearance_m:
                return False
        return True
