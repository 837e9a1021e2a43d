"""Shared helpers of the command modules: registration, JSON output, scenario arguments."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from typing import Any

from ackernav.io import dumps

__all__ = ["Commands", "add_bag_topic_arguments", "emit", "finite_float", "int_in",
           "non_negative_float", "non_negative_int", "positive_float", "positive_int"]


class Commands:
    """Where command modules add their parsers: top-level commands or group sub-commands."""

    def __init__(self, top: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
        self._top = top
        self._groups: dict[str, argparse._SubParsersAction[argparse.ArgumentParser]] = {}
        self._group_parsers: dict[str, argparse.ArgumentParser] = {}

    def add_group(self, name: str, help_text: str) -> None:
        """Create a command group (``ackernav NAME SUBCOMMAND``)."""
        p = self._top.add_parser(name, help=help_text, description=help_text)
        self._group_parsers[name] = p
        self._groups[name] = p.add_subparsers(dest=f"{name}_command", metavar="SUBCOMMAND")

        def _help(args: argparse.Namespace, p: argparse.ArgumentParser = p) -> int:
            p.print_help(sys.stderr)
            return 2

        p.set_defaults(func=_help)

    def command(self, name: str, help_text: str, group: str | None = None
                ) -> argparse.ArgumentParser:
        """A new parser for ``ackernav [GROUP] NAME``; set ``func`` with ``set_defaults``."""
        parent = self._top if group is None else self._groups[group]
        return parent.add_parser(name, help=help_text, description=help_text)

    def finish(self) -> None:
        """Drop groups that no module filled."""
        for name, sub in self._groups.items():
            if not sub.choices:
                self._top.choices.pop(name, None)


def emit(summary: dict[str, Any], as_json: bool, human: str | None = None) -> None:
    """Print the summary: one JSON line with ``--json``, else ``human`` (or indented JSON)."""
    if as_json:
        sys.stdout.write(dumps(summary) + "\n")
    else:
        sys.stdout.write((human if human is not None else dumps(summary, indent=2)) + "\n")
    sys.stdout.flush()


def add_bag_topic_arguments(p: argparse.ArgumentParser, prefix: str = "") -> None:
    """The topics and tf frames a bag is read with (``--scan --odom --tf --odom-frame
    --base-frame``); ``prefix`` starts each help text (e.g. "with --bag: ")."""
    p.add_argument("--scan", default="/scan", help=f"{prefix}sensor_msgs/LaserScan topic")
    p.add_argument("--odom", default="/odom",
                   help=f"{prefix}nav_msgs/Odometry topic; if the bag lacks it, odometry comes "
                        "from the --odom-frame -> --base-frame transform on --tf")
    p.add_argument("--tf", default="/tf", help=f"{prefix}tf topic")
    p.add_argument("--odom-frame", default="odom",
                   help=f"{prefix}tf parent frame of the odometry")
    p.add_argument("--base-frame", default="base_link", help=f"{prefix}tf child frame (the robot)")


def non_negative_int(text: str) -> int:
    """An argparse type: a whole number >= 0 (``0`` usually means "all")."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def positive_int(text: str) -> int:
    """An argparse type: a whole number >= 1 (``1e6`` is accepted for a million)."""
    try:
        value = int(text)
    except ValueError:
        try:
            as_float = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected a whole number >= 1, got {text!r}") from None
        if not (math.isfinite(as_float) and as_float == int(as_float)):
            raise argparse.ArgumentTypeError(
                f"expected a whole number >= 1, got {text!r}") from None
        value = int(as_float)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text}")
    return value


def int_in(lo: int, hi: int) -> Callable[[str], int]:
    """An argparse type: a whole number in [lo, hi] (e.g. a picture's dpi, whose square sets
    the image's memory)."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected a whole number in {lo}..{hi}, got {text!r}") from None
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"must be in {lo}..{hi}, got {value}")
        return value

    parse.__name__ = f"int in {lo}..{hi}"
    return parse


def finite_float(text: str) -> float:
    """An argparse type: any finite number (negative allowed)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text}")
    return value


def non_negative_float(text: str) -> float:
    """An argparse type: a finite number >= 0 (``0`` usually means "all")."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}") from None
    if not (value >= 0.0 and value != float("inf")):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text}")
    return value


def positive_float(text: str) -> float:
    """An argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}") from None
    if not (value > 0.0 and value != float("inf")):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text}")
    return value
