"""Hostile scene files: a clear one-line error naming the file, or a valid World."""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ackernav.world import load_scene
from tests.fuzz._harness import call, check, run_cli

FAMILY = "scene"


def base_scene() -> dict[str, Any]:
    """A small valid scene with every element kind."""
    return {
        "name": "fuzz",
        "bounds": [0, 0, 20, 10],
        "obstacles": [
            {"type": "box", "name": "b1", "center": [10, 8], "size_m": [2, 1], "yaw_rad": 0.3},
            {"type": "circle", "name": "tree", "center": [15, 2], "radius_m": 0.4},
            {"type": "polygon", "name": "hut", "points": [[1, 1], [3, 1], [3, 3], [1, 3]]},
            {"type": "wall", "name": "w", "points": [[0, 9.9], [20, 9.9]], "width_m": 0.2},
        ],
        "agents": [{"name": "p", "path": [[12, 2], [12, 6]], "speed_mps": 0.5}],
        "start": [6, 5, 0],
        "goals": {"g": [17, 5, 0]},
        "routes": {"r": {"start": [6, 5, 0], "goal": [17, 5, 0], "waypoints": [[12, 5]]}},
    }


#: Paths to number leaves of ``base_scene`` (keys and list indices).
NUMBER_LEAVES: list[tuple[Any, ...]] = [
    ("bounds", 0), ("bounds", 3), ("obstacles", 0, "center", 0), ("obstacles", 0, "size_m", 1),
    ("obstacles", 0, "yaw_rad"), ("obstacles", 1, "center", 1), ("obstacles", 1, "radius_m"),
    ("obstacles", 2, "points", 1, 0), ("obstacles", 3, "width_m"),
    ("obstacles", 3, "points", 0, 1), ("agents", 0, "speed_mps"), ("agents", 0, "path", 0, 0),
    ("start", 0), ("start", 2), ("goals", "g", 1), ("routes", "r", "start", 0),
    ("routes", "r", "waypoints", 0, 1),
]
#: Values no number field accepts.
NOT_NUMBERS: list[Any] = [math.nan, math.inf, -math.inf, "abc", "1,5", True, None, [], {},
                          [1, 2], "0x"]


def _set(doc: dict[str, Any], path: tuple[Any, ...], value: Any) -> dict[str, Any]:
    out = copy.deepcopy(doc)
    node: Any = out
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return out


def _load(tmp_path: Path, doc: Any, name: str = "scene.yaml") -> Any:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc) if not isinstance(doc, str) else doc, encoding="utf-8")
    return call(lambda: load_scene(path)), path


@pytest.mark.parametrize("leaf", NUMBER_LEAVES, ids=lambda p: ".".join(map(str, p)))
def test_a_number_leaf_refuses_what_is_not_a_finite_number(tmp_path: Path,
                                                           leaf: tuple[Any, ...]) -> None:
    for value in NOT_NUMBERS:
        outcome, path = _load(tmp_path, _set(base_scene(), leaf, value))
        check(FAMILY, outcome, invalid=True, what=f"{leaf} = {value!r}", names=[str(path)])


#: Whole sections or elements replaced by something of the wrong shape, and limits.
STRUCTURAL: list[tuple[str, Any, bool]] = [
    ("obstacles: 5", {"obstacles": 5}, True),
    ("obstacles: a string", {"obstacles": "box"}, True),
    ("an obstacle that is a list", {"obstacles": [[1, 2]]}, True),
    ("an obstacle with no type", {"obstacles": [{"center": [1, 1], "radius_m": 1}]}, True),
    ("a type that is a list", {"obstacles": [{"type": ["box"], "center": [1, 1]}]}, True),
    ("radius 0", {"obstacles": [{"type": "circle", "center": [5, 5], "radius_m": 0}]}, True),
    ("radius -1", {"obstacles": [{"type": "circle", "center": [5, 5], "radius_m": -1}]}, True),
    ("a huge radius", {"obstacles": [{"type": "circle", "center": [5, 5], "radius_m": 1e300}]},
     True),
    ("a polygon of 2 points", {"obstacles": [{"type": "polygon", "points": [[0, 0], [1, 1]]}]},
     True),
    ("a bow-tie polygon", {"obstacles": [{"type": "polygon",
                                          "points": [[1, 1], [3, 3], [3, 1], [1, 3]]}]}, True),
    ("a point of 3 numbers", {"obstacles": [{"type": "polygon",
                                             "points": [[1, 1, 1], [2, 1, 1], [2, 2, 1]]}]}, True),
    ("a wall of one point", {"obstacles": [{"type": "wall", "points": [[1, 1]],
                                            "width_m": 0.2}]}, True),
    ("bounds of 3 numbers", {"bounds": [0, 0, 20]}, True),
    ("bounds inverted", {"bounds": [20, 10, 0, 0]}, True),
    ("bounds a string", {"bounds": "0,0,20,10"}, True),
    ("bounds +-1e5 (kept: only a map of it is refused)", {"bounds": [-1e5, -1e5, 1e5, 1e5]},
     False),
    ("goals a list", {"goals": [[1, 2, 0]]}, True),
    ("routes a number", {"routes": 3}, True),
    ("a route without a goal", {"routes": {"r": {"start": [6, 5, 0]}}}, True),
    ("a pose of 2 numbers", {"start": [6, 5]}, True),
    ("a pose of strings", {"start": ["6", "5", "0"]}, True),
    ("a row of 10^9 slots", {"parking_rows": [{"origin": [1, 5, 0], "side": "left",
                                               "n_slots": 10**9, "slot_length_m": 2,
                                               "slot_depth_m": 1}]}, True),
    ("a row of -1 slots", {"parking_rows": [{"origin": [1, 5, 0], "side": "left",
                                             "n_slots": -1, "slot_length_m": 2,
                                             "slot_depth_m": 1}]}, True),
    ("an agent of one point", {"agents": [{"path": [[1, 1]], "speed_mps": 1}]}, True),
    ("a negative agent speed", {"agents": [{"path": [[1, 1], [2, 2]], "speed_mps": -1}]}, True),
    ("an unknown top-level key", {"obstacle": []}, True),
    ("a duplicate obstacle name", {"obstacles": [
        {"type": "circle", "name": "t", "center": [15, 2], "radius_m": 0.4},
        {"type": "circle", "name": "t", "center": [16, 2], "radius_m": 0.4}]}, True),
]


