"""The simulator behind the chassis double, and a lock-step rig that runs ``CanRobot`` over
python-can's virtual bus on a virtual clock, so a mission over CAN is deterministic.

``SimulatorPlant`` steps a Simulator with the speed and inner angle the double received and
returns the simulator's own odometry feedback (1 mm/s, 1 mrad, as on the bus);
``SimulatorLaser`` hands the same simulator's scans to ``CanRobot``. ``LockstepChassis`` is
the ``Clock`` of the CanRobot: each ``sleep(d)`` waits for the driver's keep-alive to carry
the newest command, gives the host frames to the double, ticks the double (and its plant)
through ``d`` in chassis periods, publishes the feedback stamped on the virtual clock and
waits until the driver's receive thread has read it.
"""

from __future__ import annotations

import threading
import time
from typing import TYPE_CHECKING, Any

from ackernav.interop.can.chassis_double import ChassisDoubleOptions, HunterChassisDouble
from ackernav.interop.can.driver import (
    HunterCanDriver,
    HunterCanOptions,
    motion_command_for,
    open_bus,
)
from ackernav.interop.can.errors import DriverStateError
from ackernav.interop.can.protocol import Frame, MotionState, encode_frame
from ackernav.interop.can.robot import CanRobot, LaserSource
from ackernav.robot.interface import LaserScan, Observation, Robot, SteerCommand, Twist
from ackernav.robot.kinematics import central_from_inner

if TYPE_CHECKING:
    from ackernav.robot.profile import RobotProfile
    from ackernav.sim.simulator import SimInfo, Simulator

__all__ = ["CanQuantisedRobot", "LockstepChassis", "SimulatorLaser", "SimulatorPlant",
           "lockstep_options"]


class SimulatorPlant:
    """A reset Simulator as the double's ``Plant``: every ``step`` is one ``sim.step`` with
    ``SteerCommand(speed, central angle of the inner angle)``."""

    def __init__(self, sim: Simulator) -> None:
        self.sim = sim
        self.scans: list[LaserScan] = []
        self.applied: list[tuple[float, float, float]] = []  # (speed, inner, dt) per step
        self.last_info: SimInfo | None = None
        self.contacts: list[Any] = []

    def step(self, speed_mps: float, inner_steer_rad: float, dt_s: float
             ) -> tuple[float, float]:
        """Advance the simulator ``dt_s``; return its measured (speed, inner angle)."""
        p = self.sim.profile
        central = float(central_from_inner(inner_steer_rad, p.wheelbase_m, p.track_m))
        obs, info = self.sim.step(SteerCommand(speed_mps, central), dt_s)
        self.applied.append((speed_mps, inner_steer_rad, dt_s))
        self.scans.extend(obs.scans)
        self.contacts.extend(info.contacts)
        self.last_info = info
        return obs.odom.v_mps, obs.odom.inner_steer_rad


class SimulatorLaser:
    """The plant's scans as the ``LaserSource`` of ``CanRobot``."""

    def __init__(self, plant: SimulatorPlant) -> None:
        self.plant = plant

    def scans_since(self, stamp_ns: int) -> tuple[LaserScan, ...]:
        """Scans stamped after ``stamp_ns``, oldest first (older ones are dropped)."""
        newer = [s for s in self.plant.scans if s.stamp_ns > stamp_ns]
        self.plant.scans = newer
        return tuple(newer)


class CanQuantisedRobot:
    """A Robot that receives what the CAN driver would send: each command clamped and
    quantised by :func:`motion_command_for` (1 mm/s, 1 mrad inner angle), as a SteerCommand."""

    def __init__(self, robot: Robot) -> None:
        self.robot = robot

    @property
    def profile(self) -> RobotProfile:
        """The wrapped robot's profile."""
        return self.robot.profile

    def step(self, command: Twist | SteerCommand, duration_s: float) -> Observation:
        """Quantise ``command`` like the bus, then step the wrapped robot."""
        p = self.robot.profile
        frame = motion_command_for(command, p)
        central = float(central_from_inner(frame.inner_steer_rad, p.wheelbase_m, p.track_m))
        return self.robot.step(SteerCommand(frame.speed_mps, central), duration_s)

    def stop(self) -> None:
        """Stop the wrapped robot."""
        self.robot.stop()


def lockstep_options(channel: str) -> HunterCanOptions:
    """Driver options for the rig: virtual channel; the start-up wait (wall clock) and the
    silent-bus watchdog (on the rig's virtual clock, see ``connect``) set wide."""
    return HunterCanOptions(channel=channel, interface="virtual", startup_timeout_s=10.0,
                            feedback_timeout_s=10.0, command_hold_s=0.45)


