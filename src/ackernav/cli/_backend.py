"""The ``--backend`` / ``--address`` / ``--progress`` options every ``ackernav experiments``
command shares, and the wrapper that runs a command's batches on the chosen backend."""

from __future__ import annotations

import argparse
from collections.abc import Callable

__all__ = ["add_backend_arguments", "on_backend"]

Handler = Callable[[argparse.Namespace], int]


def add_backend_arguments(p: argparse.ArgumentParser) -> None:
    """Add ``--backend local|ray``, ``--address`` and ``--progress``/``--no-progress``."""
    g = p.add_argument_group("where the trials run")
    g.add_argument("--backend", default="local",
                   help="local (processes on this machine, default) | ray (a Ray cluster: "
                        "pip install 'ackernav[cluster]'); results stream into the same "
                        "results.jsonl either way")
    g.add_argument("--address", default=None, metavar="HOST:PORT",
                   help="with --backend ray: an existing cluster's head (HOST:PORT, "
                        "ray://HOST:PORT or auto); default: a local Ray on --workers CPUs")
    g.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="progress bar with rate and ETA on stderr (default: when stderr "
                        "is a terminal)")


def on_backend(handler: Handler) -> Handler:
    """``handler`` with its batches on ``args.backend`` (checked before any trial runs)."""

    def run(args: argparse.Namespace) -> int:
        from ackernav.experiments.backends import make_backend, use_backend
        from ackernav.progress import forced_progress

        backend = make_backend(args.backend, args.address)
        with use_backend(backend), forced_progress(args.progress):
            return handler(args)

    run.__doc__ = handler.__doc__
    return run
