"""The experiment commands' parsers (cli/experiments_nav.py, experiments_parking.py,
experiments_localization.py, experiments_seeds.py): the headline configuration is the
default, and every experiment takes ``--seeds`` and ``--workers``."""

from __future__ import annotations

import pytest

from ackernav.cli import build_parser
from ackernav.cli.experiments_seeds import add_seed_arguments


@pytest.mark.parametrize("command", ["avoidance", "lab", "localization", "parking"])
def test_every_experiment_takes_seeds_and_workers(command: str) -> None:
    args = build_parser().parse_args(["experiments", command, "--seeds", "100:125",
                                      "--workers", "2"])
    assert args.seeds == "100:125" and args.workers == 2


@pytest.mark.parametrize("command", ["avoidance", "lab", "parking"])
def test_the_headline_configuration_is_the_default(command: str) -> None:
    args = build_parser().parse_args(["experiments", command])
    assert args.pose_source == "amcl" and args.noise == "default"
    assert args.seeds is None


def test_seed_arguments_parse_trials_or_a_range() -> None:
    import argparse

    p = argparse.ArgumentParser()
    add_seed_arguments(p, 3, "per trial")
    assert p.parse_args(["--trials", "4"]).trials == 4
    assert p.parse_args(["--seeds", "5:9"]).seeds == "5:9"


@pytest.mark.parametrize("command", ["avoidance", "lab"])
def test_the_world_the_robot_meets_is_not_its_map_by_default(command: str) -> None:
    args = build_parser().parse_args(["experiments", command])
    assert args.map_source == "slam"
    if command == "avoidance":
        assert args.variants == "mixed,blocked" and args.agents_yield is False
