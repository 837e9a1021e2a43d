"""``ackernav map export NAME|PATH -o map.yaml`` and ``ackernav map show map.yaml -o map.png``."""

from __future__ import annotations

import argparse

from ackernav.cli._common import Commands, emit, non_negative_float, positive_float

__all__ = ["register"]


def register(commands: Commands) -> None:
    """Add ``map export`` and ``map show``."""
    p = commands.command("export", "rasterise a scene into a Nav2 map (YAML + image)",
                         group="map")
    p.add_argument("scene", help="built-in scenario name or scene YAML file")
    p.add_argument("-o", "--output", required=True, help="map YAML to write")
    p.add_argument("--resolution", type=positive_float, default=0.05, help="metres per cell")
    p.add_argument("--padding", type=non_negative_float, default=1.0,
                   help="free margin around the scene [m]")
    p.add_argument("--mode", choices=("trinary", "scale", "raw"), default="trinary")
    p.add_argument("--format", choices=("pgm", "png"), default="pgm", dest="image_format")
    p.add_argument("--json", action="store_true", help="print one JSON line")
    p.set_defaults(func=_export)
    s = commands.command("show", "draw a Nav2 map (and optionally its inflated costmap)",
                         group="map")
    s.add_argument("map", help="map YAML")
    s.add_argument("-o", "--output", required=True, help="PNG to write")
    s.add_argument("--costmap", action="store_true",
                   help="draw the inflated costmap over the map")
    s.add_argument("--inflation-radius", type=non_negative_float, default=0.55)
    s.add_argument("--cost-scaling-factor", type=non_negative_float, default=10.0)
    s.add_argument("--robot", default="hunter2", help="robot profile for the footprint radii")
    s.add_argument("--json", action="store_true", help="print one JSON line")
    s.set_defaults(func=_show)


def _export(args: argparse.Namespace) -> int:
    from ackernav.maps import rasterize_world, save_map
    from ackernav.world import load_world

    world = load_world(args.scene)
    grid = rasterize_world(world, resolution_m=args.resolution, padding_m=args.padding)
    image = save_map(grid, args.output, mode=args.mode, image_format=args.image_format)
    g = grid.geometry
    summary = {"scene": world.name, "yaml": str(args.output), "image": str(image),
               "width": g.width, "height": g.height, "resolution_m": g.resolution_m,
               "origin_m": [g.origin_x_m, g.origin_y_m],
               "occupied_rate": float((grid.data == 100).mean())}
    emit(summary, args.json, f"wrote {args.output} and {image}: {g.width} x {g.height} cells "
         f"at {g.resolution_m} m")
    return 0


def _show(args: argparse.Namespace) -> int:
    from ackernav.maps import costmap_from_grid, load_map
    from ackernav.robot import load_profile
    from ackernav.viz.maps import save_map_png

    grid = load_map(args.map)
    if args.costmap:
        fp = load_profile(args.robot).footprint
        cm = costmap_from_grid(grid, fp, args.inflation_radius, args.cost_scaling_factor)
        save_map_png(cm, args.output, background=grid, title=f"{args.map} + costmap")
    else:
        save_map_png(grid, args.output, title=str(args.map))
    g = grid.geometry
    summary = {"map": str(args.map), "png": str(args.output), "width": g.width,
               "height": g.height, "costmap": bool(args.costmap)}
    emit(summary, args.json, f"wrote {args.output}")
    return 0
