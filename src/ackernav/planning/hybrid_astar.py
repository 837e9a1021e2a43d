"""Hybrid-A* on a Nav2 costmap with the robot's rectangular footprint, with the semantics
and parameter names of Nav2's SmacPlannerHybrid.

Example::

    planner = HybridAStar(HybridAStarOptions(), load_profile("hunter2"))
    path = planner.plan(costmap, Pose2D(1, 1, 0), Pose2D(8, 3, 1.57))
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ackernav.config import opt
from ackernav.geometry.footprint import Footprint
from ackernav.geometry.se2 import Pose2D
from ackernav.maps.grid import Costmap2D
from ackernav.maps.inflation import inflation_cost
from ackernav.planning import _params as kp
from ackernav.planning import _search_kernels as sk
from ackernav.planning._footprint_cells import footprint_cells_at, footprint_offsets
from ackernav.planning._kernels import DUBINS_WORDS, RS_WORDS, integrate_word
from ackernav.planning.distance_table import distance_table
from ackernav.planning.errors import (
    GoalOccupied,
    GoalOutsideMap,
    InvalidPlannerRequest,
    NoValidPathCouldBeFound,
    PlannerTimedOut,
    StartOccupied,
    StartOutsideMap,
)
from ackernav.planning.path import Path
from ackernav.robot.profile import RobotProfile

__all__ = ["HybridAStar", "HybridAStarOptions", "PlanStats", "centre_cost_threshold"]

_SUB = 4            # sub-cell positions per axis of the footprint offset tables
_ANY_FACTOR = 4     # heading bins of the any-heading table per search bin
_BSHIFT = 4         # 16 x 16 cell blocks for the "nothing forbidden nearby" shortcut
_CHUNK = 4096       # expansions between two clock checks
#: Default cap of an analytic expansion's length, in turning radii (Nav2's 3.0 m at the
#: Hunter's 1.31 m radius).
_ANALYTIC_MAX_RADII = 2.3


@dataclass(frozen=True)
class HybridAStarOptions:
    """Nav2 SmacPlannerHybrid parameters (distances in metres, times in seconds). Departures
    from Nav2 by default (measured with ``ackernav bench planner``): heuristic_weight 1.5, search
    nodes of 2 x 2 cells (node_cell_factor; the footprint check stays exact) and a
    penalty-weighted Reeds-Shepp heuristic solved exactly beyond the table; set them to 1.0 /
    1 / False / False for Nav2's search (10-100x more expansions on detours and turn-arounds)."""

    motion_model_for_search: str = opt("REEDS_SHEPP", choices=("DUBIN", "REEDS_SHEPP"))
    angle_quantization_bins: int = opt(72, ge=8, le=720)
    minimum_turning_radius: float | None = opt(None, gt=0.0, le=100.0,
                                                doc="metres; None: the profile's")
    reverse_penalty: float = opt(2.0, ge=1.0, le=100.0)
    cusp_penalty: float = opt(0.0, ge=0.0, le=1000.0, doc="ackernav extension: metres of travel "
                              "a switch between forward and reverse costs (Nav2: none)")
    change_penalty: float = opt(0.0, ge=0.0, le=100.0)
    non_straight_penalty: float = opt(1.2, ge=1.0, le=100.0)
    cost_penalty: float = opt(2.0, ge=0.0, le=100.0)
    retrospective_penalty: float = opt(0.015, ge=0.0, le=1.0)
    analytic_expansion_ratio: float = opt(3.5, gt=0.0, le=1000.0)
    analytic_expansion_max_length: float | None = opt(
        None, gt=0.0, le=1000.0, doc=f"metres; None: {_ANALYTIC_MAX_RADII} turning radii")
    analytic_expansion_max_cost: int = opt(200, ge=0, le=255)
    analytic_expansion_max_cost_override: bool = opt(False)
    max_iterations: int = opt(1_000_000, gt=0)
    max_planning_time: float = opt(5.0, gt=0.0, le=3600.0)
    tolerance: float = opt(0.0, ge=0.0, le=100.0, doc="metres; > 0: if the goal cannot be "
                           "reached, return the path to the closest node within this distance "
                           "(stats.status ends in '+tolerance' and stats.goal_error_m says how "
                           "far off it ends); 0 (default): only the exact goal")
    allow_unknown: bool = opt(True)
    lookup_table_size: float = opt(20.0, gt=0.0, le=200.0)
    smooth_path: bool = opt(True)
    global_frame: str = opt("map")
    costmap_resolution_m: float = opt(0.05, gt=0.0, le=10.0)
    heuristic_weight: float = opt(1.5, ge=1.0, le=10.0,
                                  doc="ackernav extension: weighted A* (1 = Nav2)")
    heuristic_penalty_aware: bool = opt(True, doc="ackernav extension: the Reeds-Shepp "
                                        "heuristic weights turns / reversing by the penalties")
    node_cell_factor: int = opt(2, ge=1, le=8, doc="ackernav extension: search nodes "
                                "(closed set) are this many costmap cells across (1 = Nav2)")
    swept_check_step_cells: float = opt(0.5, gt=0.0, le=8.0, doc="ackernav extension: most "
                                        "any body point moves between two poses the search "
                                        "checks along a motion (cells); its footprint grows by "
                                        "half of it, so the checks cover the swept area")
    reverse_search: bool = opt(False, doc="ackernav extension: search from the goal back to "
                               "the start (the path starts its search at the exact goal pose "
                               "and its analytic connection lands on the start): for goals "
                               "in tight slots")
    distance_heuristic_far_field: bool = opt(True, doc="ackernav extension: solve Reeds-Shepp "
                                             "exactly beyond the table (Nav2: Euclidean)")


