"""The ``ackernav`` command line.

Each command lives in its own module of this package and exposes
``register(commands: Commands) -> None``; modules are discovered at start-up, so adding a
command never touches another command's file. Handlers import their heavy dependencies
lazily. With ``--json`` a command prints exactly one JSON line (its summary) on stdout;
logs and progress go to stderr.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import re
import sys
from collections.abc import Sequence

from ackernav.cli._common import Commands, positive_int
from ackernav.errors import AckernavError
from ackernav.limits import (
    DEFAULT_MAX_GRID_CELLS,
    DEFAULT_MAX_OBSTACLES,
    GRID_CELLS_ENV,
    OBSTACLES_ENV,
    raised_limits,
)

__all__ = ["build_parser", "main"]

#: Command groups with sub-commands (``ackernav map export``, ``ackernav bench lidar``...).
GROUPS = {
    "bench": "benchmarks (JSON with --json)",
    "experiments": "the thesis's experiments, side by side with ours",
    "map": "occupancy maps: export, show, build (SLAM)",
    "scenario": "draw a scenario",
    "slam": "offline SLAM and pose-graph optimisation",
    "osm": "OpenStreetMap import",
    "bag": "rosbag2 / MCAP / ROS 1 bags",
    "can": "the Hunter's CAN bus",
    "ros2": "ROS 2: the mission node, the simulator as a ROS 2 robot",
    "robot": "robot profiles",
    "tpcap": "TPCAP parking-planning case files",
}


class _Parser(argparse.ArgumentParser):
    """argparse, refusing ``--option=--`` (argparse drops the ``--`` and hands the command
    an empty list instead of a value)."""

    def parse_known_args(self, args: Sequence[str] | None = None,  # type: ignore[override]
                         namespace: argparse.Namespace | None = None
                         ) -> tuple[argparse.Namespace, list[str]]:
        for token in sys.argv[1:] if args is None else args:
            if token.startswith("-") and token.endswith("=--"):
                self.error(f"argument {token[:-3]}: expected a value after '=', got '--'")
        return super().parse_known_args(args, namespace)


def build_parser() -> argparse.ArgumentParser:
    """The full parser with every discovered command registered."""
    from ackernav import __version__

    parser: argparse.ArgumentParser = _Parser(
        prog="ackernav",
        description="Navigation and parking for car-like robots (AgileX Hunter 2.0).")
    parser.add_argument("--version", action="version", version=f"ackernav {__version__}")
    parser.add_argument("--max-grid-cells", type=positive_int, default=None, metavar="N",
                        help="refuse grids and map images of more cells than this (default "
                             f"{DEFAULT_MAX_GRID_CELLS:.0e}; also {GRID_CELLS_ENV})")
    parser.add_argument("--max-obstacles", type=positive_int, default=None, metavar="N",
                        help="refuse scenes with more obstacles than this (default "
                             f"{DEFAULT_MAX_OBSTACLES}; also {OBSTACLES_ENV})")
    top = parser.add_subparsers(dest="command", metavar="COMMAND")
    commands = Commands(top)
    for name, help_text in GROUPS.items():
        commands.add_group(name, help_text)
    package = importlib.import_module("ackernav.cli")
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"ackernav.cli.{info.name}")
        register = getattr(module, "register", None)
        if register is not None:
            register(commands)
    commands.finish()
    _accept_negative_numbers(parser)
    return parser


#: A value like ``-2,3,0`` or ``-33.9,18.4,-33.8,18.5`` (a pose, a box) or ``-1e-3``: a
#: value, not an option, so ``--start -2,3,0`` works without ``=``.
_NUMBERS = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?(,[-+]?(\d+\.?\d*|\.\d+)"
                      r"([eE][-+]?\d+)?)*$")


def _accept_negative_numbers(parser: argparse.ArgumentParser) -> None:
    """Let every (sub)parser read negative numbers and number lists as values (argparse
    alone takes ``-2,3,0`` for an unknown option)."""
    parser._negative_number_matcher = _NUMBERS
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                _accept_negative_numbers(sub)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    func = getattr(args, "func", None)
    if func is None:
        parser.print_help(sys.stderr)
        return 2
    try:
        with raised_limits(args.max_grid_cells, args.max_obstacles):
            rc = func(args)
    except AckernavError as exc:
        print(f"ackernav: error: {exc}", file=sys.stderr)
        return 2
    except (FileExistsError, IsADirectoryError, NotADirectoryError, PermissionError) as exc:
        # An output path that names a file where a folder is needed (or the reverse), or a
        # folder the user cannot write: say which, without a traceback.
        where = exc.filename if exc.filename is not None else "output"
        print(f"ackernav: error: {where}: {exc.strerror or exc}; choose another path "
              "with -o", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ackernav: interrupted; output written so far is kept", file=sys.stderr)
        return 130
    return int(rc or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
