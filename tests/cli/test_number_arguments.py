"""Counts, distances and durations refuse negative values instead of reading them as
"all"."""

from __future__ import annotations

import pytest

from ackernav.cli import build_parser


@pytest.mark.parametrize("argv", [
    ["slam", "carmen", "x.log", "-o", "m.yaml", "--scans", "-1"],
    ["slam", "bag", "x.bag", "-o", "m.yaml", "--duration", "-5"],
    ["map", "build", "public_parking", "-o", "m.yaml", "--distance", "-3"],
    ["map", "build", "public_parking", "-o", "m.yaml", "--distance", "inf"],
    ["bench", "sim", "--duration-s", "0"],
    ["can", "monitor", "can0", "--duration", "-1"],
])
def test_negative_counts_and_durations_are_refused(
        argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_:
        build_parser().parse_args(argv)
    assert exit_.value.code == 2
    assert "must be" in capsys.readouterr().err


def test_zero_still_means_all() -> None:
    args = build_parser().parse_args(["slam", "carmen", "x.log", "-o", "m.yaml",
                                      "--scans", "0"])
    assert args.scans == 0


@pytest.mark.parametrize("argv, message", [
    (["plan", "s", "--start", "0,0,0", "--goal", "1,0,0", "--resolution", "-0.05"], "> 0"),
    (["plan", "s", "--start", "0,0,0", "--goal", "1,0,0", "--resolution", "nan"], "> 0"),
    (["map", "export", "s", "-o", "m.yaml", "--padding", "-1"], ">= 0"),
    (["osm", "import", "x.pbf", "-o", "s.yaml", "--scale", "0"], "> 0"),
    (["osm", "import", "x.pbf", "-o", "s.yaml", "--tree-radius", "inf"], "> 0"),
    (["scenario", "show", "s", "-o", "s.png", "--dpi", "100000"], "1..1200"),
    (["navigate", "s", "--goal", "1,1,0", "-o", "r", "--seed", "-1"], ">= 0"),
    (["navigate", "s", "--goal", "1,1,0", "-o", "r", "--max-time-s", "-5"], "> 0"),
    (["localize", "s", "-o", "r", "--max-scans", "-2"], ">= 0"),
    (["--max-grid-cells", "0", "scenarios"], ">= 1"),
    (["--max-obstacles", "many", "scenarios"], "whole number"),
])
def test_option_ranges_are_checked_by_the_parser(
        argv: list[str], message: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_:
        build_parser().parse_args(argv)
    assert exit_.value.code == 2
    assert message in capsys.readouterr().err.splitlines()[-1]


def test_the_size_limits_are_raised_for_one_command_only() -> None:
    import os

    from ackernav.cli import main

    assert main(["--max-grid-cells", "2e9", "--max-obstacles", "1000000", "scenarios"]) == 0
    assert "ACKERNAV_MAX_GRID_CELLS" not in os.environ