@dataclass
class PlanStats:
    """Figures of the last plan."""

    planning_ms: float = 0.0
    expansions: int = 0
    nodes: int = 0
    status: str = ""
    analytic: bool = False
    reached_goal: bool = False
    goal_error_m: float = math.nan
    goal_yaw_error_rad: float = math.nan
    extra: dict[str, Any] = field(default_factory=dict)


def centre_cost_threshold(costmap: Costmap2D, footprint: Footprint, allow_unknown: bool,
                          margin_m: float = 0.0) -> int:
    """Centre-cell cost below which no forbidden cell can meet the footprint grown by
    ``margin_m`` (0: none).

    Costs hold cell-centre distances, but the footprint centre lies anywhere in its cell and
    a lethal square reaches half a diagonal past its centre: so the circumscribed radius
    plus one cell diagonal (Nav2's threshold at the bare radius misses corner cells)."""
    reach = footprint.circumscribed_radius_center_m + margin_m + math.sqrt(2.0) * (
        costmap.geometry.resolution_m)
    r_inf, k = costmap.inflation_radius_m, costmap.cost_scaling_factor
    if not r_inf >= reach or not k > 0.0:
        return 0
    if not allow_unknown and bool((costmap.data == 255).any()):
        return 0  # unknown cells are not inflated: their distance is not in the costs
    return inflation_cost(reach, r_inf, k, costmap.inscribed_radius_m)


class _CostmapCache:
    """Per-costmap derived arrays (downsampled grid, forbidden blocks, shortcut threshold)."""

    def __init__(self, costmap: Costmap2D, allow_unknown: bool, thresh: int) -> None:
        self.costmap = costmap
        self.cost = np.ascontiguousarray(costmap.data)
        self.down, self.blocks = sk.downsample_and_blocks(self.cost, allow_unknown, _BSHIFT)
        self.thresh = thresh


@functools.lru_cache(maxsize=8)
def _footprint_offsets(half_length_cells: float, half_width_cells: float, bins: int, sub: int,
                       yaw_margin_rad: float) -> tuple[NDArray[np.int16], NDArray[np.int64]]:
    """:func:`footprint_offsets`, computed once per process per footprint (0.6 s each);
    the planners share the arrays and never write them."""
    offs, counts = footprint_offsets(half_length_cells, half_width_cells, bins, sub,
                                     yaw_margin_rad)
    return offs, counts


