"""OpenStreetMap import on the real Liechtenstein extract (a small box in Vaduz)."""

from __future__ import annotations

import pytest

from ackernav.datasets import dataset
from ackernav.interop.osm import OsmImportError, import_osm, parse_bbox

PBF = dataset("osm/liechtenstein/liechtenstein-2013-08-03.osm.pbf")
VADUZ = (47.130, 9.518, 47.136, 9.526)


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
