"""``ackernav bench planner``: Hybrid-A* on Nav2's planner-benchmark protocol (100 m x 100 m,
5 cm, 10/15/20 % random square blocks 3.5-6 m, random start/goal pairs > 3 m apart), the
thesis routes 1-4, aisle-to-slot plans in ``public_parking``, and Reeds-Shepp vs rsplan.

Two planner configurations run on every map and pair: ``navigator``, the headline, is the
planner the navigation stack builds (read from ``missions.stack.build_navigation``, so it
follows the stack), and ``planner_defaults`` is ``HybridAStarOptions()`` (the faster search
tuned for this protocol). A protocol pair that neither solves and an independent, greedier
search with a long budget cannot solve either is excluded from the success rates, and
reported with the checker's reason.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import statistics
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["CONFIGS", "HEADLINE", "HELP", "NAME", "add_arguments", "planner_configs",
           "protocol_pair", "run"]

NAME = "planner"
HELP = ("Hybrid-A* planning times and success (the navigator's configuration and the planner's "
        "defaults) on Nav2's benchmark protocol, routes, parking")

#: The configurations measured, headline first.
HEADLINE = "navigator"
CONFIGS = (HEADLINE, "planner_defaults")

_INFLATION_M = 0.7      # reaches the footprint's circumscribed radius (0.6155 m)
_SCALING = 10.0
_RESOLUTION_M = 0.05
_DENSITIES = (0.10, 0.15, 0.20)
_BLOCK_SIDE_M = (3.5, 6.0)
_MIN_PAIR_DISTANCE_M = 3.0
_MAP_M, _QUICK_MAP_M, _QUICK_PAIRS, _QUICK_RS_PAIRS, _RS_PAIRS = 100.0, 40.0, 5, 200, 2000
_BORDER_M = 1.0         # random poses keep this far from the map's edge
_INSCRIBED_COST = 253   # Nav2: the footprint centre here means a certain collision
_LETHAL_COST = 254
#: The solvability checker: a greedier search on single cells with a long budget.
_CHECKER = {"max_iterations": 1_000_000_000, "heuristic_weight": 2.0, "node_cell_factor": 1,
            "smooth_path": False}
_ROUTES = (("campus_buildings", "route1"), ("campus_buildings", "route2"),
           ("tourism_car_park", "route3"), ("justice_park", "route4"))
_SLOT_APPROACH_M = (2.5, 1.5)  # parking start: ahead along the row, beyond the slot's mouth
_PERCENTILE = 95


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of the benchmark."""
    parser.add_argument("--pairs", type=int, default=100, help="start/goal pairs per map")
    parser.add_argument("--quick", action="store_true",
                        help=f"short run: {_QUICK_MAP_M:g} m maps, at most {_QUICK_PAIRS} "
                             f"pairs, {_QUICK_RS_PAIRS} Reeds-Shepp pairs")
    parser.add_argument("--map-m", type=float, default=None,
                        help=f"protocol map side in metres (default {_MAP_M:g}, "
                             f"{_QUICK_MAP_M:g} with --quick)")
    parser.add_argument("--seed", type=int, default=0, help="seed of maps and pairs")
    parser.add_argument("--solvable-budget-s", type=float, default=60.0,
                        help="time budget of the independent solvability search")
    parser.add_argument("--skip", default="", help="comma list of parts to skip: "
                        "nav2_protocol,routes,parking,reeds_shepp")
    parser.add_argument("--out", default="runs/bench_planner",
                        help="run folder: results.jsonl (one record per plan, written as it "
                        "finishes) and summary.json")


def _pct(values: list[float], q: float) -> float | None:
    return float(np.percentile(values, q)) if values else None


def _random_blocks(rng: np.random.Generator, size_cells: int, res: float, density: float
                   ) -> NDArray[np.bool_]:
    occ = np.zeros((size_cells, size_cells), np.bool_)
    target = density * occ.size
    count = 0
    while count < target:
        side = int(round(rng.uniform(*_BLOCK_SIDE_M) / res))
        r, c = rng.integers(0, size_cells - side, size=2)
        block = occ[r:r + side, c:c + side]
        count += int(side * side - block.sum())
        block[:] = True
    return occ


