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
