"""``ackernav can monitor CHANNEL [--interface socketcan|virtual]``: decoded Hunter frames."""

from __future__ import annotations

import argparse
import sys
import time

from ackernav.cli._common import Commands, emit, non_negative_int, positive_float

__all__ = ["register"]


def register(commands: Commands) -> None:
    """Add ``can monitor``."""
    p = commands.command("monitor", "print the Hunter's CAN frames, decoded", group="can")
    p.add_argument("channel", help="CAN channel (can0; any name with --interface virtual)")
    p.add_argument("--interface", default="socketcan", choices=("socketcan", "virtual"))
    p.add_argument("--duration", type=positive_float, default=None,
                   help="stop after this many seconds (default: until Ctrl-C)")
    p.add_argument("--count", type=non_negative_int, default=None,
                   help="stop after this many frames")
    p.add_argument("--json", action="store_true",
                   help="one JSON line per frame on stdout, then the summary")
    p.set_defaults(func=_monitor)


def _line(stamp: float, arb: int, data: bytes) -> tuple[str, dict[str, object]]:
    from dataclasses import asdict

    from ackernav.interop.can.protocol import CanProtocolError, SystemState, decode_frame

    raw = data.hex(" ")
    try:
        frame = decode_frame(arb, data)
    except CanProtocolError as exc:
        return (f"{stamp:.3f} 0x{arb:03X} [{raw}] !! {exc}",
                {"stamp_s": stamp, "id": arb, "data": raw, "error": str(exc)})
    fields = asdict(frame)
    extra = ""
    if isinstance(frame, SystemState) and frame.fault_bits:
        extra = "  faults: " + "; ".join(frame.faults)
        fields["faults"] = frame.faults
    text = ", ".join(f"{k}={v}" for k, v in asdict(frame).items())
    return (f"{stamp:.3f} 0x{arb:03X} {type(frame).__name__}({text}){extra}",
            {"stamp_s": stamp, "id": arb, "type": type(frame).__name__, **fields})


def _monitor(args: argparse.Namespace) -> int:
    from ackernav.interop.can.driver import HunterCanOptions, open_bus
    from ackernav.io import dumps

    bus = open_bus(HunterCanOptions(channel=args.channel, interface=args.interface))
    end = None if args.duration is None else time.monotonic() + args.duration
    n = errors = 0
    try:
        while (end is None or time.monotonic() < end) and (args.count is None or
                                                            n < args.count):
            msg = bus.recv(timeout=0.2)
            if msg is None or msg.is_error_frame:
                continue
            n += 1
            text, record = _line(msg.timestamp, msg.arbitration_id, bytes(msg.data))
            errors += "error" in record
            sys.stdout.write((dumps(record) if args.json else text) + "\n")
            sys.stdout.flush()
    except KeyboardInterrupt:
        pass
    finally:
        bus.shutdown()
    summary = {"channel": args.channel, "interface": args.interface, "frames": n,
               "undecodable_frames": errors}
    if args.json:
        emit(summary, True)
    else:
        print(f"{n} frames, {errors} undecodable", file=sys.stderr)
    return 0
