"""``ackernav map build NAME|PATH --route NAME | --teleop -o map.yaml``: a mapping drive in the
simulator (route follower, or the keyboard, + SLAM on scans and odometry), written as a Nav2
map in the first pose's odom frame, with its error against the ground truth.

``--teleop`` reads the keys of ``ackernav teleop`` (arrows drive, space stops, q quits) from
the terminal; ``--keys SCRIPT`` or a non-terminal stdin gives them as a script instead
(``up*5 4s left 2s space q``: keys, ``KEY*N`` repeats, ``Ns`` waits). On q, Ctrl-C or the
script's end the graph is optimised and the map written atomically (a valid map or none).
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

from ackernav.cli._common import Commands, emit, non_negative_float, non_negative_int

__all__ = ["register"]


def register(commands: Commands) -> None:
    """Add ``map build``."""
    p = commands.command("build", "drive a route (or by keyboard) in the simulator and map it "
                         "with SLAM", group="map")
    p.add_argument("scene", help="built-in scenario name or scene YAML file")
    how = p.add_mutually_exclusive_group()
    how.add_argument("--route", default="", help="route to drive (default: the scene's first)")
    how.add_argument("--teleop", action="store_true",
                     help="drive by keyboard (arrows, space stops, q or Ctrl-C ends and saves)")
    p.add_argument("--keys", default=None, metavar="SCRIPT",
                   help="with --teleop: the keys as a script instead of the terminal, e.g. "
                        "'up*5 4s left 2s q' (KEY, KEY*N, Ns waits); a non-terminal stdin is "
                        "read as such a script")
    p.add_argument("--start", default=None,
                   help="with --teleop: start pose x,y,yaw (default: the scene's)")
    p.add_argument("-o", "--output", required=True, help="map YAML to write (image beside it)")
    p.add_argument("--noise", default="default", choices=("default", "none", "harsh"))
    p.add_argument("--seed", type=non_negative_int, default=0, help="simulator seed")
    p.add_argument("--profile", default="hunter2", help="robot profile name or YAML file")
    p.add_argument("--distance", type=non_negative_float, default=0.0,
                   help="stop after this many metres (0: the whole route)")
    p.add_argument("--picture", default="", help="also draw map, trajectory and truth to PNG")
    p.add_argument("--json", action="store_true", help="print one JSON line")
    p.set_defaults(func=_build)


def _build(args: argparse.Namespace) -> int:
    from ackernav.errors import ConfigError
    from ackernav.world import load_world

    if not args.teleop and (args.keys is not None or args.start is not None):
        raise ConfigError("--keys and --start go with --teleop")
    world = load_world(args.scene)
    if args.teleop:
        result, extra = _teleop_drive(world, args)
        label = "teleop"
    else:
        result, extra = _route_drive(world, args), {}
        label = result.route_name
    _write(world, args, result, label, extra)
    return 0


def _route_drive(world: Any, args: argparse.Namespace) -> Any:
    from ackernav.errors import AckernavError
    from ackernav.evaluation.mapping import run_mapping
    from ackernav.missions.mapping import MappingOptions
    from ackernav.progress import Progress
    from ackernav.world.route_check import route_length_m

    route = args.route or next(iter(world.routes), "")
    if not route:
        raise AckernavError(f"{world.name} has no routes; give a scene with a route, or "
                            "drive by keyboard with --teleop")
    total = world.route(route)
    length = route_length_m(total) if args.distance <= 0 else args.distance
    options = MappingOptions(max_distance_m=max(args.distance, 0.0))
    with Progress(max(int(length), 1), "mapping") as bar:
        done = [0]

        def tick(progress_m: float) -> None:
            while done[0] < int(progress_m) and done[0] < int(length):
                done[0] += 1
                bar.update()

        return run_mapping(world, route, args.seed, args.noise, args.profile, options, tick)


def _teleop_drive(world: Any, args: argparse.Namespace) -> tuple[Any, dict[str, Any]]:
    """Drive by keys until q, Ctrl-C or the script's end; returns (result, summary extras)."""
    from ackernav.evaluation.mapping import TeleopMapping
    from ackernav.geometry.se2 import parse_pose
    from ackernav.missions.mapping import MappingOptions
    from ackernav.sim.teleop import TeleopState, key_script

    options = MappingOptions()
    period = options.control_dt_s
    start = parse_pose(args.start, "--start") if args.start else None
    script = args.keys
    if script is None and not sys.stdin.isatty():
        script = sys.stdin.read()
    ticks = key_script(script, period) if script is not None else None   # checked up front
    session = TeleopMapping(world, args.seed, args.noise, args.profile, options, start)
    state = TeleopState.for_profile(session.profile)
    ended = "q"
    try:
        if ticks is None:
            _terminal_loop(session, state, period)
        else:
            ended = _scripted_loop(session, state, ticks)
    except KeyboardInterrupt:
        ended = "interrupt"
        sys.stderr.write("\ninterrupted: optimising and writing the map\n")
    if session.time_s > 0:
        sys.stderr.write("\n")
    return session.finish(), {"ended_by": ended, "key_source": "terminal" if ticks is None
                              else "script", "steps": session.steps}


