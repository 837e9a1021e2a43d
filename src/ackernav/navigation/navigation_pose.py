"""The navigator's pose: the localiser's refined against the static map, ``map -> odom`` smoothed.

One pipeline for the simulator (:class:`ackernav.missions.stack.NavStack`) and a robot
(:func:`ackernav.missions.live.drive`): the pose source's ``map -> odom`` is replaced by one
from matching the newest scan to the map (:mod:`ackernav.navigation.scan_refiner`, carried by
odometry between matches, restarted from the localiser once tracking is lost), then smoothed
(:mod:`ackernav.navigation.pose_smoother`). No refiner and a disabled smoother is stock Nav2.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ackernav.geometry.se2 import compose, inverse, transform_points
from ackernav.navigation.pose_smoother import MapOdomSmoother
from ackernav.navigation.scan_refiner import ScanPoseRefiner
from ackernav.robot.interface import Observation

__all__ = ["NavigationPose"]

F = NDArray[np.float64]


class NavigationPose:
    """``update(raw_pose, map_to_odom, obs, dt_s)`` -> the navigator's pose (map frame);
    ``laser_mount`` is the laser in the base frame (x, y, yaw)."""

    def __init__(self, refiner: ScanPoseRefiner | None, smoother: MapOdomSmoother,
                 laser_mount: ArrayLike) -> None:
        self.refiner = refiner
        self.smoother = smoother
        self.laser_mount = np.asarray(laser_mount, dtype=float)
        self._refined_m2o: F | None = None

    @property
    def map_to_odom(self) -> F:
        """The ``map -> odom`` the last pose used (refined and smoothed; zeros before one)."""
        return self.smoother.map_to_odom

    def reset(self) -> None:
        """Forget the refined and smoothed transforms (start again from the localiser)."""
        self._refined_m2o = None
        self.smoother.reset()

    def update(self, raw_pose: ArrayLike, map_to_odom: ArrayLike, obs: Observation,
               dt_s: float) -> F:
        """The pose for the navigator after a tick of ``dt_s`` s, from the pose source's
        ``raw_pose`` and ``map_to_odom`` and the tick's observation (odometry, scans)."""
        raw = np.asarray(raw_pose, dtype=float)
        m2o = np.asarray(map_to_odom, dtype=float)
        return self.smoother.pose(self._refined(obs, raw, m2o), obs.odom.pose, dt_s)

    def _refined(self, obs: Observation, raw: F, m2o: F) -> F:
        """``map -> odom`` from the scan match (the source's when off or never matched)."""
        if self.refiner is None or not self.refiner.options.enabled:
            return m2o
        odom = obs.odom.pose
        ro = self.refiner.options
        last = self._refined_m2o
        guess = raw if last is None else compose(last, odom)
        apart = math.hypot(guess[0] - raw[0], guess[1] - raw[1])
        if last is not None and (apart > 3.0 * ro.max_divergence_m or (
                apart > ro.max_divergence_m and self.refiner.missed > ro.max_missed_matches)):
            last, guess = None, raw  # tracking lost: start again from the localiser
        ref = None
        if obs.scans:
            pts = transform_points(self.laser_mount, obs.scans[-1].points())
            ref = self.refiner.refine(guess, guess, pts)
        if ref is not None:
            self._refined_m2o = compose(ref, inverse(odom))
        else:  # odometry carries the last good match
            self._refined_m2o = last
        return m2o if self._refined_m2o is None else self._refined_m2o
