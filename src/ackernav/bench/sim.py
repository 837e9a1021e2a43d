"""``ackernav bench sim``: real-time factor of the simulator alone on a scripted aisle drive."""

from __future__ import annotations

import argparse
import math
import statistics
import time
from typing import Any

from ackernav.bench._calib import calib_ms
from ackernav.cli._common import positive_float

__all__ = ["HELP", "NAME", "add_arguments", "run"]

NAME = "sim"
HELP = "simulator real-time factor: vehicle, 40 Hz laser, contacts, a drive down the aisle"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of the benchmark."""
    parser.add_argument("--scene", default="public_parking")
    parser.add_argument("--duration-s", type=positive_float, default=20.0, help="simulated seconds")
    parser.add_argument("--speed-mps", type=float, default=0.5)
    parser.add_argument("--control-hz", type=float, default=20.0)
    parser.add_argument("--physics-dt-s", type=float, default=0.01)
    parser.add_argument("--noise", default="default")
    parser.add_argument("--repeats", type=int, default=3)


def _drive(sim: Any, args: argparse.Namespace) -> dict[str, Any]:
    from ackernav.robot.interface import Twist

    _, info = sim.reset(0)
    start = info.start_pose
    period = 1.0 / args.control_hz
    scans = contacts = 0
    t0 = time.perf_counter()
    for _ in range(round(args.duration_s / period)):
        p = sim.true_pose  # scripted: hold the start line and heading
        dx, dy = p.x - start.x, p.y - start.y
        lateral = -math.sin(start.yaw) * dx + math.cos(start.yaw) * dy
        err = math.atan2(math.sin(p.yaw - start.yaw), math.cos(p.yaw - start.yaw))
        obs, info = sim.step(Twist(args.speed_mps, -1.5 * lateral - 2.0 * err), period)
        scans += len(obs.scans)
        contacts += len(info.contacts)
    wall = time.perf_counter() - t0
    return {"wall_s": wall, "sim_s": sim.time_s, "scans": scans, "contacts": contacts,
            "distance_m": info.true_pose.distance_to(start)}


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Drive ``--duration-s`` of simulated time ``--repeats`` times; report the median factor."""
    from ackernav.robot import load_profile
    from ackernav.sim import SimOptions, Simulator
    from ackernav.world import load_world

    world = load_world(args.scene)
    sim = Simulator(world, load_profile("hunter2"),
                    SimOptions(physics_dt_s=args.physics_dt_s, noise=args.noise))
    sim.reset(0)
    sim.step(sim_twist(), 0.1)  # warm the kernels
    runs = [_drive(sim, args) for _ in range(max(1, args.repeats))]
    factors = [r["sim_s"] / r["wall_s"] for r in runs]
    last = runs[-1]
    return {
        "realtime_factor": round(statistics.median(factors), 1),
        "realtime_factors": [round(f, 1) for f in factors],
        "ms_per_sim_s": 1e3 * statistics.median(r["wall_s"] / r["sim_s"] for r in runs),
        "scans": last["scans"], "contacts": last["contacts"], "distance_m": last["distance_m"],
        "inputs": {"scene": args.scene, "duration_s": args.duration_s,
                   "speed_mps": args.speed_mps, "control_hz": args.control_hz,
                   "physics_hz": 1.0 / args.physics_dt_s, "laser": sim.laser.name,
                   "laser_hz": sim.laser.rate_hz, "beams": sim.laser.beams, "noise": args.noise,
                   "collisions": "exact footprint swept along every physics step",
                   "repeats": args.repeats},
        "calib_ms": calib_ms(),
    }


def sim_twist() -> Any:
    """A zero command (warm-up)."""
    from ackernav.robot.interface import Twist

    return Twist(0.0, 0.0)