def _scripted_loop(session: Any, state: Any, ticks: list[tuple[str, ...]]) -> str:
    """Press each tick's keys and drive one period; 'q' or 'script end'."""
    from ackernav.progress import Progress

    with Progress(len(ticks), "teleop mapping") as bar:
        for keys in ticks:
            for key in keys:
                state = state.press(key)
            if state.quit:
                return "q"
            session.step(state.command)
            bar.update()
    return "script end"


def _terminal_loop(session: Any, state: Any, period: float) -> None:
    """The keys of ``ackernav teleop`` from the terminal, paced in real time."""
    from ackernav.cli.teleop import key_loop
    from ackernav.errors import AckernavError

    if not sys.stdin.isatty():  # pragma: no cover - guarded by the caller
        raise AckernavError("map build --teleop reads keys from a terminal; give --keys")
    t_status = [0.0]

    def tick(st: Any) -> None:
        if st.quit:
            return
        session.step(st.command)
        now = time.monotonic()
        if now - t_status[0] > 0.2:
            t_status[0] = now
            x, y, yaw = session.pose
            sys.stderr.write(f"\rt {session.time_s:6.1f} s  cmd v {st.v_mps:+.1f} omega "
                             f"{st.omega_radps:+.1f}  slam {x:+7.2f} {y:+7.2f} {yaw:+.2f}  "
                             f"scans {session.scans_mapped}  contacts {session.contacts}   ")

    key_loop(period, state, tick, paced=True)


def _write(world: Any, args: argparse.Namespace, result: Any, label: str,
           extra: dict[str, Any]) -> None:
    """Save the map (atomically), the picture, and print the summary."""
    from ackernav.evaluation.mapping import map_agreement
    from ackernav.maps.mapfile import save_map
    from ackernav.maps.raster import rasterize_world

    image = save_map(result.grid, args.output)
    agreement = map_agreement(result.grid, rasterize_world(world, 0.05), result.start)
    if args.picture:
        from ackernav.viz.slam import draw_slam
        draw_slam(args.picture, result.grid, result.estimate, result.mapper.keyframe_poses,
                  result.mapper.loop_closures, result.truth_in_map,
                  f"{world.name} {label} (odom frame of the first pose)")
    g = result.grid.geometry
    summary = {"scene": world.name, "route": None if args.teleop else result.route_name,
               "mode": "teleop" if args.teleop else "route", "map": args.output,
               "image": str(image), "seed": args.seed, "noise": args.noise,
               "distance_m": result.distance_m, "reached_goal": result.reached_goal,
               "sim_time_s": result.sim_time_s, "wall_s": result.wall_s,
               "realtime_factor": result.realtime_factor, "ate_m": result.ate_m(),
               "odometry_ate_m": result.ate_m(result.odometry),
               "start_pose": result.start.as_array(), "contacts": result.contacts,
               "width": g.width, "height": g.height, **extra, **agreement,
               **result.mapper.stats}
    human = (f"{args.output}: {g.width}x{g.height} cells from a {result.distance_m:.1f} m drive "
             f"({label}); ATE {summary['ate_m']:.3f} m (odometry "
             f"{summary['odometry_ate_m']:.2f} m), map agreement "
             f"{agreement['map_agreement']:.3f}, {result.realtime_factor:.1f}x real time")
    emit(summary, args.json, human)
