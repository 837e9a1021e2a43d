"""OpenStreetMap import on the real Liechtenstein extract (a small box in Vaduz)."""

from __future__ import annotations

import pytest

from ackernav.datasets import dataset
from ackernav.interop.osm import OsmImportError, import_osm, parse_bbox

PBF = dataset("osm/liechtenstein/liechtenstein-2013-08-03.osm.pbf")
VADUZ = (47.130, 9.518, 47.136, 9.526)
BALZERS = (47.062, 9.497, 47.0655, 9.503)  # its south-east edge cuts a wall and buildings


def test_parse_bbox_normalises():
    box, swapped = parse_bbox("36.714566,-4.469537,36.716278,-4.471253")
    assert swapped and box == (36.714566, -4.471253, 36.716278, -4.469537)
    assert parse_bbox("1,2,3,4") == ((1.0, 2.0, 3.0, 4.0), False)
    with pytest.raises(OsmImportError, match="4 numbers"):
        parse_bbox("1,2,3")
    with pytest.raises(OsmImportError, match="empty"):
        parse_bbox("1,2,1,4")


def test_vaduz_buildings_scaled_and_start_free():
    full = import_osm(PBF, VADUZ, scale=1.0)
    half = import_osm(PBF, (VADUZ[2], VADUZ[1], VADUZ[0], VADUZ[3]), scale=0.5)
    assert half.bbox_normalised and half.bbox == VADUZ
    assert full.counts["buildings"] == half.counts["buildings"] >= 40
    w1, w2 = full.world, half.world
    # 0.006 deg of latitude is 667 m; halved by the 2:1 scale
    assert w1.bounds[3] - w1.bounds[1] == pytest.approx(667.2, abs=0.5)
    assert w2.bounds[3] - w2.bounds[1] == pytest.approx(333.6, abs=0.3)
    a1 = sum(o.geometry.area for o in w1.obstacles)
    a2 = sum(o.geometry.area for o in w2.obstacles)
    assert a2 == pytest.approx(a1 / 4, rel=1e-6)
    assert all(o.geometry.is_valid for o in w1.obstacles)
    start = w2.start_pose
    from shapely.geometry import Point

    assert w2.is_free(Point(start.x, start.y), clearance_m=0.99)


def test_scene_file_round_trip(tmp_path):
    from ackernav.world import load_world, save_scene

    result = import_osm(PBF, VADUZ, scale=0.5, name="vaduz")
    save_scene(result.world, tmp_path / "vaduz.yaml")
    back = load_world(tmp_path / "vaduz.yaml")
    assert len(back.obstacles) == len(result.world.obstacles)


def test_empty_bbox_and_unreadable_file(tmp_path):
    with pytest.raises(OsmImportError, match="no buildings, trees or barriers inside the box"):
        import_osm(PBF, (10.0, 10.0, 10.001, 10.001))
    bad = tmp_path / "bad.osm.pbf"
    bad.write_bytes(b"not an osm file at all")
    with pytest.raises(OsmImportError, match=r"bad\.osm\.pbf: cannot read"):
        import_osm(bad)
    with pytest.raises(OsmImportError, match="file not found"):
        import_osm(tmp_path / "missing.osm")


def test_a_whole_extract_without_bbox_is_refused_before_it_is_read(monkeypatch):
    from ackernav.interop import osm

    def never(*args, **kwargs):
        raise AssertionError("the file was read")

    monkeypatch.setattr(osm, "_read", never)
    from ackernav.limits import SizeLimitError

    with pytest.raises(SizeLimitError,
                       match=r"scene of 12486 x 24857 m .* exceeds the limit of 5e\+07 cells; "
                             r"give --bbox") as info:
        import_osm(PBF)
    assert "--max-grid-cells" in str(info.value)


def test_the_element_count_is_checked_before_anything_is_built(monkeypatch):
    from ackernav.limits import SizeLimitError

    monkeypatch.setenv("ACKERNAV_MAX_GRID_CELLS", str(10**10))
    monkeypatch.setenv("ACKERNAV_MAX_OBSTACLES", "5")
    with pytest.raises(SizeLimitError, match=r"buildings, trees and barriers: .* exceed the "
                                             r"limit of 5"):
        import_osm(PBF)


def _clipped_extract(path, box):
    """A bbox-clipped extract as city extracts are cut: the nodes inside the box, every way
    with a node inside (its outside node references left dangling), every relation with such
    a way as a member."""
    import osmium

    nodes: set[int] = set()
    ways: set[int] = set()

    class Select(osmium.SimpleHandler):
        def node(self, n):
            if box[0] <= n.location.lat <= box[2] and box[1] <= n.location.lon <= box[3]:
                nodes.add(n.id)

        def way(self, w):
            if any(r.ref in nodes for r in w.nodes):
                ways.add(w.id)

    Select().apply_file(str(PBF))
    writer = osmium.SimpleWriter(str(path))

    class Copy(osmium.SimpleHandler):
        def node(self, n):
            if n.id in nodes:
                writer.add_node(n)

        def way(self, w):
            if w.id in ways:
                writer.add_way(w)

        def relation(self, r):
            if any(m.type == "w" and m.ref in ways for m in r.members):
                writer.add_relation(r)

    try:
        Copy().apply_file(str(PBF))
    finally:
        writer.close()
    return len(nodes), len(ways)


def test_clipped_extract_imports_cutting_or_dropping_incomplete_ways(tmp_path):
    from ackernav.world import load_world, save_scene

    clipped = tmp_path / "balzers-clipped.osm.pbf"
    n_nodes, n_ways = _clipped_extract(clipped, BALZERS)
    assert n_nodes > 500 and n_ways > 100
    result = import_osm(clipped, name="balzers_clipped")
    c = result.counts
    # ways crossing the box edge lose their outside nodes: the wall across the box edge is
    # cut to its inside part, the buildings across it are dropped, all counted
    assert c["barriers_cut_incomplete"] == 1 and c["barriers"] >= 1
    assert c["buildings_dropped_incomplete"] >= 10
    assert c["buildings"] >= 40
    full = import_osm(PBF, BALZERS)
    assert full.counts["barriers_cut_incomplete"] == full.counts["buildings_dropped_incomplete"] \
        == 0
    assert c["buildings"] <= full.counts["buildings"]
    assert all(o.geometry.is_valid for o in result.world.obstacles)
    save_scene(result.world, tmp_path / "clipped.yaml")
    back = load_world(tmp_path / "clipped.yaml")
    assert len(back.obstacles) == len(result.world.obstacles)
    assert back.is_free(__import__("shapely").geometry.Point(back.start_pose.x,
                                                              back.start_pose.y), 0.99)
