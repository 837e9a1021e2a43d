"""The thesis's open-loop parallel-parking script (section 4.6), step by step.

What the thesis says (section 4.6, "Maniobra de Aparcamiento", pp. 48-53), and what is ours
--------------------------------------------------------------------------------------------
The thesis gives the manoeuvre twice: as a plan (steps 1-6 after "se seguirán los siguientes
pasos", p. 49) and as its code's velocity list for a right-side slot (after "Se describirán
los pasos a seguir para un puesto en el lado derecho", pp. 52-53). Left side: "bastaría con
invertir el signo de todas las velocidades angulares". Each phase below quotes the thesis and
says, where it gives no number, what this module measures and why.

0. Hand-over. "Se inicia tomando el control del movimiento del robot al enviar la posición
   actual del robot como meta a Nav2": the search stops where the side beam reported the
   slot, once "se hayan recorrido los 98 centímetros y la profundidad siga siendo la
   correcta" (:mod:`ackernav.parking.side_beams`). That is *not* where the script starts:
1. ``approach`` (plan step 3): "el robot se posicionará pasado el espacio vacío, alineando el
   eje de las ruedas traseras con el borde final de este". The start distance is therefore
   "rear axle abreast of the gap's far edge". The thesis names no speed; we drive straight at
   its first script speed, 0.1 m/s (``approach_v_mps``), and find the far edge with the same
   side beam and the rule that ends a slot in its detector: "si es una profundidad menor a
   74.5 centímetros se considera que el puesto ha terminado" (or the lot ends: a reading
   beyond 4 m or a depth jump over 2 m), confirmed over the detector's minimum of cycles
   (``edge``: the :class:`SideBeamsOptions` thresholds; the beam's position comes from the
   profile's laser mount). The edge is where the laser stood at the first shallow reading
   over the gap; the phase ends when the rear axle has reached it along the row. No edge
   within ``approach_max_m`` aborts (the thesis's scene always closes a gap).
2. ``turn_out``: "un movimiento hacia adelante con velocidad lineal de 0.1 m/s y angular de
   0.45 m/s hasta alinear el robot con el puesto. Una vez con la orientación correcta...".
   omega/v = 4.5 asks for a 0.22 m radius: the profile's full lock away from the slot. The
   thesis gives no angle; "alinear el robot con el puesto" is read as its axis pointing into
   the slot: the phase ends when the line backwards along the robot's axis from the rear
   axle passes through the slot's centre (the middle of the measured gap, from where the
   beam's gap began to the far edge of phase 1, ``target_depth_fraction`` of the depth
   behind the front line). That is the orientation from which "retroceder en línea recta"
   enters the slot; a fixed angle (an earlier version stopped at 40 deg) ignores how far the
   aisle is from the slot. ``max_turn_out_deg`` only guards against a robot that never
   lines up.
3. ``back_in``: "retroceder en línea recta a -0.3 m/s hasta que toda la zona trasera del
   robot se encuentre dentro del espacio de aparcamiento": until both rear corners of the
   profile's footprint are ``rear_inside_margin_m`` (0: on the line counts) behind the row's
   front line (the detector's reference depth), in the detected slot's frame.
4. ``counter_steer`` (plan step 5, "Continúa con el retroceso, girando las ruedas delanteras al
   lado opuesto"): "-0.2 m/s, pero girando en sentido horario con velocidad angular de -0.3
   m/s hasta que la orientación del robot se aproxime a la correcta". omega/v = 1.5 is again
   past the full lock. "Aproxime" is read as the heading back to within
   ``nearly_aligned_deg`` of the row's direction (the detected slot's heading: the side
   beams report the odometry heading, the thesis drives the row "en línea recta"). The
   three alignment moves below all turn clockwise as well, so this phase must stop short of
   the row's direction and leave the rest to them: 6 deg, 2 deg per alignment move, each
   under the 3 deg of a correct final heading.
5.-7. ``align_1`` .. ``align_3`` (plan step 6, "un movimiento hacia adelante con las ruedas
   delanteras apuntando en dirección al aparcamiento"): "hacia adelante con velocidad lineal
   de 0.2 m/s y angular de -0.3 m/s", "Se retoma el movimiento de retroceso con los mismos
   -0.2 m/s ... y -0.3 m/s", "Finalmente, ... 0.2 m/s ... -0.3 m/s". The thesis gives no
   lengths; as all three turn the same way, each ends when it has taken its third of the
   heading left after phase 4 (so the script ends on the row's direction), or after
   ``align_max_m``, whichever comes first.

Every pose is the odometry the thesis's script ran on (``/odom``): the script never uses a
map. Commands are clamped to the profile (wheelbase and steering limit), as the Hunter's own
driver saturates them; overhangs and width come from the profile's footprint, the beam's
position from its laser mount. ``phase_timeout_s`` ends a phase that never meets its
condition (e.g. blocked) and the script goes on with the next, as an open-loop script would.

Every curved phase runs at full lock, so where the script ends depends on the robot's
turning radius: from the 1.5 m of a 3 m aisle into a 1.0 m deep slot, the counter-steer arc
that straightens the robot also carries it R (1 - cos) deeper, and the turn-out arc that
sets the entry angle carries it R sin forwards. A wider-turning robot (the thesis's
CoppeliaSim model, R = 1.48 m) swings into the kerb or clips the next slot's end more often
than a tighter one; the thesis's commands themselves ask for radii of 0.22 m and 0.67 m.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.geometry.se2 import relative, wrap_angle
from ackernav.parking.detection import DetectedSlot
from ackernav.parking.manoeuvre import ManoeuvreStatus
from ackernav.parking.side_beams import SideBeamsOptions
from ackernav.robot.interface import LaserScan, Odometry, SteerCommand, Twist
from ackernav.robot.kinematics import clamp_twist
from ackernav.robot.profile import RobotProfile, load_profile

__all__ = ["PHASES", "ScriptedManoeuvre", "ScriptedOptions"]

#: The script's phases, in order (see the module text).
PHASES = ("approach", "turn_out", "back_in", "counter_steer", "align_1", "align_2", "align_3")


@dataclass(frozen=True)
class ScriptedOptions:
    """The thesis's commands (right side; the left side flips every omega) and the phase-end
    thresholds where the thesis only has words (module text). Of ``edge`` only the depth,
    range, jump and cycle thresholds are used: the beam's position is the profile's."""

    approach_v_mps: float = opt(0.1, gt=0.0, le=1.5)
    turn_out_v_mps: float = opt(0.1, gt=0.0, le=1.5)
    turn_out_omega_radps: float = opt(0.45, gt=0.0, le=5.0)
    back_in_v_mps: float = opt(-0.3, ge=-1.5, lt=0.0)
    counter_v_mps: float = opt(-0.2, ge=-1.5, lt=0.0)
    counter_omega_radps: float = opt(-0.3, ge=-5.0, lt=0.0)
    align_forward_v_mps: float = opt(0.2, gt=0.0, le=1.5)
    align_reverse_v_mps: float = opt(-0.2, ge=-1.5, lt=0.0)
    align_omega_radps: float = opt(-0.3, ge=-5.0, lt=0.0)
    edge: SideBeamsOptions = opt(SideBeamsOptions())
    approach_max_m: float = opt(4.0, gt=0.0, le=50.0)
    target_depth_fraction: float = opt(0.5, ge=0.0, le=1.0)
    max_turn_out_deg: float = opt(90.0, gt=0.0, le=180.0)
    rear_inside_margin_m: float = opt(0.0, ge=-1.0, le=2.0)
    nearly_aligned_deg: float = opt(6.0, ge=0.0, le=45.0)
    align_max_m: float = opt(0.3, gt=0.0, le=2.0)
    phase_timeout_s: float = opt(60.0, gt=0.0, le=600.0)
    default_profile: str = opt("hunter2")


class ScriptedManoeuvre:
    """The thesis's velocity sequence, open loop on odometry (module text)."""

    name = "scripted"

    def __init__(self, options: ScriptedOptions | None = None,
                 profile: RobotProfile | None = None) -> None:
        self.options = options or ScriptedOptions()
        self.profile = profile or load_profile(self.options.default_profile)
        m = self.profile.laser_mount
        self._mount = np.array([m.x_m, m.y_m, m.yaw_rad])
        self._status: ManoeuvreStatus = "idle"
        self._reason = ""
        self._phase = 0
        self._gears = 0
        self._sign = 1.0
        self._slot: DetectedSlot | None = None
        self._slot_pose = np.zeros(3)
        self._phase_start = np.zeros(3)
        self._t_phase = 0.0
        self._last_v = 0.0
        # Phase 1: the far edge (x along the row, slot frame) once seen, and the run of
        # shallow readings that may become it.
        self._edge_x: float | None = None
        self._shallow = 0
        self._shallow_x = 0.0
        # Phases 5-7: heading (towards the row) left after phase 4.
        self._residual = 0.0

    @property
    def status(self) -> ManoeuvreStatus:
        """Where the script stands."""
        return self._status

    @property
    def reason(self) -> str:
        """Why it ended."""
        return self._reason

    @property
    def gear_changes(self) -> int:
        """Forward/reverse switches so far."""
        return self._gears

    @property
    def slot(self) -> DetectedSlot | None:
        """The slot it parks in (the script never re-estimates it)."""
        return self._slot

    @property
    def phase(self) -> str:
        """The current phase's name (``idle`` before start, ``done`` after the last)."""
        if self._status == "idle":
            return "idle"
        return PHASES[self._phase] if self._phase < len(PHASES) else "done"

    @property
    def far_edge_x_m(self) -> float | None:
        """The gap's far edge along the row, in the slot's frame (None until seen)."""
        return self._edge_x

    def start(self, slot: DetectedSlot, pose: NDArray[np.float64], t_s: float) -> None:
        """Take over where the side beam reported ``slot`` (odometry frame)."""
        self._status, self._reason = "active", ""
        self._phase, self._gears, self._last_v = 0, 0, 0.0
        self._sign = 1.0 if slot.side == "right" else -1.0
        self._slot = slot
        # The slot's frame: its centre, x along the row (the side beams report the odometry
        # heading of the hand-over as the row's direction).
        self._slot_pose = slot.pose.as_array()
        self._phase_start = np.asarray(pose, dtype=float).copy()
        self._t_phase = t_s
        self._edge_x, self._shallow, self._shallow_x = None, 0, 0.0
        self._residual = 0.0

    # Geometry in the slot's frame, mirrored for a left slot so that the aisle is at +y, the
    # kerb at -y and the script's first turn is to +yaw. -------------------------------------
    def _local(self, pose: NDArray[np.float64]) -> NDArray[np.float64]:
        p = relative(self._slot_pose, pose)
        return np.array([p[0], self._sign * p[1], self._sign * p[2]])

    def _depth(self) -> float:
        assert self._slot is not None
        return float(self._slot.depth_m)

    def _gap_start_x(self) -> float:
        assert self._slot is not None
        return -float(self._slot.length_m) / 2.0

    def _target(self) -> tuple[float, float]:
        """The slot's centre as measured: mid-gap, ``target_depth_fraction`` deep."""
        far = self._edge_x if self._edge_x is not None else -self._gap_start_x()
        x = (self._gap_start_x() + far) / 2.0
        y = self._depth() / 2.0 - self.options.target_depth_fraction * self._depth()
        return x, y

    def _laser(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """The laser's pose in the (mirrored) slot frame for base_link ``q`` there."""
        c, s = math.cos(q[2]), math.sin(q[2])
        mx, my = self._mount[0], self._sign * self._mount[1]
        return np.array([q[0] + c * mx - s * my, q[1] + s * mx + c * my,
                         q[2] + self._sign * self._mount[2]])

    def _read_edge(self, scans: Sequence[LaserScan], q: NDArray[np.float64]) -> None:
        """Phase 1: the detector's end-of-slot rule on the side beam."""
        e = self.options.edge
        lz = self._laser(q)
        if lz[0] < self._gap_start_x():
            return  # not yet over the gap (a known slot may be handed over before it)
        # The detector's beam (-90 deg in the laser's frame, mirrored) and how far along it
        # the row's front line lies.
        cos_b = math.cos(lz[2])
        if cos_b <= 0.0:
            return
        ref = (lz[1] - self._depth() / 2.0) / cos_b
        angle = -self._sign * math.pi / 2.0
        for scan in scans:
            i = round((angle - scan.angle_min) / scan.angle_increment)
            if not 0 <= i < scan.ranges.size:
                continue
            r = float(scan.ranges[i])
            if math.isnan(r):
                continue
            ends_lot = r > e.max_range_m or r - ref > e.max_depth_jump_m
            if r - ref >= e.min_depth_m and not ends_lot:
                self._shallow = 0
                continue
            if self._shallow == 0:
                self._shallow_x = float(lz[0])
            self._shallow += 1
            if self._shallow >= e.min_cycles:
                self._edge_x = self._shallow_x
                return

    def _corners_behind_front(self, q: NDArray[np.float64]) -> bool:
        fp = self.profile.footprint
        c, s = math.cos(q[2]), math.sin(q[2])
        half = fp.width_m / 2.0
        line = self._depth() / 2.0 - self.options.rear_inside_margin_m
        return all(q[1] - s * fp.rear_m + c * cy <= line for cy in (half, -half))

    def _pointing_at_target(self, q: NDArray[np.float64]) -> bool:
        tx, ty = self._target()
        bearing = math.atan2(ty - q[1], tx - q[0])
        # Backwards along the axis is yaw - pi; it sweeps towards the bearing as yaw grows.
        return float(wrap_angle(q[2] - math.pi - bearing)) >= 0.0

    def _command(self) -> tuple[float, float]:
        o, name = self.options, PHASES[self._phase]
        v, w = {
            "approach": (o.approach_v_mps, 0.0),
            "turn_out": (o.turn_out_v_mps, o.turn_out_omega_radps),
            "back_in": (o.back_in_v_mps, 0.0),
            "counter_steer": (o.counter_v_mps, o.counter_omega_radps),
            "align_1": (o.align_forward_v_mps, o.align_omega_radps),
            "align_2": (o.align_reverse_v_mps, o.align_omega_radps),
            "align_3": (o.align_forward_v_mps, o.align_omega_radps),
        }[name]
        return v, self._sign * w

    def _done(self, q: NDArray[np.float64], moved: float,
              scans: Sequence[LaserScan]) -> bool:
        """Whether the current phase's end condition holds."""
        o, name = self.options, PHASES[self._phase]
        heading = float(wrap_angle(q[2]))  # to the row's direction, mirrored: first turn +
        if name == "approach":
            if self._edge_x is None:
                self._read_edge(scans, q)
            if self._edge_x is None:
                if moved > o.approach_max_m:
                    self._status = "aborted"
                    self._reason = f"no far edge of the gap within {o.approach_max_m} m"
                return False
            return bool(q[0] >= self._edge_x)
        if name == "turn_out":
            return self._pointing_at_target(q) or heading >= math.radians(o.max_turn_out_deg)
        if name == "back_in":
            return self._corners_behind_front(q)
        if name == "counter_steer":
            return heading <= math.radians(o.nearly_aligned_deg)
        k = PHASES.index(name) - PHASES.index("align_1") + 1
        n = len(PHASES) - PHASES.index("align_1")
        return heading <= self._residual * (n - k) / n or moved >= o.align_max_m

    def _next_phase(self, pose: NDArray[np.float64], t_s: float) -> None:
        if PHASES[self._phase] == "counter_steer":
            self._residual = max(float(wrap_angle(self._local(pose)[2])), 0.0)
        self._phase += 1
        self._phase_start, self._t_phase = pose.copy(), t_s

    def tick(self, t_s: float, pose: NDArray[np.float64], odom: Odometry,
             scans: Sequence[LaserScan]) -> Twist | SteerCommand:
        """The next command of the script."""
        if self._status != "active":
            return Twist(0.0, 0.0)
        pose = np.asarray(pose, dtype=float)
        while self._phase < len(PHASES):
            q = self._local(pose)
            moved = math.hypot(pose[0] - self._phase_start[0], pose[1] - self._phase_start[1])
            done = self._done(q, moved, scans)
            if self._status != "active":
                return Twist(0.0, 0.0)
            if not (done or t_s - self._t_phase > self.options.phase_timeout_s):
                break
            self._next_phase(pose, t_s)
        if self._phase >= len(PHASES):
            self._status, self._reason = "done", "script finished"
            return Twist(0.0, 0.0)
        v, w = self._command()
        if self._last_v != 0.0 and (v > 0.0) != (self._last_v > 0.0):
            self._gears += 1
        self._last_v = v
        cmd = clamp_twist(v, w, self.profile)
        return Twist(cmd.v, cmd.omega)
