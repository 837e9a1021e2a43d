"""Hostile robot profiles: a clear one-line error naming the file and key, or a profile."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ackernav.robot.profile import load_profile
from tests.fuzz._harness import call, check, run_cli

FAMILY = "profile"
_BASE = Path(__file__).resolve().parents[2] / "src/ackernav/data/robots/hunter2.yaml"
NOT_NUMBERS: list[Any] = [math.nan, math.inf, -math.inf, "abc", True, None, [], {}, "1e-3x"]


def _base() -> dict[str, Any]:
    doc = yaml.safe_load(_BASE.read_text(encoding="utf-8"))
    assert isinstance(doc, dict)
    return doc


def _leaves(doc: dict[str, Any], prefix: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    out: list[tuple[str, ...]] = []
    for k, v in doc.items():
        if isinstance(v, dict):
            out += _leaves(v, (*prefix, k))
        elif isinstance(v, int | float) and not isinstance(v, bool):
            out.append((*prefix, k))
    return out


LEAVES = _leaves(_base())
#: Keys where null is a value (no central steering limit: the inner wheel's binds).
NULLABLE = {("max_central_steer_rad",)}


def _with(leaf: tuple[str, ...], value: Any) -> dict[str, Any]:
    doc = _base()
    node = doc
    for k in leaf[:-1]:
        node = node[k]
    node[leaf[-1]] = value
    return doc


def _load(tmp_path: Path, doc: Any) -> Any:
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return call(lambda: load_profile(path)), path


@pytest.mark.parametrize("leaf", LEAVES, ids=".".join)
def test_every_number_refuses_what_is_not_a_finite_number(tmp_path: Path,
                                                          leaf: tuple[str, ...]) -> None:
    for value in [*NOT_NUMBERS, -1e9, 1e300]:
        outcome, path = _load(tmp_path, _with(leaf, value))
        check(FAMILY, outcome, invalid=not (value is None and leaf in NULLABLE),
              what=f"{leaf} = {value!r}", names=[str(path)])
        assert outcome.kind != "error" or leaf[-1] in outcome.detail or "length_m" in \
            outcome.detail or "steer" in outcome.detail, outcome.detail


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(leaf=st.sampled_from(LEAVES),
       value=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(),
                       st.text(max_size=6), st.none()))
def test_any_value_in_any_key(tmp_path: Path, leaf: tuple[str, ...], value: Any) -> None:
    invalid = not (isinstance(value, int | float) and math.isfinite(value)) and not (
        value is None and leaf in NULLABLE)
    outcome, path = _load(tmp_path, _with(leaf, value))
    check(FAMILY, outcome, invalid=invalid, what=f"{leaf} = {value!r}", names=[str(path)])


@pytest.mark.parametrize("what, doc", [
    ("a missing key", {k: v for k, v in _base().items() if k != "wheelbase_m"}),
    ("an unknown key", {**_base(), "wheel_base_m": 0.65}),
    ("a section that is a number", {**_base(), "laser_mount": 3}),
    ("a list document", [1, 2, 3]),
    ("an empty document", None),
])
def test_damaged_profiles(tmp_path: Path, what: str, doc: Any) -> None:
    outcome, path = _load(tmp_path, doc)
    check(FAMILY, outcome, invalid=True, what=what, names=[str(path)])


def test_robot_show_of_a_bad_profile_is_one_line(tmp_path: Path) -> None:
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(_with(("wheelbase_m",), math.nan)), encoding="utf-8")
    check(FAMILY, run_cli(["robot", "show", str(path)]), invalid=True, what="robot show",
          names=["wheelbase_m"])
