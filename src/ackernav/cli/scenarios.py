"""``ackernav scenarios [--json]`` and ``ackernav scenario show NAME|PATH -o FILE.png``."""

from __future__ import annotations

import argparse

from ackernav.cli._common import Commands, emit, int_in, non_negative_float

__all__ = ["register"]


def register(commands: Commands) -> None:
    """Add ``scenarios`` and ``scenario show``."""
    p = commands.command("scenarios", "list the built-in scenarios")
    p.add_argument("--json", action="store_true", help="print one JSON line")
    p.set_defaults(func=_list)
    s = commands.command("show", "draw a scenario (built-in NAME or scene file PATH) to a PNG",
                         group="scenario")
    s.add_argument("scenario", help="built-in scenario name or a YAML scene file")
    s.add_argument("-o", "--output", required=True, help="PNG file to write")
    s.add_argument("--dpi", type=int_in(1, 1200), default=150, help="resolution (default 150)")
    s.add_argument("--t", dest="t_s", type=non_negative_float, default=0.0,
                   help="time [s] at which to draw moving agents")
    s.add_argument("--json", action="store_true", help="print one JSON line")
    s.set_defaults(func=_show)


def _list(args: argparse.Namespace) -> int:
    from ackernav.world import describe_scenarios

    items = describe_scenarios()
    width = max(len(i["name"]) for i in items)
    human = "\n".join(f"{i['name']:<{width}}  {i['description']}" for i in items)
    emit({"scenarios": items}, args.json, human)
    return 0


def _show(args: argparse.Namespace) -> int:
    from ackernav.viz.world import save_world_png
    from ackernav.world import load_world

    world = load_world(args.scenario)
    path = save_world_png(world, args.output, dpi=args.dpi, t_s=args.t_s)
    summary = {"scenario": world.name, "source": world.source, "output": str(path),
               "bounds_m": list(world.bounds), "obstacles": len(world.obstacles),
               "slots": len(world.slots), "routes": list(world.routes),
               "agents": len(world.agents)}
    emit(summary, args.json, f"{world.name}: wrote {path}")
    return 0
