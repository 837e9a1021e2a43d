"""Hostile CARMEN logs: lines skipped and counted, a clear error when nothing is usable, or a
map; never a traceback, and never a map sized by a wild pose."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ackernav.slam.carmen import read_carmen
from tests.fuzz._harness import call, check, run_cli

FAMILY = "carmen"


def flaser(ranges: list[float], pose: tuple[float, float, float], stamp: float) -> str:
    """One FLASER line: n, ranges, laser pose, odometry pose, ipc stamp, host, logger stamp."""
    r = " ".join(repr(v) for v in ranges)
    x, y, t = pose
    return f"FLASER {len(ranges)} {r} {x} {y} {t} {x} {y} {t} {stamp} host {stamp}\n"


def good_log(n: int = 6) -> str:
    ranges = [2.0 + 0.01 * i for i in range(180)]
    return "".join(flaser(ranges, (0.1 * k, 0.0, 0.0), 1.0 + 0.1 * k) for k in range(n))


LINES: list[tuple[str, str]] = [
    ("count larger than the values", "FLASER 500 1 2 3\n"),
    ("count negative", "FLASER -3 1 2 3 0 0 0 0 0 0 1 h 1\n"),
    ("count not a number", "FLASER many 1 2 3\n"),
    ("NaN pose", flaser([1.0] * 180, (math.nan, 0, 0), 1.0)),
    ("inf range", flaser([math.inf] * 180, (0, 0, 0), 1.0)),
    ("NaN stamp", flaser([1.0] * 180, (0, 0, 0), math.nan)),
    ("a pose at 1e300", flaser([1.0] * 180, (1e300, 0, 0), 1.0)),
    ("ROBOTLASER1 cut short", "ROBOTLASER1 0 -1.57 3.14 0.017 80 0.01 0 180 1 1 1\n"),
    ("ODOM with words", "ODOM a b c 0 0 0 1 h 1\n"),
    ("an unknown tag only", "PARAM robot_length 0.5\n"),
    ("empty", ""), ("comments only", "# nothing\n# here\n"),
    ("binary", "\x00\x01\x02 FLASER \xff\n"),
]


#: Lines that are odd but readable: a scan of max-range readings, a far pose (a map of it is
#: refused by the grid-cell limit, see below).
# A non-finite stamp reads as a missing one: the log maps time-free (real-time factor null),
# as corrected logs with all-zero stamps do.
READABLE = {"inf range", "a pose at 1e300", "NaN stamp"}


@pytest.mark.parametrize("what, text", LINES, ids=[c[0] for c in LINES])
def test_a_log_of_one_bad_line(tmp_path: Path, what: str, text: str) -> None:
    path = tmp_path / "bad.log"
    path.write_text(text, encoding="utf-8")
    check(FAMILY, call(lambda: read_carmen(path)), invalid=what not in READABLE, what=what,
          names=[str(path)])


@pytest.mark.parametrize("what, text", LINES, ids=[c[0] for c in LINES])
def test_a_bad_line_among_good_ones_is_skipped(tmp_path: Path, what: str, text: str) -> None:
    path = tmp_path / "mixed.log"
    path.write_text(good_log(3) + text + good_log(3), encoding="utf-8")
    check(FAMILY, call(lambda: read_carmen(path)), invalid=False, what=what,
          names=[str(path)])


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(tokens=st.lists(st.one_of(
    st.sampled_from(["FLASER", "ROBOTLASER1", "ODOM", "nan", "inf", "-inf", "1e308", "-0"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr), st.integers(-10, 400).map(str),
    st.text(alphabet="abc\t ", max_size=3)), max_size=40))
def test_any_line(tmp_path: Path, tokens: list[str]) -> None:
    path = tmp_path / "any.log"
    path.write_text(good_log(2) + " ".join(tokens) + "\n", encoding="utf-8")
    check(FAMILY, call(lambda: read_carmen(path)), invalid=False, what=" ".join(tokens),
          names=[str(path)])


@pytest.mark.parametrize("argv_tail", [["--scans", "-1"], ["--scans", "x"]])
def test_slam_carmen_options(tmp_path: Path, argv_tail: list[str]) -> None:
    # (A whole ``slam carmen`` run compiles the scan matcher: too slow for this suite. A log
    # with a scan 1e7 m away ends in the grid-cell limit's one-line error.)
    path = tmp_path / "good.log"
    path.write_text(good_log(), encoding="utf-8")
    outcome = run_cli(["slam", "carmen", str(path), "-o", str(tmp_path / "m.yaml"), *argv_tail])
    check(FAMILY, outcome, invalid=True, what=" ".join(argv_tail), names=["--scans"])
