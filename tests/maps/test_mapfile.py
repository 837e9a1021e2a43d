"""Nav2 map files: exact round trips and map_server's reading rules."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from ackernav.maps.grid import GridGeometry, OccupancyGrid
from ackernav.maps.mapfile import MapFileError, load_map, save_map

GEOM = GridGeometry(37, 23, 0.05, -1.5, 2.25)


@pytest.mark.parametrize("mode,fmt,values,thresh", [
    ("trinary", "pgm", [-1, 0, 100], (0.65, 0.25)),
    ("trinary", "png", [-1, 0, 100], (0.65, 0.25)),
    ("raw", "pgm", list(range(-1, 101)), (0.65, 0.25)),
    ("raw", "png", list(range(-1, 101)), (0.65, 0.25)),
    ("scale", "png", list(range(-1, 101)), (1.0, 0.0)),
])
def test_round_trip_exact(tmp_path, mode, fmt, values, thresh):
    data = np.random.default_rng(2).choice(values, (23, 37)).astype(np.int8)
    grid = OccupancyGrid(GEOM, data)
    y = tmp_path / "m.yaml"
    image = save_map(grid, y, mode=mode, image_format=fmt, occupied_thresh=thresh[0],
                     free_thresh=thresh[1])
    assert image == tmp_path / f"m.{fmt}"
    back = load_map(y)
    assert back.geometry == GEOM
    assert np.array_equal(back.data, data)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["m.yaml", f"m.{fmt}"])


def test_top_row_is_max_y_and_trinary_pixels(tmp_path):
    data = np.zeros((3, 4), np.int8)
    data[0, 0] = 100  # row 0 = min y -> bottom image row
    data[2, 3] = -1
    save_map(OccupancyGrid(GridGeometry(4, 3, 0.1, 0.0, 0.0), data), tmp_path / "a.yaml")
    img = np.asarray(Image.open(tmp_path / "a.pgm"))
    assert img[2, 0] == 0 and img[0, 3] == 205 and img[1, 1] == 254


def _write(tmp_path, pixels, mode="trinary", negate=0, occ=0.65, free=0.25, image="p.png"):
    Image.fromarray(np.asarray(pixels, np.uint8)).save(tmp_path / image)
    (tmp_path / "p.yaml").write_text(
        f"image: {image}\nmode: {mode}\nresolution: 0.1\norigin: [1.0, 2.0, 0.3]\n"
        f"negate: {negate}\noccupied_thresh: {occ}\nfree_thresh: {free}\n")
    return tmp_path / "p.yaml"


def test_reader_thresholds_and_negate_follow_map_server(tmp_path):
    px = [[0, 89, 90, 191, 192, 205, 254, 255]]
    # occ = 1 - v/255: 1.0, .651, .647, .251, .247, .196, .004, 0
    tri = load_map(_write(tmp_path, px)).data[0].tolist()
    assert tri == [100, 100, -1, -1, 0, 0, 0, 0]  # Nav2: 205 reads free with 0.25
    neg = load_map(_write(tmp_path, px, negate=1)).data[0].tolist()
    assert neg == [0, -1, -1, 100, 100, 100, 100, 100]  # occ = v/255
    sc = load_map(_write(tmp_path, px, mode="scale")).data[0].tolist()
    assert sc == [100, 100, round((1 - 90 / 255 - 0.25) / 0.4 * 100), 0, 0, 0, 0, 0]
    assert sc[2] == 99
    raw = load_map(_write(tmp_path, [[0, 50, 100, 101, 255]], mode="raw", negate=1)).data
    assert raw[0].tolist() == [0, 50, 100, -1, -1]  # raw ignores negate
    grid = load_map(tmp_path / "p.yaml")
    assert (grid.geometry.origin_x_m, grid.geometry.origin_y_m) == (1.0, 2.0)


def test_alpha_rules(tmp_path):
    rgba = np.zeros((1, 3, 4), np.uint8)
    rgba[0, :, :3] = 254
    rgba[0, :, 3] = [255, 128, 0]
    Image.fromarray(rgba, "RGBA").save(tmp_path / "p.png")
    y = _write(tmp_path, [[0]], image="x.png")
    y.write_text(y.read_text().replace("x.png", "p.png"))
    # trinary averages alpha in: (3 * 254 + a) / 4
    assert load_map(y).data[0].tolist() == [0, 0, -1]
    y.write_text(y.read_text().replace("mode: trinary", "mode: scale"))
    assert load_map(y).data[0].tolist() == [0, -1, -1]


def test_bad_inputs(tmp_path):
    y = _write(tmp_path, [[0, 255]])
    (tmp_path / "p.png").unlink()
    with pytest.raises(MapFileError, match=r"p\.yaml: image 'p\.png': no such file"):
        load_map(y)
    for occ, free, msg in [(1.2, 0.25, "outside"), (0.65, -0.1, "outside"),
                           (0.3, 0.3, "below")]:
        with pytest.raises(MapFileError, match=f"p.yaml: .*{msg}"):
            load_map(_write(tmp_path, [[0]], occ=occ, free=free))
    y = _write(tmp_path, [[0, 255]])
    y.write_text(y.read_text() + "width: 3\nheight: 1\n")
    with pytest.raises(MapFileError, match="width 3 does not match"):
        load_map(y)
    (tmp_path / "t.pgm").write_bytes(b"P5\n4 3\n255\n" + bytes(5))
    y.write_text(y.read_text().replace("p.png", "t.pgm").replace("width: 3\nheight: 1\n", ""))
    with pytest.raises(MapFileError, match=r"too short .* 4 x 3"):
        load_map(y)
    with pytest.raises(MapFileError, match="map YAML not found"):
        load_map(tmp_path / "none.yaml")
    y.write_text("image: t.pgm\nresolution: 0.1\norigin: [0, 0]\nnegate: 0\n"
                 "occupied_thresh: 0.65\nfree_thresh: 0.25\n")
    with pytest.raises(MapFileError, match="origin"):
        load_map(y)


def test_save_is_atomic_on_error(tmp_path):
    grid = OccupancyGrid(GEOM, np.zeros((23, 37), np.int8))
    with pytest.raises(MapFileError, match="free_thresh"):
        save_map(grid, tmp_path / "m.yaml", occupied_thresh=0.2, free_thresh=0.5)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("origin", ["[.nan, 0, 0]", "[0, .inf, 0]", "[0, 0, -.inf]"])
def test_a_non_finite_origin_is_refused_naming_the_key(tmp_path, origin):
    (tmp_path / "t.pgm").write_bytes(b"P5\n2 1\n255\n" + bytes(2))
    y = tmp_path / "m.yaml"
    y.write_text(f"image: t.pgm\nresolution: 0.1\norigin: {origin}\nnegate: 0\n"
                 "occupied_thresh: 0.65\nfree_thresh: 0.25\n")
    with pytest.raises(MapFileError, match=r"m\.yaml: origin must be three finite numbers"):
        load_map(y)
    y.write_text(y.read_text().replace(origin, "[0, 0, 0]").replace("0.1", ".nan"))
    with pytest.raises(MapFileError, match=r"m\.yaml: resolution must be a finite number"):
        load_map(y)


def test_an_image_over_the_cell_limit_is_refused_before_it_is_read(tmp_path, monkeypatch):
    # The header claims 10^6 x 10^6 pixels; the body is never read.
    (tmp_path / "big.pgm").write_bytes(b"P5\n1000000 1000000\n255\n" + bytes(10))
    y = tmp_path / "m.yaml"
    y.write_text("image: big.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
                 "occupied_thresh: 0.65\nfree_thresh: 0.25\n")
    with pytest.raises(MapFileError, match=r"big\.pgm: map image: 1000000 x 1000000 = 1e\+12 "
                                           r"cells exceeds the limit of 5e\+07 cells"):
        load_map(y)
    monkeypatch.setenv("ACKERNAV_MAX_GRID_CELLS", "1")
    with pytest.raises(MapFileError, match=r"limit of 1 cells.*ACKERNAV_MAX_GRID_CELLS"):
        load_map(_write(tmp_path, [[0, 255]]))


def test_the_yaml_is_renamed_into_place_after_its_image(tmp_path, monkeypatch):
    import ackernav.io

    old = OccupancyGrid(GEOM, np.zeros((23, 37), np.int8))
    new = OccupancyGrid(GEOM, np.full((23, 37), 100, np.int8))
    save_map(old, tmp_path / "m.yaml")
    order = []
    real_replace = ackernav.io.os.replace

    def replace(src, dst):
        order.append(Path(dst).name)
        if Path(dst).suffix == ".yaml":
            raise KeyboardInterrupt  # killed just before the YAML lands
        real_replace(src, dst)

    monkeypatch.setattr(ackernav.io.os, "replace", replace)
    with pytest.raises(KeyboardInterrupt):
        save_map(new, tmp_path / "m.yaml")
    assert order == ["m.pgm", "m.yaml"]
    # The old YAML is gone before the new image replaced the old one: no YAML pairs with an
    # image it was not written with.
    assert not (tmp_path / "m.yaml").exists()
    monkeypatch.setattr(ackernav.io.os, "replace", real_replace)
    save_map(new, tmp_path / "m.yaml")
    assert np.array_equal(load_map(tmp_path / "m.yaml").data, new.data)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.pgm", "m.yaml"]
