"""The /cmd_vel keeper: a command is sent at once and repeated while it holds, then zero;
engaged it never stops publishing, released it goes quiet after its zero tail; halted it
sends only zero. Counts and order are asserted, never how long anything took."""

from __future__ import annotations

import threading
import time

from ackernav.interop.ros2.commands import CommandKeeper
from ackernav.robot.interface import Twist


class Sink:
    def __init__(self) -> None:
        self.sent: list[Twist] = []
        self.lock = threading.Lock()
        self.event = threading.Event()

    def __call__(self, twist: Twist) -> None:
        with self.lock:
            self.sent.append(twist)
        self.event.set()

    def wait_count(self, n: int, timeout_s: float = 10.0) -> list[Twist]:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            with self.lock:
                if len(self.sent) >= n:
                    return list(self.sent)
            time.sleep(0.005)
        raise AssertionError(f"only {len(self.sent)} of {n} commands")


def test_a_command_is_sent_at_once_held_then_zero() -> None:
    sink = Sink()
    keeper = CommandKeeper(sink, period_s=0.01, zero_tail_s=0.3)
    try:
        keeper.set(Twist(0.3, 0.1), hold_s=0.03)
        assert sink.sent[0] == Twist(0.3, 0.1)   # published by set() itself
        sent = sink.wait_count(12)
        first_zero = sent.index(Twist(0.0, 0.0))
        assert first_zero >= 2                    # repeated while it held
        assert all(t == Twist(0.0, 0.0) for t in sent[first_zero:])
        stats = keeper.stats()
        assert stats.safe == 1 and stats.held >= 1
    finally:
        keeper.close()


def test_released_the_keeper_goes_quiet_and_engaged_it_never_does() -> None:
    sink = Sink()
    keeper = CommandKeeper(sink, period_s=0.01, zero_tail_s=0.03)
    try:
        keeper.engage()
        sink.wait_count(20)                       # zero every period, no command set
        assert set(sink.sent) == {Twist(0.0, 0.0)}
        keeper.release()
        time.sleep(0.2)
        n = len(sink.sent)
        time.sleep(0.2)
        assert len(sink.sent) == n                # quiet after the tail
    finally:
        keeper.close()


def test_halt_sends_zero_and_refuses_later_commands() -> None:
    sink = Sink()
    keeper = CommandKeeper(sink, period_s=0.02, zero_tail_s=0.02)
    try:
        keeper.set(Twist(0.5, 0.0), hold_s=10.0)
        keeper.halt()
        keeper.halt()                             # once: no second zero of its own
        keeper.set(Twist(0.5, 0.0), hold_s=10.0)  # ignored
        assert keeper.halted
        sent = sink.wait_count(4)
        first_zero = sent.index(Twist(0.0, 0.0))
        assert set(sent[:first_zero]) == {Twist(0.5, 0.0)}   # the command (or its repeat)
        assert all(t == Twist(0.0, 0.0) for t in sent[first_zero:])
    finally:
        keeper.close()
    n = len(sink.sent)
    time.sleep(0.05)
    assert len(sink.sent) == n                    # closed: nothing more
