"""The episode simulator: vehicle, actuators, odometry, laser and exact contacts.

``reset(seed)`` then ``step(command, duration_s)``; the physics runs on a fixed internal step
(``SimOptions.physics_dt_s``) whatever the control rate; scans arrive at the laser's rate,
taken and stamped at their exact times (the pose interpolated along the step's arc);
odometry is in ``odom`` (zero at reset; the true start is ``odom_origin``). A command holds
until the next one; after ``command_timeout_s`` of sim time without one the robot brakes to
a stop. Contacts come from the footprint swept along each physics step's arc, exactly
(``CollisionChecker.sweep_items``; agents walk straight over the step and are tested
conservatively, by at most ``agent_sweep_tol_m``), so nothing thin is passed through between
steps. On contact the robot stops at the last collision-free fraction of the step (bisection
of the swept test) and the contact is reported, placed where it first happened; the robot
then stands for the rest of the step while agents walk on. Everything random comes from the
reset seed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ackernav.geometry.se2 import Pose2D
from ackernav.robot.interface import LaserScan, Observation, SteerCommand, Twist
from ackernav.robot.kinematics import ClampedCommand, clamp_twist
from ackernav.robot.laser import LaserProfile, load_laser
from ackernav.robot.profile import RobotProfile
from ackernav.sim.collision import CollisionChecker, Contact
from ackernav.sim.errors import SimError, StartInCollisionError
from ackernav.sim.laser import LaserSimulator
from ackernav.sim.noise import NoiseProfile, noise_profile
from ackernav.sim.odometry import OdometryModel
from ackernav.sim.options import SimOptions
from ackernav.sim.vehicle import actuate, arc
from ackernav.world.model import World

__all__ = ["SimInfo", "SimRobot", "Simulator"]

_START_TRIES = 200


@dataclass(frozen=True)
class SimInfo:
    """Ground truth after a reset or step."""

    time_s: float
    true_pose: Pose2D
    start_pose: Pose2D
    contacts: tuple[Contact, ...]
    steer_rad: float
    v_mps: float
    commanded: ClampedCommand
    clamped: bool
    timed_out: bool = False
    agents: NDArray[np.float64] | None = None   # (N, 3) true x, y, radius of the pedestrians


def _clamp(command: Twist | SteerCommand, profile: RobotProfile) -> ClampedCommand:
    if isinstance(command, Twist):
        return clamp_twist(float(command.v_mps), float(command.omega_radps), profile)
    if isinstance(command, SteerCommand):
        vmax, lim = profile.max_speed_mps, profile.effective_max_central_steer_rad
        v = min(max(float(command.v_mps), -vmax), vmax)
        d = min(max(float(command.steer_rad), -lim), lim)
        omega = v * math.tan(d) / profile.wheelbase_m
        return ClampedCommand(v, omega, d, v != command.v_mps, d != command.steer_rad)
    raise SimError(f"command must be a Twist or a SteerCommand, got {type(command).__name__}")


class Simulator:
    """One simulated robot in one World; see the module docstring for the semantics."""

    def __init__(self, world: World, profile: RobotProfile,
                 options: SimOptions | None = None) -> None:
        self.options = options if options is not None else SimOptions()
        self._world = world
        self._profile = profile
        self._laser = load_laser(self.options.laser)
        self.noise: NoiseProfile = noise_profile(self.options.noise)
        cell = self.options.grid_cell_m
        self.laser_sim = LaserSimulator(world, profile.laser_mount, self._laser, cell)
        self.collision = CollisionChecker(world, profile.footprint, cell,
                                          self.options.agent_sweep_tol_m)
        self._decel = self.options.brake_decel_mps2 or profile.actuators.max_accel_mps2
        self._k = -1  # not reset yet
        self._stop = ClampedCommand(0.0, 0.0, 0.0, False, False)

    # Properties ---------------------------------------------------------------------------
    @property
    def world(self) -> World:
        """The scene."""
        return self._world

    @property
    def profile(self) -> RobotProfile:
        """The robot profile."""
        return self._profile

    @property
    def laser(self) -> LaserProfile:
        """The laser profile."""
        return self._laser

    @property
    def time_s(self) -> float:
        """Simulation time since reset."""
        return max(self._k, 0) * self.options.physics_dt_s

    @property
    def true_pose(self) -> Pose2D:
        """base_link in the world frame."""
        self._check_reset()
        return Pose2D(self._x, self._y, self._yaw)

    @property
    def odom_origin(self) -> Pose2D:
        """The true start pose: where ``odom`` (0, 0, 0) lies in the world."""
        self._check_reset()
        return self._start

    def _check_reset(self) -> None:
        if self._k < 0:
            raise SimError("call Simulator.reset(seed) before using the simulator")

    # Episode ------------------------------------------------------------------------------
    def _free(self, pose: Pose2D) -> bool:
        fp = self._profile.footprint.polygon_at(pose.as_array())
        return self._world.is_free(fp, 0.0) and not self.collision.collides(pose.as_array())

    def _pick_start(self, start: Pose2D, perturb: bool, rng: np.random.Generator) -> Pose2D:
        if not perturb or (self.noise.start_xy_m == 0.0 and self.noise.start_yaw_rad == 0.0):
            if not self._free(start):
                raise StartInCollisionError(
                    f"{self._world.name}: start pose {start} puts the robot on an obstacle")
            return start
        n = self.noise
        for _ in range(_START_TRIES):
            dx, dy = rng.uniform(-n.start_xy_m, n.start_xy_m, 2)
            dyaw = rng.uniform(-n.start_yaw_rad, n.start_yaw_rad)
            cand = Pose2D(start.x + float(dx), start.y + float(dy), start.yaw + float(dyaw))
            if self._free(cand):
                return cand
        raise StartInCollisionError(
            f"{self._world.name}: no collision-free start within +-{n.start_xy_m} m and "
            f"+-{math.degrees(n.start_yaw_rad):.1f} deg of {start} after {_START_TRIES} draws")

    def reset(self, seed: int, start: Pose2D | None = None,
              perturb_start: bool = False) -> tuple[Observation, SimInfo]:
        """Start an episode: pose ``start`` (default: the World's start pose), perturbed by the
        noise profile's start ranges when ``perturb_start``; returns the first observation."""
        start_rng, odom_rng, self._laser_rng = np.random.default_rng(seed).spawn(3)
        nominal = start if start is not None else self._world.start_pose
        self._start = self._pick_start(nominal, perturb_start, start_rng)
        self._x, self._y, self._yaw = self._start.x, self._start.y, self._start.yaw
        self._v = self._steer = 0.0
        self._k = 0
        self._cmd = self._stop
        self._cmd_k = 0
        self._target_s = 0.0
        self._odom = OdometryModel(self._profile, self.noise, odom_rng)
        self._next_scan_s = self._laser.scan_period_s
        self._agent_wait = np.zeros(len(self._world.agents))
        self.collision.set_agent_wait(self._agent_wait)
        self.laser_sim.agent_wait_s = self._agent_wait
        self._agent_xy = self.collision.agent_circles(0.0)
        scan = self._take_scan((self._x, self._y, self._yaw), 0.0)
        return self._observe((scan,)), self._info((), False)

    def stop(self) -> None:
        """Command zero speed now (steering held); the robot brakes at its limit."""
        self._check_reset()
        self._cmd = ClampedCommand(0.0, 0.0, self._cmd.steer_rad, False, False)
        self._cmd_k = self._k

    def step(self, command: Twist | SteerCommand,
             duration_s: float) -> tuple[Observation, SimInfo]:
        """Apply ``command`` (clamped to the profile) for ``duration_s`` of simulation time."""
        self._check_reset()
        if not (math.isfinite(duration_s) and duration_s >= 0.0):
            raise SimError(f"step duration_s must be finite and >= 0, got {duration_s}")
        self._cmd = _clamp(command, self._profile)
        self._cmd_k = self._k
        self._target_s += duration_s
        dt = self.options.physics_dt_s
        contacts: dict[str, Contact] = {}
        scans: list[LaserScan] = []
        timed_out = False
        while (self._k + 1) * dt <= self._target_s + 1e-9:
            timed_out = self._physics_step(contacts, scans) or timed_out
        return self._observe(tuple(scans)), self._info(tuple(contacts.values()), timed_out)

    # Internals ----------------------------------------------------------------------------
    def _physics_step(self, contacts: dict[str, Contact], scans: list[LaserScan]) -> bool:
        p, o, dt = self._profile, self.options, self.options.physics_dt_s
        timed_out = (self._k - self._cmd_k) * dt >= p.command_timeout_s - 1e-9
        v_target = 0.0 if timed_out else self._cmd.v
        self._steer, self._v = actuate(self._steer, self._v, self._cmd.steer_rad, v_target, dt,
                                       p.actuators, self._decel)
        t0, t_next = self._k * dt, (self._k + 1) * dt
        if self._world.agents and o.agents_yield:
            self._agents_yield(t_next, dt)
        ground = self._v * (1.0 - o.wheel_slip_ratio)
        dyaw = ground * math.tan(self._steer) / p.wheelbase_m * (1.0 - o.understeer_ratio)
        ds, turn = ground * dt, dyaw * dt
        start = (self._x, self._y, self._yaw)
        a0, a1 = self._agent_xy, self.collision.agent_circles(t_next)
        frac = 1.0
        if self.collision.sweep_collides(start, ds, turn, a0, a1):
            frac, hit = self._free_fraction(ds, turn, a0, a1)
            self._record(contacts, arc(*start, hit * ds, hit * turn), hit * ds, hit * turn,
                         a0, a0 + hit * (a1 - a0), t0 + hit * dt)
            if a0.size:  # the robot stands at frac for the rest of the step; agents walk on
                stop = arc(*start, frac * ds, frac * turn)
                self._record(contacts, stop, 0.0, 0.0, a0 + frac * (a1 - a0), a1, t_next,
                             start=stop)
        x, y, yaw = arc(*start, frac * ds, frac * turn)
        self._agent_xy = a1
        self._odom.update(self._v, self._steer, frac * dt)
        while self._next_scan_s <= t_next + 1e-9:  # scans at their exact times in this step
            f = min(max((self._next_scan_s - t0) / dt, 0.0), frac)
            pose = arc(*start, f * ds, f * turn)
            scans.append(self._take_scan(pose, self._next_scan_s))
            self._next_scan_s += self._laser.scan_period_s
        if frac < 1.0:
            self._v = 0.0
        self._x, self._y, self._yaw = x, y, yaw
        self._k += 1
        return timed_out

    def _agents_yield(self, t_next: float, dt: float) -> None:
        """Pedestrians do not walk into the robot: an agent whose next position would come
        within ``agent_yield_margin_m`` of the footprint waits this step."""
        fp = self._profile.footprint
        c, s = math.cos(self._yaw), math.sin(self._yaw)
        nxt = self._world.agent_circles_at(t_next - self._agent_wait)
        changed = False
        for i, (ax, ay, r) in enumerate(nxt):
            dx, dy = ax - self._x, ay - self._y
            lx, ly = c * dx + s * dy, -s * dx + c * dy
            ex = max(-fp.rear_m - lx, 0.0, lx - fp.front_m)
            ey = max(abs(ly) - fp.width_m / 2, 0.0)
            if math.hypot(ex, ey) < r + self.options.agent_yield_margin_m:
                self._agent_wait[i] += dt
                changed = True
        if changed:
            self.collision.set_agent_wait(self._agent_wait)

    def _free_fraction(self, ds: float, dyaw: float, a0: NDArray[np.float64],
                       a1: NDArray[np.float64]) -> tuple[float, float]:
        """Bisect the step's swept test: the largest tested fraction whose motion (robot on
        the arc, agents from ``a0`` towards ``a1``) is collision-free, and the smallest that
        is not."""
        start = (self._x, self._y, self._yaw)
        if self.collision.sweep_collides(start, 0.0, 0.0, a0, a0):
            return 0.0, 0.0
        lo, hi = 0.0, 1.0
        for _ in range(self.options.contact_bisections):
            mid = 0.5 * (lo + hi)
            if self.collision.sweep_collides(start, mid * ds, mid * dyaw, a0,
                                             a0 + mid * (a1 - a0)):
                hi = mid
            else:
                lo = mid
        return lo, hi

    def _record(self, contacts: dict[str, Contact], at: tuple[float, float, float], ds: float,
                dyaw: float, a0: NDArray[np.float64], a1: NDArray[np.float64], t_s: float,
                start: tuple[float, float, float] | None = None) -> None:
        """Add the contacts of the motion from ``start`` (default: the current pose) as
        Contacts placed at pose ``at``, agents at ``a1``, time ``t_s``; names already in
        ``contacts`` keep their first record."""
        origin = start if start is not None else (self._x, self._y, self._yaw)
        items = self.collision.sweep_items(origin, ds, dyaw, a0, a1)
        if items.size and not self.collision.item_names(items) <= contacts.keys():
            for c in self.collision.describe(items, at, a1, t_s):
                contacts.setdefault(c.obstacle, c)

    def _take_scan(self, pose: tuple[float, float, float], t_s: float) -> LaserScan:
        return self.laser_sim.scan(pose, t_s, self._laser_rng, self.noise)

    def _observe(self, scans: tuple[LaserScan, ...]) -> Observation:
        stamp = round(self.time_s * 1e9)
        return Observation(stamp, self._odom.record(stamp), scans)

    def _info(self, contacts: tuple[Contact, ...], timed_out: bool) -> SimInfo:
        agents = (self._world.agent_circles_at(self.time_s - self._agent_wait)
                  if self._world.agents else None)
        return SimInfo(self.time_s, Pose2D(self._x, self._y, self._yaw), self._start, contacts,
                       self._steer, self._v, self._cmd, self._cmd.clamped, timed_out, agents)


class SimRobot:
    """The Simulator behind the ``Robot`` protocol; ground truth stays in ``last_info`` (for
    the evaluator and the debugging ``ground_truth`` pose source, never for a mission)."""

    def __init__(self, sim: Simulator) -> None:
        self.sim = sim
        self.last_info: SimInfo | None = None

    def reset(self, seed: int, start: Pose2D | None = None,
              perturb_start: bool = False) -> Observation:
        """Start an episode (:meth:`Simulator.reset`); the truth goes to ``last_info``."""
        obs, self.last_info = self.sim.reset(seed, start=start, perturb_start=perturb_start)
        return obs

    def true_pose(self) -> Pose2D:
        """The true base_link pose now (the ``ground_truth`` pose source: debugging only)."""
        return self.sim.true_pose

    @property
    def profile(self) -> RobotProfile:
        """The robot profile."""
        return self.sim.profile

    def step(self, command: Twist | SteerCommand, duration_s: float) -> Observation:
        """Apply ``command`` for ``duration_s`` of simulation time."""
        obs, self.last_info = self.sim.step(command, duration_s)
        return obs

    def stop(self) -> None:
        """Brake to zero speed."""
        self.sim.stop()
