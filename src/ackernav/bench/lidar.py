"""``ackernav bench lidar``: scans per second from random free poses, one process.

``--mode vector`` (the default) casts the 1081-beam laser in the built-in scenes' exact
geometry. ``--mode raster`` turns each scene into a raster-walled one (the scene rasterised
at ``--resolution``, written as a Nav2 map, loaded back as ``raster_walls``), adds the map
files of ``--maps``, and casts through the cells; ``--f1tenth`` puts f1tenth_gym's ray
marcher (``ScanSimulator2D``, when installed) beside it on the same map and laser poses, with
its beam layout (1080 beams over 4.7 rad, 30 m), one scan per call as its API goes. Every
raster entry checks its ranges on ``--check-poses`` poses against a slab test of every
occupied square (``max_error_m``).
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ackernav.bench._calib import calib_ms, median_ms

__all__ = ["HELP", "NAME", "add_arguments", "free_poses", "run", "slab_ranges"]

NAME = "lidar"
HELP = "laser ray casting: scans per second (vector scenes, raster walls, f1tenth_gym beside)"
SCENES = ("public_parking", "tourism_car_park")
F1TENTH_BEAMS, F1TENTH_FOV_RAD, F1TENTH_RANGE_M = 1080, 4.7, 30.0  # its ScanSimulator2D setup


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of the benchmark."""
    parser.add_argument("--poses", type=int, default=1000, help="random free poses per scene")
    parser.add_argument("--repeats", type=int, default=5, help="timed repeats (median)")
    parser.add_argument("--laser", default="utm30lx", help="laser profile")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--scenes", default=",".join(SCENES), help="comma-separated scenes")
    parser.add_argument("--mode", default="vector", choices=("vector", "raster", "both"),
                        help="exact scene geometry, raster walls, or both")
    parser.add_argument("--resolution", type=float, default=0.05,
                        help="raster mode: cell size the scenes are rasterised at (m)")
    parser.add_argument("--maps", default="",
                        help="raster mode: comma-separated Nav2 map YAML files to add")
    parser.add_argument("--f1tenth", action="store_true",
                        help="raster mode: time f1tenth_gym's ScanSimulator2D beside (needs "
                             "f1tenth_gym installed)")
    parser.add_argument("--check-poses", type=int, default=3,
                        help="raster mode: poses checked against the exact slab reference")


