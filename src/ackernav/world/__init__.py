"""Scenes: the immutable World, scene files and built-in scenarios (layer 2)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ackernav.errors import ConfigError
from ackernav.world.builtins import builtin_names, describe_builtins, load_builtin
from ackernav.world.model import Agent, Obstacle, ParkingRow, Route, Slot, World
from ackernav.world.scene_file import load_scene, save_scene, scene_from_mapping

__all__ = ["Agent", "Obstacle", "ParkingRow", "Route", "Slot", "World", "describe_scenarios",
           "load_scene", "load_world", "save_scene", "scenario_names", "scene_from_mapping"]


def scenario_names() -> list[str]:
    """Names of the built-in scenarios."""
    return builtin_names()


def describe_scenarios() -> list[dict[str, str]]:
    """``{"name", "description"}`` of every built-in scenario."""
    return describe_builtins()


def load_world(name_or_path: str | Path, **params: Any) -> World:
    """A built-in scenario by name (with its parameters), a YAML scene file by path, or a
    generated scene ``family:NAME:SEED`` (:mod:`ackernav.world.generate`)."""
    text = str(name_or_path)
    if text.startswith("family:"):
        if params:
            raise ConfigError(f"{text}: generated scenes take no parameters, got "
                              f"{', '.join(params)}")
        from ackernav.world.generate import world_from_reference

        return world_from_reference(text)
    if text in builtin_names():
        return load_builtin(text, **params)
    path = Path(text)
    if path.suffix.lower() in (".yaml", ".yml") or path.exists():
        if params:
            raise ConfigError(f"{path}: scene files take no parameters, got {', '.join(params)}")
        return load_scene(path)
    raise ConfigError(f"unknown scenario {text!r}; built-in scenarios: "
                      f"{', '.join(builtin_names())} (or give a scene file path, or "
                      "family:NAME:SEED for a generated scene)")
