"""``ackernav warmup [--profile P] [--json]``: compile (or load from numba's cache) the planning
kernels once, so the first plan of a later process does not pay for it."""

from __future__ import annotations

import argparse

from ackernav.cli._common import Commands, emit

__all__ = ["register"]


def register(commands: Commands) -> None:
    """Add ``warmup``."""
    p = commands.command("warmup", "compile the planner's numba kernels into the cache")
    p.add_argument("--profile", default="hunter2", help="robot profile name or YAML")
    p.add_argument("--json", action="store_true", help="print one JSON line")
    p.set_defaults(func=_warmup)


def _warmup(args: argparse.Namespace) -> int:
    from ackernav.bench.tpcap import warm_up
    from ackernav.robot.profile import load_profile

    seconds = warm_up(load_profile(args.profile))
    emit({"warmup_s": seconds, "profile": args.profile}, args.json,
         f"planning kernels ready in {seconds:.1f} s")
    return 0
