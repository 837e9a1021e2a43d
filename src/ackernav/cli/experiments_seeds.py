"""The ``--trials N`` / ``--seeds A:B`` options every ``ackernav experiments`` command shares
(no command of its own: the experiment modules call :func:`add_seed_arguments`)."""

from __future__ import annotations

import argparse

from ackernav.cli._common import positive_int

__all__ = ["add_seed_arguments"]


def add_seed_arguments(p: argparse.ArgumentParser, default_trials: int, per: str) -> None:
    """Add ``--trials`` and ``--seeds`` (one of them; checked by the experiment, so a bad
    value is a one-line error and nothing is written). ``per`` ends the help texts."""
    p.add_argument("--trials", type=positive_int, default=None, metavar="N",
                   help=f"trials, seeds 0..N-1, {per} (default {default_trials})")
    p.add_argument("--seeds", default=None, metavar="A:B",
                   help=f"run seeds A..B-1 instead (Python's range(A, B), e.g. 100:125 is 25 "
                        f"trials), {per}; not with --trials. A rerun into the same folder "
                        "reuses the records of the seeds it shares")
