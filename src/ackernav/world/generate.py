"""Generated scenes: ``generate_scene(family, seed) -> World``, the built-in families and the
``family:NAME:SEED`` scene reference every command that takes a scenario accepts.

A family (:mod:`ackernav.world.family`) names a generator; the generator draws a scene
mapping from the family's distributions with a generator seeded from (family name, seed);
the mapping goes through the scene-file parser and validator like any scene file, and a
generator's own check (room for the robot between start and goal) follows. A draw that fails
either is drawn again from the same generator, up to :data:`MAX_DRAWS` times; then the family
is reported as giving no valid scene. The scene's ``metadata`` records the family, the seed,
the number of draws and the generating factors (docs/scenes.md).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from shapely.geometry import Point, Polygon

from ackernav.config import load_yaml
from ackernav.errors import ConfigError
from ackernav.geometry.footprint import Footprint
from ackernav.geometry.se2 import Pose2D
from ackernav.world import gen_bays, gen_indoor, gen_outdoor, gen_parallel
from ackernav.world._gen_common import Reject, SceneDraw
from ackernav.world.family import Family, KeySpec, family_rng, parse_family
from ackernav.world.model import Obstacle, ParkingRow, Route, Slot, World
from ackernav.world.validate import check_world

__all__ = ["FAMILY_PREFIX", "GENERATORS", "MAX_DRAWS", "describe_families", "family_names",
           "generate_scene", "is_family_reference", "load_family", "scene_reference",
           "world_from_reference"]

#: How many draws a family gets to make one valid scene.
MAX_DRAWS = 100
#: ``family:NAME:SEED`` (NAME a built-in family or a family file) names a generated scene.
FAMILY_PREFIX = "family:"

BuildFn = Callable[[Family, np.random.Generator, Footprint], SceneDraw]
CheckFn = Callable[[World, Family, Footprint], None]


def _no_check(world: World, fam: Family, footprint: Footprint) -> None:
    """Parallel and bay car parks need no check beyond the validator's."""


#: generator name -> (its keys, its draw, its check of the validated World).
GENERATORS: dict[str, tuple[Mapping[str, KeySpec], BuildFn, CheckFn]] = {
    "parallel": (gen_parallel.SCHEMA, gen_parallel.build, _no_check),
    "bays": (gen_bays.SCHEMA, gen_bays.build, _no_check),
    "corridor": (gen_indoor.CORRIDOR_SCHEMA, gen_indoor.build_corridor, gen_indoor.check),
    "office": (gen_indoor.OFFICE_SCHEMA, gen_indoor.build_office, gen_indoor.check),
    "outdoor": (gen_outdoor.SCHEMA, gen_outdoor.build, gen_outdoor.check),
}

_SCHEMAS = {name: g[0] for name, g in GENERATORS.items()}


def _family_dir() -> Any:
    return resources.files("ackernav") / "data" / "families"


def family_names() -> list[str]:
    """Names of the built-in families (``src/ackernav/data/families/*.yaml``)."""
    return sorted(p.name[:-5] for p in _family_dir().iterdir() if p.name.endswith(".yaml"))


def load_family(name_or_path: str | Path) -> Family:
    """A built-in family by name or a family YAML file by path."""
    text = str(name_or_path)
    if text in family_names():
        with resources.as_file(_family_dir() / f"{text}.yaml") as path:
            data = load_yaml(path)
        return parse_family(data, f"<built-in family {text}>", _SCHEMAS, text)
    path = Path(text)
    if not path.is_file():
        raise ConfigError(f"{text}: no such family file; built-in families: "
                          f"{', '.join(family_names())}")
    return parse_family(load_yaml(path), str(path), _SCHEMAS, path.stem)


def describe_families() -> list[dict[str, str]]:
    """``{"name", "generator", "description"}`` of every built-in family."""
    out = []
    for name in family_names():
        fam = load_family(name)
        out.append({"name": name, "generator": fam.generator, "description": fam.description})
    return out


def scene_reference(family: str, seed: int) -> str:
    """The scene reference ``family:NAME:SEED``."""
    return f"{FAMILY_PREFIX}{family}:{int(seed)}"


