"""The Hunter 2.0 CAN driver on python-can (imported lazily): start-up (0x421 CAN mode, 0x131
brake release), a 50 Hz 0x111 keep-alive, every command clamped to the profile, faults as
clear errors, an e-stop, and odometry integrated from the 0x221 feedback."""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ackernav.config import opt
from ackernav.errors import AckernavError
from ackernav.interop.can.errors import (
    CanChannelError,
    ChassisFaultError,
    DriverStateError,
    EmergencyStopError,
    HunterCanError,
    RemoteControlModeError,
    SilentBusError,
)
from ackernav.interop.can.protocol import (
    MAX_INNER_STEER_RAW,
    MAX_SPEED_RAW,
    ActuatorState,
    BrakeCommand,
    CanProtocolError,
    CommandOutOfRangeError,
    ControlMode,
    ControlModeCommand,
    DriverState,
    FaultClearCommand,
    Frame,
    MotionCommand,
    MotionState,
    SystemState,
    UnknownFrameError,
    VehicleState,
    decode_frame,
    describe_faults,
    encode_frame,
)
from ackernav.robot.interface import Odometry, SteerCommand, Twist
from ackernav.robot.kinematics import (
    central_from_inner,
    clamp_steer,
    hunter_cmd_vel_to_inner,
    inner_from_central,
    odometry_from_feedback,
)

if TYPE_CHECKING:
    from collections.abc import Callable

    from ackernav.robot.profile import RobotProfile

__all__ = ["HunterCanDriver", "HunterCanOptions", "motion_command_for", "open_bus"]


@dataclass(frozen=True)
class HunterCanOptions:
    """Bus, keep-alive and watchdog settings of the driver."""

    channel: str = opt("can0")
    interface: str = opt("socketcan", choices=("socketcan", "virtual", "slcan", "pcan",
                                               "kvaser", "gs_usb", "seeedstudio"))
    bitrate: int = opt(500_000, gt=0)
    command_period_s: float = opt(0.02, gt=0.0, le=0.1, doc="0x111 keep-alive period (50 Hz)")
    command_hold_s: float = opt(0.25, gt=0.0, lt=0.5,
                                doc="repeat the last command this long, then send zero speed")
    startup_timeout_s: float = opt(2.0, gt=0.0, le=30.0)
    feedback_timeout_s: float = opt(0.5, gt=0.0, le=10.0,
                                    doc="no frame from the chassis this long = silent bus")


def open_bus(options: HunterCanOptions) -> Any:
    """A python-can bus for the options; a missing channel raises CanChannelError."""
    try:
        import can
    except ImportError as exc:  # pragma: no cover - depends on the environment
        from ackernav.errors import DependencyMissingError

        raise DependencyMissingError("python-can", "can", "the Hunter CAN driver") from exc
    kwargs: dict[str, Any] = {"interface": options.interface, "channel": options.channel}
    if options.interface not in ("socketcan", "virtual"):
        kwargs["bitrate"] = options.bitrate
    try:
        return can.Bus(**kwargs)
    except (OSError, can.CanError, ValueError, ImportError) as exc:
        hint = (f"; bring it up with `sudo ip link set {options.channel} up type can bitrate "
                f"{options.bitrate}`" if options.interface == "socketcan" else "")
        raise CanChannelError(
            f"CAN channel '{options.channel}' ({options.interface}) cannot be opened: "
            f"{exc}{hint}") from exc


def motion_command_for(command: Twist | SteerCommand, profile: RobotProfile) -> MotionCommand:
    """The 0x111 record for a command, clamped to the profile and to the protocol's range."""
    if isinstance(command, Twist):
        values = (command.v_mps, command.omega_radps)
    else:
        values = (command.v_mps, command.steer_rad)
    if not all(math.isfinite(x) for x in values):
        raise CommandOutOfRangeError(f"command {command} is not finite; robot stopped")
    if isinstance(command, Twist):
        speed, inner = hunter_cmd_vel_to_inner(command.v_mps, command.omega_radps, profile)
    else:
        speed = float(np.clip(command.v_mps, -profile.max_speed_mps, profile.max_speed_mps))
        delta = float(clamp_steer(command.steer_rad, profile))
        inner = float(inner_from_central(delta, profile.wheelbase_m, profile.track_m))
        inner = float(np.clip(inner, -profile.max_inner_steer_rad, profile.max_inner_steer_rad))
    vmax = min(profile.max_speed_mps, MAX_SPEED_RAW / 1000.0)
    imax = min(profile.max_inner_steer_rad, MAX_INNER_STEER_RAW / 1000.0)
    # Truncate towards zero so rounding to mm/s and mrad never crosses a limit.
    speed = math.trunc(float(np.clip(speed, -vmax, vmax)) * 1000.0) / 1000.0
    inner = math.trunc(float(np.clip(inner, -imax, imax)) * 1000.0) / 1000.0
    return MotionCommand(speed, inner)


