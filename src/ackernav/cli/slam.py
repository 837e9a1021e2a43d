"""``ackernav slam carmen FILE -o map.yaml``, ``ackernav slam bag FILE -o map.yaml``,
``ackernav slam score RESULT.tum REFERENCE`` and ``ackernav slam g2o FILE``."""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Iterator
from typing import Any

from ackernav.cli._common import (
    Commands,
    add_bag_topic_arguments,
    emit,
    non_negative_float,
    non_negative_int,
    positive_float,
)

__all__ = ["register"]


def register(commands: Commands) -> None:
    """Add ``slam carmen``, ``slam bag``, ``slam score`` and ``slam g2o``."""
    p = commands.command("carmen", "build a Nav2 map from a CARMEN log (FLASER, ROBOTLASER1, "
                         "ODOM)", group="slam")
    p.add_argument("file", help="CARMEN log (.log, .clf, optionally .gz)")
    p.add_argument("-o", "--output", required=True, help="map YAML to write (image beside it)")
    p.add_argument("--scans", type=non_negative_int, default=0,
                   help="use only the first N scans (0: all)")
    p.add_argument("--picture", default="", help="also draw map, trajectory and loops to PNG")
    p.add_argument("--g2o", default="", help="also write the keyframe pose graph as g2o")
    p.add_argument("--poses", default="", help="also write every scan's pose as TUM "
                   "(stamp x y z qx qy qz qw; the scan index as stamp in a time-free log)")
    p.add_argument("--perturb-odometry", default="", metavar="FRACTION,DEG_PER_M",
                   help="add seeded white noise to the logged odometry: translation std as a "
                   "fraction of each increment, yaw std in degrees per metre (e.g. 0.05,2)")
    p.add_argument("--seed", type=int, default=0, help="seed of --perturb-odometry")
    p.add_argument("--json", action="store_true", help="print one JSON line")
    p.set_defaults(func=_carmen)
    b = commands.command("bag", "build a Nav2 map from a bag's laser scans and odometry "
                         "(rosbag2 .mcap/.db3 or ROS 1 .bag)", group="slam")
    b.add_argument("file", help="bag file or rosbag2 folder")
    add_bag_topic_arguments(b)
    b.add_argument("--start", type=non_negative_float, default=0.0, help="skip the first S seconds")
    b.add_argument("--duration", type=non_negative_float, default=0.0,
                   help="use S seconds (0: all)")
    b.add_argument("-o", "--output", required=True, help="map YAML to write (image beside it)")
    b.add_argument("--picture", default="", help="also draw map, trajectory and loops to PNG")
    b.add_argument("--poses", default="", help="also write every used scan's pose as TUM")
    b.add_argument("--json", action="store_true", help="print one JSON line")
    b.set_defaults(func=_bag)
    sc = commands.command("score", "score a TUM trajectory against a reference (TUM, or a "
                          "CARMEN log's poses): RPE over 1 m pairs, ATE after a rigid 2D "
                          "alignment", group="slam")
    sc.add_argument("result", help="TUM trajectory to score (e.g. from slam carmen --poses)")
    sc.add_argument("reference", help="reference: TUM file, or a CARMEN log (.log, .clf, .gz)")
    sc.add_argument("--pair-distance", type=positive_float, default=1.0,
                    help="RPE pairs this many metres of reference travel apart")
    sc.add_argument("--max-dt", type=positive_float, default=0.02,
                    help="seconds two stamps may differ and still be the same instant")
    sc.add_argument("--json", action="store_true", help="print one JSON line")
    sc.set_defaults(func=_score)
    g = commands.command("g2o", "optimise a g2o 2D pose graph and print its objective",
                         group="slam")
    g.add_argument("file", help="g2o file (VERTEX_SE2, EDGE_SE2)")
    g.add_argument("--init", choices=("chordal", "given"), default="chordal",
                   help="initial guess: chordal relaxation or the file's vertices")
    g.add_argument("--kernel", choices=("none", "huber", "cauchy", "dcs"), default="none")
    g.add_argument("-o", "--output", default="", help="write the optimised graph here")
    g.add_argument("--json", action="store_true", help="print one JSON line")
    g.set_defaults(func=_g2o)


@contextlib.contextmanager
def _map_of(source: str) -> Iterator[None]:
    """Name the input when its map would exceed the grid-cell limit (a wild pose or range
    stretches the map's extent)."""
    from ackernav.limits import SizeLimitError

    try:
        yield
    except SizeLimitError as exc:
        raise SizeLimitError(f"{source}: the map of its scans: {exc} (a pose or range far "
                             "from the rest?)") from None