@pytest.mark.parametrize("what, change, invalid", STRUCTURAL, ids=[s[0] for s in STRUCTURAL])
def test_structural_damage(tmp_path: Path, what: str, change: dict[str, Any],
                           invalid: bool) -> None:
    doc = base_scene()
    doc.update(change)
    outcome, path = _load(tmp_path, doc)
    check(FAMILY, outcome, invalid=invalid, what=what, names=[str(path)])


RAW_TEXT: list[tuple[str, str | bytes]] = [
    ("empty file", ""), ("a bare number", "42\n"), ("a list", "- 1\n- 2\n"),
    ("tabs", "name:\tx\n\tbounds: [0,0,1,1]\n"), ("unclosed flow", "bounds: [0, 0, 1\n"),
    ("a duplicate key", "name: a\nname: b\nbounds: [0, 0, 1, 1]\n"),
    ("an unhashable key", "? [1, 2]\n: 3\n"),
    ("deep nesting", "a: " + "[" * 5000 + "]" * 5000 + "\n"),
    ("an alias bomb", "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1]\nb: &b [*a, *a, *a, *a, *a, *a, *a]\n"
                      "c: &c [*b, *b, *b, *b, *b, *b, *b]\nd: &d [*c, *c, *c, *c, *c, *c]\n"
                      "obstacles: [*d, *d, *d, *d, *d, *d, *d, *d]\n"),
    ("a python tag", "name: !!python/object/apply:os.system ['true']\n"),
    ("latin-1 bytes", b"name: caf\xe9\n"), ("utf-16", "name: a\n".encode("utf-16")),
    ("a NUL byte", "name: a\x00b\n"), ("binary junk", bytes(range(256))),
]


@pytest.mark.parametrize("what, text", RAW_TEXT, ids=[r[0] for r in RAW_TEXT])
def test_raw_text_that_is_not_a_scene(tmp_path: Path, what: str, text: str | bytes) -> None:
    path = tmp_path / "scene.yaml"
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    check(FAMILY, call(lambda: load_scene(path)), invalid=True, what=what, names=[str(path)])


_hostile = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**30, 10**30),
    st.text(max_size=8), st.none(), st.booleans(), st.lists(st.floats(-1e6, 1e6), max_size=4),
    st.sampled_from(NOT_NUMBERS))


@settings(max_examples=120, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(leaf=st.sampled_from(NUMBER_LEAVES), value=_hostile)
def test_any_value_at_any_number_leaf(tmp_path: Path, leaf: tuple[Any, ...], value: Any) -> None:
    invalid = not (isinstance(value, int | float) and not isinstance(value, bool)
                   and math.isfinite(value))
    outcome, path = _load(tmp_path, _set(base_scene(), leaf, value))
    check(FAMILY, outcome, invalid=invalid, what=f"{leaf} = {value!r}", names=[str(path)])


@pytest.mark.parametrize("argv_tail, invalid", [
    (["--resolution", "0.0005"], True),   # 4e8 cells: refused before allocating
    (["--resolution", "0.5"], False),
])
def test_map_export_of_a_scene_file(tmp_path: Path, argv_tail: list[str], invalid: bool) -> None:
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(base_scene()), encoding="utf-8")
    outcome = run_cli(["map", "export", str(path), "-o", str(tmp_path / "m.yaml"), *argv_tail])
    check(FAMILY, outcome, invalid=invalid, what=" ".join(argv_tail), names=["limit"])


def test_a_map_of_huge_bounds_is_refused_before_allocating(tmp_path: Path) -> None:
    doc = base_scene()
    doc["bounds"] = [-1e5, -1e5, 1e5, 1e5]
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    outcome = run_cli(["map", "export", str(path), "-o", str(tmp_path / "m.yaml")])
    check(FAMILY, outcome, invalid=True, what="bounds +-1e5", names=["exceeds the limit"])
