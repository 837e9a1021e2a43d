"""TPCAP case files: parse, round trip, scale, scene, and one-line errors for bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ackernav.errors import ConfigError
from ackernav.interop.tpcap import (
    REGION_MARGIN_M,
    TpcapCase,
    case_to_world,
    format_case,
    parse_case,
    read_case,
    write_case,
)


def small_case() -> TpcapCase:
    """A generated case: two boxes beside a gap, start and goal outside them."""
    a = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 2.0], [0.0, 2.0]])
    b = np.array([[9.0, 0.0], [13.0, 0.0], [11.0, 1.0], [13.0, 2.0], [9.0, 2.0]])  # concave
    return TpcapCase("Case99", np.array([2.0, 5.0, 0.1]), np.array([6.5, 1.0, 0.0]), (a, b))


def test_round_trip_and_region(tmp_path: Path) -> None:
    case = small_case()
    f = tmp_path / "Case99.csv"
    write_case(case, f)
    back = read_case(f)
    assert back.name == "Case99"
    assert np.allclose(back.start, case.start) and np.allclose(back.goal, case.goal)
    assert [p.shape for p in back.polygons] == [(4, 2), (5, 2)]
    assert np.allclose(back.polygons[1], case.polygons[1])
    assert back.region == (2.0 - REGION_MARGIN_M, 1.0 - REGION_MARGIN_M, 6.5 + REGION_MARGIN_M,
                           5.0 + REGION_MARGIN_M)


def test_crlf_single_line_like_the_published_files() -> None:
    text = format_case(small_case()).strip() + "\r\n"
    case = parse_case(text, "x.csv")
    assert len(case.polygons) == 2


def test_scaled_shrinks_lengths_not_angles() -> None:
    case = small_case().scaled(0.5)
    assert np.allclose(case.start, [1.0, 2.5, 0.1])
    assert np.allclose(case.polygons[0][2], [2.0, 1.0])
    assert case.region_margin_m == pytest.approx(REGION_MARGIN_M * 0.5)
    assert case.scale == 0.5
    with pytest.raises(ConfigError, match="--scale"):
        small_case().scaled(0.0)


def test_scene_has_polygons_start_and_goal() -> None:
    w = case_to_world(small_case())
    assert len(w.obstacles) == 2 and w.obstacles[1].geometry.area == pytest.approx(6.0)
    assert w.start is not None and w.start.x == 2.0
    assert w.goals["goal"].x == 6.5
    assert w.routes["tpcap"].goal.x == 6.5
    assert w.bounds[0] <= -6.0 and w.bounds[2] >= 14.5


def _vals(case: TpcapCase) -> list[str]:
    return format_case(case).strip().split(",")


@pytest.mark.parametrize(("edit", "match"), [
    (lambda v: v[:5], "at least 7"),
    (lambda v: [*v[:6], "2.5", *v[7:]], "value #7"),
    (lambda v: [*v[:6], "3", *v[7:]], "value #7 says 3 obstacles|vertex count"),
    (lambda v: [*v, "1.0"], "even number"),
    (lambda v: [*v, "1.0", "2.0"], "add up to 9 vertices"),
    (lambda v: [*v[:7], "2", *v[8:]], r"value #8 \(vertex count of obstacle 1\)"),
    (lambda v: [*v[:3], "nan", *v[4:]], "value #4 is nan"),
    (lambda v: [*v[:2], "abc", *v[3:]], "value #3 'abc' is not a number"),
    (lambda v: ["1.0", "1.0", *v[2:]], r"start \(values #1-#2"),
])
def test_bad_input_names_file_and_position(edit, match) -> None:  # type: ignore[no-untyped-def]
    text = ",".join(edit(_vals(small_case())))
    with pytest.raises(ConfigError, match=match) as info:
        parse_case(text, "bad/Case5.csv")
    assert str(info.value).startswith("bad/Case5.csv:")
    assert "\n" not in str(info.value)


def test_missing_file_is_one_line(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="no such TPCAP case file"):
        read_case(tmp_path / "nope.csv")