def _costmap(lethal: NDArray[np.bool_], res: float, footprint: Any, frame: str = "map"
             ) -> Any:
    from ackernav.maps.grid import Costmap2D, GridGeometry
    from ackernav.maps.inflation import inflate

    r_in = footprint.inscribed_radius_center_m
    data = inflate(lethal, res, _INFLATION_M, _SCALING, r_in)
    geom = GridGeometry(lethal.shape[1], lethal.shape[0], res, 0.0, 0.0, frame)
    return Costmap2D(geom, data, _INFLATION_M, _SCALING, r_in)


def _free_pose(rng: np.random.Generator, costmap: Any, planner: Any, extent_m: float
               ) -> NDArray[np.float64]:
    lo, hi = _BORDER_M, extent_m - _BORDER_M
    while True:
        p = np.array([rng.uniform(lo, hi), rng.uniform(lo, hi), rng.uniform(-math.pi, math.pi)])
        off = planner.footprint.center_offset_m
        centre = p[:2] + off * np.array([math.cos(p[2]), math.sin(p[2])])
        if int(costmap.cost_at(centre)) < _INSCRIBED_COST and planner.footprint_free(costmap, p):
            return p


def _path_ok(costmap: Any, footprint: Any, path: Any) -> bool:
    from ackernav.maps.footprint_cost import footprint_cost

    return bool((footprint_cost(costmap, footprint, path.poses, full=True)
                 < _LETHAL_COST).all())


def _plan(planner: Any, costmap: Any, s: Any, g: Any) -> dict[str, Any]:
    from ackernav.planning.errors import PlannerError

    t0 = time.perf_counter()
    try:
        path = planner.plan(costmap, s, g)
    except PlannerError as exc:
        return {"ok": False, "ms": (time.perf_counter() - t0) * 1e3,
                "error": type(exc).__name__, "message": str(exc),
                "expansions": planner.stats.expansions}
    return {"ok": True, "ms": (time.perf_counter() - t0) * 1e3, "path": path,
            "length_m": path.length_m, "cusps": path.cusps,
            "expansions": planner.stats.expansions}


def _plain(r: dict[str, Any]) -> dict[str, Any]:
    """A plan result without its path, ``ms`` named ``planning_ms``."""
    out = {k: v for k, v in r.items() if k not in ("path", "ms")}
    out["planning_ms"] = r["ms"]
    return out


def _record(args: argparse.Namespace, rec: dict[str, Any]) -> None:
    from ackernav.io import append_jsonl

    append_jsonl(Path(args.out) / "results.jsonl", rec)


def _pose(p: Any) -> list[float]:
    a = p.as_array() if hasattr(p, "as_array") else np.asarray(p, dtype=float)
    return [round(float(v), 4) for v in a.reshape(3)]


def _navigator(grid: Any, profile: Any, pose: Any) -> Any:
    """The navigator the navigation stack builds on ``grid`` (default StackOptions)."""
    from ackernav.missions.stack import StackOptions, build_navigation

    return build_navigation(grid, profile, StackOptions(), 0, pose).navigator


def planner_configs(profile: Any) -> dict[str, Any]:
    """``HybridAStarOptions`` per configuration: ``navigator`` as the stack builds it (read
    from a navigator on a small empty map), ``planner_defaults`` the record's defaults."""
    from ackernav.geometry.se2 import Pose2D
    from ackernav.maps.grid import GridGeometry, OccupancyGrid
    from ackernav.planning.hybrid_astar import HybridAStar, HybridAStarOptions

    side = int(round(2.0 * _MIN_PAIR_DISTANCE_M / _RESOLUTION_M))
    grid = OccupancyGrid(GridGeometry(side, side, _RESOLUTION_M, 0.0, 0.0, "map"),
                         np.zeros((side, side), np.int8))
    half = side * _RESOLUTION_M / 2.0
    planner = _navigator(grid, profile, Pose2D(half, half, 0.0)).planner
    if not isinstance(planner, HybridAStar):  # pragma: no cover - the stack plans with it
        raise TypeError(f"the navigator plans with {type(planner).__name__}, not HybridAStar")
    return {HEADLINE: planner.options, "planner_defaults": HybridAStarOptions()}


