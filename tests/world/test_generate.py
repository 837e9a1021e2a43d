"""Generated scenes: every built-in family gives valid, reproducible scenes with their
metadata; the ``family:NAME:SEED`` reference; a family with no valid scene is an error."""

from __future__ import annotations

from pathlib import Path

import pytest

from ackernav.errors import ConfigError
from ackernav.world import load_world
from ackernav.world.generate import (
    MAX_DRAWS,
    describe_families,
    family_names,
    generate_scene,
    world_from_reference,
)
from ackernav.world.scene_file import load_scene, save_scene, scene_from_mapping, scene_to_mapping

_SEEDS = range(12)


def test_the_built_in_families() -> None:
    assert family_names() == ["bay_car_park", "corridor", "office", "outdoor",
                              "parallel_car_park", "street"]
    gens = {d["name"]: d["generator"] for d in describe_families()}
    assert gens == {"bay_car_park": "bays", "corridor": "corridor", "office": "office",
                    "outdoor": "outdoor", "parallel_car_park": "parallel", "street": "parallel"}


@pytest.mark.parametrize("family", family_names())
def test_every_seed_passes_the_parser_and_validator_and_repeats(family: str) -> None:
    for seed in _SEEDS:
        world = generate_scene(family, seed)
        # The scene-file parser (with the validator) gives the same World from its mapping.
        assert scene_from_mapping(scene_to_mapping(world), source=world.source) == world
        assert generate_scene(family, seed) == world
        meta = world.metadata
        assert meta["family"] == family and meta["seed"] == seed
        assert meta["reference"] == f"family:{family}:{seed}"
        assert 1 <= meta["draws"] <= MAX_DRAWS and isinstance(meta["factors"], dict)
        assert world.name == f"{family}_{seed}" and world.routes
    assert generate_scene(family, 0) != generate_scene(family, 1)


def test_save_and_load_keep_the_metadata(tmp_path: Path) -> None:
    world = generate_scene("street", 3)
    path = tmp_path / "street3.yaml"
    save_scene(world, path)
    back = load_scene(path)
    assert back == world and back.metadata["factors"] == world.metadata["factors"]
    text = path.read_text()
    assert "metadata:" in text and "family: street" in text


def test_metadata_must_be_a_mapping() -> None:
    with pytest.raises(ConfigError, match=r"s\.yaml: metadata: expected a mapping"):
        scene_from_mapping({"bounds": [0, 0, 10, 10], "start": [2, 2, 0], "metadata": [1]},
                           source="s.yaml")


def test_family_references_load_like_scenes() -> None:
    w = load_world("family:office:2")
    assert w == generate_scene("office", 2) and w.source == "family:office:2"
    for bad in ("family:office", "family:office:x", "family::3"):
        with pytest.raises(ConfigError, match="expected family:NAME:SEED"):
            world_from_reference(bad)
    with pytest.raises(ConfigError, match="no such family file"):
        load_world("family:nowhere:1")
    with pytest.raises(ConfigError, match="take no parameters"):
        load_world("family:office:1", seed=3)


def test_a_family_with_no_valid_scene_names_its_file_and_key(tmp_path: Path) -> None:
    path = tmp_path / "narrow.yaml"
    path.write_text("generator: parallel\naisle_width_m: 1.0\n")
    with pytest.raises(ConfigError, match=rf"{path}: aisle_width_m: no valid scene after "
                                          rf"{MAX_DRAWS} draws \(seed 0\)"):
        generate_scene(path, 0)
    tight = tmp_path / "tight.yaml"
    tight.write_text("generator: corridor\ncorridor_width_m: 0.8\n")
    with pytest.raises(ConfigError, match=rf"{tight}: corridor_width_m: no valid scene after "
                                          rf"{MAX_DRAWS} draws"):
        generate_scene(tight, 0)
    doors = tmp_path / "doors.yaml"
    doors.write_text("generator: office\ndoor_width_m: 0.8\n")
    with pytest.raises(ConfigError, match=rf"{doors}: door_width_m: no valid scene"):
        generate_scene(doors, 0)
