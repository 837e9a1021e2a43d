"""``ackernav tpcap import CASE.csv -o scene.yaml [--scale S] [--json]``: a TPCAP case file as
a scene (exact obstacle polygons, start, goal ``goal`` and route ``tpcap``)."""

from __future__ import annotations

import argparse
import sys

from ackernav.cli._common import Commands, emit

__all__ = ["register"]


def register(commands: Commands) -> None:
    """Add ``tpcap import``."""
    p = commands.command("import", "turn a TPCAP case file into a scene file", group="tpcap")
    p.add_argument("case", help="TPCAP case file (CaseN.csv)")
    p.add_argument("-o", "--output", required=True, help="scene file to write (YAML)")
    p.add_argument("--scale", type=float, default=1.0,
                   help="multiply every length by this (0.394: the Hunter's turning radius, "
                        "0.209: its length)")
    p.add_argument("--json", action="store_true", help="print one JSON line")
    p.set_defaults(func=_import)


def _import(args: argparse.Namespace) -> int:
    from ackernav.interop.tpcap import case_to_world, read_case
    from ackernav.world.scene_file import save_scene

    case = read_case(args.case).scaled(args.scale)
    world = case_to_world(case)
    save_scene(world, args.output)
    print(f"wrote {args.output}", file=sys.stderr)
    emit({"case": case.name, "scene": args.output, "scale": args.scale,
          "obstacles": len(world.obstacles), "start": case.start.tolist(),
          "goal": case.goal.tolist(), "region": list(case.region), "bounds": list(world.bounds)},
         args.json, f"{case.name}: {len(world.obstacles)} obstacles -> {args.output}")
    return 0
