"""``ackernav robot show [PROFILE] [--json]``."""

from __future__ import annotations

import argparse

from ackernav.cli._common import Commands, emit

__all__ = ["register"]


def register(commands: Commands) -> None:
    """Add ``robot show``."""
    p = commands.command("show", "show a robot profile and its derived limits", group="robot")
    p.add_argument("profile", nargs="?", default="hunter2",
                   help="built-in profile name (hunter2, hunter2_thesis, tpcap_car) or a YAML file")
    p.add_argument("--json", action="store_true", help="print one JSON line")
    p.set_defaults(func=_show)


def _show(args: argparse.Namespace) -> int:
    from ackernav.config import to_mapping
    from ackernav.robot import load_profile

    profile = load_profile(args.profile)
    summary = {**profile.summary(), "profile": to_mapping(profile)}
    lines = [f"{profile.name}: {profile.description}"]
    for k, v in to_mapping(profile).items():
        if k not in ("name", "description"):
            lines.append(f"  {k}: {v}")
    lines.append("derived:")
    lines.extend(f"  {k}: {v:.4f}" for k, v in profile.summary().items())
    emit(summary, args.json, "\n".join(lines))
    return 0