class LockstepChassis:
    """A HunterChassisDouble on ``channel`` ticked in lock-step by the CanRobot it serves."""

    def __init__(self, profile: RobotProfile, channel: str, plant: Any = None,
                 options: ChassisDoubleOptions | None = None, *, epoch_s: float = 1.0,
                 wait_s: float = 10.0) -> None:
        import can

        # python-can reads a zero timestamp as "unset" (the driver then takes wall time):
        # the virtual clock starts at epoch_s.
        if not epoch_s > 0:
            raise DriverStateError(f"epoch_s: must be > 0, got {epoch_s}")
        self.profile = profile
        self.channel = channel
        self.bus = can.Bus(interface="virtual", channel=channel, preserve_timestamps=True)
        self.double = HunterChassisDouble(profile, channel, plant, options, bus=self.bus)
        self._o = self.double.options
        self._epoch_ns = round(epoch_s * 1e9)
        self._t_ns = 0
        self._period_ns = round(self._o.motion_period_s * 1e9)
        self._status_ns = round(self._o.status_period_s * 1e9)
        self._next_status_ns = 0
        self._wait_s = wait_s
        self._published = 0
        self.driver: HunterCanDriver | None = None
        self._driver_bus: Any = None

    # Clock ------------------------------------------------------------------------------
    def monotonic(self) -> float:
        """Virtual seconds."""
        return (self._epoch_ns + self._t_ns) * 1e-9

    def time_ns(self) -> int:
        """Virtual nanoseconds (the stamp of CanRobot's observations)."""
        return self._epoch_ns + self._t_ns

    def sleep(self, duration_s: float) -> None:
        """Let ``duration_s`` of virtual time pass on the chassis (see the module doc)."""
        self.advance(duration_s)

    # Bus --------------------------------------------------------------------------------
    def _publish(self, frame: Frame) -> None:
        import can

        arb, data = encode_frame(frame)
        self.bus.send(can.Message(arbitration_id=arb, data=data, is_extended_id=False,
                                  timestamp=self.monotonic()))
        self._published += 1

    def _deliver(self) -> None:
        """Give every host frame waiting on the bus to the double, at the virtual time."""
        while True:
            msg = self.bus.recv(timeout=0.0)
            if msg is None:
                return
            if not msg.is_error_frame:
                self.double.handle(msg.arbitration_id, bytes(msg.data), self.monotonic())

    def _wait(self, ready: Any, what: str) -> None:
        end = time.monotonic() + self._wait_s
        while not ready():
            if time.monotonic() > end:
                raise DriverStateError(f"lock-step rig: {what} within {self._wait_s} s "
                                       "(wall clock)")
            time.sleep(0.0005)

    # Life cycle -------------------------------------------------------------------------
    def connect(self, options: HunterCanOptions | None = None,
                laser: LaserSource | None = None) -> CanRobot:
        """A started CanRobot on this channel with this rig as its clock; the double answers
        the driver's start-up (CAN mode, brake release) while virtual time stands still."""
        opts = options or lockstep_options(self.channel)
        self._driver_bus = open_bus(opts)
        driver = HunterCanDriver(self.profile, opts, bus=self._driver_bus,
                                 watchdog_clock=self.monotonic)
        self.driver = driver
        self._publish(MotionState(0.0, 0.0))  # odometry starts at the epoch
        out: dict[str, Any] = {}

        def build() -> None:
            try:
                out["robot"] = CanRobot(self.profile, opts, laser, driver, clock=self)
            except BaseException as exc:  # handed to the caller below
                out["error"] = exc

        thread = threading.Thread(target=build, name="lockstep-connect", daemon=True)
        thread.start()
        while thread.is_alive():
            self._deliver()
            self._publish(self.double.system_frame())
            thread.join(0.01)
        self._deliver()
        if "error" in out:
            raise out["error"]
        robot: CanRobot = out["robot"]
        self._wait(lambda: driver.counters["frames"] >= self._published,
                   "the driver did not read the start-up feedback")
        return robot

    def advance(self, duration_s: float) -> None:
        """One lock-step: newest command to the double, ticks over ``duration_s``, feedback
        read by the driver."""
        driver = self.driver
        if driver is None:
            raise DriverStateError("lock-step rig: call connect() first")
        sent = driver.counters["commands_sent"]
        # The second keep-alive frame after this call was read after the newest
        # set_command, so the bus carries the newest command once it has been counted.
        self._wait(lambda: driver.counters["commands_sent"] >= sent + 2,
                   "the driver's keep-alive sent no command")
        self._deliver()
        left = round(duration_s * 1e9)
        while left > 0:
            chunk = min(self._period_ns, left)
            left -= chunk
            self._t_ns += chunk
            d = self.double
            d.tick(chunk * 1e-9, self.monotonic())
            self._publish(MotionState(round(d.speed_mps, 3), round(d.inner_steer_rad, 3)))
            if self._t_ns >= self._next_status_ns:
                self._next_status_ns += self._status_ns
                self._publish(d.system_frame())
        self._wait(lambda: driver.counters["frames"] >= self._published,
                   "the driver did not read the chassis feedback")

    def close(self) -> None:
        """Release both buses (close the CanRobot first)."""
        for bus in (self.bus, self._driver_bus):
            if bus is not None:
                bus.shutdown()
        self._driver_bus = None

    def __enter__(self) -> LockstepChassis:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
