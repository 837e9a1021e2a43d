"""``ackernav osm import FILE -o scene.yaml [--bbox ...] [--scale 0.5] [--tree-radius 0.5]``."""

from __future__ import annotations

import argparse
import sys

from ackernav.cli._common import Commands, emit, positive_float

__all__ = ["register"]


def register(commands: Commands) -> None:
    """Add ``osm import``."""
    p = commands.command("import", "import an OpenStreetMap extract as a scene", group="osm")
    p.add_argument("file", help=".osm, .osm.pbf or .osm.bz2 file")
    p.add_argument("-o", "--output", required=True, help="scene YAML to write")
    p.add_argument("--bbox", default=None, help="minlat,minlon,maxlat,maxlon")
    p.add_argument("--scale", type=positive_float, default=1.0,
                   help="scale factor (the thesis used 0.5, i.e. 2:1)")
    p.add_argument("--tree-radius", type=positive_float, default=0.5, help="tree radius [scene m]")
    p.add_argument("--wall-thickness", type=positive_float, default=0.2,
                   help="thickness of barriers, walls and fences [scene m]")
    p.add_argument("--name", default=None, help="scene name (default: the output file name)")
    p.add_argument("--json", action="store_true", help="print one JSON line")
    p.set_defaults(func=_import)


def _import(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ackernav.interop.osm import import_osm, parse_bbox
    from ackernav.world import save_scene

    bbox, swapped = (None, False) if args.bbox is None else parse_bbox(args.bbox)
    if swapped:
        print(f"ackernav: note: --bbox {args.bbox} had a minimum above its maximum; "
              f"using {','.join(map(str, bbox or ()))}", file=sys.stderr)
    name = args.name or Path(args.output).name.split(".")[0]
    result = import_osm(args.file, bbox, scale=args.scale, tree_radius_m=args.tree_radius,
                        wall_thickness_m=args.wall_thickness, name=name)
    save_scene(result.world, args.output)
    w = result.world
    summary = {"file": str(args.file), "scene": str(args.output), "bbox": list(result.bbox),
               "bbox_normalised": swapped, "scale": args.scale, **result.counts,
               "bounds_m": list(w.bounds), "start": [w.start_pose.x, w.start_pose.y,
                                                     w.start_pose.yaw]}
    emit(summary, args.json, f"wrote {args.output}: {result.counts['buildings']} buildings, "
         f"{result.counts['trees']} trees, {result.counts['barriers']} barriers"
         + (" (bbox normalised)" if swapped else ""))
    return 0
