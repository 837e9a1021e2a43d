"""Poses and boxes with negative numbers are values, not options, without ``=``."""

from __future__ import annotations

import pytest

from ackernav.cli import build_parser


@pytest.mark.parametrize("value", ["-2,3,0", "-60,12,0", "-.5,1e-3,-1e2", "-1", "-0.25"])
def test_a_negative_pose_is_a_value(value: str) -> None:
    args = build_parser().parse_args(["navigate", "justice_park", "--start", value,
                                      "--route", "route4", "-o", "run"])
    assert args.start == value


def test_a_negative_bbox_is_a_value() -> None:
    args = build_parser().parse_args(["osm", "import", "x.osm", "-o", "y.yaml",
                                      "--bbox", "-33.9,18.4,-33.8,18.5"])
    assert args.bbox == "-33.9,18.4,-33.8,18.5"


def test_an_unknown_option_is_still_an_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        build_parser().parse_args(["navigate", "justice_park", "--route", "route4",
                                   "-o", "run", "-x2"])
    assert "unrecognized arguments: -x2" in capsys.readouterr().err