_STOP = MotionCommand(0.0, 0.0)


@dataclass
class _State:
    system: SystemState | None = None
    motion: MotionState | None = None
    actuators: dict[int, ActuatorState] = field(default_factory=dict)
    drivers: dict[int, DriverState] = field(default_factory=dict)
    last_rx: float = 0.0
    last_motion_t: float | None = None
    pose: np.ndarray = field(default_factory=lambda: np.zeros(3))
    odom_stamp_ns: int = 0
    frames: int = 0
    unknown_frames: int = 0
    bad_frames: int = 0
    commands_sent: int = 0


class HunterCanDriver:
    """Drives a Hunter 2.0 over CAN; use as a context manager or ``start()`` / ``close()``."""

    def __init__(self, profile: RobotProfile, options: HunterCanOptions | None = None,
                 bus: Any = None, watchdog_clock: Callable[[], float] | None = None) -> None:
        self.profile = profile
        # The clock of the command hold and of the silent-bus watchdog: wall time on a robot;
        # a lock-step rig passes its virtual clock, which stands still while the mission
        # computes (a replan on a loaded machine is not a silent bus).
        self._now = watchdog_clock or time.monotonic
        self.options = options or HunterCanOptions()
        self._bus = bus
        self._owns_bus = bus is None
        self._lock = threading.Lock()
        self._send_lock = threading.Lock()
        self._s = _State()
        self._command = _STOP
        self._command_t = 0.0
        self._error: AckernavError | None = None
        self._running = False
        self._estopped = False
        self._stop_event = threading.Event()
        self._threads: list[threading.Thread] = []

    # Life cycle -------------------------------------------------------------------------
    def start(self) -> None:
        """Open the bus, wait for the chassis, enter CAN mode, release the brake, keep alive."""
        if self._bus is None:
            self._bus = open_bus(self.options)
        self._stop_event.clear()
        rx = threading.Thread(target=self._rx_loop, name="hunter-can-rx", daemon=True)
        rx.start()
        self._threads = [rx]
        try:
            system = self._wait(lambda s: s.system is not None, "a 0x211 system state frame")
            assert system is not None
            if system.control_mode == ControlMode.REMOTE:
                raise RemoteControlModeError(
                    "the Hunter is in remote-control mode (0x211 mode 2): CAN commands are "
                    "ignored; switch the remote's mode lever to command mode (or turn the "
                    "remote off) and start again")
            if system.fault_bits:
                self._send(FaultClearCommand(0))
            self._send(ControlModeCommand(ControlMode.CAN))
            self._send(_STOP)
            self._send(BrakeCommand(locked=False))
            tx = threading.Thread(target=self._tx_loop, name="hunter-can-keepalive",
                                  daemon=True)
            self._running = True
            tx.start()
            self._threads.append(tx)
            self._wait(lambda s: s.system is not None and s.system.control_mode ==
                       ControlMode.CAN and not s.system.brake_locked,
                       "CAN command mode with the brake released")
        except BaseException:
            self.close()
            raise

    def _wait(self, ready: Any, what: str) -> SystemState | None:
        deadline = time.monotonic() + self.options.startup_timeout_s
        while time.monotonic() < deadline:
            with self._lock:
                if ready(self._s):
                    return self._s.system
                if self._s.system is not None and (
                        self._s.system.control_mode == ControlMode.REMOTE):
                    raise RemoteControlModeError(
                        "the remote control took the Hunter during start-up (mode 2); switch "
                        "the remote to command mode")
                heard = self._s.frames
            time.sleep(0.01)
        if heard == 0:
            raise SilentBusError(
                f"no frames from the Hunter on '{self.options.channel}' within "
                f"{self.options.startup_timeout_s} s: is the chassis switched on, the CAN "
                f"cable on the CAN port and the bitrate {self.options.bitrate}?")
        raise DriverStateError(
            f"the Hunter did not reach {what} within {self.options.startup_timeout_s} s "
            f"(last state: {self.system_state})")

    def close(self) -> None:
        """Stop the robot (zero speed, brake, standby), stop the threads, release the bus."""
        was_running = self._running
        self._running = False
        if self._bus is not None and was_running and not self._estopped:
            for frame in (_STOP, BrakeCommand(locked=True), ControlModeCommand(
                    ControlMode.STANDBY)):
                try:
                    self._send(frame)
                except HunterCanError:  # pragma: no cover - bus gone
                    break
        self._stop_event.set()
        for t in self._threads:
            if t is not threading.current_thread():
                t.join(timeout=2.0)
        self._threads = []
        if self._bus is not None and self._owns_bus:
            self._bus.shutdown()
            self._bus = None

    def __enter__(self) -> HunterCanDriver:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # Commands ---------------------------------------------------------------------------
    def set_command(self, command: Twist | SteerCommand) -> MotionCommand:
        """Clamp and hold ``command`` (repeated by the keep-alive); returns what is sent."""
        self.check()
        if self._estopped:
            raise EmergencyStopError("the e-stop was pressed: call release_estop() first")
        try:
            frame = motion_command_for(command, self.profile)
        except CommandOutOfRangeError as exc:
            self._fail(exc)
            raise
        with self._lock:
            self._command = frame
            self._command_t = self._now()
        return frame

    def stop(self, brake: bool = False) -> None:
        """Zero speed now (kept by the keep-alive); optionally lock the brake."""
        with self._lock:
            self._command = _STOP
            self._command_t = self._now()
        if self._bus is not None:
            self._send(_STOP)
            if brake:
                self._send(BrakeCommand(locked=True))

    def release_brake(self) -> None:
        """Release the brake (after ``stop(brake=True)``)."""
        self._send(BrakeCommand(locked=False))

    def emergency_stop(self) -> None:
        """Zero speed, lock the brake and stop sending commands."""
        self._estopped = True
        self._running = False
        if self._bus is not None:
            self._send(_STOP)
            self._send(BrakeCommand(locked=True))

    def release_estop(self) -> None:
        """Resume after an e-stop: clear faults, CAN mode, brake released, keep-alive on."""
        self._estopped = False
        with self._lock:
            self._error = None
            self._command = _STOP
        self._send(FaultClearCommand(0))
        self._send(ControlModeCommand(ControlMode.CAN))
        self._send(BrakeCommand(locked=False))
        self._running = True

    def check(self) -> None:
        """Raise the pending error (fault, silent bus, remote mode) if there is one."""
        if self._bus is None:
            raise DriverStateError("the CAN driver is not started")
        if self._error is not None:
            raise self._error

    # State ------------------------------------------------------------------------------
    @property
    def system_state(self) -> SystemState | None:
        """The newest 0x211 frame."""
        with self._lock:
            return self._s.system

    @property
    def motion_state(self) -> MotionState | None:
        """The newest 0x221 frame."""
        with self._lock:
            return self._s.motion

    @property
    def counters(self) -> dict[str, int]:
        """Frames received, unknown and malformed, and 0x111 commands sent."""
        with self._lock:
            s = self._s
            return {"frames": s.frames, "unknown_frames": s.unknown_frames,
                    "bad_frames": s.bad_frames, "commands_sent": s.commands_sent}

    def odometry(self) -> Odometry:
        """Odometry of base_link integrated from the 0x221 feedback (Hunter's own model)."""
        with self._lock:
            s = self._s
            m = s.motion or MotionState(0.0, 0.0)
            delta = float(central_from_inner(m.inner_steer_rad, self.profile.wheelbase_m,
                                             self.profile.track_m))
            omega = m.speed_mps * math.tan(delta) / self.profile.wheelbase_m
            return Odometry(s.odom_stamp_ns, float(s.pose[0]), float(s.pose[1]),
                            float(s.pose[2]), m.speed_mps, omega, delta, m.inner_steer_rad)

    # Threads ----------------------------------------------------------------------------
    def _send(self, frame: Frame) -> None:
        import can

        arb, data = encode_frame(frame)
        msg = can.Message(arbitration_id=arb, data=data, is_extended_id=False)
        with self._send_lock:
            try:
                self._bus.send(msg, timeout=0.1)
            except can.CanError as exc:
                raise CanChannelError(f"sending 0x{arb:03X} on '{self.options.channel}' "
                                      f"failed: {exc}") from exc
        if isinstance(frame, MotionCommand):
            with self._lock:
                self._s.commands_sent += 1

    def _fail(self, error: AckernavError) -> None:
        with self._lock:
            if self._error is None:
                self._error = error
            self._command = _STOP

    def _tx_loop(self) -> None:
        period = self.options.command_period_s
        next_t = time.monotonic()
        while not self._stop_event.is_set():
            now = self._now()
            if self._running:
                with self._lock:
                    cmd = self._command
                    if self._error is not None or now - self._command_t > \
                            self.options.command_hold_s:
                        cmd = _STOP
                    silent = now - self._s.last_rx > self.options.feedback_timeout_s
                if silent:
                    self._fail(SilentBusError(
                        f"the Hunter went silent on '{self.options.channel}': no frame for "
                        f"{self.options.feedback_timeout_s} s; robot stopped"))
                    cmd = _STOP
                try:
                    self._send(cmd)
                except HunterCanError as exc:
                    self._fail(exc)
            next_t += period
            delay = next_t - time.monotonic()
            if delay < -period:  # fell behind (loaded machine): do not burst
                next_t = time.monotonic()
                delay = 0.0
            self._stop_event.wait(max(delay, 0.0))

    def _rx_loop(self) -> None:
        while not self._stop_event.is_set():
            try:
                msg = self._bus.recv(timeout=0.05)
            except Exception as exc:
                self._fail(CanChannelError(f"reading '{self.options.channel}' failed: {exc}"))
                return
            if msg is None or msg.is_error_frame or msg.is_remote_frame:
                continue
            self._on_frame(msg.arbitration_id, bytes(msg.data),
                           msg.timestamp or time.time())

    def _on_frame(self, arb: int, data: bytes, stamp_s: float) -> None:
        try:
            frame = decode_frame(arb, data)
        except UnknownFrameError:
            with self._lock:
                self._s.unknown_frames += 1  # other devices may share the bus
            return
        except CanProtocolError as exc:
            with self._lock:
                self._s.bad_frames += 1
            self._fail(DriverStateError(f"malformed frame from the chassis: {exc}; robot "
                                        "stopped (is this a Hunter 2.0 on protocol V2?)"))
            return
        with self._lock:
            s = self._s
            s.frames += 1
            s.last_rx = self._now()
        if isinstance(frame, SystemState):
            self._on_system(frame)
        elif isinstance(frame, MotionState):
            self._on_motion(frame, stamp_s)
        elif isinstance(frame, ActuatorState):
            with self._lock:
                self._s.actuators[frame.index] = frame
        elif isinstance(frame, DriverState):
            with self._lock:
                self._s.drivers[frame.index] = frame

    def _on_system(self, frame: SystemState) -> None:
        with self._lock:
            self._s.system = frame
        if not self._running:
            return
        if frame.control_mode == ControlMode.REMOTE:
            self._fail(RemoteControlModeError(
                "the remote control took over the Hunter (mode 2); CAN commands stopped"))
        elif frame.fault_bits or frame.vehicle_state != VehicleState.NORMAL:
            state = {VehicleState.ESTOP: "e-stop pressed", VehicleState.FAULT: "fault"}.get(
                frame.vehicle_state, "normal")
            faults = "; ".join(describe_faults(frame.fault_bits)) or "no fault bits"
            self._fail(ChassisFaultError(
                f"Hunter reports {state} (fault bits 0x{frame.fault_bits:04X}: {faults}); "
                "robot stopped", frame.fault_bits))

    def _on_motion(self, frame: MotionState, stamp_s: float) -> None:
        with self._lock:
            s = self._s
            if s.last_motion_t is not None:
                dt = min(max(stamp_s - s.last_motion_t, 0.0), 0.1)
                s.pose = odometry_from_feedback(s.pose, frame.speed_mps,
                                                frame.inner_steer_rad, dt, self.profile)
            s.last_motion_t = stamp_s
            s.motion = frame
            s.odom_stamp_ns = int(stamp_s * 1e9)
