"""Progress bars on stderr for every long command (experiments, SLAM, map build, benchmarks):
count, rate and ETA, drawn by tqdm (``ackernav[progress]``).

Silent when stderr is not a terminal unless forced with ``enabled=True``; without tqdm
installed a forced bar prints a plain ``label done/total rate ETA`` line instead, so a
missing optional library never stops a run.
"""

from __future__ import annotations

import contextlib
import contextvars
import sys
import time
from collections.abc import Iterator
from types import TracebackType
from typing import Any

__all__ = ["Progress", "forced_progress", "format_eta"]

_FORCED: contextvars.ContextVar[bool | None] = contextvars.ContextVar(
    "ackernav_progress_forced", default=None)


@contextlib.contextmanager
def forced_progress(enabled: bool | None) -> Iterator[None]:
    """Inside the block, bars left to decide (``enabled=None``) are on (True) or off (False)
    whatever stderr is (``--progress`` / ``--no-progress``); None keeps the terminal test."""
    token = _FORCED.set(enabled)
    try:
        yield
    finally:
        _FORCED.reset(token)

#: Redraws of the plain fallback line per second, at most.
_FALLBACK_REDRAW_S = 0.5


def format_eta(done: int, total: int, elapsed_s: float) -> str:
    """``m:ss`` left at the mean rate so far (``?`` before the first item is done)."""
    if done <= 0 or total <= done:
        return "?" if done <= 0 else "0:00"
    left = elapsed_s / done * (total - done)
    minutes, seconds = divmod(round(left), 60)
    return f"{minutes}:{seconds:02d}"


class Progress:
    """``with Progress(total, "trials") as bar: bar.update()``; draws on stderr."""

    def __init__(self, total: int, label: str = "", enabled: bool | None = None) -> None:
        self.total = max(int(total), 0)
        self.label = label
        self.done = 0
        if enabled is None:
            forced = _FORCED.get()
            enabled = sys.stderr.isatty() if forced is None else forced
        self.enabled = enabled
        self._t0 = time.monotonic()
        self._last = 0.0
        self._bar: Any = None
        if self.enabled:
            try:
                from tqdm import tqdm
            except ImportError:  # the plain line below stands in
                self._bar = None
            else:
                self._bar = tqdm(total=self.total, desc=label, unit="", file=sys.stderr,
                                 dynamic_ncols=True, leave=True)

    def update(self, n: int = 1, note: str = "") -> None:
        """Advance by ``n`` (``note``: the item just finished, shown after the bar)."""
        self.done += n
        if not self.enabled:
            return
        if self._bar is not None:
            if note:
                self._bar.set_postfix_str(note[:40], refresh=False)
            self._bar.update(n)
            return
        now = time.monotonic()
        if now - self._last > _FALLBACK_REDRAW_S or self.done >= self.total:
            self._last = now
            elapsed = now - self._t0
            rate = self.done / max(elapsed, 1e-9)
            sys.stderr.write(f"{self.label} {self.done}/{self.total} {rate:.2f}/s ETA "
                             f"{format_eta(self.done, self.total, elapsed)} {note}\n")
            sys.stderr.flush()

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if self._bar is not None:
            self._bar.close()
