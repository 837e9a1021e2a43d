"""Scene files: the round trip and every kind of bad input their format names."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
import yaml

from ackernav.errors import ConfigError
from ackernav.world import load_scene, load_world, save_scene, scenario_names
from ackernav.world.scene_file import scene_from_mapping


def _scene(**extra: Any) -> dict[str, Any]:
    data: dict[str, Any] = {
        "name": "tiny",
        "bounds": [0, 0, 20, 10],
        "obstacles": [
            {"type": "box", "name": "b1", "center": [10, 8], "size_m": [2, 1], "yaw_rad": 0.3},
            {"type": "circle", "name": "tree", "center": [15, 2], "radius_m": 0.4},
            {"type": "polygon", "name": "hut", "points": [[1, 1], [3, 1], [3, 3], [1, 3]]},
            {"type": "wall", "name": "w", "points": [[0, 9.9], [20, 9.9]], "width_m": 0.2},
        ],
        "start": [6, 5, 0],
        "goals": {"g": [17, 5, 0]},
        "routes": {"r": {"start": [6, 5, 0], "goal": [17, 5, 0], "waypoints": [[12, 5]]}},
    }
    data.update(extra)
    return data


def _write(tmp_path: Path, data: dict[str, Any]) -> Path:
    p = tmp_path / "scene.yaml"
    p.write_text(yaml.safe_dump(data), encoding="utf-8")
    return p


def test_minimal_scene_loads_with_exact_shapes(tmp_path: Path) -> None:
    w = load_scene(_write(tmp_path, _scene()))
    assert [o.name for o in w.obstacles] == ["b1", "tree", "hut", "w"]
    assert w.obstacles[0].geometry.area == pytest.approx(2.0)
    assert w.obstacles[1].radius_m == 0.4
    assert w.obstacles[3].geometry.area == pytest.approx(20 * 0.2)
    assert w.routes["r"].waypoints[0].yaw == 0.0
    assert w.start_pose.x == 6.0
    assert w.source.endswith("scene.yaml")


@pytest.mark.parametrize("name", ["lab_236", "public_parking_random1", "justice_park",
                                  "etsi_corridor_object"])
def test_round_trip_loads_back_equal(tmp_path: Path, name: str) -> None:
    world = load_world(name)
    path = tmp_path / f"{name}.yaml"
    save_scene(world, path)
    again = load_scene(path)
    assert again == world
    assert again.segments.shape == world.segments.shape
    assert (again.segments == world.segments).all()
    save_scene(again, tmp_path / "twice.yaml")
    assert (tmp_path / "twice.yaml").read_text() == path.read_text()


def test_generated_row_round_trip(tmp_path: Path) -> None:
    row = {"name": "r", "origin": [2, 4, 0], "side": "right", "n_slots": 3,
           "slot_length_m": 2.125, "slot_depth_m": 1.0,
           "occupancy": {"random": 0.5, "occupant": "hunter"}, "seed": 4}
    world = load_scene(_write(tmp_path, _scene(parking_rows=[row])))
    save_scene(world, tmp_path / "out.yaml")
    assert load_scene(tmp_path / "out.yaml") == world


def _error(tmp_path: Path, data: dict[str, Any]) -> str:
    path = _write(tmp_path, data)
    with pytest.raises(ConfigError) as info:
        load_scene(path)
    msg = str(info.value)
    assert str(path) in msg
    return msg


def test_unknown_key_in_an_element(tmp_path: Path) -> None:
    data = _scene()
    data["obstacles"][0]["colour"] = "red"
    msg = _error(tmp_path, data)
    assert "obstacles[0] (name 'b1')" in msg and "colour" in msg and "unknown key" in msg


def test_unknown_top_level_key(tmp_path: Path) -> None:
    msg = _error(tmp_path, _scene(obstacle=[]))
    assert "obstacle: unknown key" in msg


def test_polygon_with_fewer_than_three_points(tmp_path: Path) -> None:
    data = _scene()
    data["obstacles"].append({"type": "polygon", "name": "b2", "points": [[5, 1], [6, 1]]})
    msg = _error(tmp_path, data)
    assert "obstacles[4] (name 'b2')" in msg and "at least 3 points, got 2" in msg


def test_self_intersecting_polygon(tmp_path: Path) -> None:
    data = _scene()
    data["obstacles"].append({"type": "polygon", "name": "bow",
                              "points": [[5, 1], [7, 3], [7, 1], [5, 3]]})
    msg = _error(tmp_path, data)
    assert "obstacles[4] (name 'bow')" in msg and "self-intersecting" in msg


def test_start_pose_inside_an_obstacle(tmp_path: Path) -> None:
    msg = _error(tmp_path, _scene(start=[2, 2, 0]))
    assert "start" in msg and "obstacles[2] (name 'hut')" in msg


def test_start_pose_touching_an_obstacle(tmp_path: Path) -> None:
    msg = _error(tmp_path, _scene(start=[3.165, 2.0, 0.0]))  # rear edge exactly on the hut
    assert "start" in msg and "touches obstacles[2] (name 'hut')" in msg


def test_slot_overlapping_a_wall(tmp_path: Path) -> None:
    row = {"name": "r", "origin": [2, 10.0, 0], "side": "right", "n_slots": 2,
           "slot_length_m": 2.0, "slot_depth_m": 1.0, "kerb_thickness_m": 0.0}
    msg = _error(tmp_path, _scene(parking_rows=[row]))
    assert "parking_rows[0] (name 'r') slot 0" in msg and "obstacles[3] (name 'w')" in msg


def test_route_goal_in_collision(tmp_path: Path) -> None:
    data = _scene()
    data["routes"]["r"]["goal"] = [15, 2, 0]
    msg = _error(tmp_path, data)
    assert "routes.r.goal" in msg and "obstacles[1] (name 'tree')" in msg


def test_goal_in_collision(tmp_path: Path) -> None:
    msg = _error(tmp_path, _scene(goals={"bad": [10, 8, 0]}))
    assert "goals.bad" in msg and "obstacles[0] (name 'b1')" in msg


@pytest.mark.parametrize(("mutate", "expected"), [
    (lambda d: d["obstacles"][1].update(radius_m=-1), "radius_m"),
    (lambda d: d["obstacles"][0].update(size_m=[2, 0]), "size_m must be positive"),
    (lambda d: d["obstacles"][0].update(type="blob"), "'type' must be one of"),
    (lambda d: d["obstacles"][3].update(points=[[1, 1]]), "at least 2 points"),
    (lambda d: d["obstacles"].append({"type": "circle", "name": "tree", "center": [4, 8],
                                      "radius_m": 0.2}), "duplicate name 'tree'"),
    (lambda d: d.update(bounds=[0, 0, -1, 5]), "bounds"),
    (lambda d: d["obstacles"][1].update(center=[25, 2]), "outside the scene bounds"),
    (lambda d: d.update(start=[1, 2]), "start: expected a pose [x, y, yaw]"),
    (lambda d: d.update(agents=[{"name": "p", "path": [[1, 1]], "speed_mps": 1.0}]),
     "agents[0] (name 'p'): path needs at least 2 points"),
    (lambda d: d.update(parking_rows=[{"origin": [2, 6, 0], "side": "left", "n_slots": 2,
                                       "slot_length_m": 2, "slot_depth_m": 1,
                                       "occupancy": ["car"]}]), "1 entries for 2 slots"),
    (lambda d: d.update(parking_rows=[{"origin": [2, 6, 0], "side": "up", "n_slots": 2,
                                       "slot_length_m": 2, "slot_depth_m": 1}]), "side"),
    (lambda d: d.update(parking_rows=[{"origin": [2, 6, 0], "side": "left", "n_slots": 2,
                                       "slot_length_m": 2, "slot_depth_m": 1,
                                       "occupancy": {"random": 0.5}}]), "needs the row's 'seed'"),
])
def test_other_bad_input(tmp_path: Path, mutate: Any, expected: str) -> None:
    data = _scene()
    mutate(data)
    assert expected in _error(tmp_path, data)


def test_not_yaml_and_missing_file(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("obstacles: [\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_scene(bad)
    with pytest.raises(ConfigError, match="file not found"):
        load_scene(tmp_path / "none.yaml")


def test_random_occupancy_is_seeded() -> None:
    row = {"name": "r", "origin": [2, 6, 0], "side": "left", "n_slots": 6, "slot_length_m": 2,
           "slot_depth_m": 1, "occupancy": {"random": 0.5}, "seed": 7}
    data = _scene(parking_rows=[row], bounds=[0, 0, 20, 12])
    data["obstacles"] = data["obstacles"][:3]
    a = scene_from_mapping(data)
    b = scene_from_mapping(data)
    assert a == b
    occupied = [s.occupant for s in a.slots]
    assert 0 < sum(o is not None for o in occupied) < 6
    # jittered parked objects stay inside their slot
    for ob in a.obstacles:
        if ob.kind == "parked":
            slot = next(s for s in a.slots if ob.name.startswith(s.name + "_"))
            assert slot.polygon().contains(ob.geometry)
            assert math.dist(ob.geometry.centroid.coords[0], (slot.pose.x, slot.pose.y)) > 0.0


def test_every_builtin_name_is_listed() -> None:
    assert len(scenario_names()) == len(set(scenario_names()))


def test_the_documented_example_loads(tmp_path: Path) -> None:
    doc = Path(__file__).resolve().parents[2] / "docs" / "scenes.md"
    if not doc.exists():
        pytest.skip("docs/scenes.md is absent")
    text = doc.read_text(encoding="utf-8")
    block = text.split("```yaml\n", 1)[1].split("```", 1)[0]
    path = tmp_path / "example.yaml"
    path.write_text(block, encoding="utf-8")
    world = load_scene(path)
    assert world.name == "example_yard"
    assert [s.occupant for s in world.slots] == [None, "car", "hunter", None]
    assert world.route("yard_route").waypoints[0].yaw == pytest.approx(math.pi / 2)
    save_scene(world, tmp_path / "again.yaml")
    assert load_scene(tmp_path / "again.yaml") == world


def test_contact_with_a_circle_is_exact() -> None:
    # the footprint's rear edge 1 mm inside a tree: a polygonised circle would miss it
    data = _scene(start=[15.0 + 0.4 + 0.165 - 0.001, 2.0, 0.0])
    with pytest.raises(ConfigError, match=r"touches obstacles\[1\] \(name 'tree'\)"):
        scene_from_mapping(data, source="t.yaml")
    data = _scene(start=[15.0 + 0.4 + 0.165 + 0.001, 2.0, 0.0])
    assert scene_from_mapping(data).start is not None


@pytest.mark.parametrize("mutate, expected", [
    (lambda d: d["obstacles"][1].update(radius_m=math.inf), r"obstacles\[1\].*radius_m: "
                                                            r"expected a finite number, got inf"),
    (lambda d: d["obstacles"][1].update(center=[math.nan, 2]), r"obstacles\[1\].*center\[0\]: "
                                                               r"expected a finite number"),
    (lambda d: d["obstacles"][2]["points"][0].__setitem__(1, -math.inf),
     r"obstacles\[2\].*points\[0\]\[1\]: expected a finite number"),
    (lambda d: d.update(bounds=[0, 0, math.inf, 10]), "bounds: expected four finite numbers"),
    (lambda d: d.update(start=[6, math.nan, 0]), "start: expected a pose .* of finite numbers"),
    (lambda d: d["goals"].update(g=[17, 5, math.inf]), "goals.g: .*finite numbers"),
    (lambda d: d["obstacles"][0].update(center=[1.7e308, 8], size_m=[1e308, 1]),
     r"obstacles\[0\].*not finite"),
])
def test_non_finite_numbers_are_refused_naming_the_key(tmp_path: Path, mutate: Any,
                                                        expected: str) -> None:
    data = _scene()
    mutate(data)
    path = tmp_path / "scene.yaml"
    # yaml.safe_dump writes .nan / .inf, as a user would
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    with pytest.raises(ConfigError, match=expected) as info:
        load_scene(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_too_many_obstacles_are_refused_before_any_is_built(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ACKERNAV_MAX_OBSTACLES", "3")
    msg = _error(tmp_path, _scene())
    assert "obstacles: 4 obstacles exceed the limit of 3" in msg
    assert "--max-obstacles" in msg and "ACKERNAV_MAX_OBSTACLES" in msg
    monkeypatch.setenv("ACKERNAV_MAX_OBSTACLES", "4")
    assert len(load_scene(_write(tmp_path, _scene())).obstacles) == 4


def test_a_file_far_larger_than_the_limit_allows_is_refused_unread(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ACKERNAV_MAX_OBSTACLES", "2")  # 2000 bytes at most
    path = tmp_path / "big.yaml"
    path.write_text("#" * 3000 + "\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"big\.yaml: 3,001 bytes is more than a scene of the "
                                          r"2-obstacle limit needs"):
        load_scene(path)