def _carmen(args: argparse.Namespace) -> int:
    import math
    import time

    from ackernav.maps.mapfile import save_map
    from ackernav.progress import Progress
    from ackernav.slam.carmen import read_carmen
    from ackernav.slam.g2o import write_g2o
    from ackernav.slam.offline import map_log

    noise = _perturbation(args.perturb_odometry)
    log = read_carmen(args.file)
    if args.scans > 0:
        log = log.head(args.scans)
    odometry = None
    if noise is not None:
        import numpy as np

        from ackernav.slam.evaluation import perturb_odometry
        odometry = perturb_odometry(log.robot_poses, np.random.default_rng(args.seed),
                                    noise[0], math.radians(noise[1]))
    t0 = time.perf_counter()
    with _map_of(args.file), Progress(len(log.scans), "slam") as bar:
        mapper = map_log(log, odometry, on_scan=lambda _k: bar.update())
        grid = mapper.build_grid()
    elapsed = time.perf_counter() - t0
    image = save_map(grid, args.output)
    if args.g2o:
        write_g2o(args.g2o, mapper.graph)
    if args.poses:
        from ackernav.slam.trajectory import write_tum
        stamps = log.stamps_s if log.has_stamps else range(len(log.scans))
        write_tum(args.poses, list(stamps), mapper.poses())
    if args.picture:
        from ackernav.viz.slam import draw_slam
        draw_slam(args.picture, grid, mapper.poses(), mapper.keyframe_poses,
                  mapper.loop_closures)
    duration = log.duration_s
    summary = {"file": args.file, "map": args.output, "image": str(image),
               "poses": args.poses or None, "scans": len(log.scans),
               "has_stamps": log.has_stamps, "duration_s": duration, "time_s": elapsed,
               "realtime_factor": None if duration is None else duration / max(elapsed, 1e-9),
               "odometry_noise": None if noise is None else {
                   "distance_fraction": noise[0], "deg_per_m": noise[1], "seed": args.seed},
               "skipped": log.skipped, "nan_ranges": log.nan_ranges, **mapper.stats}
    human = (f"{args.output}: {grid.geometry.width}x{grid.geometry.height} cells from "
             f"{len(log.scans)} scans, {mapper.stats['keyframes']} keyframes, "
             f"{mapper.stats['loop_closures']} loop closures in {elapsed:.1f} s"
             + (f"; skipped {log.skipped}" if log.skipped else ""))
    emit(summary, args.json, human)
    return 0


def _perturbation(text: str) -> tuple[float, float] | None:
    """``--perturb-odometry FRACTION,DEG_PER_M`` -> the pair (None when not given)."""
    from ackernav.errors import ConfigError

    if not text:
        return None
    try:
        frac, deg = (float(v) for v in text.split(","))
    except ValueError:
        raise ConfigError(f"--perturb-odometry {text!r}: expected FRACTION,DEG_PER_M, e.g. "
                          "0.05,2") from None
    if not (0.0 <= frac <= 1.0 and 0.0 <= deg <= 90.0):
        raise ConfigError(f"--perturb-odometry {text!r}: FRACTION must be in [0, 1] and "
                          "DEG_PER_M in [0, 90]")
    return frac, deg


def _reference(path: str) -> Any:
    """A reference trajectory: a TUM file, or a CARMEN log's laser poses (time-free when its
    stamps are no clock)."""
    import numpy as np

    from ackernav.slam.trajectory import Trajectory, read_tum

    name = path.lower()
    if name.endswith((".log", ".clf", ".gz", ".log.gz", ".clf.gz")):
        from ackernav.slam.carmen import read_carmen
        log = read_carmen(path)
        stamps = log.stamps_s if log.has_stamps else np.zeros(len(log.scans))
        return Trajectory(stamps, log.laser_poses, path)
    return read_tum(path)


def _score(args: argparse.Namespace) -> int:
    from ackernav.slam.trajectory import read_tum, score

    result = read_tum(args.result)
    reference = _reference(args.reference)
    figures = score(result, reference, args.pair_distance, args.max_dt)
    summary = {"result": args.result, "reference": args.reference, **figures}
    emit(summary, args.json, f"{args.result} vs {args.reference}: ATE {figures['ate_m']:.3f} m, "
         f"RPE {figures['rpe_m']:.3f} m / {figures['rpe_deg']:.2f} deg over "
         f"{figures['rpe_pairs']} pairs of {args.pair_distance:g} m ({figures['association']})")
    return 0


def _laser_offset(reader: Any, topic: str, base: str, laser: str) -> tuple[float, float, float]:
    """The ``base -> laser`` transform from /tf_static or ``topic`` (identity if the scan is
    in the base frame); an error naming the frames if neither has it."""
    from ackernav.interop.bag import TopicNotFoundError

    if laser in ("", base):
        return (0.0, 0.0, 0.0)
    for tf_topic in ("/tf_static", topic):
        if tf_topic not in reader.topics:
            continue
        for t in reader.transforms(tf_topic):
            if t.frame_id.lstrip("/") == base and t.child_frame_id.lstrip("/") == laser:
                return (t.x, t.y, t.yaw)
    raise TopicNotFoundError(f"no '{base}' -> '{laser}' transform on /tf_static or {topic} in "
                             f"bag '{reader.path}': the laser mount is unknown")