def _planners(profile: Any, configs: dict[str, Any]) -> dict[str, Any]:
    from ackernav.planning.hybrid_astar import HybridAStar

    return {name: HybridAStar(o, profile) for name, o in configs.items()}


def protocol_pair(planners: dict[str, Any], checker: Any, cm: Any, s: Any, g: Any
                  ) -> dict[str, Any]:
    """Plan one pair with every configuration; if none solves it, ask ``checker``: a pair
    the checker cannot solve either is ``excluded``, its reason the checker's error."""
    rec: dict[str, Any] = {"excluded": False, "excluded_reason": None}
    results = {name: _plan(p, cm, s, g) for name, p in planners.items()}
    for name, r in results.items():
        rec[name] = _plain(r)
        if r["ok"]:
            rec[name]["collision_free"] = _path_ok(cm, planners[name].footprint, r["path"])
    if not any(r["ok"] for r in results.values()):
        chk = _plan(checker, cm, s, g)
        rec["checker"] = _plain(chk)
        if not chk["ok"]:
            rec["excluded"] = True
            rec["excluded_reason"] = chk["error"]
    return rec


def _warm_up(planners: dict[str, Any]) -> None:
    """One short plan per planner on an empty map, so no timed plan pays the kernels'
    just-in-time compilation (the first planner to run would pay it alone)."""
    side = int(round(4.0 * _MIN_PAIR_DISTANCE_M / _RESOLUTION_M))
    for p in planners.values():
        cm = _costmap(np.zeros((side, side), np.bool_), _RESOLUTION_M, p.footprint)
        mid = side * _RESOLUTION_M / 2.0
        _plan(p, cm, np.array([mid - _MIN_PAIR_DISTANCE_M / 2.0, mid, 0.0]),
              np.array([mid + _MIN_PAIR_DISTANCE_M / 2.0, mid, 0.0]))


def _config_block(recs: list[dict[str, Any]], name: str) -> dict[str, Any]:
    """Success rate over the pairs not excluded; times, lengths and cusps of the successes."""
    kept = [r for r in recs if not r["excluded"]]
    ok = [r[name] for r in kept if r[name]["ok"]]
    ms = [r["planning_ms"] for r in ok]
    return {"success_rate": len(ok) / len(kept) if kept else None,
            "median_ms": _pct(ms, 50), "p95_ms": _pct(ms, _PERCENTILE),
            "solved_pairs": len(ok), "counted_pairs": len(kept),
            "paths_in_collision": sum(1 for r in ok if not r.get("collision_free", True)),
            "median_length_m": _pct([r["length_m"] for r in ok], 50),
            "mean_cusps": float(np.mean([r["cusps"] for r in ok])) if ok else None,
            "failures": dict(Counter(str(r[name]["error"]) for r in kept
                                     if not r[name]["ok"]))}


def _density_key(density: float) -> str:
    return f"{round(density * 100)}%"


