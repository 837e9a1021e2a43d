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
