"""``ackernav bench scene-load``: load a generated scene file of N obstacles (a third each
circles, boxes and triangles on a 3 m lattice) and time its stages: reading and parsing the
YAML, building and validating the World (options records, shapely shapes, bounds and pose
checks). Wall and CPU seconds: on a shared machine CPU time is the steadier figure."""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Any

__all__ = ["HELP", "NAME", "add_arguments", "run", "write_scene"]

NAME = "scene-load"
HELP = "time loading a scene file of N obstacles (YAML parse, World build and checks)"
_PITCH_M = 3.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of the benchmark."""
    from ackernav.cli._common import positive_int

    parser.add_argument("--obstacles", type=positive_int, default=10_000,
                        help="obstacles in the generated scene (default 10000)")


def write_scene(path: Path, n: int) -> None:
    """A valid scene of ``n`` obstacles on a square lattice, the start in a free corner."""
    import yaml

    side = int(n ** 0.5) + 1
    obstacles: list[dict[str, Any]] = []
    for i in range(n):
        x, y = (i % side) * _PITCH_M, (i // side) * _PITCH_M
        if i % 3 == 0:
            obstacles.append({"type": "circle", "center": [x, y], "radius_m": 0.5})
        elif i % 3 == 1:
            obstacles.append({"type": "box", "center": [x, y], "size_m": [1.0, 1.0]})
        else:
            obstacles.append({"type": "polygon",
                              "points": [[x, y], [x + 1, y], [x, y + 1]]})
    far = side * _PITCH_M + 5.0
    doc = {"name": f"lattice{n}", "bounds": [-5.0, -5.0, far, far], "start": [-3.5, -3.5, 0.0],
           "obstacles": obstacles}
    path.write_text(yaml.safe_dump(doc, default_flow_style=None), encoding="utf-8")


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Time the stages once (a load is seconds long; repeats would add little)."""
    from ackernav.bench._calib import calib_ms
    from ackernav.config import load_yaml
    from ackernav.world.scene_file import scene_from_mapping

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "scene.yaml"
        write_scene(path, args.obstacles)
        size = path.stat().st_size
        w0, c0 = time.perf_counter(), time.process_time()
        doc = load_yaml(path)
        w1, c1 = time.perf_counter(), time.process_time()
        world = scene_from_mapping(doc, source=str(path))
        w2, c2 = time.perf_counter(), time.process_time()
    return {"bench": NAME,
            "inputs": {"obstacles": args.obstacles, "file_bytes": size,
                       "kinds": "circle, box, triangle (a third each)"},
            "obstacles_loaded": len(world.obstacles),
            "yaml_wall_s": w1 - w0, "yaml_cpu_s": c1 - c0,
            "build_wall_s": w2 - w1, "build_cpu_s": c2 - c1,
            "total_wall_s": w2 - w0, "total_cpu_s": c2 - c0, "calib_ms": calib_ms()}