def _nav2_protocol(args: argparse.Namespace, profile: Any, configs: dict[str, Any]
                   ) -> dict[str, Any]:
    from ackernav.planning.hybrid_astar import HybridAStar
    from ackernav.progress import Progress

    res = _RESOLUTION_M
    extent = _map_m(args)
    n_pairs = _pairs(args)
    planners = _planners(profile, configs)
    first = planners[HEADLINE]
    checker = HybridAStar(dataclasses.replace(configs[HEADLINE],
                                              max_planning_time=args.solvable_budget_s,
                                              **_CHECKER), profile)
    _warm_up({**planners, "checker": checker})
    recs: list[dict[str, Any]] = []
    maps: dict[str, Any] = {}
    with Progress(len(_DENSITIES) * n_pairs, "nav2 protocol") as bar:
        for i, density in enumerate(_DENSITIES):
            rng = np.random.default_rng([args.seed, i])
            occ = _random_blocks(rng, int(round(extent / res)), res, density)
            cm = _costmap(occ, res, first.footprint)
            maps[_density_key(density)] = {"occupied_fraction": float(occ.mean()),
                                           "pairs": n_pairs}
            for j in range(n_pairs):
                while True:
                    s = _free_pose(rng, cm, first, extent)
                    g = _free_pose(rng, cm, first, extent)
                    if math.hypot(*(g[:2] - s[:2])) > _MIN_PAIR_DISTANCE_M:
                        break
                rec = {"part": "nav2_protocol", "density": density, "pair": j,
                       "start": _pose(s), "goal": _pose(g),
                       **protocol_pair(planners, checker, cm, s, g)}
                bar.update(1)
                _record(args, rec)
                recs.append(rec)
    excluded = [r for r in recs if r["excluded"]]
    for key, m in maps.items():
        mine = [r for r in recs if _density_key(r["density"]) == key]
        m["excluded_pairs"] = sum(1 for r in mine if r["excluded"])
        m.update({name: _config_block(mine, name) for name in planners})
    return {
        **{name: _config_block(recs, name) for name in planners},
        "pairs": len(recs), "excluded_pairs": len(excluded),
        "excluded_reasons": dict(Counter(str(r["excluded_reason"]) for r in excluded)),
        "excluded": [{"density": r["density"], "pair": r["pair"], "start": r["start"],
                      "goal": r["goal"], "reason": r["excluded_reason"],
                      "checker_ms": r["checker"]["planning_ms"],
                      "checker_expansions": r["checker"]["expansions"]} for r in excluded],
        "by_density": maps, "map_m": extent, "resolution_m": res,
        "inflation_radius_m": _INFLATION_M, "cost_scaling_factor": _SCALING,
    }


def _summary_of(per: dict[str, dict[str, Any]]) -> dict[str, Any]:
    ok = [r for r in per.values() if r["ok"]]
    ms = [r["planning_ms"] for r in ok]
    return {"success_rate": len(ok) / len(per) if per else None, "median_ms": _pct(ms, 50),
            "p95_ms": _pct(ms, _PERCENTILE), "solved": len(ok), "plans": len(per)}


def _warm(planner: Any, cm: Any, s: Any, g: Any) -> dict[str, Any]:
    """Plan twice, report the second (warm) call's time and the first call's apart."""
    r = _plan(planner, cm, s, g)
    r2 = _plan(planner, cm, s, g) if r["ok"] else r
    out = _plain(r)
    out["planning_ms"], out["first_call_ms"] = r2["ms"], r["ms"]
    if r["ok"]:
        out["collision_free"] = _path_ok(cm, planner.footprint, r["path"])
    return out


def _routes(args: argparse.Namespace, profile: Any, configs: dict[str, Any]) -> dict[str, Any]:
    from ackernav.maps.raster import rasterize_world
    from ackernav.missions.stack import StackOptions
    from ackernav.world import load_world

    stack = StackOptions()
    planners = _planners(profile, configs)
    _warm_up(planners)
    per: dict[str, dict[str, Any]] = {name: {} for name in planners}
    cache: dict[str, Any] = {}
    for scene, route in _ROUTES:
        world = load_world(scene)
        rt = world.route(route)
        if scene not in cache:  # the very costmap the navigator plans on
            grid = rasterize_world(world, stack.map_resolution_m)
            cache[scene] = _navigator(grid, profile, rt.start).global_costmap.costmap
        cm = cache[scene]
        for name, planner in planners.items():
            per[name][route] = {"scene": scene, "start": _pose(rt.start),
                                "goal": _pose(rt.goal), **_warm(planner, cm, rt.start, rt.goal)}
            _record(args, {"part": "routes", "config": name, "route": route,
                           **per[name][route]})
    return {**{name: {**_summary_of(p), "per_route": p} for name, p in per.items()},
            "costmap": "the navigator's global costmap (build_navigation, StackOptions "
                       "defaults)",
            "inflation_radius_m": stack.inflation_radius_m,
            "cost_scaling_factor": stack.cost_scaling_factor}


