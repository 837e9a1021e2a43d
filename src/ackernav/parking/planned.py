"""Our closed-loop parallel-parking manoeuvre.

1. Target: the footprint centred in the detected slot, aligned with the row.
2. Plan: leave the slot backwards in time (:func:`moves.unpark_moves`: alternate full-lock
   arcs until the robot is out, exact sweep checks against the measured free region), then
   drive that path forwards in time: forward to the staging pose in the aisle, then the moves
   in reverse order. Short slots simply need more moves (at most ``max_gear_changes``).
   Plans steer at ``steer_fraction`` of full lock (tracking headroom), at full lock only
   where the gear budget needs it; leaving forwards first or backwards first, whichever fits.
3. Track every move with :class:`tracker.SegmentTracker`. While approaching, re-estimate
   the slot every ``refresh_period_s`` and re-plan on the fly; at every cusp stop, re-steer
   while standing, re-estimate, and re-plan if the slot or the robot moved off the plan (in
   the aisle: a fresh approach). A move the robot cannot drive (held ``stall_s`` by the
   collision monitor) is given up and re-planned from where the robot stands.
4. Finish with greedy two-move corrections (:func:`moves.best_move`) until the pose is well
   inside the ``correct`` bounds, or the gear budget is spent.
5. Abort (stop, report) if anything appears inside the slot (a given slot the detector has
   not confirmed yet is checked with a wider wall margin).
All of it runs in the odometry frame, where the pose is smooth and locally exact.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.geometry.se2 import compose, inverse, relative, transform_points, wrap_angle
from ackernav.parking.detection import DetectedSlot
from ackernav.parking.manoeuvre import ManoeuvreStatus
from ackernav.parking.moves import Move, MoveSearchOptions, best_move, reverse_moves, unpark_moves
from ackernav.parking.region import GridRegion, ParkingRegion, Region
from ackernav.parking.tracker import SegmentTracker, TrackerOptions, steer_curvature
from ackernav.robot.interface import LaserScan, Odometry, SteerCommand, Twist
from ackernav.robot.profile import RobotProfile

__all__ = ["PlannedManoeuvre", "PlannedOptions"]

#: Returns the current best estimate of a slot near the given one (or None).
SlotEstimator = Callable[[DetectedSlot], DetectedSlot | None]
#: Returns the obstacle points seen around a slot (frame of the poses), for slots whose ends
#: are not walls from the kerb.
ObstacleSource = Callable[[DetectedSlot], NDArray[np.float64]]


@dataclass(frozen=True)
class PlannedOptions:
    """Margins, budgets and tolerances of the planned manoeuvre."""

    wall_margin_m: float = opt(0.03, ge=0.0, le=0.5)
    nominal_noise_m: float = opt(0.01, ge=0.0, le=0.5)
    noise_margin_sigmas: float = opt(3.0, ge=0.0, le=10.0)
    steer_fraction: float = opt(0.92, gt=0.1, le=1.0)
    tight_steer_fraction: float = opt(1.0, gt=0.1, le=1.0)
    reserve_gear_changes: int = opt(1, ge=0, le=10)
    # The shortest slot the manoeuvre accepts: its plan leaves this many gear changes of
    # the budget for corrections (6 of 10: 1.416 m; the sweep parked 1.45 m 5/5 and
    # 1.40 m 3/5 within 8); a slot measured a little shorter still fits the budget.
    limit_reserve_gear_changes: int = opt(4, ge=0, le=10)
    aisle_m: float = opt(2.5, gt=0.5, le=20.0)
    lane_clearance_m: float = opt(0.5, ge=0.0, le=10.0)
    max_gear_changes: int = opt(10, ge=1, le=50)
    done_lateral_m: float = opt(0.03, gt=0.0, le=0.5)
    done_longitudinal_m: float = opt(0.06, gt=0.0, le=1.0)
    done_heading_deg: float = opt(2.0, gt=0.0, le=45.0)
    replan_offset_m: float = opt(0.03, gt=0.0, le=1.0)
    replan_heading_deg: float = opt(2.0, gt=0.0, le=45.0)
    resume_gap_m: float = opt(0.2, gt=0.0, le=2.0)
    # A fresh approach (straight along the aisle) only from a heading this close to it;
    # otherwise corrections, every one checked against the free region.
    reapproach_heading_deg: float = opt(10.0, gt=0.0, le=90.0)
    pocket_tolerance_m: float = opt(0.1, ge=0.0, le=2.0)
    max_slot_jump_m: float = opt(0.3, gt=0.0, le=5.0)
    # At a cusp the robot stands and re-steers: at least ``steer_settle_min_s`` (the
    # actuator's lag), at most ``steer_settle_s``, until the steering feedback is within
    # the tracker's ``steer_ready_rad`` of the move's first angle.
    steer_settle_s: float = opt(1.2, ge=0.0, le=5.0)
    steer_settle_min_s: float = opt(0.2, ge=0.0, le=5.0)
    approach_speed_mps: float = opt(0.8, gt=0.0, le=1.5)
    # Also try staging on the plan's own lane (the lane change driven forwards on the
    # approach): a shorter path, but the approach's tracking error at the staging pose
    # carries into the parking moves; off by default.
    plan_lane_approach: bool = False
    approach_steer_fraction: float = opt(0.4, gt=0.0, le=1.0)
    min_approach_m: float = opt(0.3, gt=0.0, le=10.0)
    approach_straight_m: float = opt(0.8, ge=0.0, le=10.0)
    intrusion_points: int = opt(4, ge=1, le=1000)
    intrusion_margin_m: float = opt(0.1, ge=0.0, le=1.0)
    unconfirmed_margin_m: float = opt(0.25, ge=0.0, le=1.0)
    refresh_period_s: float = opt(0.5, gt=0.0, le=10.0)
    stall_s: float = opt(3.0, gt=0.0, le=60.0)
    max_stalls: int = opt(6, ge=0, le=100)
    stall_retreat_m: float = opt(0.15, ge=0.0, le=2.0)
    tracker: TrackerOptions = opt(TrackerOptions())
    search: MoveSearchOptions = opt(MoveSearchOptions())


class PlannedManoeuvre:
    """Closed-loop parking (see the module text)."""

    name = "planned"

    def __init__(self, profile: RobotProfile, options: PlannedOptions | None = None,
                 estimator: SlotEstimator | None = None,
                 obstacles: ObstacleSource | None = None,
                 range_noise: Callable[[], float] | None = None) -> None:
        self.profile = profile
        self.range_noise = range_noise
        self.options = options or PlannedOptions()
        self.estimator = estimator
        self.obstacles = obstacles
        self.tracker = SegmentTracker(profile, self.options.tracker)
        self._status: ManoeuvreStatus = "idle"
        self._reason = ""
        self._gears = 0
        self.slot: DetectedSlot | None = None
        self.plan: list[Move] = []
        self.replans = 0
        self.debug = False
        self._queue: list[Move] = []
        self._mirror = 1.0
        self._target = np.zeros(3)
        self._region: Region | None = None
        self._last_dir = 1
        self._settle_until = -1.0
        self._settle_from = -1.0
        self._retreat: Move | None = None
        self._phase = "idle"
        self._lane_y: float | None = None
        self._plan_lane: float | None = None
        self._aisle_m = self.options.aisle_m
        self._confirmed = False
        self._approach_move: Move | None = None
        self._approaching = False
        self._next_refresh = 0.0
        self._still_since: float | None = None
        self.stalls = 0
        self._reapproaches = 0
        self._kappa_max = math.tan(profile.effective_max_central_steer_rad) / profile.wheelbase_m
        self._kappa = self.options.steer_fraction * self._kappa_max

    # Manoeuvre protocol ---------------------------------------------------------------
    @property
    def status(self) -> ManoeuvreStatus:
        """Where the manoeuvre stands."""
        return self._status

    @property
    def reason(self) -> str:
        """Why it ended."""
        return self._reason

    @property
    def gear_changes(self) -> int:
        """Forward/reverse switches so far (the approach counts as forward)."""
        return self._gears

    def start(self, slot: DetectedSlot, pose: NDArray[np.float64], t_s: float) -> None:
        """Plan from ``pose`` into ``slot`` and begin."""
        self._status = "active"
        self._reason = ""
        self._gears = 0
        self._last_dir = 1
        self.stalls = 0
        self.replans = 0
        self._reapproaches = 0
        self._settle_until = -1.0
        self._still_since = None
        self._approaching = False
        self._next_refresh = 0.0
        self._queue = []
        self._approach_move = None
        self.tracker.stop()  # a manoeuvre started again never drives an old segment
        self._aisle_m = self.options.aisle_m
        self._set_slot(slot)
        # A slot found by the search is the detector's; a given one waits for confirmation.
        self._confirmed = slot.detector not in ("", "given")
        self._refresh_slot()
        self._phase = "approach"
        if not self._replan(np.asarray(pose, dtype=float), approach=True):
            self._abort(f"no manoeuvre fits slot of {slot.length_m:.2f} m x "
                        f"{slot.depth_m:.2f} m within {self.options.max_gear_changes} gear changes")

    def tick(self, t_s: float, pose: NDArray[np.float64], odom: Odometry,
             scans: Sequence[LaserScan]) -> Twist | SteerCommand:
        """The next command, in the odometry frame."""
        if self._status != "active":
            return SteerCommand(0.0, 0.0)
        pose = np.asarray(pose, dtype=float)
        if scans and self._intrusion(pose, scans[-1]):
            self._abort("an obstacle entered the slot")
            return SteerCommand(0.0, 0.0)
        if t_s < self._settle_until:
            target = self.tracker.initial_steer()
            ready = abs(odom.steer_rad - target) <= self.options.tracker.steer_ready_rad
            if not ready or t_s < self._settle_from + self.options.steer_settle_min_s:
                return SteerCommand(0.0, target)
            self._settle_until = t_s
        if not self.tracker.done and self._approaching and t_s >= self._next_refresh:
            self._next_refresh = t_s + self.options.refresh_period_s
            self._update_approach(pose)
        if not self.tracker.done:
            cmd = self.tracker.command(pose, odom.v_mps)
            if not self._stalled(t_s, cmd, odom):
                return cmd
            self.stalls += 1
            if self.stalls > self.options.max_stalls:
                self._abort(f"held still {self.stalls} times (an obstacle blocks the path)")
                return SteerCommand(0.0, 0.0)
            # Give the move up: back off along what was driven, then re-plan from there
            # with the newest slot estimate (resuming mid-move where the plan passes).
            back = self.tracker.driven_back(pose, self.options.stall_retreat_m)
            self.tracker.stop()
            if back is not None:
                self._queue.insert(0, Move(-self.tracker.direction,
                                           self.to_canonical(back), (0.0,)))
                self._retreat = self._queue[0]
        if abs(odom.v_mps) > 0.01:
            return SteerCommand(0.0, 0.0)  # wait for the stop before deciding
        return self._next(t_s, pose)

    def shortest_slot_m(self, depth_m: float, resolution_m: float = 0.005) -> float:
        """The shortest slot ``depth_m`` deep (between walls from the kerb) the manoeuvre
        plans into from the aisle within ``max_gear_changes`` less
        ``limit_reserve_gear_changes``: the acceptance length it asks of a detector."""
        o = self.options
        fp = self.profile.footprint
        budget = o.max_gear_changes - o.limit_reserve_gear_changes

        def fits(length: float) -> bool:
            region = ParkingRegion.for_slot(length, depth_m, fp.center_offset_m, o.aisle_m,
                                            self.wall_margin_m)
            for fraction in dict.fromkeys((o.steer_fraction, o.tight_steer_fraction)):
                for first in (1, -1):
                    moves = unpark_moves(region, fp, fraction * self._kappa_max, first=first)
                    if moves is not None and _gear_changes(reverse_moves(moves), 1) <= budget:
                        return True
            return False

        lo, hi = fp.length_m, 4.0 * fp.length_m   # too short to fit at all; roomy
        if not fits(hi):
            return math.inf
        while hi - lo > resolution_m:
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if fits(mid) else (mid, hi)
        return hi

    # Frames --------------------------------------------------------------------------
    def _set_slot(self, slot: DetectedSlot) -> None:
        self.slot = slot
        c = self.profile.footprint.center_offset_m
        p = slot.pose
        self._target = np.array([p.x - c * math.cos(p.yaw), p.y - c * math.sin(p.yaw), p.yaw])
        # Canonical frame: +y towards the aisle. Right-side slots have the aisle on the left.
        self._mirror = 1.0 if slot.side == "right" else -1.0
        o = self.options
        margin = self.wall_margin_m
        standing_off = slot.reach_m > slot.depth_m + o.pocket_tolerance_m
        if standing_off and self.obstacles is not None:
            # Pillars standing off the wall: plan against what the laser saw, not a pocket.
            pts = self.obstacles(slot)
            canon = self.to_canonical(np.column_stack([pts, np.zeros(len(pts))]))[:, :2]
            self._region = GridRegion.from_points(canon, slot.depth_m, slot.reach_m,
                                                  self._aisle_m, margin)
        else:
            self._region = ParkingRegion.for_slot(slot.length_m, slot.depth_m,
                                                  self.profile.footprint.center_offset_m,
                                                  self._aisle_m, margin, front_m=slot.reach_m)

    @property
    def wall_margin_m(self) -> float:
        """The plan's clearance to walls and parked objects: ``wall_margin_m``, widened by
        ``noise_margin_sigmas`` of the laser's range noise beyond ``nominal_noise_m`` (what
        the laser saw, and what the monitor sees, sits that much closer under a noisier
        laser)."""
        o = self.options
        sigma = self.range_noise() if self.range_noise is not None else 0.0
        return o.wall_margin_m + o.noise_margin_sigmas * max(sigma - o.nominal_noise_m, 0.0)

    def to_canonical(self, pose: NDArray[np.float64]) -> NDArray[np.float64]:
        """Odometry-frame base_link poses to the canonical target frame."""
        rel = relative(self._target, pose)
        rel[..., 1] *= self._mirror
        rel[..., 2] *= self._mirror
        return rel

    def from_canonical(self, poses: NDArray[np.float64]) -> NDArray[np.float64]:
        """Canonical-frame poses back to the odometry frame."""
        q = np.array(poses, dtype=float, copy=True)
        q[..., 1] *= self._mirror
        q[..., 2] *= self._mirror
        return compose(self._target, q)

    def error(self, pose: NDArray[np.float64]) -> tuple[float, float, float]:
        """(longitudinal m, lateral m, heading deg) of base_link ``pose`` from the target."""
        c = self.to_canonical(np.asarray(pose, dtype=float))
        return float(c[0]), float(c[1]), math.degrees(float(wrap_angle(c[2])))

    # Planning ------------------------------------------------------------------------
    def _replan(self, pose: NDArray[np.float64], approach: bool, under_way: bool = False
                ) -> bool:
        """Plan the parking moves again from ``pose``. ``approach``: drive (along the robot's
        own lane) to the plan's staging pose first; otherwise resume at the planned move that
        starts nearest the robot (none if it is further than ``resume_gap_m``).
        ``under_way``: re-planned while driving an approach (its lane change may already
        be under way: it may steer up to the tracker's headroom)."""
        here = self.to_canonical(pose)
        o = self.options
        if approach:
            # Park from the robot's own lane, so the approach is straight along it; the
            # aisle reaches at least ``lane_clearance_m`` past the robot's far side on that
            # lane (where it drove, in the laser's and the monitor's view), however far
            # out in a wide aisle it drives.
            self._lane_y = float(here[1])
            assert self._region is not None and self.slot is not None
            reach = (self._lane_y + self.profile.footprint.width_m / 2 + o.lane_clearance_m
                     - self._region.sy1 + self.wall_margin_m)
            if reach > self._aisle_m + 1e-6:
                self._aisle_m = reach
                self._set_slot(self.slot)
        budget = o.max_gear_changes - self._gears
        # Candidates: the tracker's steering headroom first, full lock after; leaving the
        # slot forwards first or backwards first (parking then ends forwards). The first
        # that keeps ``reserve_gear_changes`` for corrections wins, else the fewest gears.
        # Candidates: the tracker's steering headroom first, full lock after; leaving the
        # slot forwards first or backwards first (parking then ends forwards); from the
        # approach, the staging pose on the robot's own lane (a straight approach) or on
        # the plan's own (the lane change is driven forwards, the reverse path is shorter),
        # where the approach stays gentle. Of those keeping ``reserve_gear_changes`` for
        # corrections, the headroom ones first, then by rank; else the fewest gears.
        lanes = (self._lane_y, None) if approach and o.plan_lane_approach else (
            (self._lane_y,) if approach else (self._plan_lane,))
        # An approach steering harder than the gentle limit only where nothing else fits
        # (a short slot reported late, with the lane change still to do).
        for relaxed in (False, True):
            fits = self._candidates(here, approach, under_way, relaxed, lanes, budget)
            if fits or not approach:
                break
        if not fits:
            if not approach:
                self._queue = []   # off every plan: corrections (or a fresh approach)
            return False
        roomy = [c for c in fits if c[0] <= budget - o.reserve_gear_changes]
        best = (min(roomy, key=lambda c: (c[1], c[2])) if roomy
                else min(fits, key=lambda c: c[0]))
        _, _, _, park, queue, lane = best
        if approach:
            self._plan_lane = lane
        self.plan = park
        self._queue = queue
        if approach:
            self._approach_move = queue[0] if queue and queue[0] is not park[0] else None
        self.replans += 1
        return True

    def _candidates(self, here: NDArray[np.float64], approach: bool, under_way: bool,
                    relaxed: bool, lanes: tuple[float | None, ...], budget: int
                    ) -> list[tuple[int, bool, float, list[Move], list[Move], float | None]]:
        """Every plan (gear changes, not at headroom steering, rank, parking moves, queue,
        staging lane) within ``budget`` gear changes (see :meth:`_replan`). The approach
        steers at most ``approach_steer_fraction`` of full lock to a staging pose off the
        robot's lane, ``steer_fraction`` on it or ``under_way``, full lock if ``relaxed``."""
        o = self.options
        options: list[tuple[int, bool, float, list[Move], list[Move], float | None]] = []
        for fraction in dict.fromkeys((o.steer_fraction, o.tight_steer_fraction)):
            for first in (1, -1):
                for lane in dict.fromkeys(lanes):
                    park = self._park_moves(fraction * self._kappa_max, first, lane)
                    if park is None:
                        continue
                    if approach:
                        staging = park[0].poses[0]
                        if abs(staging[0] - here[0]) < o.min_approach_m:
                            # Standing at the staging pose already (or too close to
                            # change lanes on the way): park from here, or not at all.
                            if _pose_gap(here, staging) > o.resume_gap_m:
                                continue
                            queue = list(park)
                        else:
                            lead = self._approach(here, staging)
                            limit = (o.tight_steer_fraction if relaxed
                                     else o.steer_fraction if lane is not None or under_way
                                     else o.approach_steer_fraction)
                            if not self._gentle(lead, limit):
                                continue
                            queue = [lead, *park]
                    else:
                        queue = _resume(here, park, o.resume_gap_m)
                        if not queue:
                            continue   # this plan does not pass near the robot
                    # From the approach the shortest path wins; resuming, the plan that
                    # passes nearest the robot.
                    rank = (sum(m.length_m for m in queue) if approach
                            else _pose_gap(here, queue[0].poses[0]))
                    options.append((_gear_changes(queue, self._last_dir),
                                    fraction != o.steer_fraction, rank, park, queue, lane))
        return [c for c in options if c[0] <= budget]

    def _park_moves(self, kappa: float, first: int, lane_y: float | None = None
                    ) -> list[Move] | None:
        """The parking path (staging pose to target) in the current region at curvature
        ``kappa``, leaving the slot (backwards in time) first in direction ``first``, to a
        staging pose on ``lane_y`` if it can (else where the moves leave the slot)."""
        assert self._region is not None
        fp = self.profile.footprint
        moves = None
        if lane_y is not None:
            moves = unpark_moves(self._region, fp, kappa, lane_y=lane_y, first=first)
        if moves is None:
            moves = unpark_moves(self._region, fp, kappa, first=first)
        return None if moves is None else reverse_moves(moves)

    def _gentle(self, move: Move, fraction: float) -> bool:
        """True if ``move`` steers at most ``fraction`` of full lock."""
        k = steer_curvature(move.poses, move.direction)
        limit = fraction * self._kappa_max
        return bool(np.all(np.abs(k) <= limit))

    def _update_approach(self, pose: NDArray[np.float64]) -> None:
        """While driving to the staging pose: take the newest slot estimate and, if it
        moved, re-plan and continue on the new approach without stopping."""
        if not self._refresh_slot():
            return
        saved = (self._queue, self.plan, self._lane_y, self._approach_move, self._plan_lane)
        if self._replan(pose, approach=True, under_way=True) and \
                self._approach_move is not None and \
                self._queue[0].direction == self.tracker.direction:
            move = self._queue.pop(0)
            self.tracker.set_segment(self.from_canonical(move.poses), move.direction,
                                     self.options.approach_speed_mps)
            if self.debug:
                print(f"  approach re-planned: {np.round(self.to_canonical(pose), 3)} -> "
                      f"{np.round(move.poses[-1], 3)}", file=sys.stderr)
            return
        # Keep driving the old approach; the stop at its end re-plans.
        self._queue, self.plan, self._lane_y, self._approach_move, self._plan_lane = saved

    def _in_aisle(self, here: NDArray[np.float64]) -> bool:
        """True if the footprint at canonical ``here`` lies wholly in front of the row."""
        assert self._region is not None
        corners = self.profile.footprint.corners_at(here)
        return bool(np.all(corners[..., 1] >= self._region.sy1))

    def _stalled(self, t_s: float, cmd: SteerCommand, odom: Odometry) -> bool:
        """True once the robot stood still ``stall_s`` while the move asked it to drive
        (the collision monitor holds it)."""
        if abs(cmd.v_mps) < 1e-6 or abs(odom.v_mps) > 0.01:
            self._still_since = None
            return False
        if self._still_since is None:
            self._still_since = t_s
            return False
        if t_s - self._still_since < self.options.stall_s:
            return False
        self._still_since = None
        return True

    def _approach(self, here: NDArray[np.float64], staging: NDArray[np.float64]) -> Move:
        """Forward (or back) along the aisle to the staging pose with a gentle lane change,
        done ``approach_straight_m`` before the staging pose where there is room (so the
        tracker has settled on the lane when the parking moves begin)."""
        direction = 1 if staging[0] >= here[0] else -1
        n = max(2, round(abs(staging[0] - here[0]) / 0.01))
        x = np.linspace(here[0], staging[0], n + 1)
        span = staging[0] - here[0]
        straight = self.options.approach_straight_m
        change = span - direction * straight if abs(span) > 2.0 * straight else span
        f = np.clip((x - here[0]) / change, 0.0, 1.0) if change != 0 else np.ones_like(x)
        smooth = f * f * f * (10 - 15 * f + 6 * f * f)
        y = here[1] + (staging[1] - here[1]) * smooth
        yaw = np.arctan2(np.gradient(y), np.gradient(x))
        if direction < 0:  # reversing: the robot faces against its motion
            yaw = yaw + math.pi
        poses = np.stack([x, y, np.asarray(wrap_angle(yaw))], axis=1)
        return Move(direction, poses, (0.0,))

    def _next(self, t_s: float, pose: NDArray[np.float64]) -> SteerCommand:
        """Between moves: re-estimate, maybe re-plan, then start the next move."""
        o = self.options
        changed = self._refresh_slot()
        here = self.to_canonical(pose)
        if self._phase == "approach":
            # Plan with the newest slot estimate, from where the robot stands now.
            if not self._replan(pose, approach=True):
                self._abort("no manoeuvre fits the slot")
                return SteerCommand(0.0, 0.0)
            self._phase = "moves"
        elif self._phase == "moves" and self._queue and self._queue[0] is not self._retreat:
            off = _pose_gap(here, self._queue[0].poses[0])
            if changed or off > o.replan_offset_m:
                self._replan(pose, approach=False)
        if (not self._queue and self._in_aisle(here) and self._reapproaches < 3
                and abs(float(wrap_angle(here[2]))) <= math.radians(o.reapproach_heading_deg)):
            # Off the plan but still in the aisle: approach the staging pose afresh.
            self._reapproaches += 1
            self._replan(pose, approach=True)
            self._phase = "moves"
        if not self._queue:
            self._phase = "correct"
            lon, lat, head = self.error(pose)
            if (abs(lon) <= o.done_longitudinal_m and abs(lat) <= o.done_lateral_m
                    and abs(head) <= o.done_heading_deg):
                return self._finish("parked")
            if self._gears >= o.max_gear_changes:
                return self._finish("gear budget spent")
            assert self._region is not None
            mv = best_move(here, self._region, self.profile.footprint, self._kappa, o.search)
            if mv is None:
                return self._finish("no correction improves the pose")
            self._queue = [mv]
        move = self._queue.pop(0)
        if self.debug:
            print(f"t={t_s:.1f} [{self._phase}] at {np.round(here, 3)} dir={move.direction} "
                  f"from {np.round(move.poses[0], 3)} to {np.round(move.poses[-1], 3)} "
                  f"len={move.length_m:.2f} queue={len(self._queue)}", file=sys.stderr)
        if move.direction != self._last_dir:
            if self._gears >= o.max_gear_changes:
                return self._finish("gear budget spent")
            self._gears += 1
            self._last_dir = move.direction
        self._approaching = move is self._approach_move
        self.tracker.set_segment(self.from_canonical(move.poses), move.direction,
                                 o.approach_speed_mps if self._approaching else None)
        self._still_since = None
        self._settle_until = t_s + o.steer_settle_s
        self._settle_from = t_s
        return SteerCommand(0.0, self.tracker.initial_steer())

    def _refresh_slot(self) -> bool:
        """Take the detector's newest estimate of the slot; True if it moved."""
        if self.estimator is None or self.slot is None:
            return False
        new = self.estimator(self.slot)
        if new is None:
            return False
        d = math.hypot(new.pose.x - self.slot.pose.x, new.pose.y - self.slot.pose.y)
        dyaw = abs(float(wrap_angle(new.pose.yaw - self.slot.pose.yaw)))
        if d > self.options.max_slot_jump_m:
            return False  # that is another slot (or a broken estimate): keep ours
        self._confirmed = True
        if d > 0.005 or dyaw > math.radians(0.3) or abs(new.length_m - self.slot.length_m) > 0.01:
            self._set_slot(new)
            return True
        return False

    def _intrusion(self, pose: NDArray[np.float64], scan: LaserScan) -> bool:
        """Scan points well inside the slot (clear of its walls and of the robot)."""
        if self.slot is None:
            return False
        m = self.profile.laser_mount
        pts = transform_points(compose(pose, np.array([m.x_m, m.y_m, m.yaw_rad])),
                               scan.points(6.0))
        rel = transform_points(inverse(self.slot.pose.as_array()), pts)
        # A slot the detector has not confirmed yet (given from a drifting pose) may sit a
        # few centimetres off: keep the check clear of where its walls may really be.
        o = self.options
        margin = o.intrusion_margin_m if self._confirmed else o.unconfirmed_margin_m
        hl, hd = self.slot.length_m / 2 - margin, self.slot.depth_m / 2 - margin
        inside = (np.abs(rel[:, 0]) < hl) & (np.abs(rel[:, 1]) < hd)
        if not np.any(inside):
            return False
        robot = transform_points(inverse(pose), pts[inside])
        fp = self.profile.footprint
        off_robot = ~((robot[:, 0] > -fp.rear_m - 0.1) & (robot[:, 0] < fp.front_m + 0.1)
                      & (np.abs(robot[:, 1]) < fp.width_m / 2 + 0.1))
        return int(np.count_nonzero(off_robot)) >= o.intrusion_points

    def _finish(self, reason: str) -> SteerCommand:
        self._status = "done"
        self._reason = reason
        return SteerCommand(0.0, 0.0)

    def _abort(self, reason: str) -> None:
        self._status = "aborted"
        self._reason = reason


def _gear_changes(moves: Sequence[Move], direction: int) -> int:
    """Direction switches driving ``moves`` after moving in ``direction``."""
    changes = 0
    for m in moves:
        if m.direction != direction:
            changes += 1
            direction = m.direction
    return changes


def _resume(here: NDArray[np.float64], park: Sequence[Move], gap_m: float,
            heading_rad: float = 0.1) -> list[Move]:
    """The moves left of ``park`` from the planned pose nearest ``here`` (mid-move too,
    where the heading is within ``heading_rad``: where a held move stopped), or none if it
    is further than ``gap_m``; the tracker absorbs the small remaining offset."""
    best, bi, bj = math.inf, 0, 0
    for i, m in enumerate(park):
        g = _pose_gaps(here, m.poses)
        g[1:][np.abs(wrap_angle(m.poses[1:, 2] - here[2])) > heading_rad] = math.inf
        j = int(np.argmin(g))
        if float(g[j]) < best:
            best, bi, bj = float(g[j]), i, j
    if best > gap_m:
        return []
    m = park[bi]
    if bj >= len(m.poses) - 2:
        return list(park[bi + 1:])
    return [Move(m.direction, m.poses[bj:], m.steer_rad), *park[bi + 1:]]


def _pose_gaps(a: NDArray[np.float64], poses: NDArray[np.float64]) -> NDArray[np.float64]:
    """:func:`_pose_gap` from ``a`` to every pose of ``poses``."""
    p = np.asarray(poses, dtype=float)
    return np.asarray(np.hypot(p[:, 0] - a[0], p[:, 1] - a[1])
                      + 0.5 * np.abs(wrap_angle(p[:, 2] - a[2])), dtype=float)


def _pose_gap(a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
    """Position gap plus heading gap (0.5 m per rad)."""
    return math.hypot(a[0] - b[0], a[1] - b[1]) + 0.5 * abs(float(wrap_angle(a[2] - b[2])))
