"""Which seeds an experiment runs: ``--trials N`` (seeds 0..N-1) or ``--seeds A:B`` (seeds
A..B-1, Python's ``range(A, B)``). Each trial's seed is its simulator seed and part of its
``trial_id``, so a rerun in the same folder reuses the records of the seeds it shares.

>>> parse_seeds("100:103")
(100, 101, 102)
>>> resolve_seeds(None, None, default_trials=2)
(0, 1)
"""

from __future__ import annotations

import re
from collections.abc import Sequence

from ackernav.errors import ConfigError

__all__ = ["SEEDS_FORM", "parse_seeds", "resolve_seeds", "seed_tuple", "seeds_text"]

#: The allowed form of ``--seeds``, quoted by every error about it.
SEEDS_FORM = "A:B with integers 0 <= A < B (runs seeds A..B-1, as Python's range(A, B))"


_INTEGER = re.compile(r"\s*-?[0-9]+\s*")


def _int(text: str, option: str, whole: str) -> int:
    if not _INTEGER.fullmatch(text):
        raise ConfigError(f"{option}: {whole!r} is not of the form {SEEDS_FORM}")
    return int(text)


def parse_seeds(text: str, option: str = "--seeds") -> tuple[int, ...]:
    """The seeds of ``"A:B"``: A..B-1. Empty or reversed ranges, negatives and anything that
    is not two integers raise :class:`ConfigError` naming ``option`` and the allowed form."""
    parts = text.split(":")
    if len(parts) != 2:
        raise ConfigError(f"{option}: {text!r} is not of the form {SEEDS_FORM}")
    start, stop = (_int(p, option, text) for p in parts)
    if start < 0 or stop < 0:
        raise ConfigError(f"{option}: {text!r} has a negative seed; expected {SEEDS_FORM}")
    if stop <= start:
        raise ConfigError(f"{option}: {text!r} is an empty range (no seeds); expected "
                          f"{SEEDS_FORM}")
    return tuple(range(start, stop))


def seed_tuple(seeds: int | Sequence[int], option: str = "--trials") -> tuple[int, ...]:
    """``N`` -> seeds 0..N-1 (N >= 1); a sequence -> itself, checked: non-empty, distinct
    integers >= 0."""
    if isinstance(seeds, bool):
        raise ConfigError(f"{option}: expected an integer >= 1 or a list of seeds, got {seeds}")
    if isinstance(seeds, int):
        if seeds < 1:
            raise ConfigError(f"{option}: must be >= 1, got {seeds}")
        return tuple(range(seeds))
    out = tuple(seeds)
    if not out:
        raise ConfigError("seeds: the list is empty; give at least one seed")
    bad = [s for s in out if isinstance(s, bool) or not isinstance(s, int) or s < 0]
    if bad:
        raise ConfigError(f"seeds: {bad!r} are not integers >= 0")
    if len(set(out)) != len(out):
        raise ConfigError(f"seeds: {list(out)!r} repeats a seed")
    return out


def resolve_seeds(trials: int | None, seeds: str | Sequence[int] | None,
                  default_trials: int) -> tuple[int, ...]:
    """The seeds of ``--trials`` or ``--seeds`` (a string ``A:B`` or the seeds); giving both
    is an error; neither gives seeds 0..``default_trials``-1."""
    if trials is not None and seeds is not None:
        raise ConfigError("--trials and --seeds: give one of them (--trials N runs seeds "
                          "0..N-1; --seeds A:B runs seeds A..B-1)")
    if seeds is not None:
        return parse_seeds(seeds) if isinstance(seeds, str) else seed_tuple(seeds)
    return seed_tuple(default_trials if trials is None else trials)


def seeds_text(seeds: Sequence[int]) -> str:
    """``seeds 100..124`` for a run of consecutive seeds, else ``seeds 1, 5, 9``."""
    s = list(seeds)
    if s and s == list(range(s[0], s[0] + len(s))):
        return f"seed {s[0]}" if len(s) == 1 else f"seeds {s[0]}..{s[-1]}"
    return "seeds " + ", ".join(str(v) for v in s)
