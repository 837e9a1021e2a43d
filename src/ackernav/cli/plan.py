"""``ackernav plan NAME|PATH --start x,y,yaw --goal x,y,yaw [--reverse] [-o plan.png] [--json]``."""

from __future__ import annotations

import argparse

from ackernav.cli._common import Commands, emit, non_negative_float, positive_float

__all__ = ["register"]


def register(commands: Commands) -> None:
    """Add ``plan``."""
    p = commands.command("plan", "plan a Hybrid-A* path in a built-in scene or scene file")
    p.add_argument("scene", help="built-in scene name or a scene file")
    p.add_argument("--start", required=True, help="x,y,yaw (m, m, rad)")
    p.add_argument("--goal", required=True, help="x,y,yaw (m, m, rad)")
    p.add_argument("--reverse", action="store_true",
                   help="allow reversing (REEDS_SHEPP); default forward only (DUBIN)")
    p.add_argument("--resolution", type=positive_float, default=0.05, help="costmap cell size (m)")
    p.add_argument("--profile", default="hunter2", help="robot profile name or file")
    p.add_argument("--inflation", type=non_negative_float, default=0.7, help="inflation radius (m)")
    p.add_argument("-o", "--output", default=None, help="write a PNG picture of the plan")
    p.add_argument("--json", action="store_true", help="print one JSON line")
    p.set_defaults(func=_plan)


def _plan(args: argparse.Namespace) -> int:
    import sys
    import time

    from ackernav.geometry.se2 import parse_pose
    from ackernav.maps.costmap import costmap_from_grid
    from ackernav.maps.raster import rasterize_world
    from ackernav.planning import PlannerError, make_planner
    from ackernav.robot.profile import load_profile
    from ackernav.world import load_world

    start, goal = parse_pose(args.start, "start"), parse_pose(args.goal, "goal")
    profile = load_profile(args.profile)
    world = load_world(args.scene)
    grid = rasterize_world(world, args.resolution)
    costmap = costmap_from_grid(grid, profile.footprint, args.inflation, 10.0)
    planner = make_planner("hybrid_astar", profile, {
        "motion_model_for_search": "REEDS_SHEPP" if args.reverse else "DUBIN",
        "costmap_resolution_m": args.resolution}, source="command line")
    t0 = time.perf_counter()
    try:
        path = planner.plan(costmap, start, goal)
    except PlannerError as exc:
        emit({"ok": False, "error": type(exc).__name__, "reason": str(exc)}, args.json,
             f"no plan: {type(exc).__name__}: {exc}")
        return 1
    ms = (time.perf_counter() - t0) * 1e3
    stats = getattr(planner, "stats", None)
    summary = {"ok": True, "scene": args.scene, "start": str(start), "goal": str(goal),
               "reverse": bool(args.reverse), "resolution_m": args.resolution,
               "length_m": path.length_m, "cusps": path.cusps, "poses": len(path),
               "planning_ms": ms, "expansions": getattr(stats, "expansions", None),
               "frame_id": path.frame_id}
    if args.output:
        from ackernav.viz.plan import plot_plan

        plot_plan(costmap, path, profile.footprint, args.output,
                  f"{args.scene}: {path.length_m:.2f} m, {path.cusps} cusps, {ms:.0f} ms")
        summary["picture"] = args.output
        print(f"wrote {args.output}", file=sys.stderr)
    emit(summary, args.json, f"{path.length_m:.2f} m, {path.cusps} cusps, {len(path)} poses, "
         f"{ms:.1f} ms")
    return 0