def free_poses(world: Any, footprint: Any, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` uniform random base_link poses in the World's bounds where the footprint is free."""
    from ackernav.sim.collision import CollisionChecker

    checker = CollisionChecker(world, footprint)
    x0, y0, x1, y1 = world.bounds
    out: list[np.ndarray] = []
    while len(out) < n:
        cand = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(-np.pi, np.pi)])
        if not checker.collides(cand) and not checker.contacts(cand):
            out.append(cand)
    return np.array(out)


def slab_ranges(occupied: NDArray[np.bool_], origin_xy: tuple[float, float], cell_m: float,
                laser_pose: NDArray[np.float64], dirs: NDArray[np.float64]) -> NDArray[np.float64]:
    """Exact reference: each ray's nearest entry t >= 0 into any occupied closed square,
    by the slab test against every square (inf: none). Slow; for checking."""
    rows, cols = np.nonzero(occupied)
    lo_x, lo_y = origin_xy[0] + cols * cell_m, origin_xy[1] + rows * cell_m
    hi_x, hi_y = origin_xy[0] + (cols + 1) * cell_m, origin_xy[1] + (rows + 1) * cell_m
    out = np.full(dirs.shape[0], np.inf)
    for i, (dx, dy) in enumerate(dirs):
        near, far = np.full(rows.size, -np.inf), np.full(rows.size, np.inf)
        for lo, hi, o, d in ((lo_x, hi_x, laser_pose[0], dx), (lo_y, hi_y, laser_pose[1], dy)):
            if d == 0.0:
                near = np.where((lo <= o) & (o <= hi), near, np.inf)
                continue
            a, b = (lo - o) / d, (hi - o) / d
            near, far = np.maximum(near, np.minimum(a, b)), np.minimum(far, np.maximum(a, b))
        ok = (far >= near) & (far >= 0.0)
        if ok.any():
            out[i] = max(float(near[ok].min()), 0.0)
    return out


def _vector(args: argparse.Namespace, profile: Any, laser: Any) -> dict[str, Any]:
    from ackernav.sim.laser import LaserSimulator
    from ackernav.world import load_world

    summary: dict[str, Any] = {}
    details: dict[str, Any] = {}
    for name in [s for s in args.scenes.split(",") if s]:
        world = load_world(name)
        t0 = time.perf_counter()
        sim = LaserSimulator(world, profile.laser_mount, laser)
        sim.ranges(np.zeros((1, 3)))  # build the grid, compile or load the kernel
        setup_ms = (time.perf_counter() - t0) * 1e3
        poses = free_poses(world, profile.footprint, args.poses, np.random.default_rng(args.seed))
        ms = median_ms(lambda sim=sim, poses=poses: sim.ranges(poses), repeats=args.repeats,
                       warmup=1)
        r = sim.ranges(poses)
        summary[name] = {"scans_per_s": round(poses.shape[0] / (ms / 1e3), 1),
                         "beams": laser.beams, "median_ms_per_scan": ms / poses.shape[0]}
        details[name] = {"bounds": list(world.bounds), "segments": int(world.segments.shape[0]),
                         "circles": int(world.circles.shape[0]),
                         "finite_beam_rate": float(np.isfinite(r).mean()),
                         "setup_ms": setup_ms}
    summary["inputs"] = details
    return summary


def _raster_maps(args: argparse.Namespace, folder: Path) -> list[tuple[str, Path, str]]:
    """(label, map YAML) of every raster entry: the scenes rasterised, then ``--maps``."""
    from ackernav.maps import rasterize_world, save_map
    from ackernav.world import load_world

    out = []
    for name in [s for s in args.scenes.split(",") if s]:
        path = folder / f"{name}.yaml"
        save_map(rasterize_world(load_world(name), args.resolution), path)
        out.append((f"{name}@{args.resolution:g}m", path, "the scene rasterised"))
    for m in [s for s in args.maps.split(",") if s]:
        out.append((Path(m).stem, Path(m).resolve(), str(m)))
    return out


def _f1tenth() -> Any:
    try:
        from f110_gym.envs.laser_models import ScanSimulator2D
    except ImportError:
        from ackernav.errors import AckernavError

        raise AckernavError("--f1tenth needs f1tenth_gym's Python package f110_gym importable "
                            "(it is not on PyPI: pip install it from its repository)") from None
    return ScanSimulator2D


def _max_error(sim: Any, world: Any, poses: NDArray[np.float64], got: NDArray[np.float64],
               laser: Any) -> float:
    """Largest |ours - exact| over the beams of ``poses`` (both finite, same inf pattern)."""
    walls = world.raster_walls
    worst = 0.0
    a = laser.angles()
    for pose, row in zip(poses, got, strict=True):
        lp = sim.laser_poses(pose)
        c, s = math.cos(lp[2]), math.sin(lp[2])
        dirs = np.stack([np.cos(a) * c - np.sin(a) * s, np.sin(a) * c + np.cos(a) * s], 1)
        ref = slab_ranges(walls.occupied, (walls.origin_x_m, walls.origin_y_m),
                          walls.resolution_m, lp, dirs)
        ref[ref > laser.range_max_m] = np.inf
        ref[ref < laser.range_min_m] = -np.inf
        fin = np.isfinite(ref)
        if not np.array_equal(fin, np.isfinite(row)) or not np.array_equal(row[~fin], ref[~fin]):
            return math.inf
        if fin.any():
            worst = max(worst, float(np.abs(row[fin] - ref[fin]).max()))
    return worst


def _raster(args: argparse.Namespace, profile: Any, laser: Any) -> dict[str, Any]:
    from ackernav.robot.laser import LaserProfile
    from ackernav.robot.profile import LaserMount
    from ackernav.sim.laser import LaserSimulator
    from ackernav.world.scene_file import scene_from_mapping

    f1_cls = _f1tenth() if args.f1tenth else None
    summary: dict[str, Any] = {}
    details: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for label, path, origin in _raster_maps(args, Path(tmp)):
            t0 = time.perf_counter()
            world = scene_from_mapping({"name": label, "raster_walls": {"map": str(path)}},
                                       "<bench>")
            load_ms = (time.perf_counter() - t0) * 1e3
            poses = free_poses(world, profile.footprint, args.poses,
                               np.random.default_rng(args.seed))
            entry: dict[str, Any] = {}
            lasers = [("", laser, profile.laser_mount)]
            if f1_cls is not None:  # f1tenth's beams, cast from the poses themselves
                n, fov = F1TENTH_BEAMS, F1TENTH_FOV_RAD
                lasers.append(("f1tenth_layout_", LaserProfile(
                    "f1tenth", -fov / 2, fov / 2, fov / (n - 1), n, laser.scan_period_s, 0.0,
                    F1TENTH_RANGE_M), LaserMount(0.0, 0.0, 0.0, 0.0)))
            for prefix, las, mount in lasers:
                sim = LaserSimulator(world, mount, las)
                sim.ranges(poses[:1])
                ms = median_ms(lambda sim=sim, poses=poses: sim.ranges(poses),
                               repeats=args.repeats, warmup=1)
                one_ms = median_ms(
                    lambda sim=sim, poses=poses: [sim.ranges(p[None]) for p in poses],
                    repeats=max(1, args.repeats // 2), warmup=0)
                got = sim.ranges(poses)
                k = min(args.check_poses, poses.shape[0])
                entry[prefix + "scans_per_s"] = round(poses.shape[0] / (ms / 1e3), 1)
                entry[prefix + "scans_per_s_one_per_call"] = round(
                    poses.shape[0] / (one_ms / 1e3), 1)
                entry[prefix + "beams"] = las.beams
                entry[prefix + "max_error_m"] = _max_error(sim, world, poses[:k], got[:k], las)
                entry[prefix + "finite_beam_rate"] = float(np.isfinite(got).mean())
            if f1_cls is not None:  # interleaved rounds: the same load for both
                f1 = f1_cls(F1TENTH_BEAMS, F1TENTH_FOV_RAD, max_range=F1TENTH_RANGE_M)
                f1.set_map(str(path), Path(_image_of(path)).suffix)
                f1.scan(poses[0], None)
                sim = LaserSimulator(world, lasers[1][2], lasers[1][1])
                ours, ours_one, theirs = _interleaved_ms(
                    [lambda sim=sim, poses=poses: sim.ranges(poses),
                     lambda sim=sim, poses=poses: [sim.ranges(p[None]) for p in poses],
                     lambda f1=f1, poses=poses: [f1.scan(p, None) for p in poses]],
                    args.repeats)
                m = poses.shape[0]
                entry["f1tenth_scans_per_s"] = round(m / (theirs / 1e3), 1)
                entry["f1tenth_layout_scans_per_s"] = round(m / (ours / 1e3), 1)
                entry["f1tenth_layout_scans_per_s_one_per_call"] = round(m / (ours_one / 1e3), 1)
                entry["speedup_vs_f1tenth"] = round(theirs / ours, 2)
                entry["speedup_vs_f1tenth_one_per_call"] = round(theirs / ours_one, 2)
            summary[label] = entry
            walls = world.raster_walls
            assert walls is not None
            details[label] = {"map": origin,
                              "cells": [walls.width, walls.height],
                              "resolution_m": walls.resolution_m,
                              "occupied_cells": int(walls.occupied.sum()),
                              "load_ms": load_ms}
    summary["inputs"] = details
    return summary


def _interleaved_ms(fns: list[Any], repeats: int) -> list[float]:
    """Median wall time of each of ``fns`` in ms over ``repeats`` rounds that call each once
    (a drifting load falls on all of them alike)."""
    times: list[list[float]] = [[] for _ in fns]
    for _ in range(max(1, repeats)):
        for k, fn in enumerate(fns):
            t0 = time.perf_counter()
            fn()
            times[k].append((time.perf_counter() - t0) * 1e3)
    return [float(np.median(t)) for t in times]


def _image_of(yaml_path: Path) -> str:
    """The image file a map YAML names (f1tenth_gym looks it up by extension)."""
    import yaml

    doc = yaml.safe_load(yaml_path.read_text(encoding="utf-8"))
    return str(doc["image"])


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Time ``LaserSimulator.ranges`` over the poses; report the median scans per second."""
    from ackernav.robot import load_profile
    from ackernav.robot.laser import load_laser

    profile = load_profile("hunter2")
    laser = load_laser(args.laser)
    summary: dict[str, Any] = {}
    inputs: dict[str, Any] = {"poses": args.poses, "repeats": args.repeats, "laser": laser.name,
                              "seed": args.seed, "robot": profile.name, "mode": args.mode,
                              "pose_sampling": "uniform in scene bounds, footprint free",
                              "threads": 1}
    if args.mode in ("vector", "both"):
        vec = _vector(args, profile, laser)
        inputs["scenes"] = vec.pop("inputs")
        summary.update(vec)
    if args.mode in ("raster", "both"):
        ras = _raster(args, profile, laser)
        inputs["raster"] = ras.pop("inputs")
        inputs["resolution_m"] = args.resolution
        inputs["f1tenth"] = ({"beams": F1TENTH_BEAMS, "fov_rad": F1TENTH_FOV_RAD,
                              "max_range_m": F1TENTH_RANGE_M, "laser_pose": "the pose itself"}
                             if args.f1tenth else None)
        summary["raster"] = ras
    summary["inputs"] = inputs
    summary["calib_ms"] = calib_ms()
    return summary