def _sub_poses(prim: tuple[float, ...], r_c: float, angle: float, n_sub: int) -> list[float]:
    """(dx, dy, dyaw) of ``n_sub`` poses evenly spaced strictly inside one primitive
    ``(dx, dy, dbin, reverse, turn)`` (cells, radians), flattened."""
    sign = -1.0 if prim[3] else 1.0
    turn = prim[4]
    out: list[float] = []
    for j in range(1, n_sub + 1):
        f = j / (n_sub + 1)
        if turn == 0:
            out += [prim[0] * f, 0.0, 0.0]
        else:
            a = angle * f
            out += [sign * r_c * math.sin(a), turn * r_c * (1.0 - math.cos(a)),
                    sign * turn * a]
    return out


def _reversed(path: Path) -> Path:
    """The same curve driven the other way: poses in reverse order, each motion's
    direction flipped, its curvature (the steering) kept."""
    n = len(path)
    poses = path.poses[::-1].copy()
    direction = np.empty(n, np.int8)
    curv = np.empty(n)
    if n > 1:
        direction[1:] = -path.direction[:0:-1]
        curv[1:] = path.curvature[:0:-1]
        direction[0], curv[0] = direction[1], curv[1]
    else:
        direction[:], curv[:] = path.direction, path.curvature
    return Path(poses, direction, curv, path.frame_id)


