"""Hostile Nav2 map files (YAML and PGM image): a clear error naming the file, or a grid."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ackernav.maps.mapfile import load_map
from tests.fuzz._harness import call, check, run_cli

FAMILY = "map"
GOOD = {"image": "m.pgm", "mode": "trinary", "resolution": 0.05, "origin": [-1.0, 2.0, 0.0],
        "negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196}
PGM = b"P5\n# ok\n4 3\n255\n" + bytes([0, 254, 205, 0] * 3)


def _files(tmp_path: Path, doc: Any, image: bytes = PGM) -> Path:
    (tmp_path / "m.pgm").write_bytes(image)
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(doc) if not isinstance(doc, str) else doc, encoding="utf-8")
    return path


YAML_CASES: list[tuple[str, Any]] = [
    *[(f"{key} = {value!r}", {**GOOD, key: value})
      for key in ("resolution", "occupied_thresh", "free_thresh")
      for value in (math.nan, math.inf, -1.0, 0.0 if key == "resolution" else 2.0, "x", None,
                    [0.1])],
    *[(f"origin = {value!r}", {**GOOD, "origin": value})
      for value in ([math.nan, 0, 0], [0, math.inf, 0], [0, 0, -math.inf], [0, 0], "0,0,0",
                    [0, 0, "a"], [True, 0, 0], None)],
    *[(f"negate = {value!r}", {**GOOD, "negate": value}) for value in (2, -1, "yes", 0.5, None)],
    *[(f"mode = {value!r}", {**GOOD, "mode": value}) for value in ("tri", 3, None, ["raw"])],
    *[(f"image = {value!r}", {**GOOD, "image": value})
      for value in ("", "missing.pgm", 5, None, ".", "/dev/null")],
    ("free above occupied", {**GOOD, "free_thresh": 0.9}),
    ("a list document", [1, 2]), ("not YAML", "image: [m.pgm\n"),
    ("a duplicate key", "image: m.pgm\nimage: n.pgm\n"),
]


@pytest.mark.parametrize("what, doc", YAML_CASES, ids=[c[0] for c in YAML_CASES])
def test_a_damaged_map_yaml(tmp_path: Path, what: str, doc: Any) -> None:
    path = _files(tmp_path, doc)
    check(FAMILY, call(lambda: load_map(path)), invalid=True, what=what, names=[str(path)])


IMAGE_CASES: list[tuple[str, bytes]] = [
    ("empty", b""), ("only magic", b"P5"), ("P6 truncated", b"P6\n2 1\n255\n\x00\x00\x00"),
    ("zero width", b"P5\n0 3\n255\n"), ("negative height", b"P5\n4 -3\n255\n"),
    ("maxval 0", b"P5\n4 3\n0\n" + bytes(12)), ("maxval 70000", b"P5\n4 3\n70000\n" + bytes(24)),
    ("short body", b"P5\n4 3\n255\n" + bytes(5)), ("text size", b"P5\nfour 3\n255\n"),
    ("10^6 x 10^6 header", b"P5\n1000000 1000000\n255\n" + bytes(16)),
    ("ascii with junk", b"P2\n2 1\n255\n1 x\n"), ("ascii short", b"P2\n2 2\n255\n1 2\n"),
    ("a comment forever", b"P5\n#" + b"x" * 10000),
    ("not an image at all", b"\x89PNG\r\n\x1a\n" + bytes(20)), ("random", bytes(range(256))),
]


@pytest.mark.parametrize("what, image", IMAGE_CASES, ids=[c[0] for c in IMAGE_CASES])
def test_a_damaged_image(tmp_path: Path, what: str, image: bytes) -> None:
    path = _files(tmp_path, GOOD, image)
    check(FAMILY, call(lambda: load_map(path)), invalid=True, what=what,
          names=[str(tmp_path / "m.pgm"), str(path)])


@settings(max_examples=80, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(header=st.tuples(st.sampled_from([b"P5", b"P2", b"P4", b"p5", b""]),
                        st.integers(-5, 10**7), st.integers(-5, 10**7),
                        st.integers(-1, 70000)),
       body=st.binary(max_size=64))
def test_any_pgm_header_and_body(tmp_path: Path, header: tuple[bytes, int, int, int],
                                 body: bytes) -> None:
    magic, w, h, maxval = header
    image = magic + f"\n{w} {h}\n{maxval}\n".encode() + body
    path = _files(tmp_path, GOOD, image)
    check(FAMILY, call(lambda: load_map(path)), invalid=False, what=repr(image[:40]),
          names=[str(tmp_path / "m.pgm"), str(path)])


def test_map_show_of_a_nan_origin_is_one_line(tmp_path: Path) -> None:
    path = _files(tmp_path, {**GOOD, "origin": [math.nan, 0.0, 0.0]})
    outcome = run_cli(["map", "show", str(path), "-o", str(tmp_path / "m.png")])
    check(FAMILY, outcome, invalid=True, what="map show, NaN origin", names=["origin"])
