"""YAML files: clear one-line errors for bad encodings, duplicate keys and syntax; numbers
written as ``1e-3`` are numbers."""

from __future__ import annotations

from pathlib import Path

import pytest

from ackernav.config import load_yaml, parse_yaml
from ackernav.errors import ConfigError


def test_exponent_numbers_are_numbers() -> None:
    doc = parse_yaml("a: 1e-3\nb: 1.0e308\nc: -2E5\nd: 3\ne: e5\nf: '1e-3'\n", "x.yaml")
    assert doc == {"a": 0.001, "b": 1e308, "c": -200000.0, "d": 3, "e": "e5", "f": "1e-3"}


def test_a_duplicate_key_is_an_error_naming_both_lines() -> None:
    with pytest.raises(ConfigError) as err:
        parse_yaml("name: a\nbounds: [0, 0, 1, 1]\nname: b\n", "scene.yaml")
    msg = str(err.value)
    assert msg == ("scene.yaml: not valid YAML: line 3, column 1: duplicate key 'name' "
                   "(lines 1 and 3)")
    with pytest.raises(ConfigError, match="duplicate key 'x'"):
        parse_yaml("outer:\n  x: 1\n  x: 2\n", "nested.yaml")


@pytest.mark.parametrize("data", [b"\xff\xfe\x00garbage\x9c", "name: a\n".encode("utf-16")])
def test_a_file_that_is_not_utf8_is_a_clear_error(tmp_path: Path, data: bytes) -> None:
    path = tmp_path / "scene.yaml"
    path.write_bytes(data)
    with pytest.raises(ConfigError, match=r"scene\.yaml: not UTF-8 text") as err:
        load_yaml(path)
    assert "\n" not in str(err.value)


def test_missing_folder_and_syntax_errors_are_one_line(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="file not found"):
        load_yaml(tmp_path / "nope.yaml")
    with pytest.raises(ConfigError, match="is a folder"):
        load_yaml(tmp_path)
    bad = tmp_path / "bad.yaml"
    bad.write_text("a: [1, 2\n")
    with pytest.raises(ConfigError) as err:
        load_yaml(bad)
    assert "\n" not in str(err.value) and "line 2" in str(err.value)


def test_non_finite_numbers_are_refused_unless_the_default_is_infinite() -> None:
    import math
    from dataclasses import dataclass

    from ackernav.config import from_mapping, opt

    @dataclass(frozen=True)
    class Opts:
        gain: float = opt(1.0)
        limit_m: float = opt(math.inf, gt=0.0)
        point: tuple[float, float] = (0.0, 0.0)

    for data, key in [({"gain": math.nan}, "gain"), ({"gain": -math.inf}, "gain"),
                      ({"point": [0.0, math.inf]}, r"point\[1\]"),
                      ({"limit_m": math.nan}, "limit_m")]:
        with pytest.raises(ConfigError, match=f"o.yaml: {key}: expected a finite number"):
            from_mapping(Opts, data, source="o.yaml")
    assert from_mapping(Opts, {"limit_m": math.inf}).limit_m == math.inf
    assert from_mapping(Opts, {"point": [1, 2.5]}).point == (1.0, 2.5)


def test_the_lean_builder_reads_what_the_safe_loader_reads() -> None:
    import yaml

    text = ("a: &x {p: 1, q: [1.5, -2, 0x1f, 1_000, .inf, ~, yes, 'no', 2001-12-14]}\n"
            "b:\n  <<: *x\n  q: 3\nc: [*x, *x]\nd: !!set {k}\ne: !!binary aGk=\n")
    ours, theirs = parse_yaml(text, "t.yaml"), yaml.safe_load(text)
    assert ours == theirs
    assert ours["c"][0] is ours["c"][1]  # an alias is shared, not copied
    with pytest.raises(ConfigError, match="unhashable key"):
        parse_yaml("? [1]\n: 2\n", "t.yaml")
