"""The registry of built-in scenarios: names, descriptions and ``load_builtin``.

Parameter-free loads are cached (a World is immutable), so repeated loads are cheap.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from functools import lru_cache
from typing import Any

from ackernav.errors import ConfigError
from ackernav.world.indoor import etsi_corridor, lab_236, public_parking, public_parking_one_free
from ackernav.world.model import World
from ackernav.world.outdoor import campus_buildings, justice_park, tourism_car_park
from ackernav.world.scene_file import scene_from_mapping

__all__ = ["bay_car_park", "builtin_names", "describe_builtins", "load_builtin"]


def bay_car_park(angle_deg: float = 90.0, n_bays: int = 8, free: Sequence[int] = (4,),
                 bay_width_m: float = 1.1, bay_depth_m: float = 1.6,
                 aisle_m: float = 3.5) -> World:
    """A row of ``n_bays`` bays on the right of a straight aisle along +x, their axes at
    ``angle_deg`` to the row (90: perpendicular; 45 or 60: angled, entered forwards while
    driving along +x), every bay but ``free`` holding a parked car box (0.1 m inside the
    bay's sides, 0.05 m off its back); a wall behind the row's back corners. Bay slots are
    deeper than long: the slot frame's y runs from the back to the mouth."""
    th = math.radians(angle_deg)
    if not 30.0 <= angle_deg <= 90.0:
        raise ConfigError(f"angle_deg: {angle_deg} is not in [30, 90]")
    yaw = math.pi / 2 - th                       # slot frame: y axis from back to mouth
    ux, uy = -math.cos(th), math.sin(th)          # back -> mouth
    vx, vy = math.cos(yaw), math.sin(yaw)         # across the bay
    pitch = bay_width_m / math.sin(th)
    top = bay_depth_m * math.sin(th)                # the mouths' centres lie on y = top
    slots: list[dict[str, Any]] = []
    obstacles: list[dict[str, Any]] = []
    centres_y: list[float] = []
    for i in range(n_bays):
        mx, my = 3.0 + i * pitch, top               # mouth centre
        cx, cy = mx - ux * bay_depth_m / 2, my - uy * bay_depth_m / 2
        centres_y.append(cy)
        occupant = "free" if i in free else "car"
        slots.append({"name": f"bay_{i}", "index": i, "pose": [cx, cy, yaw],
                      "length_m": bay_width_m, "depth_m": bay_depth_m, "occupant": occupant})
        if occupant == "car":
            hw, hd = bay_width_m / 2 - 0.1, bay_depth_m / 2 - 0.05
            back = (cx - ux * 0.025, cy - uy * 0.025)
            pts = [[back[0] + a * vx * hw + b * ux * hd, back[1] + a * vy * hw + b * uy * hd]
                   for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
            obstacles.append({"type": "polygon", "kind": "parked", "name": f"bay_{i}_car",
                              "points": pts})
    low = min(centres_y) - abs(uy) * bay_depth_m / 2 - abs(vy) * bay_width_m / 2
    end = 3.0 + n_bays * pitch + 3.0
    obstacles.append({"type": "polygon", "kind": "kerb", "name": "back_wall",
                      "points": [[0.0, low - 0.15], [end, low - 0.15], [end, low - 0.05],
                                 [0.0, low - 0.05]]})
    y_lane = top + aisle_m / 2
    data = {
        "name": "bay_car_park",
        "description": f"{n_bays} bays at {angle_deg:g} deg to the aisle, free: "
                       f"{', '.join(str(i) for i in free) or 'none'}",
        "bounds": [-1.0, low - 1.0, end + 1.0, top + aisle_m + 1.0],
        "obstacles": obstacles,
        "parking_rows": [{"name": "bays", "side": "right", "slots": slots}],
        "start": [1.0, y_lane, 0.0],
        "goals": {"aisle_end": [end - 0.5, y_lane, 0.0]},
    }
    return scene_from_mapping(data, source=f"<built-in bay_car_park {angle_deg:g}>")


# name -> (factory, accepts parameters, description)
_REGISTRY: dict[str, tuple[Callable[..., World], bool, str]] = {
    "lab_236": (lab_236, False,
                "lab 2.3.6: two rooms, 0.95 m doors, a 2.4 m corridor; route lab_route"),
    "etsi_corridor": (etsi_corridor, True,
                      "ETSI corridor, 30 m, round pillars forming 3.0 x 1.0 m slots on both "
                      "sides (params: occupied_left, occupied_right, object_sides, occupant)"),
    "etsi_corridor_object": (lambda: etsi_corridor(object_sides=("left", "right")), False,
                             "ETSI corridor with a 0.4 m box 1 m into the first free slot of "
                             "each side"),
    "campus_buildings": (campus_buildings, False,
                         "scene 1, campus buildings and lawns (95 x 77 m); routes route1, route2"),
    "tourism_car_park": (tourism_car_park, False,
                         "scene 2, car park with rows of trees and narrow gaps (110 x 78 m); "
                         "route route3"),
    "justice_park": (justice_park, False,
                     "scene 3, park with trees, a building and a pedestrian (77 x 54 m); "
                     "route route4"),
    "public_parking": (public_parking, True,
                       "public car park, 2 x 6 parallel slots 2.125 x 1.0 m, 3.0 m aisle, empty "
                       "(params: occupied_left, occupied_right, random_occupancy, seed, "
                       "occupant)"),
    "public_parking_first_occupied": (
        lambda: public_parking(occupied_left=(0,), occupied_right=(0,)), False,
        "public car park with the first slot of each side occupied"),
    "public_parking_random1": (lambda: public_parking_one_free(seed=1), False,
                               "public car park, random occupancy #1: one free slot per side"),
    "public_parking_random2": (lambda: public_parking_one_free(seed=2), False,
                               "public car park, random occupancy #2: one free slot per side"),
    "perpendicular_bays": (lambda: bay_car_park(90.0), False,
                           "8 perpendicular bays 1.1 x 1.6 m on a 3.5 m aisle, bay 4 free"),
    "angled_bays_60": (lambda: bay_car_park(60.0), False,
                       "8 bays at 60 deg to the aisle, 1.1 x 1.6 m, bay 4 free"),
    "angled_bays_45": (lambda: bay_car_park(45.0), False,
                       "8 bays at 45 deg to the aisle, 1.1 x 1.6 m, bay 4 free"),
    "bay_car_park": (bay_car_park, True,
                     "a row of bays (params: angle_deg, n_bays, free, bay_width_m, "
                     "bay_depth_m, aisle_m)"),
}


def builtin_names() -> list[str]:
    """Names of the built-in scenarios, in a stable order."""
    return list(_REGISTRY)


def describe_builtins() -> list[dict[str, str]]:
    """``[{"name": ..., "description": ...}, ...]`` for every built-in scenario."""
    return [{"name": n, "description": d} for n, (_, _, d) in _REGISTRY.items()]


def _named(world: World, name: str) -> World:
    if world.name == name:
        return world
    return dataclasses.replace(world, name=name, source=f"<built-in {name}>")


@lru_cache(maxsize=32)
def _cached(name: str) -> World:
    return _named(_REGISTRY[name][0](), name)


def load_builtin(name: str, **params: Any) -> World:
    """Build the named scenario; only parameterised ones accept ``params``."""
    if name not in _REGISTRY:
        raise ConfigError(f"unknown scenario {name!r}; built-in scenarios: "
                          f"{', '.join(_REGISTRY)} (or give a scene file path)")
    factory, takes_params, _ = _REGISTRY[name]
    if not params:
        return _cached(name)
    if not takes_params:
        raise ConfigError(f"scenario {name!r} takes no parameters, got {', '.join(params)}")
    try:
        return _named(factory(**params), name)
    except TypeError as exc:
        raise ConfigError(f"scenario {name!r}: {exc}") from None
