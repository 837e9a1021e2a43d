"""Hostile bags and OpenStreetMap files: a clear one-line error naming the file, or a result."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ackernav.datasets import dataset
from ackernav.interop.osm import import_osm
from tests.fuzz._harness import call, check, run_cli

BAG = dataset("bags/pioneer3dx_bham_lgfloor2/lgfloor2.bag")
PBF = dataset("osm/liechtenstein/liechtenstein-2013-08-03.osm.pbf")


def _bag_bytes() -> bytes:
    return Path(BAG).read_bytes()


BAGS: list[tuple[str, str, bytes]] = [
    ("empty .bag", "x.bag", b""), ("junk .bag", "x.bag", bytes(range(256)) * 4),
    ("a bag cut at 1 kB", "x.bag", b""), ("a bag cut at half", "x.bag", b""),
    ("a bag with a flipped header", "x.bag", b""),
    ("an .mcap without metadata", "x.mcap", b"\x89MCAP0\r\n" + bytes(64)),
    ("a text file", "x.bag", b"#ROSBAG V2.0\nnot really\n"),
    ("an unknown suffix", "x.bin", b"data"),
]


@pytest.mark.parametrize("what, name, data", BAGS, ids=[b[0] for b in BAGS])
def test_bag_info_of_a_damaged_bag(tmp_path: Path, what: str, name: str, data: bytes) -> None:
    whole = _bag_bytes()
    data = {"a bag cut at 1 kB": whole[:1024], "a bag cut at half": whole[:len(whole) // 2],
            "a bag with a flipped header": whole[:13] + bytes(64) + whole[77:4096]}.get(what, data)
    path = tmp_path / name
    path.write_bytes(data)
    # A ROS 1 bag cut in half still has its first chunks: reading them is a valid result.
    check("bag", run_cli(["bag", "info", str(path), "--json"]), invalid=what != "a bag cut at "
          "half", what=what, names=[str(path)])


def test_slam_bag_of_a_missing_topic_is_one_line(tmp_path: Path) -> None:
    outcome = run_cli(["slam", "bag", str(BAG), "-o", str(tmp_path / "m.yaml"),
                       "--scan", "/nope"])
    check("bag", outcome, invalid=True, what="missing topic", names=["/nope"])


OSM_TEXT: list[tuple[str, str, bytes]] = [
    ("empty .osm", "x.osm", b""), ("junk .osm", "x.osm", bytes(range(256))),
    ("junk .pbf", "x.osm.pbf", bytes(range(256)) * 8), ("not XML", "x.osm", b"<osm><node"),
    ("no nodes", "x.osm", b"<?xml version='1.0'?><osm version='0.6'></osm>"),
    ("a node at lat 1000", "x.osm", b"<?xml version='1.0'?><osm version='0.6'>"
                                    b"<node id='1' lat='1000' lon='0'/></osm>"),
    ("a node at NaN", "x.osm", b"<?xml version='1.0'?><osm version='0.6'>"
                               b"<node id='1' lat='nan' lon='nan'/></osm>"),
    ("a way of missing nodes", "x.osm", b"<?xml version='1.0'?><osm version='0.6'>"
                                        b"<node id='1' lat='47.1' lon='9.5'/>"
                                        b"<way id='2'><nd ref='7'/><nd ref='8'/>"
                                        b"<tag k='barrier' v='wall'/></way></osm>"),
    ("a pbf cut in half", "x.osm.pbf", b""),
    ("a folder", "dir.osm", b""),
]


@pytest.mark.parametrize("what, name, data", OSM_TEXT, ids=[c[0] for c in OSM_TEXT])
def test_osm_import_of_a_damaged_file(tmp_path: Path, what: str, name: str, data: bytes) -> None:
    path = tmp_path / name
    if what == "a folder":
        path.mkdir()
    else:
        if what == "a pbf cut in half":
            whole = Path(PBF).read_bytes()
            data = whole[:len(whole) // 2]
        path.write_bytes(data)
    outcome = call(lambda: import_osm(path))
    check("osm", outcome, invalid=True, what=what, names=[str(path)])


@pytest.mark.parametrize("bbox, invalid", [
    ("1,2,3", True), ("a,b,c,d", True), ("nan,9.5,47.2,9.6", True), ("47.1,9.5,inf,9.6", True),
    ("-91,9.5,47.2,9.6", True), ("47.1,9.5,47.1,9.6", True),
    ("-33.9,18.4,-33.8,18.5", True),      # valid box, nothing of the file inside
    ("47.1335,9.5225,47.1325,9.5215", False),  # swapped: normalised, and said so
])
def test_osm_import_bbox_values(tmp_path: Path, bbox: str, invalid: bool) -> None:
    outcome = run_cli(["osm", "import", str(PBF), "-o", str(tmp_path / "s.yaml"),
                       "--bbox", bbox])
    check("osm", outcome, invalid=invalid, what=f"--bbox {bbox}", names=["bbox", str(PBF)])


def test_osm_import_of_a_whole_extract_is_refused_up_front(tmp_path: Path) -> None:
    outcome = run_cli(["osm", "import", str(PBF), "-o", str(tmp_path / "s.yaml")], hang_s=10)
    check("osm", outcome, invalid=True, what="no --bbox", names=["--bbox"])


@settings(max_examples=40, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.binary(max_size=200))
def test_any_bytes_as_an_osm_file(tmp_path: Path, data: bytes) -> None:
    path = tmp_path / "any.osm"
    path.write_bytes(b"<?xml version='1.0'?><osm version='0.6'>" + data)
    check("osm", call(lambda: import_osm(path)), invalid=False, what=repr(data[:40]),
          names=[str(path)])
