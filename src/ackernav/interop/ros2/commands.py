"""The /cmd_vel keeper: a thread that publishes a command every control period on the wall
clock, whatever the mission thread is doing. The mission sets a command with how long it
holds (:meth:`CommandKeeper.set`, published at once); the keeper repeats it while it holds
and publishes a zero command once it has run out, so a base driver that keeps the last
command (hunter_ros2) never drives blind while the mission computes (numba compiling, a long
plan). Between :meth:`CommandKeeper.engage` and :meth:`CommandKeeper.release` (a mission) it
never goes silent; after a release (and after a command set outside a mission) it publishes
zero for ``zero_tail_s`` and then stays quiet, so a joystick can drive an idle node's robot.
:meth:`CommandKeeper.halt` publishes zero and refuses anything else until closed."""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

from ackernav.robot.interface import Twist

__all__ = ["CommandKeeper", "CommandStats"]

_ZERO = Twist(0.0, 0.0)


@dataclass(frozen=True)
class CommandStats:
    """What the keeper published: counts and the largest gap between two commands."""

    published: int
    held: int          # repeats of a command that still held
    safe: int          # zero commands published because the mission's command ran out
    max_gap_s: float


class CommandKeeper:
    """Publishes through ``publish`` at least every ``period_s`` (wall clock) from its own
    thread: the newest command while it holds, else zero."""

    def __init__(self, publish: Callable[[Twist], None], period_s: float,
                 zero_tail_s: float = 0.5) -> None:
        self._publish = publish
        self.period_s = period_s
        self.zero_tail_s = zero_tail_s
        self._engaged = False
        self._active_until = 0.0
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._closed = False
        self._halted = False
        self._twist = _ZERO
        self._valid_until = 0.0
        self._last_pub = 0.0
        self._by_mission = False   # the newest publish was a set(): wait a grace longer
        self._published = self._held = self._safe = 0
        self._max_gap = 0.0
        self.stamps: deque[float] = deque(maxlen=10_000)
        self._thread = threading.Thread(target=self._run, name="cmd_vel keeper", daemon=True)
        self._thread.start()

    def _send(self, twist: Twist, now: float) -> None:
        """Publish (lock held)."""
        if self._published:
            self._max_gap = max(self._max_gap, now - self._last_pub)
        self._publish(twist)
        self._last_pub = now
        self._published += 1
        self.stamps.append(now)

    def set(self, twist: Twist, hold_s: float) -> None:
        """Publish ``twist`` now (on the next period if a command went out less than half a
        period ago) and repeat it for ``hold_s`` (then zero)."""
        with self._lock:
            if self._closed or self._halted:
                return
            now = time.monotonic()
            self._twist, self._valid_until = twist, now + hold_s
            self._active_until = now + hold_s + self.zero_tail_s
            if self._published and now - self._last_pub < 0.5 * self.period_s:
                # The keeper just filled a late step in: this command goes out on its
                # next period, so two commands never come within half a period.
                self._by_mission = False
            else:
                self._send(twist, now)
                self._by_mission = True
        self._wake.set()

    def engage(self) -> None:
        """A mission starts: publish every period until :meth:`release`."""
        with self._lock:
            self._engaged = True
        self._wake.set()

    def release(self) -> None:
        """The mission ended: zero for ``zero_tail_s``, then quiet."""
        with self._lock:
            self._engaged = False
            self._valid_until = 0.0
            self._active_until = time.monotonic() + self.zero_tail_s

    def halt(self) -> None:
        """Publish zero now (once) and keep publishing zero every period; later :meth:`set`
        calls are ignored."""
        with self._lock:
            if self._halted:   # zero was sent and is repeated every period
                return
            self._halted = True
            self._twist, self._valid_until = _ZERO, 0.0
            self._active_until = time.monotonic() + self.zero_tail_s
            if not self._closed:
                self._send(_ZERO, time.monotonic())
                self._by_mission = False

    @property
    def halted(self) -> bool:
        """:meth:`halt` was called."""
        return self._halted

    def stats(self) -> CommandStats:
        """Counts so far."""
        with self._lock:
            return CommandStats(self._published, self._held, self._safe, self._max_gap)

    def _run(self) -> None:
        while True:
            with self._lock:
                if self._closed:
                    return
                now = time.monotonic()
                # The mission publishes each step itself; fill in only when it is half a
                # period late, then keep the period.
                grace = 0.5 * self.period_s if self._by_mission else 0.0
                due = self._last_pub + self.period_s + grace
                active = self._engaged or self._halted or now < self._active_until
                if active and now >= due - 1e-4:
                    if now < self._valid_until:
                        self._held += 1
                        self._send(self._twist, now)
                    else:
                        if self._twist != _ZERO:
                            self._safe += 1
                        self._twist = _ZERO
                        self._send(_ZERO, now)
                    self._by_mission = False
                    due = now + self.period_s
                wait = max(0.0, due - now) if active else None
                self._wake.clear()
            self._wake.wait(wait)

    def close(self) -> None:
        """Stop the thread (no more commands; :meth:`halt` first to end on zero)."""
        with self._lock:
            self._closed = True
        self._wake.set()
        self._thread.join(timeout=1.0)