def _parking(args: argparse.Namespace, profile: Any, configs: dict[str, Any]) -> dict[str, Any]:
    from ackernav.maps.costmap import costmap_from_grid
    from ackernav.maps.raster import rasterize_world
    from ackernav.world import load_world

    planners = _planners(profile, configs)
    _warm_up(planners)
    fp = planners[HEADLINE].footprint
    world = load_world("public_parking")
    cm = costmap_from_grid(rasterize_world(world, _RESOLUTION_M), fp, _INFLATION_M, _SCALING)
    off = fp.center_offset_m
    per: dict[str, dict[str, Any]] = {name: {} for name in planners}
    along, beyond = _SLOT_APPROACH_M
    for slot in world.slots:
        if not slot.free:
            continue
        yaw = slot.pose.yaw
        c, s = math.cos(yaw), math.sin(yaw)
        goal = np.array([slot.pose.x - off * c, slot.pose.y - off * s, yaw])
        # in the aisle: ahead along the row, on the aisle's centre line
        lx, ly = along, slot.depth_m / 2.0 + beyond
        start = np.array([slot.pose.x + c * lx - s * ly, slot.pose.y + s * lx + c * ly, yaw])
        for name, planner in planners.items():
            per[name][slot.name] = _warm(planner, cm, start, goal)
            _record(args, {"part": "parking", "config": name, "slot": slot.name,
                           "start": _pose(start), "goal": _pose(goal), **per[name][slot.name]})
    return {**{name: {**_summary_of(p), "per_slot": p} for name, p in per.items()},
            "slots": len(per[HEADLINE]), "scene": "public_parking", "reverse": True,
            "inflation_radius_m": _INFLATION_M, "cost_scaling_factor": _SCALING,
            "note": "Hybrid-A* from the aisle into each free slot; the parking missions plan "
                    "their own manoeuvres (parking.planned), not with this planner"}


def _reeds_shepp(n: int, seed: int) -> dict[str, Any]:
    from ackernav.planning.reeds_shepp import shortest_path

    try:
        from rsplan import planner as rsplanner
    except ImportError:
        return {"speedup_vs_rsplan": None, "error": "rsplan not installed"}
    rng = np.random.default_rng(seed)
    pairs = [(tuple(rng.uniform([-10, -10, -math.pi], [10, 10, math.pi])),
              tuple(rng.uniform([-10, -10, -math.pi], [10, 10, math.pi]))) for _ in range(n)]
    radius = 1.3087
    shortest_path(pairs[0][0], pairs[0][1], radius)
    t_ref: list[float] = []
    t_me: list[float] = []
    worst = 0.0
    for s, g in pairs:
        t0 = time.perf_counter()
        ref = rsplanner.path(s, g, radius, 0.0, 1.0, length_tolerance=0.0)
        t1 = time.perf_counter()
        me = shortest_path(s, g, radius)
        t2 = time.perf_counter()
        t_ref.append(t1 - t0)
        t_me.append(t2 - t1)
        worst = max(worst, abs(ref.total_length - me.length_m))
    return {"speedup_vs_rsplan": statistics.median(t_ref) / statistics.median(t_me),
            "speedup_total_time": sum(t_ref) / sum(t_me),
            "rsplan_median_us": statistics.median(t_ref) * 1e6,
            "ackernav_median_us": statistics.median(t_me) * 1e6,
            "max_length_diff_m": worst, "pairs": n, "radius_m": radius,
            "rsplan_call": "path(start, goal, R, runway 0, step 1.0, length_tolerance=0.0)",
            "ackernav_call": "reeds_shepp.shortest_path(start, goal, R)"}


def _map_m(args: argparse.Namespace) -> float:
    if args.map_m is not None:
        return float(args.map_m)
    return _QUICK_MAP_M if args.quick else _MAP_M


def _pairs(args: argparse.Namespace) -> int:
    return min(args.pairs, _QUICK_PAIRS) if args.quick else int(args.pairs)


def _check(args: argparse.Namespace) -> set[str]:
    from ackernav.errors import ConfigError

    parts = ("nav2_protocol", "routes", "parking", "reeds_shepp")
    skip = {s.strip() for s in args.skip.split(",") if s.strip()}
    if skip - set(parts):
        raise ConfigError(f"--skip: unknown {', '.join(sorted(skip - set(parts)))}; a comma "
                          f"list of {', '.join(parts)}")
    if args.pairs < 1:
        raise ConfigError(f"--pairs: must be >= 1, got {args.pairs}")
    least = 2.0 * _BLOCK_SIDE_M[1]  # room for the largest block beside free space
    if args.map_m is not None and not args.map_m >= least:
        raise ConfigError(f"--map-m: must be >= {least:g} (twice the largest block), got "
                          f"{args.map_m}")
    if not args.solvable_budget_s > 0.0:
        raise ConfigError(f"--solvable-budget-s: must be > 0, got {args.solvable_budget_s}")
    return skip


