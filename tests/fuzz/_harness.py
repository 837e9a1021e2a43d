"""Run hostile input through ackernav and classify what happened.

Every outcome is one of:
- ``ok``: a valid result (exit 0, or a library call that returned);
- ``error``: a clear error: exit 2 with one ``ackernav...: error: ...`` line naming what is
  wrong, or a library call raising an ``AckernavError`` with a one-line message;
- ``declined``: a command's own "no result" answer (exit 1 with its summary, e.g. no plan);
- ``traceback``: any other exception;
- ``hang``: still running after the time limit;
- ``unclear``: an error exit without the one-line error (several lines, no "error:").

A case marked invalid must end in ``error``; ``ok`` there is a *silent accept*.
"""

from __future__ import annotations

import contextlib
import io
import re
import signal
import threading
import traceback
from collections import Counter
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from ackernav.cli import main
from ackernav.errors import AckernavError

__all__ = ["TALLY", "Outcome", "call", "check", "run_cli"]

#: Seconds one case may take before it counts as a hang.
HANG_S = 20.0
#: Outcomes per family over the session (printed at the end by the fuzz conftest).
TALLY: dict[str, Counter[str]] = {}
_ERROR_LINE = re.compile(r"^ackernav(?: [\w-]+)*: (?:error|note): \S.*$")


class _Hang(BaseException):
    """Raised by the alarm when a case runs past ``HANG_S``."""


@dataclass(frozen=True)
class Outcome:
    """What one hostile case ended in, with the text to show when it is wrong."""

    kind: str
    detail: str = ""


@contextlib.contextmanager
def _time_limit(seconds: float) -> Iterator[None]:
    def alarm(signum: int, frame: Any) -> None:
        raise _Hang

    if threading.current_thread() is not threading.main_thread():
        yield  # signals reach the main thread only: no hang detection here
        return
    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, old)


def _classify_exit(rc: int, err: str) -> Outcome:
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    if rc == 0:
        return Outcome("ok", err)
    if "Traceback" in err:
        return Outcome("traceback", err)
    if rc == 2 and lines and _ERROR_LINE.match(lines[-1]):
        # argparse prints its usage lines first; ours is one line
        usage = all(ln.startswith(("usage:", " ")) for ln in lines[:-1])
        if len(lines) == 1 or usage:
            return Outcome("error", lines[-1])
    if rc == 1:
        return Outcome("declined", err)
    return Outcome("unclear", f"exit {rc}: {err}")


def run_cli(argv: Sequence[str], hang_s: float = HANG_S) -> Outcome:
    """Run ``ackernav ARGV`` in this process (fast), classifying the outcome."""
    out, err = io.StringIO(), io.StringIO()
    try:
        with _time_limit(hang_s), contextlib.redirect_stdout(out), \
                contextlib.redirect_stderr(err):
            try:
                rc = main(list(argv))
            except SystemExit as exc:  # argparse
                rc = exc.code if isinstance(exc.code, int) else 2
    except _Hang:
        return Outcome("hang", " ".join(argv))
    except Exception:
        return Outcome("traceback", traceback.format_exc())
    return _classify_exit(int(rc), err.getvalue())


def call(fn: Callable[[], Any], hang_s: float = HANG_S) -> Outcome:
    """Call a library function on hostile input, classifying the outcome."""
    try:
        with _time_limit(hang_s):
            fn()
    except _Hang:
        return Outcome("hang", getattr(fn, "__name__", "call"))
    except AckernavError as exc:
        msg = str(exc)
        if "\n" in msg.strip() or not msg.strip():
            return Outcome("unclear", msg)
        return Outcome("error", msg)
    except Exception:
        return Outcome("traceback", traceback.format_exc())
    return Outcome("ok")


def check(family: str, outcome: Outcome, invalid: bool, what: str = "",
          names: Sequence[str] = ()) -> None:
    """Record ``outcome`` under ``family`` and fail on a traceback, a hang, an unclear error,
    a silent accept (``invalid`` and ``ok``), or an error naming none of ``names``."""
    kind = outcome.kind
    if invalid and kind == "ok":
        kind = "silent_accept"
    TALLY.setdefault(family, Counter())[kind] += 1
    assert kind not in ("traceback", "hang", "unclear", "silent_accept"), (
        f"{family}: {what}: {kind}\n{outcome.detail}")
    if kind == "error" and names:
        assert any(n in outcome.detail for n in names), (
            f"{family}: {what}: the error names none of {list(names)}: {outcome.detail}")
