"""``ackernav teleop NAME|PATH``: drive the simulated robot from the keyboard;
``ackernav teleop --robot can:can0``: drive the Hunter over CAN.

Keys: up/down +-0.1 m/s, left/right +-0.1 rad/s yaw rate, space stops, q quits. In the
simulator a live matplotlib window where a display exists, else a PNG rewritten every
second; on the robot the odometry on stderr. ``--foxglove`` serves odom, tf, cmd_vel and the
footprint (and the scan in the simulator) live.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
from pathlib import Path
from typing import Any

from ackernav.cli._common import Commands, emit, positive_float

__all__ = ["key_loop", "register"]

_ESCAPES = {"\x1b[A": "up", "\x1b[B": "down", "\x1b[C": "right", "\x1b[D": "left",
            " ": "space", "q": "q", "Q": "q"}


def register(commands: Commands) -> None:
    """Add ``teleop``."""
    p = commands.command("teleop", "drive the simulated robot (or the Hunter, --robot can:...) "
                         "from the keyboard")
    p.add_argument("scenario", nargs="?", default=None,
                   help="built-in scenario name or scene file path (the simulator only)")
    p.add_argument("--profile", default="hunter2", help="robot profile name or YAML file")
    p.add_argument("--start", default=None, help="start pose x,y,yaw (default: the scene's)")
    p.add_argument("--noise", default="default", choices=("default", "none", "harsh"))
    p.add_argument("--rate-hz", type=positive_float, default=20.0, help="control rate")
    p.add_argument("--max-speed", type=positive_float, default=None,
                   help="speed limit of the keys in m/s (default: the profile's)")
    from ackernav.cli._robot import add_robot_arguments
    from ackernav.interop.foxglove.arguments import add_live_arguments

    add_robot_arguments(p, laser=False)
    add_live_arguments(p)
    p.add_argument("-o", "--output", default="teleop.png",
                   help="PNG rewritten every second when there is no display")
    p.add_argument("--json", action="store_true", help="print one JSON line at the end")
    p.set_defaults(func=_teleop)


def _keys(buffer: str) -> tuple[list[str], str]:
    """Keys decoded from raw terminal input, and the undecoded rest."""
    out: list[str] = []
    while buffer:
        for seq, key in _ESCAPES.items():
            if buffer.startswith(seq):
                out.append(key)
                buffer = buffer[len(seq):]
                break
        else:
            if buffer.startswith("\x1b") and len(buffer) < 3:
                break
            buffer = buffer[1:]
    return out, buffer


def _live_axes() -> Any:
    if not os.environ.get("DISPLAY") and sys.platform.startswith("linux"):
        return None
    try:
        import matplotlib.pyplot as plt

        plt.ion()
        fig, ax = plt.subplots(figsize=(8, 6))
        return fig, ax
    except Exception:  # no usable interactive backend: fall back to the PNG
        return None


def key_loop(period_s: float, state: Any, tick: Any, paced: bool) -> Any:
    """Read keys, call ``tick(state)`` every ``period_s``; returns the final state."""
    import select
    import termios
    import tty

    fd = sys.stdin.fileno()
    saved = termios.tcgetattr(fd)
    buffer = ""
    sys.stderr.write("keys: arrows drive, space stops, q quits\n")
    try:
        tty.setcbreak(fd)
        next_tick = time.monotonic()
        while not state.quit:
            while select.select([sys.stdin], [], [], 0.0)[0]:
                buffer += os.read(fd, 32).decode(errors="ignore")
            keys, buffer = _keys(buffer)
            for key in keys:
                state = state.press(key)
            tick(state)
            if paced:
                next_tick += period_s
                time.sleep(max(0.0, next_tick - time.monotonic()))
    finally:
        termios.tcsetattr(fd, termios.TCSADRAIN, saved)
        sys.stderr.write("\n")
    return state


def _check(args: argparse.Namespace) -> Any:
    """The profile and the key state, every argument checked before anything moves."""
    from ackernav.cli._robot import check_robot_spec
    from ackernav.errors import AckernavError, ConfigError
    from ackernav.robot import load_profile
    from ackernav.sim.teleop import TeleopState

    check_robot_spec(args)
    if not (args.rate_hz > 0 and args.rate_hz <= 100):
        raise ConfigError(f"--rate-hz: must be in (0, 100], got {args.rate_hz}")
    profile = load_profile(args.profile)
    state = TeleopState.for_profile(profile)
    if args.max_speed is not None:
        if not 0 < args.max_speed <= profile.max_speed_mps:
            raise ConfigError(f"--max-speed: must be in (0, {profile.max_speed_mps}] m/s, got "
                              f"{args.max_speed}")
        state = dataclasses.replace(state, max_v_mps=float(args.max_speed))
    if args.robot == "sim" and args.scenario is None:
        raise ConfigError("teleop: name a scenario for the simulator (or --robot can:CHANNEL)")
    if not sys.stdin.isatty():
        raise AckernavError("teleop reads keys from a terminal; run it in one")
    return profile, state


def _sink(args: argparse.Namespace, profile: Any) -> tuple[Any, Any]:
    from ackernav.interop.foxglove.arguments import live_view_from_args

    live = live_view_from_args(args)
    if live is None:
        return None, None
    from ackernav.interop.run_sink import RunSink

    sink = RunSink(None, record=False, live=live)
    sink.static_tf(profile)
    sys.stderr.write(f"foxglove: {live.url}\n")
    return sink, live


def _publish(sink: Any, obs: Any, cmd: Any, profile: Any, map_to_odom: Any) -> None:
    if sink is None:
        return
    for scan in obs.scans:
        sink.scan(scan.stamp_ns, scan)
    sink.odom(obs.stamp_ns, obs.odom)
    sink.tf(obs.stamp_ns, map_to_odom, obs.odom.pose)
    sink.cmd_vel(obs.stamp_ns, cmd.v_mps, cmd.omega_radps)
    from ackernav.geometry.se2 import compose

    sink.footprint(obs.stamp_ns, compose(map_to_odom, obs.odom.pose), profile.footprint)


def _teleop(args: argparse.Namespace) -> int:
    profile, state = _check(args)
    if args.robot != "sim":
        return _teleop_robot(args, profile, state)
    import numpy as np

    from ackernav.geometry.se2 import parse_pose
    from ackernav.sim import SimOptions, Simulator
    from ackernav.sim.trace import TraceRecorder
    from ackernav.viz.run import draw_trace, save_run_png
    from ackernav.world import load_world

    world = load_world(args.scenario)
    sim = Simulator(world, profile, SimOptions(noise=args.noise))
    start = parse_pose(args.start, "--start") if args.start else None
    m = profile.laser_mount
    rec = TraceRecorder(profile.footprint, np.array([m.x_m, m.y_m, m.yaw_rad]))
    rec.add(*sim.reset(0, start))
    live = _live_axes()
    period = 1.0 / args.rate_hz
    sink, view = _sink(args, profile)
    shown = {"last_draw": 0.0, "contacts": 0}

    def tick(st: Any) -> None:
        obs, info = sim.step(st.command, period)
        rec.add(obs, info)
        _publish(sink, obs, st.command, profile, sim.odom_origin.as_array())
        shown["contacts"] += len(info.contacts)
        sys.stderr.write(f"\rt {info.time_s:6.1f} s  cmd v {st.v_mps:+.1f} omega "
                         f"{st.omega_radps:+.1f}  v {info.v_mps:+.2f}  pose "
                         f"{info.true_pose}  contacts {shown['contacts']}   ")
        now = time.monotonic()
        if now - shown["last_draw"] > 1.0:
            shown["last_draw"] = now
            _draw(live, world, rec, save_run_png, draw_trace, Path(args.output))

    try:
        key_loop(period, state, tick, paced=True)
    finally:
        if sink is not None:
            sink.close()
            view.close()
    contacts = shown["contacts"]
    trace = rec.trace()
    save_run_png(world, trace, args.output)
    emit({"scenario": world.name, "robot": "sim", "time_s": sim.time_s, "contacts": contacts,
          "final_pose": sim.true_pose.as_array(), "picture": args.output}, args.json,
         f"drove {sim.time_s:.1f} s, {contacts} contacts; picture: {args.output}")
    return 0


def _teleop_robot(args: argparse.Namespace, profile: Any, state: Any) -> int:
    """Keys to the Hunter over CAN; CanRobot.step paces the loop in real time."""
    import numpy as np

    from ackernav.cli._robot import open_can_robot
    from ackernav.geometry.se2 import parse_pose

    start = parse_pose(args.start, "--start").as_array() if args.start else np.zeros(3)
    period = 1.0 / args.rate_hz
    robot, _ = open_can_robot(args, profile)
    sink, view = _sink(args, profile)
    t0 = time.monotonic()
    last: dict[str, Any] = {"odom": None}

    def tick(st: Any) -> None:
        obs = robot.step(st.command, period)
        last["odom"] = obs.odom
        _publish(sink, obs, st.command, profile, start)
        o = obs.odom
        sys.stderr.write(f"\rt {time.monotonic() - t0:6.1f} s  cmd v {st.v_mps:+.1f} omega "
                         f"{st.omega_radps:+.1f}  v {o.v_mps:+.2f}  odom {o.x:+.2f} "
                         f"{o.y:+.2f} {o.yaw:+.2f}   ")

    try:
        key_loop(period, state, tick, paced=False)
    finally:
        try:
            robot.stop()
        finally:
            robot.close()
            if sink is not None:
                sink.close()
                view.close()
    odom = last["odom"]
    pose = [odom.x, odom.y, odom.yaw] if odom is not None else [0.0, 0.0, 0.0]
    elapsed = time.monotonic() - t0
    emit({"robot": args.robot, "time_s": elapsed, "final_odom": pose,
          "counters": robot.driver.counters}, args.json,
         f"drove {elapsed:.1f} s on {args.robot}; odometry {pose[0]:+.2f}, {pose[1]:+.2f}, "
         f"{pose[2]:+.2f}")
    return 0


def _draw(live: Any, world: Any, rec: Any, save_png: Any, draw: Any, out: Path) -> None:
    trace = rec.trace()
    if live is None:
        save_png(world, trace, out, footprint_every=100)
        return
    import matplotlib.pyplot as plt

    fig, ax = live
    ax.clear()
    draw(ax, world, trace, 100)
    fig.canvas.draw_idle()
    plt.pause(0.001)