def _headline(out: dict[str, Any]) -> dict[str, Any]:
    """The navigator's protocol figures, and the planner defaults' beside them."""
    p = out.get("nav2_protocol")
    if p is None:
        return {"config": HEADLINE, "part": None}
    nav, fast = p[HEADLINE], p["planner_defaults"]
    return {"config": HEADLINE, "part": "nav2_protocol", "success_rate": nav["success_rate"],
            "median_ms": nav["median_ms"], "p95_ms": nav["p95_ms"],
            "planner_defaults_success_rate": fast["success_rate"],
            "planner_defaults_median_ms": fast["median_ms"],
            "planner_defaults_p95_ms": fast["p95_ms"],
            "pairs": p["pairs"], "excluded_pairs": p["excluded_pairs"]}


def _inputs(args: argparse.Namespace, profile: Any, configs: dict[str, Any],
            out_dir: Path) -> dict[str, Any]:
    opts = {name: dataclasses.asdict(o) for name, o in configs.items()}
    nav, fast = opts[HEADLINE], opts["planner_defaults"]
    return {
        "profile": profile.name, "min_turning_radius_m": profile.min_turning_radius_m,
        "headline_config": HEADLINE,
        "configs": {
            HEADLINE: {"source": "missions.stack.build_navigation: the navigator's planner",
                       "heuristic_weight": nav["heuristic_weight"],
                       "node_cell_factor": nav["node_cell_factor"]},
            "planner_defaults": {"source": "HybridAStarOptions() defaults",
                                 "heuristic_weight": fast["heuristic_weight"],
                                 "node_cell_factor": fast["node_cell_factor"]}},
        "config_differences": {k: {HEADLINE: nav[k], "planner_defaults": fast[k]}
                               for k in nav if nav[k] != fast[k]},
        "planner_options": opts,
        "solvability_checker": {**_CHECKER, "max_planning_time": args.solvable_budget_s,
                                "base": HEADLINE, "runs": "only on pairs no configuration "
                                "solves; a pair it cannot solve is excluded"},
        "results": str(out_dir / "results.jsonl"),
        "densities": list(_DENSITIES), "block_side_m": list(_BLOCK_SIDE_M),
        "map_m": _map_m(args), "resolution_m": _RESOLUTION_M,
        "pairs_per_map": _pairs(args), "min_pair_distance_m": _MIN_PAIR_DISTANCE_M,
        "protocol_inflation_radius_m": _INFLATION_M, "protocol_cost_scaling_factor": _SCALING,
        "seed": args.seed, "quick": bool(args.quick),
        "routes": [f"{s}:{r}" for s, r in _ROUTES],
        "timing": "second call (warm) for routes/parking (first_call_ms beside it); first "
                  "call per pair for the protocol; success times only in median/p95",
        "skip": args.skip}


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Run the benchmark and return its summary."""
    from ackernav.bench._calib import calib_ms
    from ackernav.io import write_json
    from ackernav.robot.profile import load_profile

    skip = _check(args)
    profile = load_profile("hunter2")
    configs = planner_configs(profile)
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "results.jsonl").write_text("")
    out: dict[str, Any] = {}
    t0 = time.perf_counter()
    if "nav2_protocol" not in skip:
        out["nav2_protocol"] = _nav2_protocol(args, profile, configs)
    if "routes" not in skip:
        out["routes"] = _routes(args, profile, configs)
    if "parking" not in skip:
        out["parking"] = _parking(args, profile, configs)
    if "reeds_shepp" not in skip:
        out["reeds_shepp"] = _reeds_shepp(_QUICK_RS_PAIRS if args.quick else _RS_PAIRS,
                                          args.seed)
    out["headline"] = _headline(out)
    out["inputs"] = _inputs(args, profile, configs, out_dir)
    out["wall_s"] = time.perf_counter() - t0
    out["calib_ms"] = calib_ms()
    write_json(out_dir / "summary.json", out)
    print(f"planner bench done in {out['wall_s']:.1f} s", file=sys.stderr)
    return out
