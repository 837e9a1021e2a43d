"""``ackernav scenes generate FAMILY --seed N -o scene.yaml``, ``ackernav scenes families`` and
``ackernav scenes check FAMILY|all --seeds A:B`` (every seed validated, generation time)."""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

from ackernav.cli._common import Commands, emit, non_negative_int

__all__ = ["register"]


def register(commands: Commands) -> None:
    """Add the ``scenes`` group: ``generate``, ``families``, ``check``."""
    commands.add_group("scenes", "generated scene families: draw, list, check")
    g = commands.command("generate", "draw scene SEED of FAMILY (a built-in family or a family "
                         "YAML file) and write it as a scene file", group="scenes")
    g.add_argument("family", help="built-in family name (ackernav scenes families) or a "
                   "family YAML file")
    g.add_argument("--seed", type=non_negative_int, default=0, help="scene seed (default 0)")
    g.add_argument("-o", "--output", required=True, help="scene YAML file to write")
    g.add_argument("--png", default=None, help="also draw the scene to this PNG file")
    g.add_argument("--json", action="store_true", help="print one JSON line")
    g.set_defaults(func=_generate)
    f = commands.command("families", "list the built-in scene families", group="scenes")
    f.add_argument("--json", action="store_true", help="print one JSON line")
    f.set_defaults(func=_families)
    c = commands.command("check", "draw every seed of FAMILY (or all built-in families), "
                         "validate each scene, and time the generation", group="scenes")
    c.add_argument("family", help="built-in family name, a family YAML file, or 'all'")
    c.add_argument("--seeds", default="0:100", help="A:B, seeds A..B-1 (default 0:100)")
    c.add_argument("--json", action="store_true", help="print one JSON line")
    c.set_defaults(func=_check)


def _generate(args: argparse.Namespace) -> int:
    from ackernav.world.generate import generate_scene
    from ackernav.world.scene_file import save_scene

    t0 = time.perf_counter()
    world = generate_scene(args.family, args.seed)
    gen_ms = (time.perf_counter() - t0) * 1e3
    save_scene(world, args.output)
    summary: dict[str, Any] = {"scene": world.name, "family": world.metadata["family"],
                               "seed": args.seed, "reference": world.metadata["reference"],
                               "output": args.output, "draws": world.metadata["draws"],
                               "generation_ms": gen_ms, "factors": world.metadata["factors"],
                               "obstacles": len(world.obstacles),
                               "free_slots": len(world.slots)}
    if args.png:
        from ackernav.viz.world import save_world_png

        summary["png"] = str(save_world_png(world, args.png))
    factors = ", ".join(f"{k} {v}" for k, v in world.metadata["factors"].items())
    emit(summary, args.json, f"{world.name}: wrote {args.output} ({factors})")
    return 0


def _families(args: argparse.Namespace) -> int:
    from ackernav.world.generate import describe_families

    items = describe_families()
    width = max(len(i["name"]) for i in items)
    human = "\n".join(f"{i['name']:<{width}}  [{i['generator']}] {i['description']}"
                      for i in items)
    emit({"families": items}, args.json, human)
    return 0


def _check_one(name: str, seeds: tuple[int, ...]) -> dict[str, Any]:
    from ackernav.errors import ConfigError
    from ackernav.robot.profile import load_profile
    from ackernav.world.generate import generate_scene, load_family

    fam = load_family(name)
    footprint = load_profile("hunter2").footprint
    generate_scene(fam, seeds[0], footprint)   # warm-up: compiled kernels, imports
    times: list[float] = []
    cpu: list[float] = []
    draws: list[int] = []
    failures: list[str] = []
    for seed in seeds:
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            world = generate_scene(fam, seed, footprint)
        except ConfigError as exc:
            failures.append(f"seed {seed}: {exc}")
            continue
        times.append((time.perf_counter() - t0) * 1e3)
        cpu.append((time.process_time() - c0) * 1e3)
        draws.append(int(world.metadata["draws"]))
    return {"family": fam.name, "generator": fam.generator, "scenes": len(seeds),
            "valid": len(times), "valid_rate": len(times) / len(seeds),
            "median_ms": statistics.median(times) if times else None,
            "max_ms": max(times) if times else None,
            # CPU time of this process: what a draw costs, whatever else the machine runs.
            "cpu_median_ms": statistics.median(cpu) if cpu else None,
            "cpu_max_ms": max(cpu) if cpu else None,
            "mean_draws": statistics.mean(draws) if draws else None,
            "max_draws": max(draws) if draws else None, "failures": failures[:5]}


def _check(args: argparse.Namespace) -> int:
    from ackernav.bench._calib import calib_ms
    from ackernav.experiments.seeds import parse_seeds
    from ackernav.world.generate import family_names

    seeds = parse_seeds(args.seeds)
    names = family_names() if args.family == "all" else [args.family]
    rows = [_check_one(n, seeds) for n in names]
    summary = {"families": rows, "calib_ms": calib_ms(),
               "inputs": {"families": names, "seeds": [seeds[0], seeds[-1] + 1],
                          "footprint": "hunter2", "timing": "generate_scene wall and process "
                          "CPU time per scene, one warm-up draw first"}}
    lines = [f"{'family':<18} {'valid':>9} {'median_ms':>9} {'max_ms':>7} {'cpu_median':>10} "
             f"{'cpu_max':>7} {'draws':>9}"]

    def ms(v: float | None) -> str:
        return "-" if v is None else f"{v:.1f}"

    for r in rows:
        dr = "-" if r["mean_draws"] is None else f"{r['mean_draws']:.2f}/{r['max_draws']}"
        lines.append(f"{r['family']:<18} {r['valid']:>4}/{r['scenes']:<4} "
                     f"{ms(r['median_ms']):>9} {ms(r['max_ms']):>7} "
                     f"{ms(r['cpu_median_ms']):>10} {ms(r['cpu_max_ms']):>7} {dr:>9}")
        lines += [f"  {f}" for f in r["failures"]]
    lines.append(f"calib_ms {summary['calib_ms']:.1f}")
    emit(summary, args.json, "\n".join(lines))
    return 0