def _bag(args: argparse.Namespace) -> int:
    import time

    from ackernav.interop.bag import TopicNotFoundError, open_bag
    from ackernav.maps.mapfile import save_map
    from ackernav.progress import Progress
    from ackernav.slam.offline import map_records

    with open_bag(args.file) as reader:
        topics = reader.topics
        if args.scan not in topics:
            have = ", ".join(f"{n} ({m})" for n, m in sorted(topics.items())) or "none"
            raise TopicNotFoundError(f"scan topic '{args.scan}' is not in bag '{args.file}'; "
                                     f"it has: {have}")
        scans = list(reader.scans(args.scan))
        if args.odom in topics:
            odom = list(reader.odometry(args.odom))
            odom_source = args.odom
        elif args.tf in topics:
            odom = reader.odometry_from_tf(args.odom_frame, args.base_frame, args.tf)
            odom_source = f"{args.tf} {args.odom_frame}->{args.base_frame}"
        else:
            have = ", ".join(sorted(topics)) or "none"
            raise TopicNotFoundError(f"odometry topic '{args.odom}' is not in bag "
                                     f"'{args.file}' and there is no '{args.tf}' to take it "
                                     f"from; the bag has: {have}")
        laser = scans[0].frame_id.lstrip("/") if scans else ""
        offset = _laser_offset(reader, args.tf, args.base_frame, laser)
    if not scans:
        raise TopicNotFoundError(f"scan topic '{args.scan}' in bag '{args.file}' has no "
                                 "messages")
    t_first = scans[0].stamp_ns + int(args.start * 1e9)
    t_last = t_first + int(args.duration * 1e9) if args.duration > 0 else None
    scans = [s for s in scans if s.stamp_ns >= t_first
             and (t_last is None or s.stamp_ns <= t_last)]
    t0 = time.perf_counter()
    with _map_of(args.file), Progress(len(scans), "slam") as bar:
        mapper, used = map_records(scans, odom, offset, on_scan=lambda _k: bar.update())
    if not used.any():
        raise TopicNotFoundError(f"odometry ({odom_source}) in bag '{args.file}' does not "
                                 f"overlap the scans of '{args.scan}' in time")
    with _map_of(args.file):
        grid = mapper.build_grid()
    elapsed = time.perf_counter() - t0
    image = save_map(grid, args.output)
    if args.picture:
        from ackernav.viz.slam import draw_slam
        draw_slam(args.picture, grid, mapper.poses(), mapper.keyframe_poses,
                  mapper.loop_closures, title=f"{args.file} ({args.scan}, {odom_source})")
    used_scans = [s for s, u in zip(scans, used, strict=True) if u]
    duration = (used_scans[-1].stamp_ns - used_scans[0].stamp_ns) / 1e9
    if args.poses:
        from ackernav.slam.trajectory import write_tum
        write_tum(args.poses, [sc.stamp_ns / 1e9 for sc in used_scans], mapper.poses())
    summary = {"file": args.file, "map": args.output, "image": str(image),
               "scan_topic": args.scan, "odometry": odom_source, "laser_offset": offset,
               "scans": int(used.sum()), "skipped_scans": int((~used).sum()),
               "duration_s": duration, "time_s": elapsed,
               "realtime_factor": duration / max(elapsed, 1e-9),
               "width": grid.geometry.width, "height": grid.geometry.height, **mapper.stats}
    human = (f"{args.output}: {grid.geometry.width}x{grid.geometry.height} cells from "
             f"{summary['scans']} scans ({duration:.0f} s), {mapper.stats['keyframes']} "
             f"keyframes, {mapper.stats['loop_closures']} loop closures in {elapsed:.1f} s")
    emit(summary, args.json, human)
    return 0


def _g2o(args: argparse.Namespace) -> int:
    from ackernav.slam.g2o import read_g2o, write_g2o
    from ackernav.slam.pose_graph import PoseGraphOptions, optimize, sesync_objective

    f = read_g2o(args.file)
    result = optimize(f.graph, PoseGraphOptions(initialization=args.init,
                                                robust_kernel=args.kernel))
    if args.output:
        from dataclasses import replace
        write_g2o(args.output, replace(f.graph, poses=result.poses), f.vertex_ids)
    summary = {"file": args.file, "vertices": f.graph.num_vertices,
               "edges": f.graph.num_edges, "objective": result.chi2,
               "initial_objective": result.initial_chi2,
               "sesync_objective_at_solution": sesync_objective(result.poses, f.graph),
               "iterations": result.iterations, "converged": result.converged,
               "time_s": result.time_s, "skipped": f.skipped}
    human = (f"{args.file}: chi2 {result.initial_chi2:.6g} -> {result.chi2:.6g} "
             f"({result.iterations} iterations, {result.time_s:.2f} s)")
    emit(summary, args.json, human)
    return 0
