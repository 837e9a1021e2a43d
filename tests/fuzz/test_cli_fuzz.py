"""Hostile command lines: numbers, poses, boxes and paths as a user might mistype them. The
parser or the command answers in one line naming the option; a valid value runs."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ackernav.cli import build_parser
from tests.fuzz._harness import Outcome, check, run_cli

FAMILY = "cli"
PARSER = build_parser()
#: Templates ``(argv before the option, option, kind)``; ``kind`` is the allowed range.
NUMBER_OPTIONS: list[tuple[list[str], str, str]] = [
    (["plan", "public_parking", "--start", "4,4.3,0", "--goal", "8,4.3,0"], "--resolution", ">0"),
    (["plan", "public_parking", "--start", "4,4.3,0", "--goal", "8,4.3,0"], "--inflation", ">=0"),
    (["map", "export", "public_parking", "-o", "m.yaml"], "--resolution", ">0"),
    (["map", "export", "public_parking", "-o", "m.yaml"], "--padding", ">=0"),
    (["map", "build", "public_parking", "-o", "m.yaml"], "--distance", ">=0"),
    (["map", "build", "public_parking", "-o", "m.yaml"], "--seed", "int>=0"),
    (["osm", "import", "x.pbf", "-o", "s.yaml"], "--scale", ">0"),
    (["osm", "import", "x.pbf", "-o", "s.yaml"], "--tree-radius", ">0"),
    (["slam", "carmen", "x.log", "-o", "m.yaml"], "--scans", "int>=0"),
    (["slam", "bag", "x.bag", "-o", "m.yaml"], "--duration", ">=0"),
    (["navigate", "justice_park", "--route", "route4", "-o", "r"], "--max-time-s", ">0"),
    (["navigate", "justice_park", "--route", "route4", "-o", "r"], "--seed", "int>=0"),
    (["park", "public_parking", "--side", "right", "-o", "r"], "--max-time-s", ">0"),
    (["localize", "lab_236", "-o", "r"], "--max-scans", "int>=0"),
    (["scenario", "show", "lab_236", "-o", "x.png"], "--dpi", "1..1200"),
    (["teleop", "lab_236"], "--rate-hz", ">0"),
    (["--max-grid-cells"], "", "count>=1"),  # 1e9 is accepted for a billion
]


def _allowed(kind: str, text: str) -> bool:
    """Whether ``text`` is in the range ``kind`` (the oracle the parser is held to)."""
    try:
        if kind == "count>=1":
            c = float(text)
            return math.isfinite(c) and c == int(c) and c >= 1
        if kind.startswith("int") or kind == "1..1200":
            v = int(text)
            return {"int>=0": v >= 0, "int>=1": v >= 1}.get(kind, 1 <= v <= 1200)
        f = float(text)
    except ValueError:
        return False
    if not math.isfinite(f):
        return False
    return f > 0 if kind == ">0" else f >= 0


def _parse(argv: list[str]) -> Outcome:
    import contextlib
    import io

    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err):
            PARSER.parse_args(argv)
    except SystemExit as exc:
        last = err.getvalue().strip().splitlines()[-1:] or [""]
        return Outcome("error" if exc.code == 2 and ": error: " in last[0] else "unclear",
                       last[0])
    return Outcome("ok")


_VALUES = st.one_of(
    st.sampled_from(["-1", "0", "1", "-0", "nan", "inf", "-inf", "1e-3", "-1e-3", "1e400",
                     "0x10", "", " ", "1,2", "one", "1.5", "--", "-", "1_000", "1e9"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-10**6, 10**6).map(str))


@settings(max_examples=300, deadline=None, derandomize=True)
@given(template=st.sampled_from(NUMBER_OPTIONS), value=_VALUES)
def test_any_number_option_value(template: tuple[list[str], str, str], value: str) -> None:
    head, option, kind = template
    if option:
        argv = [*head, f"{option}={value}"]
    else:  # a top-level option: before the command
        argv = [*head, value, "scenarios"]
    outcome = _parse(argv)
    check(FAMILY, outcome, invalid=not _allowed(kind, value), what=" ".join(argv),
          names=[option or head[0]])


POSES = ["1,2", "1,2,3,4", "a,b,c", "nan,0,0", "0,inf,0", "1e400,0,0", ",,", "", "-2,3,0x"]


@pytest.mark.parametrize("pose", POSES)
def test_a_bad_pose_is_one_line_naming_the_option(pose: str) -> None:
    outcome = run_cli(["plan", "public_parking", f"--start={pose}", "--goal", "8,4.3,0"])
    check(FAMILY, outcome, invalid=True, what=f"--start {pose}", names=["start"])


@pytest.mark.parametrize("slot", ["1,2,3", "1,2,3,0,1", "1,2,3,4,-1", "nan,2,3,4,1", "a,2,3,4,1"])
def test_a_bad_slot_is_one_line_naming_the_option(tmp_path: Path, slot: str) -> None:
    outcome = run_cli(["park", "public_parking", "--side", "right", f"--slot={slot}",
                       "-o", str(tmp_path / "run")])
    check(FAMILY, outcome, invalid=True, what=f"--slot {slot}", names=["--slot"])


def test_bad_output_paths_are_one_line(tmp_path: Path) -> None:
    blocker = tmp_path / "afile"
    blocker.write_text("x")
    for out in (blocker / "m.yaml", tmp_path):
        outcome = run_cli(["map", "export", "lab_236", "-o", str(out), "--resolution", "0.5"])
        check(FAMILY, outcome, invalid=True, what=f"-o {out}", names=[str(blocker), str(out)])


@pytest.mark.parametrize("argv", [
    ["plan", "no_such_scene", "--start", "0,0,0", "--goal", "1,0,0"],
    ["plan", "public_parking", "--start", "0,0,0", "--goal", "1,0,0", "--profile", "nope"],
    ["map", "show", "missing.yaml", "-o", "x.png"],
    ["slam", "carmen", "missing.log", "-o", "m.yaml"],
    ["robot", "show", "missing.yaml"],
    ["navigate", "lab_236", "--route", "no_route", "-o", "r"],
])
def test_missing_inputs_are_one_line(argv: list[str]) -> None:
    check(FAMILY, run_cli(argv), invalid=True, what=" ".join(argv))


@pytest.mark.parametrize("workers", ["0", "-2"])
def test_workers_below_one_are_refused_before_anything_runs(tmp_path: Path,
                                                             workers: str) -> None:
    outcome = run_cli(["experiments", "avoidance", "--workers", workers,
                       "-o", str(tmp_path / "runs")])
    check(FAMILY, outcome, invalid=True, what=f"--workers {workers}", names=["--workers"])
    assert not (tmp_path / "runs").exists()


def test_a_valid_command_still_runs(tmp_path: Path) -> None:
    outcome = run_cli(["map", "export", "lab_236", "-o", str(tmp_path / "m.yaml"),
                       "--resolution", "0.2", "--padding", "0"])
    check(FAMILY, outcome, invalid=False, what="map export lab_236")
    assert outcome.kind == "ok" and (tmp_path / "m.pgm").exists()


def test_a_huge_inflation_radius_is_bounded_by_the_map(tmp_path: Path) -> None:
    # The cost table once had (radius / resolution)^2 entries: 4e14 for 1e6 m.
    assert run_cli(["map", "export", "lab_236", "-o", str(tmp_path / "m.yaml"),
                    "--resolution", "0.2"]).kind == "ok"
    outcome = run_cli(["map", "show", str(tmp_path / "m.yaml"), "-o", str(tmp_path / "m.png"),
                       "--inflation-radius", "1e6"])
    check(FAMILY, outcome, invalid=False, what="--inflation-radius 1e6")
    assert outcome.kind == "ok"
