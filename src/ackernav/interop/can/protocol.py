"""AgileX CAN protocol V2 of the Hunter 2.0 (the protocol of AgileX's ugv_sdk): every frame of the
sheet as a frozen record, encoded and decoded byte-exactly (big-endian, two's complement)."""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import Final

from ackernav.errors import AckernavError

__all__ = [
    "ACTUATOR_IDS",
    "BRAKE_ID",
    "CONTROL_MODE_ID",
    "DRIVER_IDS",
    "FAULT_BITS",
    "FAULT_CLEAR_ID",
    "HOST_COMMS_LOST",
    "MAX_INNER_STEER_RAW",
    "MAX_SPEED_RAW",
    "MOTION_COMMAND_ID",
    "MOTION_STATE_ID",
    "SYSTEM_STATE_ID",
    "ActuatorState",
    "BrakeCommand",
    "CanProtocolError",
    "CommandOutOfRangeError",
    "ControlMode",
    "ControlModeCommand",
    "DriverState",
    "FaultClearCommand",
    "Frame",
    "FrameLengthError",
    "MotionCommand",
    "MotionState",
    "SystemState",
    "UnknownFrameError",
    "VehicleState",
    "decode_frame",
    "describe_faults",
    "encode_frame",
]

MOTION_COMMAND_ID: Final = 0x111
BRAKE_ID: Final = 0x131
SYSTEM_STATE_ID: Final = 0x211
MOTION_STATE_ID: Final = 0x221
ACTUATOR_IDS: Final = (0x251, 0x252, 0x253)   # steering, rear right, rear left
DRIVER_IDS: Final = (0x261, 0x262, 0x263)
CONTROL_MODE_ID: Final = 0x421
FAULT_CLEAR_ID: Final = 0x441

MAX_SPEED_RAW: Final = 1500        # mm/s, the sheet's valid range
MAX_INNER_STEER_RAW: Final = 576   # 0.001 rad
HOST_COMMS_LOST: Final = 0x1000

#: Fault bits of 0x211 bytes 4-5 and what they mean to the user.
FAULT_BITS: Final = {
    0x0001: "battery under-voltage",
    0x0008: "steering driver communication lost",
    0x0010: "rear-right driver communication lost",
    0x0020: "rear-left driver communication lost",
    0x0040: "motor or driver over-temperature",
    0x0080: "over-current",
    0x0200: "steering encoder fault",
    0x0400: "remote-control link lost",
    HOST_COMMS_LOST: "host communication lost (no 0x111 command for 500 ms)",
    0x4000: "motor driver error",
}


class CanProtocolError(AckernavError):
    """A CAN frame does not follow the Hunter's protocol V2."""


class UnknownFrameError(CanProtocolError):
    """A frame with an identifier the protocol does not define."""


class FrameLengthError(CanProtocolError):
    """A frame of a known identifier with the wrong number of data bytes."""


class CommandOutOfRangeError(CanProtocolError, ValueError):
    """A command outside the protocol's valid range; it is never encoded, never sent."""


class VehicleState:
    """Values of 0x211 byte 0."""

    NORMAL: Final = 0
    ESTOP: Final = 1
    FAULT: Final = 2


class ControlMode:
    """Values of 0x211 byte 1 and of the 0x421 command."""

    STANDBY: Final = 0
    CAN: Final = 1
    REMOTE: Final = 2

    NAMES: Final = {0: "standby", 1: "CAN command", 2: "remote control"}


@dataclass(frozen=True)
class MotionCommand:
    """0x111: speed (mm/s resolution) and inner-wheel steering angle (0.001 rad)."""

    speed_mps: float
    inner_steer_rad: float


@dataclass(frozen=True)
class MotionState:
    """0x221: measured speed and inner-wheel steering angle."""

    speed_mps: float
    inner_steer_rad: float


@dataclass(frozen=True)
class SystemState:
    """0x211: vehicle state, control mode, battery, fault bits, brake, rolling counter."""

    vehicle_state: int
    control_mode: int
    battery_v: float
    fault_bits: int
    brake_locked: bool
    counter: int

    @property
    def faults(self) -> list[str]:
        """The active faults in words."""
        return describe_faults(self.fault_bits)


@dataclass(frozen=True)
class ActuatorState:
    """0x251-0x253: motor speed, current and pulse count (1 steering, 2 rear right, 3 left)."""

    index: int
    rpm: int
    current_a: float
    pulse_count: int


@dataclass(frozen=True)
class DriverState:
    """0x261-0x263: driver voltage and temperature, motor temperature, driver state bits."""

    index: int
    voltage_v: float
    driver_temp_c: int
    motor_temp_c: int
    state_bits: int


@dataclass(frozen=True)
class ControlModeCommand:
    """0x421: 0 standby, 1 CAN command mode."""

    mode: int


@dataclass(frozen=True)
class BrakeCommand:
    """0x131: release (False) or lock (True) the brake."""

    locked: bool


@dataclass(frozen=True)
class FaultClearCommand:
    """0x441: clear faults (``code`` 0 clears all)."""

    code: int = 0


Frame = (MotionCommand | MotionState | SystemState | ActuatorState | DriverState
         | ControlModeCommand | BrakeCommand | FaultClearCommand)

_EIGHT = 8
_ONE = 1


def _raw(value: float, scale: float, limit: int, what: str) -> int:
    raw = round(value * scale)
    if not -limit <= raw <= limit:
        raise CommandOutOfRangeError(
            f"{what} {value} is outside the Hunter's range +-{limit / scale}; not sent")
    return int(raw)


def _i16(value: int, what: str) -> int:
    if not -(1 << 15) <= value < 1 << 15:
        raise CanProtocolError(f"{what} {value} does not fit in a signed 16-bit field")
    return int(value)