def is_family_reference(text: str) -> bool:
    """True for ``family:...``."""
    return str(text).startswith(FAMILY_PREFIX)


def world_from_reference(text: str, footprint: Footprint | None = None) -> World:
    """The scene ``family:NAME:SEED`` names (NAME a built-in family or a family file)."""
    body = str(text)[len(FAMILY_PREFIX):]
    name, sep, seed_text = body.rpartition(":")
    if not sep or not name or not seed_text.isdigit():
        raise ConfigError(f"{text!r}: expected family:NAME:SEED (NAME a built-in family or a "
                          f"family file, SEED a whole number >= 0); built-in families: "
                          f"{', '.join(family_names())}")
    return generate_scene(name, int(seed_text), footprint, reference=name)


def generate_scene(family: Family | str | Path, seed: int, footprint: Footprint | None = None,
                   reference: str | None = None) -> World:
    """Scene ``seed`` of ``family`` (a Family, a built-in name or a family file): the same
    World for the same (family, seed). ``reference`` is how its source names the family
    (default: the family's name)."""
    fam = family if isinstance(family, Family) else load_family(family)
    if footprint is None:
        from ackernav.robot.profile import load_profile

        footprint = load_profile("hunter2").footprint
    _, build, check = GENERATORS[fam.generator]
    rng = family_rng(fam.name, seed)
    ref = scene_reference(reference or fam.name, seed)
    last = ("", "")
    for draw in range(1, MAX_DRAWS + 1):
        try:
            d = build(fam, rng, footprint)
            mapping = {"name": f"{fam.name}_{seed}",
                       "description": f"{fam.name} seed {seed}: {fam.description}".strip(),
                       **d.mapping,
                       "metadata": {"family": fam.name, "family_source": fam.source,
                                    "generator": fam.generator, "seed": int(seed),
                                    "draws": draw, "reference": ref, "factors": d.factors}}
            world = _world(mapping, ref, footprint)
            check(world, fam, footprint)
            return world
        except Reject as exc:
            last = (exc.key, exc.reason)
        except ConfigError as exc:      # the scene validator refused the draw
            last = ("scene validation", str(exc))
    raise ConfigError(f"{fam.source}: {last[0]}: no valid scene after {MAX_DRAWS} draws "
                      f"(seed {seed}); the last draw: {last[1]}")


def _world(data: Mapping[str, Any], source: str, footprint: Footprint) -> World:
    """The World ``scene_from_mapping(data)`` gives, for the subset of the scene schema the
    generators write (polygons and circles with their kind, explicit rows of slots, start,
    goals, routes without waypoints, bounds), built directly and checked by the same
    validator (:func:`ackernav.world.validate.check_world`): the parser's per-element
    option records cost more than the rest of a draw. A test checks that both agree."""
    obstacles: list[Obstacle] = []
    labels: dict[str, str] = {}
    for i, item in enumerate(data["obstacles"]):
        if item["type"] == "circle":
            ob = Obstacle(item["name"], item["kind"], Point(item["center"]), item["radius_m"])
        else:
            ob = Obstacle(item["name"], item["kind"], Polygon(item["points"]))
        obstacles.append(ob)
        labels[ob.name] = f"obstacles[{i}] (name {ob.name!r})"
    rows = tuple(ParkingRow(r["name"], r["side"], tuple(
        Slot(s["name"], r["name"], s["index"], Pose2D(*s["pose"]), s["length_m"], s["depth_m"])
        for s in r["slots"])) for r in data.get("parking_rows", []))
    routes = {name: Route(name, Pose2D(*r["start"]), Pose2D(*r["goal"]), (),
                          r.get("description", "")) for name, r in data["routes"].items()}
    goals = {name: Pose2D(*g) for name, g in data["goals"].items()}
    b = data["bounds"]
    world = World(data["name"], data["description"], (b[0], b[1], b[2], b[3]),
                  tuple(obstacles), rows, (), routes, goals, Pose2D(*data["start"]), source,
                  data["metadata"])
    check_world(world, labels, footprint)
    return world