class HybridAStar:
    """Nav2-style Hybrid-A*; ``plan(costmap, start, goal) -> Path`` of base_link poses."""

    def __init__(self, options: HybridAStarOptions, profile: RobotProfile) -> None:
        o = options
        robot_r = profile.min_turning_radius_m
        radius = robot_r if o.minimum_turning_radius is None else o.minimum_turning_radius
        if radius < robot_r - 1e-9:
            raise InvalidPlannerRequest(
                f"minimum_turning_radius: {radius} m is tighter than {profile.name} can turn "
                f"({robot_r:.4f} m); use >= {robot_r:.4f} or leave it unset")
        res = o.costmap_resolution_m
        if radius / res < 1.0:
            raise InvalidPlannerRequest(
                f"costmap_resolution_m: {res} m is coarser than the turning radius {radius} m")
        if o.reverse_search and o.tolerance > 0.0:
            raise InvalidPlannerRequest(
                "reverse_search: a search from the goal cannot end short of the start; "
                "set tolerance to 0 or reverse_search to false")
        self.options = o
        self.profile = profile
        self.footprint = profile.footprint
        self.radius_m = float(radius)
        self.reeds_shepp = o.motion_model_for_search == "REEDS_SHEPP"
        self.stats = PlanStats()
        bins = o.angle_quantization_bins
        self._bin = 2.0 * math.pi / bins
        r_c = radius / res
        # Nav2's primitive: one cell diagonal at minimum radius, at least one heading bin.
        angle = 2.0 * math.asin(min(1.0, math.sqrt(2.0) / (2.0 * r_c)))
        inc = max(1, math.ceil(angle / self._bin - 1e-9))
        angle = inc * self._bin
        dx, dy = r_c * math.sin(angle), r_c * (1.0 - math.cos(angle))
        chord = math.hypot(dx, dy)
        prims = [(chord, 0.0, 0, 0, 0), (dx, dy, inc, 0, 1), (dx, -dy, -inc, 0, -1)]
        if self.reeds_shepp:
            prims += [(-chord, 0.0, 0, 1, 0), (-dx, dy, -inc, 1, 1), (-dx, -dy, inc, 1, -1)]
        fp = self.footprint
        # Swept check: poses along each primitive close enough that no body point moves
        # more than swept_check_step_cells between two of them (a point is at most r + the
        # base_link circumscribed radius from the turning centre).
        reach_c = r_c + fp.circumscribed_radius_base_m / res
        sweep = o.swept_check_step_cells
        n_sub = max(1, math.ceil(max(chord, angle * reach_c) / sweep - 1e-9)) - 1
        self._prims = np.array([(*pr, *_sub_poses(pr, r_c, angle, n_sub)) for pr in prims],
                               dtype=np.float64)
        self._margin_cells = sweep / 2.0
        hl, hw = fp.length_m / 2.0 / res, fp.width_m / 2.0 / res
        self._hl, self._hw = hl, hw
        m = self._margin_cells
        self._offs_any, self._counts_any = _footprint_offsets(
            hl + m, hw + m, bins * _ANY_FACTOR, _SUB, math.pi / (bins * _ANY_FACTOR))
        aware = o.heuristic_penalty_aware and self.reeds_shepp
        w_turn = o.non_straight_penalty if aware else 1.0
        w_rev = o.reverse_penalty if aware else 1.0
        self._table = distance_table(self.reeds_shepp, radius, res, bins, o.lookup_table_size,
                                     w_turn, w_rev)
        self._pf = np.zeros(kp.N_PF)
        self._pi = np.zeros(kp.N_PI, np.int64)
        self._pf[kp.PF_WTURN] = w_turn
        self._pf[kp.PF_WREV] = w_rev
        self._pf[kp.PF_HSCALE] = (1.0 - o.retrospective_penalty) if aware else 1.0
        self._pi[kp.PI_FAR] = int(o.distance_heuristic_far_field)
        self._pf[kp.PF_R] = r_c
        self._pf[kp.PF_HWEIGHT] = o.heuristic_weight
        self._pf[kp.PF_TRAVEL] = chord
        self._pf[kp.PF_REWARD] = 1.0 - o.retrospective_penalty
        self._pf[kp.PF_COSTPEN] = o.cost_penalty
        self._pf[kp.PF_NONSTRAIGHT] = o.non_straight_penalty
        self._pf[kp.PF_CHANGE] = o.change_penalty
        self._pf[kp.PF_REVERSE] = o.reverse_penalty
        self._pf[kp.PF_RATIO] = o.analytic_expansion_ratio
        max_len = (_ANALYTIC_MAX_RADII * radius if o.analytic_expansion_max_length is None
                   else o.analytic_expansion_max_length)
        self._pf[kp.PF_MAXLEN] = max_len / res
        self._pf[kp.PF_ASTEP] = sweep / reach_c
        self._pf[kp.PF_MAXCOST] = o.analytic_expansion_max_cost
        self._pf[kp.PF_TOL] = o.tolerance / res
        self._pf[kp.PF_OFF] = fp.center_offset_m / res
        self._pf[kp.PF_RAD] = math.hypot(hl + m, hw + m) + 1.0
        self._pf[kp.PF_HL], self._pf[kp.PF_HW] = hl + m, hw + m
        self._pf[kp.PF_CUSP] = o.cusp_penalty / res
        # tables' margins are dropped (exact cell-by-cell checks) within one circumscribed
        # radius of either end, where tight requests are tight
        self._pf[kp.PF_NEAR2] = (fp.circumscribed_radius_base_m / res) ** 2
        self._pi[kp.PI_BINS] = bins
        self._pi[kp.PI_SUB] = _SUB
        self._pi[kp.PI_BSHIFT] = _BSHIFT
        self._pi[kp.PI_UNKNOWN] = int(o.allow_unknown)
        self._pi[kp.PI_RS] = int(self.reeds_shepp)
        self._pi[kp.PI_MAXIT] = o.max_iterations
        self._pi[kp.PI_OVERRIDE] = int(o.analytic_expansion_max_cost_override)
        self._pi[kp.PI_HALF] = (self._table.shape[1] - 1)
        self._pi[kp.PI_BINS_ANY] = bins * _ANY_FACTOR
        self._pi[kp.PI_CELL] = o.node_cell_factor
        self._pi[kp.PI_NSUB] = n_sub
        self._cache: _CostmapCache | None = None
        self._delta = 0.0
        self._gen = 0
        self._pool: dict[str, NDArray[Any]] = {}
        self._grid2: dict[str, NDArray[Any]] = {}

    @property
    def sweep_margin_m(self) -> float:
        """How much the search's footprint checks grow the footprint (m): a costmap's
        inflation must reach the circumscribed radius plus this for the centre-cost shortcut."""
        return self._margin_cells * self.options.costmap_resolution_m

    # ---- request checks ----------------------------------------------------------------
    def _as_pose(self, p: Pose2D | ArrayLike, what: str) -> NDArray[np.float64]:
        if isinstance(p, Pose2D):
            return p.as_array()
        try:
            a = np.asarray(p, dtype=float).reshape(3)
        except (TypeError, ValueError) as exc:
            raise InvalidPlannerRequest(f"{what} must be (x, y, yaw), got {p!r}") from exc
        if not np.isfinite(a).all():
            raise InvalidPlannerRequest(f"{what} must be finite, got {a.tolist()}")
        return a

    def _costmap_cache(self, costmap: Costmap2D) -> _CostmapCache:
        if self._cache is None or self._cache.costmap is not costmap:
            thresh = centre_cost_threshold(costmap, self.footprint, self.options.allow_unknown,
                                           self._margin_cells * costmap.geometry.resolution_m)
            self._cache = _CostmapCache(costmap, self.options.allow_unknown, thresh)
        return self._cache

    def footprint_free(self, costmap: Costmap2D, pose: ArrayLike) -> bool:
        """Exact check: no forbidden cell's square meets the footprint at ``pose``."""
        p = np.asarray(pose, dtype=float)
        g = costmap.geometry
        res = g.resolution_m
        off = self.footprint.center_offset_m
        cx = (p[0] + off * math.cos(p[2]) - g.origin_x_m) / res
        cy = (p[1] + off * math.sin(p[2]) - g.origin_y_m) / res
        cells = footprint_cells_at(self._hl, self._hw, cx, cy, float(p[2]))
        inside = (cells[:, 0] >= 0) & (cells[:, 0] < g.height) & (cells[:, 1] >= 0) & (
            cells[:, 1] < g.width)
        if not inside.all():
            return False
        c = costmap.data[cells[:, 0], cells[:, 1]]
        bad = (c == 254) | ((c == 255) & (not self.options.allow_unknown))
        return not bool(bad.any())

    def search_free(self, costmap: Costmap2D, poses: ArrayLike) -> NDArray[np.bool_]:
        """Per base_link pose ``(N, 3)``: free by the search's own check (with its shortcuts)."""
        p = np.asarray(poses, dtype=float).reshape(-1, 3)
        cache = self._costmap_cache(costmap)
        g = costmap.geometry
        pi = self._pi.copy()
        pi[kp.PI_THRESH] = cache.thresh
        nb = int(pi[kp.PI_BINS_ANY])
        out = np.empty(len(p), np.bool_)
        for i, (x, y, th) in enumerate(p):
            kb = round(th * nb / (2.0 * math.pi)) % nb
            hit, _ = sk.pose_collides(cache.cost, cache.blocks, self._offs_any, self._counts_any,
                                      pi, self._pf, (x - g.origin_x_m) / g.resolution_m,
                                      (y - g.origin_y_m) / g.resolution_m, th, kb)
            out[i] = not hit
        return out

    def _check(self, costmap: Costmap2D, start: NDArray[np.float64], goal: NDArray[np.float64]
               ) -> None:
        g = costmap.geometry
        if g.frame_id != self.options.global_frame:
            raise InvalidPlannerRequest(
                f"costmap frame '{g.frame_id}' is not the planner's global_frame "
                f"'{self.options.global_frame}'")
        if abs(g.resolution_m - self.options.costmap_resolution_m) > 1e-9:
            raise InvalidPlannerRequest(
                f"costmap resolution {g.resolution_m} m differs from the planner's "
                f"costmap_resolution_m {self.options.costmap_resolution_m} m (its tables are "
                "built for that resolution)")
        for pose, err, what in ((start, StartOutsideMap, "start"), (goal, GoalOutsideMap, "goal")):
            rc = g.world_to_cell(pose[:2])
            if not bool(g.contains(rc)):
                raise err(f"{what} ({pose[0]:.3f}, {pose[1]:.3f}) lies outside the costmap "
                          f"(x {g.extent[0]:.2f}..{g.extent[1]:.2f}, "
                          f"y {g.extent[2]:.2f}..{g.extent[3]:.2f})")
        if not self.footprint_free(costmap, start):
            raise StartOccupied(f"the footprint at start {start.round(3).tolist()} touches a "
                                "lethal or forbidden unknown cell")
        if not self.footprint_free(costmap, goal):
            raise GoalOccupied(f"the footprint at goal {goal.round(3).tolist()} touches a "
                               "lethal or forbidden unknown cell")

    # ---- state arrays ---------------------------------------------------------------------
    def _ensure_pool(self, need_nodes: int) -> None:
        p = self._pool
        cap = p["nf"].shape[0] if p else 0
        if cap >= need_nodes:
            return
        new_cap = max(1 << 16, 1 << math.ceil(math.log2(need_nodes)))
        nf = np.zeros((new_cap, 4))
        ni = np.zeros((new_cap, 4), np.int64)
        npos = np.full(new_cap, -1, np.int32)
        heap = np.zeros(new_cap, np.int32)
        hk = np.zeros(new_cap)
        hcap = 2 * new_cap
        hkeys = np.zeros(hcap, np.int64)
        hvals = np.zeros(hcap, np.int32)
        hgen = np.zeros(hcap, np.int32)
        if p:
            nf[:cap] = p["nf"]
            ni[:cap] = p["ni"]
            npos[:cap] = p["npos"]
            heap[:cap] = p["heap"]
            hk[:cap] = p["hk"]
            sk.hash_rehash(p["hkeys"], p["hvals"], p["hgen"], self._gen, hkeys, hvals, hgen)
        self._pool = {"nf": nf, "ni": ni, "npos": npos, "heap": heap, "hk": hk,
                      "hkeys": hkeys, "hvals": hvals, "hgen": hgen}

    def _ensure_grid2(self, shape: tuple[int, int]) -> None:
        n2 = shape[0] * shape[1]
        if self._grid2 and self._grid2["g2"].shape[0] == n2:
            return
        self._grid2 = {"g2": np.zeros(n2, np.float32), "gen2": np.zeros(n2, np.int32),
                       "closed2": np.zeros(n2, np.int32), "pos2": np.zeros(n2, np.int32),
                       "heap2": np.zeros(n2, np.int32), "keys2": np.zeros(n2, np.float32)}

    # ---- planning -------------------------------------------------------------------------
    def plan(self, costmap: Costmap2D, start: Pose2D | ArrayLike, goal: Pose2D | ArrayLike
             ) -> Path:
        """A path of base_link poses from ``start`` to ``goal`` in the costmap's frame."""
        t0 = time.perf_counter()
        o = self.options
        s = self._as_pose(start, "start")
        gpose = self._as_pose(goal, "goal")
        self._check(costmap, s, gpose)
        if o.reverse_search:
            path = _reversed(self._search(costmap, gpose, s, t0, True))
        else:
            path = self._search(costmap, s, gpose, t0, False)
        if o.smooth_path and len(path) > 2:
            from ackernav.planning.smoother import smooth

            path = smooth(path, costmap, self.footprint, min_radius_m=self.radius_m,
                          allow_unknown=o.allow_unknown)
        end = path.poses[-1]
        self.stats.goal_error_m = float(math.hypot(end[0] - gpose[0], end[1] - gpose[1]))
        self.stats.goal_yaw_error_rad = abs(math.remainder(float(end[2] - gpose[2]),
                                                           2.0 * math.pi))
        self.stats.planning_ms = (time.perf_counter() - t0) * 1e3
        if len(path) > 1:
            # The first pose has no arriving motion; give it the curvature the path leaves
            # with, so a controller starting on it steers right away.
            path.curvature[0] = path.curvature[1]
        return path

    def _search(self, costmap: Costmap2D, s: NDArray[np.float64], gpose: NDArray[np.float64],
                t0: float, flip: bool) -> Path:
        """The search from ``s`` to ``gpose`` (``flip``: costs as if the path were driven
        backwards, the search running from the goal to the start)."""
        o = self.options
        cache = self._costmap_cache(costmap)
        g = costmap.geometry
        res = g.resolution_m
        bins = o.angle_quantization_bins
        sx, sy = (s[0] - g.origin_x_m) / res, (s[1] - g.origin_y_m) / res
        gx, gy = (gpose[0] - g.origin_x_m) / res, (gpose[1] - g.origin_y_m) / res
        k0 = round(s[2] / self._bin) % bins
        delta = s[2] - round(s[2] / self._bin) * self._bin
        gk = round((gpose[2] - delta) / self._bin) % bins
        pf, pi = self._pf.copy(), self._pi.copy()
        pi[kp.PI_FLIP] = int(flip)
        pf[kp.PF_DELTA] = delta
        self._delta = delta
        pf[kp.PF_GX], pf[kp.PF_GY], pf[kp.PF_GT] = gx, gy, gpose[2]
        pf[kp.PF_SX], pf[kp.PF_SY] = sx, sy
        pi[kp.PI_GOALKEY] = sk.node_key(gx, gy, gk, g.width, bins, o.node_cell_factor)
        pi[kp.PI_THRESH] = cache.thresh
        self._gen += 1
        gen = self._gen
        self._ensure_pool(1 << 16)
        self._ensure_grid2(cache.down.shape)
        p, q = self._pool, self._grid2
        w2 = cache.down.shape[1]
        meta = np.zeros(9, np.int64)
        meta[kp.M_GEN] = gen
        meta[kp.M_COUNTDOWN] = 1 << 30
        meta[kp.M_RESULT] = -1
        meta[kp.M_TOLNODE] = -1
        fmeta = np.zeros(7)
        fmeta[kp.F_CLOSEST] = np.inf
        fmeta[kp.F_TOLDIST] = np.inf
        # 2D search starts at the goal, aims at the start
        off = self._pf[kp.PF_OFF]
        gcx, gcy = gx + off * math.cos(gpose[2]), gy + off * math.sin(gpose[2])
        scx, scy = sx + off * math.cos(s[2]), sy + off * math.sin(s[2])
        goal2 = (int(gcy) >> 1) * w2 + (int(gcx) >> 1)
        target2 = np.array([int(scy) >> 1, int(scx) >> 1], np.int64)
        q["g2"][goal2] = 0.0
        q["gen2"][goal2] = gen
        q["heap2"][0] = goal2
        q["keys2"][0] = 0.0
        q["pos2"][goal2] = 0
        meta[kp.M_HEAP2] = 1
        hs = sk.heuristic(sx, sy, k0, cache.down, q["g2"], q["gen2"], q["closed2"], q["pos2"],
                          q["heap2"], q["keys2"], meta, self._table, pi, pf,
                          int(target2[0]), int(target2[1]), np.empty(9))
        self.stats = PlanStats()
        if not hs < np.inf:
            raise NoValidPathCouldBeFound(
                "the goal cannot be reached even by a point robot on the downsampled costmap")
        key0 = sk.node_key(sx, sy, k0, g.width, bins, o.node_cell_factor)
        p["nf"][0] = (sx, sy, 0.0, hs)
        p["ni"][0] = (k0, -1, -1, key0)
        p["npos"][0] = 0
        p["heap"][0] = 0
        p["hk"][0] = hs
        sk._hash_put(p["hkeys"], p["hvals"], p["hgen"], gen, key0, 0)
        meta[kp.M_NODES] = 1
        meta[kp.M_HEAP] = 1
        status = sk.RUNNING
        n_prims = self._prims.shape[0]
        while status == sk.RUNNING:
            self._ensure_pool(int(meta[kp.M_NODES]) + n_prims * _CHUNK + 1)
            p = self._pool
            status = sk.search_chunk(
                cache.cost, cache.blocks, self._offs_any,
                self._counts_any, self._prims, self._table, pi, pf, p["nf"], p["ni"],
                p["npos"], p["heap"], p["hk"], p["hkeys"], p["hvals"], p["hgen"], cache.down,
                q["g2"], q["gen2"], q["closed2"], q["pos2"], q["heap2"], q["keys2"], target2,
                meta, fmeta, _CHUNK)
            if status == sk.RUNNING and time.perf_counter() - t0 > o.max_planning_time:
                status = -1
        self.stats.expansions = int(meta[kp.M_ITER])
        self.stats.nodes = int(meta[kp.M_NODES])
        names = {sk.FOUND_GOAL: "goal", sk.FOUND_ANALYTIC: "analytic", sk.EXHAUSTED: "exhausted",
                 sk.MAX_ITERATIONS: "max_iterations", -1: "timed_out"}
        self.stats.status = names[status]
        if status in (sk.FOUND_GOAL, sk.FOUND_ANALYTIC):
            path = self._reconstruct(int(meta[kp.M_RESULT]), costmap, s, gpose, status, meta,
                                     fmeta)
        elif o.tolerance > 0.0 and meta[kp.M_TOLNODE] >= 0:
            self.stats.status += "+tolerance"
            path = self._reconstruct(int(meta[kp.M_TOLNODE]), costmap, s, gpose, -1, meta, fmeta)
        elif status == -1:
            raise PlannerTimedOut(
                f"no path within max_planning_time {o.max_planning_time} s "
                f"({self.stats.expansions} expansions); raise it or simplify the request")
        else:
            raise NoValidPathCouldBeFound(
                f"search {self.stats.status} after {self.stats.expansions} expansions "
                f"(max_iterations {o.max_iterations})")
        self.stats.analytic = status in (sk.FOUND_GOAL, sk.FOUND_ANALYTIC)
        self.stats.reached_goal = self.stats.analytic
        return path

    def _reconstruct(self, node: int, costmap: Costmap2D, start: NDArray[np.float64],
                     goal: NDArray[np.float64], status: int, meta: NDArray[np.int64],
                     fmeta: NDArray[np.float64]) -> Path:
        p = self._pool
        g = costmap.geometry
        res = g.resolution_m
        chain = []
        while node >= 0:
            chain.append(node)
            node = int(p["ni"][node, 1])
        idx = np.array(chain[::-1], np.int64)
        nf, ni = p["nf"][idx], p["ni"][idx]
        poses = np.empty((len(idx), 3))
        poses[:, 0] = g.origin_x_m + nf[:, 0] * res
        poses[:, 1] = g.origin_y_m + nf[:, 1] * res
        poses[:, 2] = ni[:, 0] * self._bin + float(self._delta)
        poses[0] = start
        prim = ni[:, 2]
        direction = np.where(prim >= 0, np.where(self._prims[np.maximum(prim, 0), 3] > 0, -1, 1),
                             1).astype(np.int8)
        curv = np.where(prim >= 0, self._prims[np.maximum(prim, 0), 4], 0.0) / self.radius_m
        if len(idx) > 1:
            direction[0] = direction[1]
        parts_p, parts_d, parts_k = [poses], [direction], [curv]
        if status in (sk.FOUND_GOAL, sk.FOUND_ANALYTIC):
            word = int(meta[kp.M_WORD])
            if self.reeds_shepp:
                letters = RS_WORDS[word]
            else:
                letters = np.full(5, 9, np.int8)
                letters[:3] = DUBINS_WORDS[word]
            r = self.radius_m
            rel, dirs, lets = integrate_word(letters, fmeta[kp.F_LEN:kp.F_LEN + 5].copy(),
                                             res / r)
            x0, y0, t0 = poses[-1]
            c, s = math.cos(t0), math.sin(t0)
            ap = np.empty((len(rel) - 1, 3))
            ap[:, 0] = x0 + r * (c * rel[1:, 0] - s * rel[1:, 1])
            ap[:, 1] = y0 + r * (s * rel[1:, 0] + c * rel[1:, 1])
            ap[:, 2] = t0 + rel[1:, 2]
            if len(ap):
                ap[-1] = goal
            if len(idx) == 1:
                parts_d[0][0] = dirs[0]
            parts_p.append(ap)
            parts_d.append(dirs[1:].astype(np.int8))
            parts_k.append(lets[1:].astype(np.float64) / r)
        out = np.concatenate(parts_p)
        out[:, 2] = (out[:, 2] + math.pi) % (2 * math.pi) - math.pi
        return Path(out, np.concatenate(parts_d), np.concatenate(parts_k), g.frame_id)
