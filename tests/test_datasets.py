"""The datasets folder: the repository's data/, $ACKERNAV_DATA, a clear error for a missing
file, and every file there described (source, licence, size, sha256) by its SOURCE.txt."""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

import pytest

from ackernav.datasets import ENV_VAR, data_dir, dataset
from ackernav.errors import ConfigError

_REPO_DATA = Path(__file__).resolve().parents[1] / "data"


def _entries(source: Path) -> dict[str, dict[str, str]]:
    """``file:`` blocks of a SOURCE.txt: name -> {size_bytes, sha256, ...}."""
    entries: dict[str, dict[str, str]] = {}
    current: dict[str, str] = {}
    for line in source.read_text().splitlines():
        if m := re.fullmatch(r"file: (\S+)", line):
            current = entries.setdefault(m.group(1), {})
        elif m := re.fullmatch(r"  (\w+): (\S+)", line):
            current[m.group(1)] = m.group(2)
    return entries


def test_default_is_the_repository_data_folder(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(ENV_VAR, raising=False)
    assert data_dir() == _REPO_DATA
    assert dataset("slam/intel/intel.g2o") == _REPO_DATA / "slam" / "intel" / "intel.g2o"


def test_environment_variable_overrides(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "osm").mkdir()
    (tmp_path / "osm" / "x.pbf").write_bytes(b"")
    monkeypatch.setenv(ENV_VAR, str(tmp_path))
    assert data_dir() == tmp_path
    assert dataset("osm/x.pbf") == tmp_path / "osm" / "x.pbf"
    with pytest.raises(ConfigError, match=r"osm/y\.pbf not found.*searched \$ACKERNAV_DATA"):
        dataset("osm/y.pbf")


def test_missing_file_names_it_and_the_remedy(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(ENV_VAR, raising=False)
    with pytest.raises(ConfigError, match=r"slam/none\.log not found") as info:
        dataset("slam/none.log")
    assert "ACKERNAV_DATA" in str(info.value) and "data/" in str(info.value)


def test_every_file_is_described_by_its_source_txt() -> None:
    files = [p for p in _REPO_DATA.rglob("*") if p.is_file()]
    assert files
    for path in files:
        source = path.parent / "SOURCE.txt"
        assert source.is_file(), f"{path} has no SOURCE.txt beside it"
        if path.name == "SOURCE.txt":
            text = path.read_text()
            for key in ("DATASET:", "SOURCE:", "LICENCE:", "USED BY:"):
                assert key in text, f"{path}: no {key} line"
            continue
        entry = _entries(source).get(path.name)
        assert entry is not None, f"{source} does not list {path.name}"
        data = path.read_bytes()
        assert int(entry["size_bytes"]) == len(data), path
        assert entry["sha256"] == hashlib.sha256(data).hexdigest(), path
