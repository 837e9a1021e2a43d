"""Plan among obstacle polygons in one call: the grid, the costmap and the planner built
consistently from the robot profile, far-from-origin coordinates shifted, the result checked
on the exact polygons with the true footprint.

Example::

    res = plan_in_polygons(load_profile("tpcap_car"), polygons, start, goal)
    res.path.poses[-1], res.min_clearance_m, res.goal_error_m
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray
from shapely.geometry import Polygon

from ackernav.geometry.footprint import Footprint
from ackernav.maps.grid import Costmap2D, GridGeometry
from ackernav.maps.inflation import inflate
from ackernav.maps.raster import rasterize_geometry
from ackernav.planning.errors import (
    GoalOccupied,
    GoalOutsideMap,
    InvalidPlannerRequest,
    NoValidPathCouldBeFound,
    PlannerError,
    PlannerTimedOut,
    StartOccupied,
    StartOutsideMap,
)
from ackernav.planning.hybrid_astar import HybridAStar, HybridAStarOptions, PlanStats
from ackernav.planning.path import Path
from ackernav.robot.profile import RobotProfile

__all__ = ["PolygonPlan", "attempt_resolutions_m", "default_resolution_m", "plan_in_polygons",
           "polygon_costmap", "swept_clearance_m"]

#: Default cell size: this fraction of the robot's width (rounded to 5 mm).
_CELLS_PER_WIDTH = 40.0
_ROUND_M = 0.005
#: Default region: the start/goal box grown by this many turning radii.
_REGION_RADII = 3.0
#: Body points move at most this far between two poses of the exact clearance check (m).
_CHECK_STEP_M = 0.005
#: The heuristic's table spans this many turning radii (at most Nav2's 20 m).
_TABLE_RADII = 6.0
_TABLE_MAX_M = 20.0


@dataclass(frozen=True)
class PolygonPlan:
    """A plan among polygons: the path (in the caller's frame), the planner's figures, the
    exact swept clearance (m; a lower bound, <= 0 means contact) and the end pose's error."""

    path: Path
    stats: PlanStats
    min_clearance_m: float
    goal_error_m: float
    goal_yaw_error_rad: float
    resolution_m: float
    smoothed: bool


def default_resolution_m(profile: RobotProfile) -> float:
    """The default cell size for ``profile``: its width / 40, to 5 mm."""
    w = profile.width_m / _CELLS_PER_WIDTH
    return max(_ROUND_M, round(w / _ROUND_M) * _ROUND_M)


def _shapes(polygons: Sequence[ArrayLike]) -> list[Polygon]:
    out = []
    for i, p in enumerate(polygons):
        a = np.asarray(p, dtype=float)
        if a.ndim != 2 or a.shape[1] != 2 or a.shape[0] < 3:
            raise InvalidPlannerRequest(f"polygons[{i}]: must be (K >= 3, 2) vertices, got "
                                        f"shape {a.shape}")
        if not np.isfinite(a).all():
            raise InvalidPlannerRequest(f"polygons[{i}]: vertices must be finite")
        shape = Polygon(a)
        out.append(shape if shape.is_valid else shape.buffer(0))
    return out


def polygon_costmap(profile: RobotProfile, shapes: Sequence[Polygon],
                    region: tuple[float, float, float, float], resolution_m: float,
                    margin_m: float = 0.0) -> Costmap2D:
    """Costmap over ``region`` (xmin, ymin, xmax, ymax): every cell a polygon meets is lethal;
    inflated out to the footprint's circumscribed radius + ``margin_m`` + two cells, so the
    planner's centre-cost shortcut holds, with a decay scaled to the footprint."""
    x0, y0, x1, y1 = region
    w = max(1, math.ceil((x1 - x0) / resolution_m - 1e-9))
    h = max(1, math.ceil((y1 - y0) / resolution_m - 1e-9))
    geom = GridGeometry(w, h, resolution_m, x0, y0, "map")
    occ = np.zeros((h, w), np.bool_)
    for s in shapes:
        rasterize_geometry(occ, geom, s)
    fp = profile.footprint
    r_in = fp.inscribed_radius_center_m
    r_inf = fp.circumscribed_radius_center_m + margin_m + 2.0 * math.sqrt(2.0) * resolution_m
    k = 3.0 / r_in  # costs fall to 5 % one inscribed radius out
    return Costmap2D(geom, inflate(occ, resolution_m, r_inf, k, r_in), r_inf, k, r_in)


def _dense(poses: NDArray[np.float64], reach_m: float) -> NDArray[np.float64]:
    """Poses interpolated so no body point (within ``reach_m`` of base_link) moves more
    than the check step between two of them."""
    out = [poses[:1]]
    for a, b in itertools.pairwise(poses):
        dyaw = math.remainder(float(b[2] - a[2]), 2.0 * math.pi)
        move = math.hypot(b[0] - a[0], b[1] - a[1]) + reach_m * abs(dyaw)
        n = max(1, math.ceil(move / _CHECK_STEP_M))
        f = np.arange(1, n + 1)[:, None] / n
        seg = a + f * np.array([b[0] - a[0], b[1] - a[1], dyaw])
        out.append(seg)
    return np.concatenate(out)


def swept_clearance_m(footprint: Footprint, shapes: Sequence[Polygon],
                      poses: ArrayLike) -> float:
    """Exact distance between the footprint swept along ``poses`` (interpolated linearly in
    x, y and yaw) and the polygons: a lower bound (the distance at poses every 5 mm of body
    motion, less half that step); inf without polygons."""
    p = np.asarray(poses, dtype=float).reshape(-1, 3)
    if not shapes:
        return math.inf
    dense = _dense(p, footprint.circumscribed_radius_base_m)
    corners = footprint.corners_at(dense)
    bodies = shapely.polygons(corners)
    union = shapely.union_all(list(shapes))
    shapely.prepare(union)
    d = shapely.distance(bodies, union)
    inside = shapely.intersects(bodies, union)
    d = np.where(inside, 0.0, d)
    return float(d.min()) - _CHECK_STEP_M / 2.0


def attempt_resolutions_m(profile: RobotProfile) -> tuple[float, float]:
    """The cell sizes :func:`plan_in_polygons` tries by default: width / 20, then / 40."""
    fine = default_resolution_m(profile)
    return max(fine, round(2.0 * fine / _ROUND_M) * _ROUND_M), fine


def _attempts(profile: RobotProfile, resolution_m: float | None, reverse: bool | None
              ) -> list[tuple[float, bool, float]]:
    """(cell size, search from the goal, share of the time budget) in the order tried."""
    dirs = (True, False) if reverse is None else (reverse,)
    if resolution_m is not None:
        return [(resolution_m, d, 1.0 if d == dirs[-1] else 0.5) for d in dirs]
    coarse, fine = attempt_resolutions_m(profile)
    out = [(coarse, d, 0.15) for d in dirs]
    out += [(fine, d, 1.0 if d == dirs[-1] else 0.5) for d in dirs]
    return out


def _plan_once(profile: RobotProfile, shapes: Sequence[Polygon],
               box: tuple[float, float, float, float], start: NDArray[np.float64],
               goal: NDArray[np.float64], res: float, options: HybridAStarOptions
               ) -> tuple[Path, PlanStats, float, bool]:
    """One plan at one resolution; the path checked on the exact polygons (the search's
    unsmoothed path when the smoothed one would touch)."""
    planner = HybridAStar(options, profile)
    costmap = polygon_costmap(profile, shapes, box, res, planner.sweep_margin_m)
    path = planner.plan(costmap, start, goal)
    clear = swept_clearance_m(profile.footprint, shapes, path.poses)
    if clear > 0.0 or not options.smooth_path:
        return path, planner.stats, clear, options.smooth_path
    raw = HybridAStar(replace(options, smooth_path=False), profile)
    path = raw.plan(costmap, start, goal)
    return path, raw.stats, swept_clearance_m(profile.footprint, shapes, path.poses), False


def plan_in_polygons(profile: RobotProfile, polygons: Sequence[ArrayLike], start: ArrayLike,
                     goal: ArrayLike, *, region: tuple[float, float, float, float] | None = None,
                     resolution_m: float | None = None,
                     overrides: Mapping[str, Any] | None = None) -> PolygonPlan:
    """Plan from ``start`` to ``goal`` (rear-axle poses) among ``polygons`` ((K, 2) vertex
    arrays, any orientation, convex or not) inside ``region`` (default: the start/goal box
    grown by three turning radii). The grid is shifted next to the origin internally; the
    path comes back in the caller's frame, checked on the exact polygons (the smoothed path
    if it stays clear, else the search's own). Without ``resolution_m`` it tries cells of
    the robot's width / 20, then / 40, each searching from the goal first and then from the
    start, within ``max_planning_time`` in all. ``overrides`` are HybridAStarOptions."""
    s = np.asarray(start, dtype=float).reshape(3)
    g = np.asarray(goal, dtype=float).reshape(3)
    if not (np.isfinite(s).all() and np.isfinite(g).all()):
        raise InvalidPlannerRequest("start and goal must be finite (x, y, yaw)")
    if resolution_m is not None and not resolution_m > 0.0:
        raise InvalidPlannerRequest(f"resolution_m: must be > 0, got {resolution_m}")
    if region is None:
        m = _REGION_RADII * profile.min_turning_radius_m
        region = (min(s[0], g[0]) - m, min(s[1], g[1]) - m, max(s[0], g[0]) + m,
                  max(s[1], g[1]) + m)
    ref = np.array([math.floor(region[0]), math.floor(region[1])])
    shapes = _shapes(polygons)
    local = [shapely.transform(sh, lambda xy: xy - ref) for sh in shapes]
    box = (region[0] - ref[0], region[1] - ref[1], region[2] - ref[0], region[3] - ref[1])
    r = profile.min_turning_radius_m
    opts: dict[str, Any] = {
        "lookup_table_size": min(_TABLE_MAX_M, _TABLE_RADII * r),
        "max_planning_time": 10.0,
        "cusp_penalty": r,  # a switch costs as much as one turning radius of travel
        "swept_check_step_cells": 1.0,  # the costmap is inflated to match: no shortcut lost
        **dict(overrides or {})}
    from ackernav.config import from_mapping

    base = from_mapping(HybridAStarOptions, {**opts, "costmap_resolution_m": 1.0},
                        source="plan_in_polygons overrides")
    shift = np.array([ref[0], ref[1], 0.0])
    ls, lg = s - shift, g - shift
    t0 = time.perf_counter()
    total = base.max_planning_time
    failure: PlannerError | None = None
    given = dict(overrides or {}).get("reverse_search")
    for res, from_goal, share in _attempts(profile, resolution_m,
                                           None if given is None else bool(given)):
        left = total - (time.perf_counter() - t0)
        if left <= 0.0:
            break
        options = replace(base, costmap_resolution_m=res, reverse_search=from_goal,
                          max_planning_time=max(1e-3, min(left, share * total)))
        try:
            path, stats, clear, smoothed = _plan_once(profile, local, box, ls, lg, res, options)
        except (StartOccupied, GoalOccupied, StartOutsideMap, GoalOutsideMap):
            raise
        except PlannerError as exc:
            failure = exc
            continue
        if clear <= 0.0:
            failure = NoValidPathCouldBeFound(
                f"the planned path touches an obstacle polygon (clearance {clear:.4f} m)")
            continue
        stats.extra.update(resolution_m=res, reverse_search=from_goal,
                           total_ms=(time.perf_counter() - t0) * 1e3)
        poses = path.poses + shift
        out = Path(poses, path.direction, path.curvature, path.frame_id)
        end = poses[-1]
        err = float(math.hypot(end[0] - g[0], end[1] - g[1]))
        yaw_err = abs(math.remainder(float(end[2] - g[2]), 2.0 * math.pi))
        return PolygonPlan(out, stats, clear, err, yaw_err, res, smoothed)
    if failure is None:
        raise PlannerTimedOut(f"no path within max_planning_time {total} s")
    raise failure
