"""The node's parameters YAML: the example in config/ loads; bad files are clear errors
naming the file and the key."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from ackernav.errors import ConfigError
from ackernav.interop.ros2.params import (
    MissionNodeOptions,
    Ros2Options,
    load_node_params,
    node_params_from_mapping,
)

EXAMPLE = Path(__file__).resolve().parents[3] / "config" / "ros2_node.yaml"


def test_the_example_loads() -> None:
    ros, mission = load_node_params(EXAMPLE)
    assert ros == Ros2Options()   # the example spells out the defaults
    assert mission.scene == "etsi_corridor" and mission.initial_pose == (1.7, 3.45, 0.0)
    assert (mission.desired_linear_vel, mission.inflation_radius_m) == (0.3, 0.5)
    from ackernav.world import load_world

    load_world(mission.scene)   # the example's scene exists


def test_a_flat_mapping_works_too() -> None:
    ros, mission = node_params_from_mapping({"map_file": "lab.yaml", "scan_topic": "/front"})
    assert ros.scan_topic == "/front" and mission.map_file == "lab.yaml"
    assert isinstance(mission, MissionNodeOptions)


def _write(tmp_path: Path, params: object) -> Path:
    f = tmp_path / "node.yaml"
    f.write_text(yaml.safe_dump(params) if not isinstance(params, str) else params)
    return f


@pytest.mark.parametrize(("params", "message"), [
    ({"ackernav": {"ros__parameters": {"scene": "x", "scan_topik": "/scan"}}},
     "ackernav.ros__parameters.scan_topik: unknown parameter"),
    ({"ackernav": {"ros__parameters": {"scene": "x", "desired_linear_vel": 3.0}}},
     "desired_linear_vel: 3.0 is out of range; allowed: > 0.0 and <= 1.5"),
    ({"ackernav": {"ros__parameters": {"scene": "x", "initial_pose": [1, 2]}}},
     "initial_pose: expected 3 values"),
    ({"ackernav": {"ros__parameters": {"scene": "x", "pose_source": "ground_truth"}}},
     "pose_source: 'ground_truth' is not allowed"),
    ({"ackernav": {"ros__parameters": {"scene": "x", "scan_queue": "many"}}},
     "scan_queue: expected an integer"),
    ({"ackernav": {"ros__parameters": {"scene": "x", "map_file": "m.yaml"}}},
     "exactly one of scene and map_file"),
    ({"ackernav": {"ros__parameters": {}}}, "exactly one of scene and map_file"),
    ({"ackernav": {"ros__parameters": {"scene": "x"}, "use_sim_time": True}},
     "expected only 'ros__parameters'"),
    ({"ackernav": {"ros__parameters": {"scene": "x"}}, "urg_node": {}},
     "urg_node: parameters for another node"),
    ({"ackernav": {"ros__parameters": {"scene": "x", "initial_pose": [0, "nan", 0]}}},
     "initial_pose[1]: expected a number"),
    ("- just\n- a list\n", "expected a mapping of parameters"),
    ("ackernav: [unclosed\n", "not valid YAML"),
])
def test_bad_parameters(tmp_path: Path, params: object, message: str) -> None:
    f = _write(tmp_path, params)
    with pytest.raises(ConfigError) as info:
        load_node_params(f)
    assert str(f) in str(info.value) and message in str(info.value)


def test_a_missing_file() -> None:
    with pytest.raises(ConfigError, match="file not found"):
        load_node_params("/nonexistent/node.yaml")


def test_the_defaults_say_which_map_to_set() -> None:
    with pytest.raises(ConfigError, match=r"neither is set; set scene .* or map_file"):
        MissionNodeOptions()
    with pytest.raises(ConfigError, match=r"both are set \(scene 'x', map_file 'm\.yaml'\)"):
        MissionNodeOptions(scene="x", map_file="m.yaml")
    assert MissionNodeOptions(scene="etsi_corridor").map_file == ""
