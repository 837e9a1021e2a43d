"""JSON-lines files survive a kill mid-write: a torn last line is cut before appending."""

from __future__ import annotations

from pathlib import Path

from ackernav.io import append_jsonl, read_jsonl, repair_jsonl


def test_repair_cuts_only_a_torn_last_line(tmp_path: Path) -> None:
    path = tmp_path / "r.jsonl"
    assert repair_jsonl(path) == 0                      # no file: nothing to do
    append_jsonl(path, {"a": 1})
    whole = path.read_bytes()
    assert repair_jsonl(path) == 0 and path.read_bytes() == whole
    path.write_bytes(whole + b'{"a": 2, "b')
    assert repair_jsonl(path) == len(b'{"a": 2, "b')
    assert path.read_bytes() == whole
    append_jsonl(path, {"a": 3})
    assert read_jsonl(path) == [{"a": 1}, {"a": 3}]


def test_repair_of_a_file_with_only_a_torn_line_empties_it(tmp_path: Path) -> None:
    path = tmp_path / "r.jsonl"
    path.write_bytes(b'{"a": ')
    assert repair_jsonl(path) == 6 and path.read_bytes() == b""
