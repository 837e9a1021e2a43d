"""``ackernav localize NAME|PATH [--route R] [--global] -o run/``: drive a route in the simulator
with AMCL and draw estimate vs ground truth; ``--bag FILE --map map.yaml``: AMCL on a log."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import numpy as np

from ackernav.cli._common import Commands, emit, non_negative_int, positive_float

__all__ = ["register"]

_MODELS = {"ackermann": "ackermann", "omni": "omnidirectional", "omnidirectional":
           "omnidirectional", "differential": "differential"}


def register(commands: Commands) -> None:
    """Add ``localize``."""
    p = commands.command("localize", "run AMCL along a route (or on a bag) and compare it "
                         "with the ground truth")
    p.add_argument("scenario", nargs="?", default="", help="built-in scene or scene file "
                   "(not with --bag)")
    p.add_argument("--route", default="", help="route name (default: the scene's first)")
    p.add_argument("--global", dest="global_", action="store_true",
                   help="global localisation (particles over the free space)")
    p.add_argument("--model", "--motion-model", dest="model", default="",
                   choices=sorted(_MODELS),
                   help="AMCL motion model (default ackermann; with --bag differential)")
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--max-distance-m", type=positive_float, default=1e9,
                   help="stop after this much travel (default: the whole route)")
    p.add_argument("--drive-on", choices=("truth", "estimate"), default="truth",
                   help="pose the route follower steers on (default truth)")
    p.add_argument("--initial", default="", help="initial pose x,y,yaw (default: the true "
                   "start perturbed by +-0.3 m, +-10 deg; with --bag: required unless --global)")
    p.add_argument("--amcl", default="", help="YAML of AMCL options (over the experiment's)")
    p.add_argument("--bag", default="", help="ROS 1 / ROS 2 bag to localise in")
    p.add_argument("--map", default="", help="Nav2 map YAML (with --bag)")
    p.add_argument("--scan-topic", default="/base_scan", help="scan topic in the bag")
    p.add_argument("--laser-pose", default="",
                   help="laser in base_link x,y,yaw for the bag (default: the base -> laser "
                   "transform on /tf_static or --tf; this option overrides it, with a warning "
                   "if they disagree)")
    p.add_argument("--odom", default="", help="bag: nav_msgs/Odometry topic (default: the "
                   "--odom-frame -> --base-frame transform on --tf)")
    p.add_argument("--tf", default="/tf", help="bag: tf topic")
    p.add_argument("--odom-frame", default="odom", help="bag: tf parent frame of the odometry")
    p.add_argument("--base-frame", default="base_link", help="bag: tf frame of the robot")
    p.add_argument("--converged-std-m", type=positive_float, default=0.5,
                   help="bag: warn when the final position spread exceeds this (m)")
    p.add_argument("--converged-std-deg", type=positive_float, default=10.0,
                   help="bag: warn when the final heading spread exceeds this (deg)")
    p.add_argument("--max-scans", type=non_negative_int, default=0,
                   help="bag: use the first N scans")
    p.add_argument("-o", "--output", required=True, help="run folder")
    p.add_argument("--json", action="store_true", help="print one JSON line")
    p.set_defaults(func=_run)


def _options(args: argparse.Namespace, extra: dict[str, Any] | None = None) -> Any:
    from ackernav.config import from_mapping, load_yaml
    from ackernav.experiments.localization import EXPERIMENT_AMCL
    from ackernav.localization.options import AmclOptions

    data: dict[str, Any] = {**EXPERIMENT_AMCL, **(extra or {})}
    if args.amcl:
        data.update(dict(load_yaml(args.amcl)))
    data["robot_model_type"] = _MODELS[args.model or "ackermann"]
    return from_mapping(AmclOptions, data, source=args.amcl or "localize", section="amcl")


def _run(args: argparse.Namespace) -> int:
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    if args.bag:
        return _run_bag(args, out)
    if not args.scenario:
        from ackernav.errors import ConfigError
        raise ConfigError("localize: give a scene NAME|PATH, or --bag FILE --map map.yaml")
    return _run_sim(args, out)


def _run_sim(args: argparse.Namespace, out: Path) -> int:
    from ackernav.experiments.localization import (
        GLOBAL_AMCL,
        GLOBAL_SCENES,
        drive_route,
        error_metrics,
        global_metrics,
        perturbed_estimate,
        scene_and_map,
    )
    from ackernav.geometry.se2 import parse_pose
    from ackernav.io import write_json
    from ackernav.localization.pose_source import make_pose_source
    from ackernav.robot.profile import load_profile

    world, grid = scene_and_map(args.scenario)
    route = args.route or next(iter(world.routes), "")
    profile = load_profile("hunter2")
    rng_init, rng_filter = np.random.default_rng([args.seed, 7]).spawn(2)
    extra = GLOBAL_AMCL if args.global_ else None
    opts = _options(args, extra)
    src = make_pose_source("amcl", grid=grid, profile=profile, rng=rng_filter, options=opts,
                           global_localization=args.global_)
    init: Any = None
    if args.initial:
        init = parse_pose(args.initial, "--initial")
    elif not args.global_:
        init = perturbed_estimate(rng_init, 0.3, math.radians(10.0))
    snaps = (0.0, 2.0, 10.0, 1e9) if args.global_ else (0.0, 5.0, 1e9)
    run = drive_route(world, route, {"amcl": src}, init, args.seed, args.max_distance_m,
                      drive_on=args.drive_on, snapshot_at_m=snaps, profile=profile)
    pos, yaw = run.errors("amcl")
    metrics = (global_metrics if args.global_ else error_metrics)(run.distance_m, pos, yaw)
    _write_errors(out / "errors.csv", run.t_s, run.distance_m, run.true_poses,
                  run.estimates["amcl"], pos, yaw)
    png = out / "localize.png"
    _draw(png, grid, run.true_poses, run.estimates["amcl"], run.snapshots,
          f"{world.name} {route}: AMCL ({opts.robot_model_type}"
          f"{', global' if args.global_ else ''}) vs truth", world=world)
    summary = {
        "scenario": world.name, "route": route, "pose_source": "amcl",
        "model": opts.robot_model_type, "global": bool(args.global_), "seed": args.seed,
        "distance_m": float(run.distance_m[-1]), "duration_s": float(run.t_s[-1]),
        "stop_reason": run.stop_reason, "contacts": run.contacts, "drive_on": args.drive_on,
        "mean_pos_err_m": float(pos.mean()), "max_pos_err_m": float(pos.max()),
        "mean_yaw_err_deg": float(np.degrees(yaw.mean())),
        "max_yaw_err_deg": float(np.degrees(yaw.max())),
        "convergence_distance_m": metrics["convergence_distance_m"],
        "after_convergence": metrics, "global_scene_recommended": world.name in GLOBAL_SCENES,
        "errors": str(out / "errors.csv"), "picture": str(png),
    }
    write_json(out / "summary.json", summary)
    conv = summary["convergence_distance_m"]
    human = (f"{world.name} {route}: {summary['distance_m']:.1f} m, mean error "
             f"{summary['mean_pos_err_m']:.3f} m / {summary['mean_yaw_err_deg']:.2f} deg, "
             f"max {summary['max_pos_err_m']:.3f} m, converged after "
             f"{'never' if conv is None else f'{conv:.1f} m'}; wrote {out}")
    emit(summary, args.json, human)
    return 0


def _write_errors(path: Path, t: Any, d: Any, true: Any, est: Any, pos: Any, yaw: Any) -> None:
    from ackernav.io import atomic_write_text

    lines = ["t_s,distance_m,true_x_m,true_y_m,true_yaw_rad,est_x_m,est_y_m,est_yaw_rad,"
             "pos_err_m,yaw_err_deg"]
    for k in range(len(t)):
        lines.append(f"{t[k]:.3f},{d[k]:.4f},{true[k, 0]:.4f},{true[k, 1]:.4f},"
                     f"{true[k, 2]:.5f},{est[k, 0]:.4f},{est[k, 1]:.4f},{est[k, 2]:.5f},"
                     f"{pos[k]:.4f},{math.degrees(yaw[k]):.3f}")
    atomic_write_text(path, "\n".join(lines) + "\n")


def _draw(path: Path, grid: Any, true: Any, est: Any, snapshots: Any, title: str,
          world: Any = None) -> None:
    """Map, true and estimated trajectories, and particle clouds at a few instants."""
    import io

    from ackernav.io import atomic_write_bytes
    from ackernav.viz.run import _plt

    plt = _plt()
    g = grid.geometry
    n = len(snapshots)
    fig, axes = plt.subplots(1, 1 + n, figsize=(7 + 3.2 * n, 6),
                             gridspec_kw={"width_ratios": [2.2] + [1] * n})
    axes = np.atleast_1d(axes)
    extent = (g.origin_x_m, g.origin_x_m + g.width * g.resolution_m, g.origin_y_m,
              g.origin_y_m + g.height * g.resolution_m)
    img = np.where(grid.data < 0, 0.8, np.where(grid.data >= 65, 0.0, 1.0))
    try:
        for ax in axes:
            ax.imshow(img, cmap="gray", vmin=0, vmax=1, origin="lower", extent=extent)
            ax.set_aspect("equal")
        ax = axes[0]
        if true is not None:
            ax.plot(true[:, 0], true[:, 1], color="#1565c0", lw=1.2, label="ground truth")
        ax.plot(est[:, 0], est[:, 1], color="#e53935", lw=1.0, ls="--", label="AMCL estimate")
        ax.set_title(title, fontsize=9)
        ax.legend(loc="best", fontsize=7)
        for k, (dist, parts) in enumerate(snapshots):
            a = axes[1 + k]
            sub = parts[:: max(1, len(parts) // 5000)]
            a.scatter(sub[:, 0], sub[:, 1], s=0.5, color="#e53935", alpha=0.4)
            cx, cy = np.median(parts[:, 0]), np.median(parts[:, 1])
            span = max(2.0, 3.0 * float(np.hypot(parts[:, 0].std(), parts[:, 1].std())))
            if span > 0.5 * (extent[1] - extent[0]):
                a.set_xlim(extent[0], extent[1])
                a.set_ylim(extent[2], extent[3])
            else:
                a.set_xlim(cx - span, cx + span)
                a.set_ylim(cy - span, cy + span)
            if true is not None:
                a.plot(true[:, 0], true[:, 1], color="#1565c0", lw=0.8)
            a.set_title(f"particles at {dist:.1f} m ({len(parts)})", fontsize=8)
        fig.tight_layout()
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=110)
    finally:
        plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())


def _run_bag(args: argparse.Namespace, out: Path) -> int:
    from ackernav.errors import ConfigError
    from ackernav.geometry.se2 import Pose2D, compose, parse_pose
    from ackernav.interop.bag import open_bag
    from ackernav.io import write_json
    from ackernav.localization.pose_source import AmclPoseSource
    from ackernav.maps import load_map
    from ackernav.progress import Progress
    from ackernav.robot.profile import load_profile

    if not args.map:
        raise ConfigError("localize --bag needs --map map.yaml (the map the log was taken in)")
    if not (args.initial or args.global_):
        raise ConfigError("localize --bag needs --initial x,y,yaw or --global")
    grid = load_map(args.map)
    extra: dict[str, Any] = {"global_localization_max_particles": 100000} if args.global_ \
        else {}
    extra.update({"sigma_hit": 0.2, "z_hit": 0.5, "z_rand": 0.5})  # an unknown real laser
    if not args.model:
        args.model = "differential"  # the common logging robots (Pioneer) are differential
    opts = _options(args, extra)
    with open_bag(args.bag) as bag:
        odoms, odom_source = _bag_odometry(bag, args)
        if args.scan_topic not in bag.topics:
            from ackernav.interop.bag import TopicNotFoundError
            raise TopicNotFoundError(f"scan topic '{args.scan_topic}' is not in bag "
                                     f"'{args.bag}'; it has: {', '.join(sorted(bag.topics))}")
        scans = list(bag.scans(args.scan_topic))
        laser, laser_source = _bag_laser_pose(bag, args, scans)
    rng = np.random.default_rng(args.seed)
    src = AmclPoseSource(grid, load_profile("hunter2"), opts, rng, laser,
                         global_localization=args.global_)
    if args.max_scans > 0:
        scans = scans[: args.max_scans]
    stamps = np.array([o.stamp_ns for o in odoms])
    init = parse_pose(args.initial, "--initial") if args.initial else Pose2D(0.0, 0.0, 0.0)
    est_rows, odom_rows, t_rows, n_upd = [], [], [], 0
    scans_used: list[Any] = []
    snaps: list[tuple[float, Any]] = []
    started = False
    travelled, last = 0.0, None
    with Progress(len(scans), "scans") as bar:
        for scan in scans:
            k = int(np.searchsorted(stamps, scan.stamp_ns, side="right")) - 1
            bar.update()
            if k < 0:
                continue
            odom = odoms[k]
            if not started:
                src.reset(init, odom, scan)
                snaps.append((0.0, src.particles))
                started = True
                m2o = src.map_to_odom
            e = src.update(odom, [scan])
            n_upd += int(e.updated)
            if last is not None:
                travelled += math.hypot(odom.x - last.x, odom.y - last.y)
            last = odom
            est_rows.append(e.pose.as_array())
            scans_used.append(scan)
            odom_rows.append(compose(m2o, odom.pose))
            t_rows.append(scan.stamp_ns / 1e9)
            if len(snaps) < 3 and travelled >= (2.0 if len(snaps) == 1 else 10.0):
                snaps.append((travelled, src.particles))
    if not started:
        raise ConfigError(f"{args.bag}: no scan on {args.scan_topic} after the first odometry")
    snaps.append((travelled, src.particles))
    est = np.array(est_rows)
    dead = np.array(odom_rows)
    gap = np.hypot(est[:, 0] - dead[:, 0], est[:, 1] - dead[:, 1])
    png = out / "localize.png"
    _draw(png, grid, None, est, snaps, f"{Path(args.bag).name}: AMCL ({opts.robot_model_type}"
          f"{', global' if args.global_ else ''})")
    _write_bag_csv(out / "trajectory.csv", np.array(t_rows), est, dead)
    final_cov = src.amcl.estimate.covariance
    std_xy = float(math.sqrt(max(final_cov[0, 0] + final_cov[1, 1], 0.0)))
    std_yaw = float(math.degrees(math.sqrt(max(final_cov[2, 2], 0.0))))
    converged = std_xy <= args.converged_std_m and std_yaw <= args.converged_std_deg
    if not converged:
        import sys
        print(f"ackernav: warning: AMCL has not converged on {args.bag}: final spread "
              f"{std_xy:.2f} m / {std_yaw:.1f} deg (limits --converged-std-m "
              f"{args.converged_std_m:g}, --converged-std-deg {args.converged_std_deg:g}); "
              "the pose is not to be trusted (check --laser-pose, --initial, the map)",
              file=sys.stderr)
    agreement = _map_agreement(grid, scans_used, est, laser)
    summary = {
        "bag": args.bag, "map": args.map, "pose_source": "amcl", "model": opts.robot_model_type,
        "global": bool(args.global_), "scans": len(est_rows), "filter_updates": n_upd,
        "odometry_travel_m": travelled, "duration_s": float(t_rows[-1] - t_rows[0]),
        "odometry": odom_source, "laser_pose": [float(v) for v in laser],
        "laser_pose_source": laser_source,
        "final_pose": est[-1].tolist(), "final_std_xy_m": std_xy, "final_std_yaw_deg": std_yaw,
        "converged": converged, "map_agreement_median_m": agreement,
        "estimate_minus_odometry_final_m": float(gap[-1]),
        "estimate_minus_odometry_max_m": float(gap.max()),
        "ground_truth": "none in the bag: compare with the odometry and the map picture",
        "trajectory": str(out / "trajectory.csv"), "picture": str(png),
    }
    write_json(out / "summary.json", summary)
    emit(summary, args.json, f"{args.bag}: {len(est_rows)} scans, {n_upd} filter updates, "
         f"{travelled:.1f} m; final std {summary['final_std_xy_m']:.2f} m; wrote {out}")
    return 0


def _bag_odometry(bag: Any, args: argparse.Namespace) -> tuple[list[Any], str]:
    """Odometry from ``--odom TOPIC`` or the tf edge; an error naming what the bag lacks."""
    from ackernav.interop.bag import TopicNotFoundError

    topics = bag.topics
    if args.odom:
        if args.odom not in topics:
            raise TopicNotFoundError(f"odometry topic '{args.odom}' is not in bag '{args.bag}'; "
                                     f"it has: {', '.join(sorted(topics)) or 'none'}")
        return list(bag.odometry(args.odom)), args.odom
    if args.tf not in topics:
        raise TopicNotFoundError(f"bag '{args.bag}' has no '{args.tf}' to take odometry from "
                                 "(give --odom TOPIC); it has: "
                                 f"{', '.join(sorted(topics)) or 'none'}")
    odoms = bag.odometry_from_tf(args.odom_frame, args.base_frame, args.tf)
    if not odoms:
        raise TopicNotFoundError(f"no '{args.odom_frame}' -> '{args.base_frame}' transform on "
                                 f"{args.tf} in bag '{args.bag}' (give --odom TOPIC, or "
                                 "--odom-frame / --base-frame)")
    return odoms, f"{args.tf} {args.odom_frame}->{args.base_frame}"


def _bag_laser_pose(bag: Any, args: argparse.Namespace, scans: list[Any]
                    ) -> tuple[Any, str]:
    """The laser mount: ``--laser-pose`` if given (warning when the bag's tf disagrees),
    else the bag's base -> laser transform (identity when the scan is in the base frame)."""
    import sys

    from ackernav.cli.slam import _laser_offset
    from ackernav.errors import AckernavError
    from ackernav.geometry.se2 import parse_pose

    frame = scans[0].frame_id.lstrip("/") if scans else ""
    try:
        from_tf: tuple[float, float, float] | None = _laser_offset(bag, args.tf,
                                                                   args.base_frame, frame)
    except AckernavError:
        from_tf = None
    if args.laser_pose:
        given = parse_pose(args.laser_pose, "--laser-pose").as_array()
        if from_tf is not None:
            d = math.hypot(given[0] - from_tf[0], given[1] - from_tf[1])
            dyaw = abs((given[2] - from_tf[2] + math.pi) % (2 * math.pi) - math.pi)
            if d > 0.01 or dyaw > math.radians(1.0):
                print(f"ackernav: warning: --laser-pose {args.laser_pose} differs from the "
                      f"bag's {args.base_frame} -> {frame} transform "
                      f"({from_tf[0]:.3f},{from_tf[1]:.3f},{from_tf[2]:.4f}); using "
                      "--laser-pose", file=sys.stderr)
        return given, "--laser-pose"
    if from_tf is None:
        print(f"ackernav: warning: no {args.base_frame} -> {frame} transform on /tf_static or "
              f"{args.tf} in {args.bag}: assuming the laser at the base origin (give "
              "--laser-pose x,y,yaw)", file=sys.stderr)
        return np.zeros(3), "assumed 0,0,0"
    return np.asarray(from_tf, dtype=float), f"tf {args.base_frame}->{frame}"


def _map_agreement(grid: Any, scans: list[Any], poses: Any, laser: Any,
                   max_scans: int = 200) -> float | None:
    """Median distance (m) from the scan endpoints, placed by the estimate, to the nearest
    occupied map cell (over up to ``max_scans`` evenly spread scans); None without hits."""
    from scipy.ndimage import distance_transform_edt

    from ackernav.geometry.se2 import compose, transform_points

    g = grid.geometry
    occupied = grid.data >= 65
    if not scans or not occupied.any():
        return None
    dist = distance_transform_edt(~occupied) * g.resolution_m
    picks = np.unique(np.linspace(0, len(scans) - 1, min(max_scans, len(scans))).astype(int))
    out: list[Any] = []
    for k in picks:
        sc = scans[k]
        r = np.asarray(sc.ranges, dtype=float)
        a = sc.angle_min + np.arange(r.size) * sc.angle_increment
        ok = np.isfinite(r) & (r >= sc.range_min) & (r <= sc.range_max)
        if not ok.any():
            continue
        pts = np.stack([r[ok] * np.cos(a[ok]), r[ok] * np.sin(a[ok])], axis=1)
        world = transform_points(compose(np.asarray(poses[k]), laser), pts)
        rc = np.asarray(g.world_to_cell(world))
        inside = (rc[:, 0] >= 0) & (rc[:, 0] < g.height) & (rc[:, 1] >= 0) & (rc[:, 1] < g.width)
        out.append(dist[rc[inside, 0], rc[inside, 1]])
    hits = np.concatenate(out) if out else np.zeros(0)
    return float(np.median(hits)) if hits.size else None


def _write_bag_csv(path: Path, t: Any, est: Any, dead: Any) -> None:
    from ackernav.io import atomic_write_text

    lines = ["t_s,est_x_m,est_y_m,est_yaw_rad,odom_x_m,odom_y_m,odom_yaw_rad"]
    for k in range(len(t)):
        lines.append(f"{t[k]:.3f},{est[k, 0]:.4f},{est[k, 1]:.4f},{est[k, 2]:.5f},"
                     f"{dead[k, 0]:.4f},{dead[k, 1]:.4f},{dead[k, 2]:.5f}")
    atomic_write_text(path, "\n".join(lines) + "\n")
