"""Scenes whose walls come from a Nav2 map file: loading, tiles, round trip, bad input."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from ackernav.errors import ConfigError
from ackernav.maps.grid import GridGeometry, OccupancyGrid
from ackernav.maps.mapfile import save_map
from ackernav.world import load_scene, save_scene
from ackernav.world.raster_walls import RasterWalls, load_raster_walls, wall_tiles

RES = 0.05


def _map(tmp_path: Path, name: str = "building") -> Path:
    """A 6 m x 4 m floor: outer walls, an inner wall with a door, an unknown room corner."""
    data = np.zeros((80, 120), np.int8)
    data[[0, -1], :] = 100
    data[:, [0, -1]] = 100
    data[:, 60:62] = 100
    data[30:50, 60:62] = 0  # a 1 m door
    data[60:79, 100:119] = -1
    path = tmp_path / "maps" / f"{name}.yaml"
    path.parent.mkdir(exist_ok=True)
    save_map(OccupancyGrid(GridGeometry(120, 80, RES, 10.0, -2.0), data), path)
    return path


def _scene(tmp_path: Path, **walls: Any) -> dict[str, Any]:
    _map(tmp_path)
    return {"name": "floor", "raster_walls": {"map": "maps/building.yaml", **walls},
            "obstacles": [{"type": "box", "name": "crate", "center": [12.0, 0.0],
                           "size_m": [0.5, 0.5]}],
            "agents": [{"name": "p", "path": [[11.0, -1.0], [14.0, -1.0]], "speed_mps": 1.0}],
            "start": [11.0, 1.0, 0.0], "goals": {"far": [14.5, 0.0, 0.0]}}


def _write(tmp_path: Path, data: dict[str, Any]) -> Path:
    p = tmp_path / "scene.yaml"
    p.write_text(yaml.safe_dump(data), encoding="utf-8")
    return p


def test_walls_load_as_exact_squares_in_tiles(tmp_path: Path) -> None:
    world = load_scene(_write(tmp_path, _scene(tmp_path)))
    walls = world.raster_walls
    assert walls is not None and walls.unknown == "free"
    assert walls.occupied.shape == (80, 120) and not walls.occupied[70, 110]
    tiles = [o for o in world.obstacles if o.kind == "map"]
    assert world.obstacles[0].name == "crate" and len(tiles) == len(world.obstacles) - 1
    area = sum(t.geometry.area for t in tiles)
    assert area == pytest.approx(walls.occupied.sum() * RES * RES, rel=1e-12)
    assert world.bounds == (10.0, -2.0, 16.0, 2.0)  # the map's extent: the elements lie in it
    assert {t.name for t in tiles} <= {f"walls@{x},{y}" for x in range(3) for y in range(2)}
    assert not world.is_free(tiles[0].geometry.buffer(-0.01))


def test_unknown_cells_can_be_walls(tmp_path: Path) -> None:
    world = load_scene(_write(tmp_path, _scene(tmp_path, unknown="occupied")))
    assert world.raster_walls is not None and world.raster_walls.occupied[70, 110]


def test_tile_size_changes_only_the_grouping(tmp_path: Path) -> None:
    walls = load_raster_walls(_map(tmp_path))
    small = load_raster_walls(_map(tmp_path), tile_m=0.5)
    assert len(wall_tiles(small)) > len(wall_tiles(walls))
    assert sum(t.geometry.area for t in wall_tiles(small)) == pytest.approx(
        sum(t.geometry.area for t in wall_tiles(walls)), rel=1e-12)


def test_round_trip_from_another_folder(tmp_path: Path) -> None:
    world = load_scene(_write(tmp_path, _scene(tmp_path)))
    out = tmp_path / "elsewhere" / "copy.yaml"
    out.parent.mkdir()
    save_scene(world, out)
    text = out.read_text(encoding="utf-8")
    assert "../maps/building.yaml" in text and "walls@" not in text
    again = load_scene(out)
    assert again == world
    assert again.raster_walls == world.raster_walls


def _error(tmp_path: Path, data: dict[str, Any]) -> str:
    with pytest.raises(ConfigError) as err:
        load_scene(_write(tmp_path, data))
    msg = str(err.value)
    assert "\n" not in msg
    return msg


@pytest.mark.parametrize(("mutate", "expected"), [
    (lambda d: d["raster_walls"].update(map="maps/none.yaml"),
     "raster_walls.map: map file 'maps/none.yaml' not found"),
    (lambda d: d["raster_walls"].update(colour="red"), "colour"),
    (lambda d: d["raster_walls"].update(unknown="maybe"), "unknown"),
    (lambda d: d["raster_walls"].update(occupied_min_percent=0), "occupied_min_percent"),
    (lambda d: d.update(start=[13.05, 1.5, 0.0]), "start: robot footprint"),
    (lambda d: d.update(bounds=[10.0, -2.0, 15.0, 2.0]), "outside the scene bounds"),
])
def test_bad_input_names_the_key(tmp_path: Path, mutate: Any, expected: str) -> None:
    data = _scene(tmp_path)
    mutate(data)
    msg = _error(tmp_path, data)
    assert expected in msg and "scene.yaml" in msg


def test_start_on_a_wall_names_the_map(tmp_path: Path) -> None:
    data = _scene(tmp_path)
    data["start"] = [13.05, 0.9, 0.0]
    assert "raster_walls (map " in _error(tmp_path, data)


def test_a_bad_map_file_is_named(tmp_path: Path) -> None:
    data = _scene(tmp_path)
    (tmp_path / "maps" / "building.pgm").write_bytes(b"P5\n2 2\n255\n\x00")
    msg = _error(tmp_path, data)
    assert "building.pgm" in msg


def test_raster_walls_check_their_arrays() -> None:
    with pytest.raises(ConfigError, match="resolution_m"):
        RasterWalls("w", np.zeros((2, 2), bool), 0.0, 0.0, 0.0)
    with pytest.raises(ConfigError, match="non-empty"):
        RasterWalls("w", np.zeros((0, 2), bool), 0.05, 0.0, 0.0)