def _check_u(value: int, bits: int, what: str) -> int:
    if not 0 <= value < 1 << bits:
        raise CanProtocolError(f"{what} {value} does not fit in {bits} unsigned bits")
    return value


def encode_frame(frame: Frame) -> tuple[int, bytes]:
    """``(arbitration id, data bytes)`` of a record; commands beyond the sheet's range raise."""
    if isinstance(frame, MotionCommand):
        speed = _raw(frame.speed_mps, 1000.0, MAX_SPEED_RAW, "speed_mps")
        steer = _raw(frame.inner_steer_rad, 1000.0, MAX_INNER_STEER_RAW, "inner_steer_rad")
        return MOTION_COMMAND_ID, struct.pack(">hxxxxh", speed, steer)
    if isinstance(frame, MotionState):
        speed = _i16(round(frame.speed_mps * 1000.0), "speed_mps")
        steer = _i16(round(frame.inner_steer_rad * 1000.0), "inner_steer_rad")
        return MOTION_STATE_ID, struct.pack(">hxxxxh", speed, steer)
    if isinstance(frame, SystemState):
        return SYSTEM_STATE_ID, struct.pack(
            ">BBHHBB", _check_u(frame.vehicle_state, 8, "vehicle_state"),
            _check_u(frame.control_mode, 8, "control_mode"),
            _check_u(round(frame.battery_v * 10.0), 16, "battery_v"),
            _check_u(frame.fault_bits, 16, "fault_bits"), int(frame.brake_locked),
            _check_u(frame.counter, 8, "counter"))
    if isinstance(frame, ActuatorState):
        if frame.index not in (1, 2, 3):
            raise CanProtocolError(f"actuator index {frame.index} must be 1, 2 or 3")
        return ACTUATOR_IDS[frame.index - 1], struct.pack(
            ">hhi", frame.rpm, round(frame.current_a * 10.0), frame.pulse_count)
    if isinstance(frame, DriverState):
        if frame.index not in (1, 2, 3):
            raise CanProtocolError(f"driver index {frame.index} must be 1, 2 or 3")
        return DRIVER_IDS[frame.index - 1], struct.pack(
            ">HhbBxx", _check_u(round(frame.voltage_v * 10.0), 16, "voltage_v"),
            frame.driver_temp_c, frame.motor_temp_c, _check_u(frame.state_bits, 8, "state_bits"))
    if isinstance(frame, ControlModeCommand):
        if frame.mode not in (ControlMode.STANDBY, ControlMode.CAN):
            raise CommandOutOfRangeError(f"control mode {frame.mode} must be 0 or 1; not sent")
        return CONTROL_MODE_ID, bytes([frame.mode])
    if isinstance(frame, BrakeCommand):
        return BRAKE_ID, bytes([int(frame.locked)])
    if isinstance(frame, FaultClearCommand):
        return FAULT_CLEAR_ID, bytes([_check_u(frame.code, 8, "fault clear code")])
    raise CanProtocolError(f"not a Hunter CAN record: {frame!r}")


def _need(arb_id: int, data: bytes, lengths: tuple[int, ...]) -> None:
    if len(data) not in lengths:
        raise FrameLengthError(
            f"CAN frame 0x{arb_id:03X} has {len(data)} data bytes, protocol V2 needs "
            f"{' or '.join(map(str, lengths))}: {data.hex(' ')}")


def decode_frame(arb_id: int, data: bytes | bytearray) -> Frame:
    """The record of one frame; unknown identifiers and wrong lengths raise clear errors."""
    b = bytes(data)
    if arb_id in (MOTION_COMMAND_ID, MOTION_STATE_ID):
        _need(arb_id, b, (_EIGHT,))
        speed, steer = struct.unpack(">hxxxxh", b)
        if arb_id == MOTION_STATE_ID:
            return MotionState(speed / 1000.0, steer / 1000.0)
        return MotionCommand(speed / 1000.0, steer / 1000.0)
    if arb_id == SYSTEM_STATE_ID:
        _need(arb_id, b, (_EIGHT,))
        state, mode, batt, faults, brake, counter = struct.unpack(">BBHHBB", b)
        return SystemState(state, mode, batt / 10.0, faults, brake != 0, counter)
    if arb_id in ACTUATOR_IDS:
        _need(arb_id, b, (_EIGHT,))
        rpm, current, pulses = struct.unpack(">hhi", b)
        return ActuatorState(ACTUATOR_IDS.index(arb_id) + 1, rpm, current / 10.0, pulses)
    if arb_id in DRIVER_IDS:
        _need(arb_id, b, (_EIGHT,))
        volt, dtemp, mtemp, bits = struct.unpack(">HhbBxx", b)
        return DriverState(DRIVER_IDS.index(arb_id) + 1, volt / 10.0, dtemp, mtemp, bits)
    if arb_id in (CONTROL_MODE_ID, BRAKE_ID, FAULT_CLEAR_ID):
        _need(arb_id, b, tuple(range(_ONE, _EIGHT + 1)))
        if arb_id == CONTROL_MODE_ID:
            return ControlModeCommand(b[0])
        if arb_id == BRAKE_ID:
            return BrakeCommand(b[0] != 0)
        return FaultClearCommand(b[0])
    raise UnknownFrameError(f"CAN frame 0x{arb_id:03X} is not part of the Hunter's protocol V2")


def describe_faults(bits: int) -> list[str]:
    """Fault bits as sentences, unknown bits named by their value."""
    out = [text for bit, text in FAULT_BITS.items() if bits & bit]
    rest = bits & ~sum(FAULT_BITS)
    if rest:
        out.append(f"unknown fault bits 0x{rest:04X}")
    return out
