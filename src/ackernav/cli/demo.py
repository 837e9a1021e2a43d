"""``ackernav demo``: the main job. In ``public_parking`` with a random occupancy and AMCL in
the loop, the robot drives the aisle, finds the free slot with its laser and parks in it."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ackernav.cli._common import Commands, emit, non_negative_int

__all__ = ["register"]


def register(commands: Commands) -> None:
    """Add ``demo``."""
    p = commands.command("demo", "find a free slot with the laser and park in it (simulated)")
    p.add_argument("-o", "--out", type=Path, default=Path("runs/demo"), help="run folder")
    p.add_argument("--scenario", default="public_parking_random1",
                   help="built-in name or scene file (default: public_parking_random1)")
    p.add_argument("--side", choices=("left", "right"), default="right")
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--pose-source", default="amcl",
                   choices=("amcl", "odometry", "ground_truth"))
    p.add_argument("--no-gif", action="store_true", help="skip the animation")
    p.add_argument("--no-record", dest="record", action="store_false",
                   help="do not write run/run.mcap (a rosbag2 of the standard topics)")
    from ackernav.interop.foxglove.arguments import add_live_arguments

    add_live_arguments(p)
    p.add_argument("--json", action="store_true", help="print one JSON line")
    p.set_defaults(func=_demo)


def _demo(args: argparse.Namespace) -> int:
    from ackernav.cli.park import run_parking_with_sink
    from ackernav.evaluation.parking import ParkingRequest
    from ackernav.robot import load_profile
    from ackernav.world import load_world

    world = load_world(args.scenario)
    profile = load_profile("hunter2")
    phases = {"search": "driving the aisle, looking for a free slot", "park": "parking"}
    shown = {"phase": ""}

    def progress(t: float, phase: str) -> None:
        if phase != shown["phase"]:
            shown["phase"] = phase
            print(f"[{t:6.1f} s] {phases.get(phase, phase)}", file=sys.stderr, flush=True)

    print(f"ackernav demo: {world.name}, {args.side} side, pose source {args.pose_source}",
          file=sys.stderr)
    req = ParkingRequest(world, profile, args.side, "planned", args.pose_source, seed=args.seed)
    args.gif = not args.no_gif
    summary = run_parking_with_sink(args, req, args.out, on_tick=progress)
    human = (f"outcome: {summary['outcome']} in slot {summary['slot']} "
             f"(heading {summary['heading_error_deg']:+.2f} deg, lateral "
             f"{summary['lateral_offset_m']:+.3f} m, longitudinal "
             f"{summary['longitudinal_offset_m']:+.3f} m), {summary['gear_changes']} gear "
             f"changes, manoeuvre {summary['time_s'] or 0:.1f} s; run folder: {args.out}")
    emit(summary, args.json, human)
    return 0 if summary["success"] else 1
