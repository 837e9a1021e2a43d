"""Exact contacts of the robot footprint with the World's obstacles and agents.

A numba separating test (edge clipping against the body rectangle, circle-to-rectangle
distance) on the bucket grid finds what touches the footprint's boundary or lies inside it;
``contacts`` adds a shapely STRtree test for a footprint wholly inside a polygon (which a
robot driving from a free start cannot reach without touching an edge first) and describes
each contact.

``sweep_items`` tests the whole motion along one arc, not its end pose: the footprint swept
along the arc, exactly. Every footprint point moves on a circle (a line when straight), and
the first touch of the rectangle with an edge puts a rectangle corner on the edge or an edge
end on a rectangle side (with a circle: the centre one radius from a corner or from a side),
so the start pose plus those point-on-arc tests, each a quadratic solved in closed form, is
exact for static obstacles whatever the step and however thin the obstacle. Agents move in a
straight line over the motion (their positions at its ends); each is tested in parts short
enough that it moves at most ``2 * agent_tol_m`` in one, standing at the part's midpoint with
its radius grown by half that move: conservative, by at most ``agent_tol_m``. Only items the
start footprint comes within the motion's reach of (the farthest any footprint point moves,
``|ds| + |dyaw| * circumscribed radius about base_link``) get the exact tests.

Raster walls (a scene's walls from a map file) are tested on their cells, each a closed
square (``sim/_raster_kernels.py``): at a pose every occupied square near the footprint, along
an arc the same closed-form arc tests on the squares' exposed faces (those with free space
across: a first touch lies on one). A contact names the ``map`` obstacle of the cell's tile.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from shapely import STRtree
from shapely.geometry import Point
from shapely.ops import nearest_points

from ackernav.geometry.footprint import Footprint
from ackernav.geometry.se2 import relative
from ackernav.sim._kernels import footprint_hits, sweep_hits
from ackernav.sim._raster_kernels import raster_footprint_hits, raster_sweep_hits
from ackernav.sim.errors import SimError
from ackernav.sim.raster import raster_geometry
from ackernav.sim.scene import scene_geometry
from ackernav.world.model import World

__all__ = ["CollisionChecker", "Contact", "robot_side"]

RobotSide = Literal["front", "back", "left", "right"]
PoseLike = tuple[float, float, float] | NDArray[np.float64]  # base_link x, y, yaw


@dataclass(frozen=True)
class Contact:
    """The robot touched ``obstacle`` (of ``kind``; ``agent`` for moving agents) at ``point``
    (world frame), on its ``robot_side``, at simulation time ``time_s``."""

    obstacle: str
    kind: str
    point: tuple[float, float]
    robot_side: RobotSide
    time_s: float


def robot_side(footprint: Footprint, pose: ArrayLike, point: ArrayLike) -> RobotSide:
    """Which side of the footprint at base_link ``pose`` a world ``point`` lies nearest to."""
    p = np.asarray(point, dtype=float)
    local = relative(np.asarray(pose, dtype=float), np.array([p[0], p[1], 0.0]))
    u = (local[0] - footprint.center_offset_m) / (footprint.length_m / 2.0)
    w = local[1] / (footprint.width_m / 2.0)
    if abs(u) >= abs(w):
        return "front" if u > 0 else "back"
    return "left" if w > 0 else "right"


class CollisionChecker:
    """Exact footprint-versus-world contact tests at base_link poses and along arcs."""

    def __init__(self, world: World, footprint: Footprint, cell_m: float = 2.0,
                 agent_tol_m: float = 1e-3) -> None:
        if not agent_tol_m > 0.0:
            raise SimError(f"agent_tol_m must be > 0, got {agent_tol_m}")
        self.world = world
        self.agent_tol_m = agent_tol_m
        self.footprint = footprint
        self._geom = scene_geometry(world, cell_m)
        self._raster = raster_geometry(world)
        self._raster_base = self._geom.item_count + len(world.agents)  # first tile item
        self._fp = np.array([footprint.rear_m, footprint.front_m, footprint.width_m / 2.0])
        self._hits = np.empty(64, np.int64)
        self._at = np.zeros(3)
        self._motion = np.array([0.0, 0.0, agent_tol_m])  # ds, dyaw, agent tolerance
        self._agent_shapes = ((0, 3), (len(world.agents), 3))
        self._no_agents = np.zeros((0, 3))
        self._agents_at: tuple[float, NDArray[np.float64]] = (math.nan, self._no_agents)
        self._poly_index = [k for k, ob in enumerate(world.obstacles) if not ob.is_circle]
        self._tree = STRtree([world.obstacles[k].geometry for k in self._poly_index])

    #: Seconds each agent has waited (set by the Simulator when pedestrians yield).
    agent_wait_s: NDArray[np.float64] | None = None

    def set_agent_wait(self, wait_s: NDArray[np.float64]) -> None:
        """Delay each agent by the time it has waited (clears the position cache)."""
        self.agent_wait_s = wait_s
        self._agents_at = (math.nan, self._no_agents)

    def agent_circles(self, t_s: float) -> NDArray[np.float64]:
        """Agents ``(A, 3)`` (x, y, radius) at time ``t_s``, each delayed by its wait."""
        if not self.world.agents:
            return self._no_agents
        if self._agents_at[0] != t_s:  # one-entry cache: bisection asks many times per t
            circles = (self.world.agent_circles(t_s) if self.agent_wait_s is None
                       else self.world.agent_circles_at(t_s - self.agent_wait_s))
            self._agents_at = (t_s, np.ascontiguousarray(circles))
        return self._agents_at[1]

    def hit_items(self, pose: ArrayLike, t_s: float = 0.0) -> NDArray[np.int64]:
        """Kernel item numbers touching the footprint (segments, circles, then agents)."""
        return self._hits[:self._hit_count(pose, t_s)].copy()

    def _hit_count(self, pose: ArrayLike, t_s: float) -> int:
        g = self._geom
        at = np.asarray(pose, dtype=float)
        n = int(footprint_hits(at, self._fp, g.segments, g.circles, self.agent_circles(t_s),
                               g.cell_start, g.cell_items, g.grid, self._hits))
        r = self._raster
        if r is not None:
            n = int(raster_footprint_hits(at, self._fp, r.cheb, r.grid, r.tiles, r.tile_cells,
                                          self._raster_base, self._hits, n))
        return n

    def hit_names(self, pose: ArrayLike, t_s: float = 0.0) -> set[str]:
        """Names of the obstacles and agents the fast test finds touching the footprint."""
        return self.item_names(self.hit_items(pose, t_s))

    def item_names(self, items: NDArray[np.int64]) -> set[str]:
        """Names of the obstacles and agents behind kernel item numbers."""
        out = set()
        for k in items.tolist():
            what, idx = self._item_owner(k)
            out.add(self.world.agents[idx].name if what == "agent"
                    else self.world.obstacles[idx].name)
        return out

    def _item_owner(self, k: int) -> tuple[str, int]:
        """("obstacle", index into world.obstacles) or ("agent", index) of kernel item k."""
        g = self._geom
        if k >= self._raster_base and self._raster is not None:
            return "obstacle", int(self._raster.tile_owner[k - self._raster_base])
        if k >= g.item_count:
            return "agent", k - g.item_count
        return "obstacle", g.owner(k)

    def sweep_items(self, pose: PoseLike, ds_m: float, dyaw_rad: float,
                    agents0: NDArray[np.float64] | None = None,
                    agents1: NDArray[np.float64] | None = None) -> NDArray[np.int64]:
        """Kernel item numbers the footprint touches while base_link moves from ``pose``
        along the arc of length ``ds_m`` turning by ``dyaw_rad`` (exact, see the module
        docstring), agents moving straight from ``agents0`` to ``agents1`` ``(A, 3)``
        meanwhile (default: none)."""
        return self._hits[:self._sweep(pose, ds_m, dyaw_rad, agents0, agents1)].copy()

    def sweep_collides(self, pose: PoseLike, ds_m: float, dyaw_rad: float,
                       agents0: NDArray[np.float64] | None = None,
                       agents1: NDArray[np.float64] | None = None) -> bool:
        """True if anything touches the footprint during the motion of ``sweep_items``."""
        return self._sweep(pose, ds_m, dyaw_rad, agents0, agents1) > 0

    def _sweep(self, pose: PoseLike, ds_m: float, dyaw_rad: float,
               agents0: NDArray[np.float64] | None,
               agents1: NDArray[np.float64] | None) -> int:
        a0 = self._no_agents if agents0 is None else agents0
        a1 = a0 if agents1 is None else agents1
        if a0 is not self._no_agents or a1 is not self._no_agents:  # checks off the hot path
            a0 = np.ascontiguousarray(a0, dtype=float)
            a1 = np.ascontiguousarray(a1, dtype=float)
            if a0.shape != a1.shape or a0.shape not in self._agent_shapes:
                raise SimError(f"agents0 and agents1 must both be ({len(self.world.agents)}, "
                               f"3) rows x, y, radius; got {a0.shape} and {a1.shape}")
        g, at, motion = self._geom, self._at, self._motion  # buffers: runs every physics step
        at[0], at[1], at[2] = pose
        motion[0], motion[1] = ds_m, dyaw_rad
        n = int(sweep_hits(at, motion, self._fp, g.segments, g.circles, a0, a1,
                           g.cell_start, g.cell_items, g.grid, self._hits))
        r = self._raster
        if r is not None:
            n = int(raster_sweep_hits(at, motion, self._fp, r.cheb, r.exposed, r.grid, r.tiles,
                                      r.tile_cells, self._raster_base, self._hits, n))
        return n

    def collides(self, pose: ArrayLike, t_s: float = 0.0) -> bool:
        """True if anything touches the footprint at ``pose`` at time ``t_s`` (the fast
        boundary test: a footprint wholly inside a polygon is found by ``contacts`` only)."""
        return self._hit_count(pose, t_s) > 0

    def contacts(self, pose: ArrayLike, t_s: float = 0.0) -> tuple[Contact, ...]:
        """Every obstacle or agent touching the footprint at ``pose``, one Contact each."""
        fp = self.footprint.polygon_at(pose)
        inside = [self._poly_index[j]
                  for j in self._tree.query(fp, predicate="within").tolist()]
        return self.describe(self.hit_items(pose, t_s), pose, self.agent_circles(t_s), t_s,
                             inside)

    def describe(self, items: NDArray[np.int64], pose: ArrayLike,
                 agents: NDArray[np.float64], t_s: float,
                 inside: list[int] | None = None) -> tuple[Contact, ...]:
        """One Contact per obstacle or agent behind kernel ``items`` (and per obstacle index
        in ``inside``), placed at the footprint at ``pose`` with agents at ``agents``: the
        overlap's centroid, else the footprint's point nearest to the obstacle."""
        owners: dict[tuple[str, int], None] = {}
        for idx in inside or ():
            owners[("obstacle", idx)] = None
        for k in items.tolist():
            owners[self._item_owner(k)] = None
        if not owners:
            return ()
        fp = self.footprint.polygon_at(pose)
        out = []
        for what, idx in owners:
            if what == "agent":
                centre = Point(float(agents[idx, 0]), float(agents[idx, 1]))
                name, kind = self.world.agents[idx].name, "agent"
                pt = nearest_points(fp, centre)[0]
            else:
                ob = self.world.obstacles[idx]
                name, kind = ob.name, str(ob.kind)
                if ob.is_circle:
                    pt = nearest_points(fp, ob.geometry)[0]
                else:
                    inter = fp.intersection(ob.geometry)
                    pt = inter.centroid if not inter.is_empty else nearest_points(
                        fp, ob.geometry)[0]
            xy = (float(pt.x), float(pt.y))
            out.append(Contact(name, kind, xy, robot_side(self.footprint, pose, xy), t_s))
        return tuple(out)
