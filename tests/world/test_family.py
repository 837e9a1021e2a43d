"""Family files: distributions, their checks (each error names the file and the key) and the
seeded generator."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ackernav.errors import ConfigError
from ackernav.world.family import (
    Choice,
    IntRange,
    KeySpec,
    Uniform,
    family_rng,
    length_key,
    parse_family,
)
from ackernav.world.generate import load_family

_SCHEMAS = {"toy": {"slot_length_m": length_key([1.45, 2.6], hi=20.0),
                    "count": KeySpec("int", [0, 3], lo=0, hi=10),
                    "kerb": KeySpec("choice", {"wall": 1, "none": 1}, choices=("wall", "none"))}}


def _parse(data: dict[str, object]) -> object:
    return parse_family({"generator": "toy", **data}, "fam.yaml", _SCHEMAS, "fam")


def test_defaults_and_forms() -> None:
    fam = parse_family({"generator": "toy", "count": 2, "kerb": "wall"}, "fam.yaml", _SCHEMAS,
                       "fam")
    assert fam.name == "fam" and fam.generator == "toy"
    assert fam.params["slot_length_m"] == Uniform(1.45, 2.6)
    assert fam.params["count"] == IntRange(2, 2)
    assert fam.params["kerb"] == Choice(("wall",), (1.0,))
    listed = _parse({"kerb": ["wall", "none"]})
    assert listed.params["kerb"] == Choice(("wall", "none"), (1.0, 1.0))  # type: ignore[attr-defined]
    assert fam.to_mapping()["slot_length_m"] == [1.45, 2.6]


@pytest.mark.parametrize(("data", "match"), [
    ({"slot_lenght_m": [1, 2]}, r"fam\.yaml: slot_lenght_m: unknown key"),
    ({"slot_length_m": [2.6, 1.45]}, r"fam\.yaml: slot_length_m: min 2\.6 is above max 1\.45"),
    ({"slot_length_m": [-1.0, 2.0]}, r"fam\.yaml: slot_length_m: -1 is out of range; allowed: > 0"),
    ({"slot_length_m": 0.0}, r"fam\.yaml: slot_length_m: 0 is out of range"),
    ({"slot_length_m": "long"}, r"fam\.yaml: slot_length_m: expected a number or \[min, max\]"),
    ({"slot_length_m": [1, 2, 3]}, r"slot_length_m: expected a number"),
    ({"slot_length_m": True}, r"slot_length_m: expected a number"),
    ({"count": [0.5, 2]}, r"fam\.yaml: count: expected a whole number"),
    ({"count": [0, 11]}, r"count: 11 is out of range; allowed: >= 0 and <= 10"),
    ({"kerb": "brick"}, r"fam\.yaml: kerb: 'brick' is not allowed; one of wall, none"),
    ({"kerb": {"wall": -1}}, r"fam\.yaml: kerb\.wall: weight must be a number >= 0"),
    ({"kerb": {"wall": 0, "none": 0}}, r"fam\.yaml: kerb: every weight is 0"),
    ({"kerb": []}, r"fam\.yaml: kerb: expected a name"),
    ({"name": ""}, r"fam\.yaml: name: expected a non-empty text"),
])
def test_bad_values_name_the_file_and_key(data: dict[str, object], match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        _parse(data)


def test_bad_generator_and_document() -> None:
    with pytest.raises(ConfigError, match=r"fam\.yaml: generator: expected one of toy"):
        parse_family({"generator": "moon"}, "fam.yaml", _SCHEMAS, "fam")
    with pytest.raises(ConfigError, match=r"fam\.yaml: a family file must be a mapping"):
        parse_family([1, 2], "fam.yaml", _SCHEMAS, "fam")


def test_draws_stay_in_range_and_follow_weights() -> None:
    rng = np.random.default_rng(0)
    u = Uniform(1.45, 2.6)
    xs = [u.sample(rng) for _ in range(500)]
    assert min(xs) >= 1.45 and max(xs) <= 2.6 and max(xs) - min(xs) > 1.0
    i = IntRange(0, 3)
    assert {i.sample(rng) for _ in range(200)} == {0, 1, 2, 3}
    c = Choice(("a", "b"), (3.0, 0.0))
    assert {c.sample(rng) for _ in range(50)} == {"a"}


def test_family_rng_depends_on_name_and_seed_only() -> None:
    a = family_rng("street", 3).random(4)
    assert np.array_equal(a, family_rng("street", 3).random(4))
    assert not np.array_equal(a, family_rng("street", 4).random(4))
    assert not np.array_equal(a, family_rng("streets", 3).random(4))
    with pytest.raises(ConfigError, match="--seed"):
        family_rng("street", -1)


def test_family_files_by_path(tmp_path: Path) -> None:
    path = tmp_path / "mine.yaml"
    path.write_text("generator: parallel\nslot_length_m: [1.8, 2.0]\nkerb: wall\n")
    fam = load_family(path)
    assert fam.name == "mine" and fam.source == str(path)
    assert fam.params["slot_length_m"] == Uniform(1.8, 2.0)
    bad = tmp_path / "bad.yaml"
    bad.write_text("generator: parallel\nslot_length_m: [2.6, 1.45]\n")
    with pytest.raises(ConfigError, match=rf"{bad}: slot_length_m: min 2\.6 is above max"):
        load_family(bad)
    with pytest.raises(ConfigError, match="no such family file; built-in families: "
                                          "bay_car_park, corridor"):
        load_family(tmp_path / "missing.yaml")
