"""ScanGapsDetector where the laser sees parked objects only (no kerb wall), short
neighbours, a lane off the aisle centre, the shortest slot and harsh range noise: scans of
the simulator driving along a street (:mod:`tests.parking.street_scenes`), poses from
laser odometry as the parking mission feeds them."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from ackernav.geometry.se2 import compose, inverse
from ackernav.parking.detection import DetectedSlot
from ackernav.parking.scan_gaps import ScanGapsDetector
from ackernav.robot.interface import SteerCommand
from ackernav.robot.profile import load_profile
from ackernav.sim import SimOptions, Simulator
from ackernav.slam.laser_odometry import LaserOdometry
from tests.parking.street_scenes import street

PROFILE = load_profile("hunter2")


def _search(noise: str, seed: int, steps: int = 430, **scene: Any
            ) -> tuple[list[DetectedSlot], ScanGapsDetector, np.ndarray]:
    """Drive the street's lane (steered on the true pose, as the navigator would hold it);
    return the reports, the detector and the free slot's pose in the detector's frame."""
    world = street(**scene)
    sim = Simulator(world, PROFILE, SimOptions(noise=noise))
    obs, info = sim.reset(seed)
    m = PROFILE.laser_mount
    lo = LaserOdometry(np.array([m.x_m, m.y_m, m.yaw_rad]))
    det = ScanGapsDetector(sides=("right",))
    det.accept_length(1.42)
    reports: list[DetectedSlot] = []
    last: np.ndarray | None = None
    lane = world.start_pose.y
    for _ in range(steps):
        scan = obs.scans[-1]
        odom = obs.odom.pose
        if last is None or math.hypot(*(odom[:2] - last[:2])) > 0.005:
            pose, last = np.asarray(lo.update(scan, odom)), odom
        else:
            pose = np.asarray(lo.predict(odom))
        reports += det.update(scan, pose)
        if reports:
            break
        tp = info.true_pose
        steer = float(np.clip(-(tp.y - lane) - 2.0 * math.remainder(tp.yaw, 2 * math.pi),
                              -0.4, 0.4))
        obs, info = sim.step(SteerCommand(0.5, steer), 0.05)
    free = next(s for s in world.slots if s.free)
    return reports, det, compose(inverse(sim.odom_origin.as_array()), free.pose.as_array())


@pytest.mark.parametrize(("noise", "seed", "scene"), [
    ("default", 1, {}),                                                  # no kerb wall
    ("default", 1, {"neighbour_depth_m": 0.72, "gap_m": 3.35}),          # short boxes
    ("harsh", 2, {"gap_m": 1.45, "neighbour_depth_m": 0.75, "start_offset_m": 0.4}),
    ("default", 3, {"gap_m": 1.45, "kerb_wall": True, "start_offset_m": 0.4}),
])
def test_the_free_gap_is_found_centred_and_standard_deep(noise: str, seed: int,
                                                         scene: dict[str, Any]) -> None:
    reports, det, true = _search(noise, seed, **scene)
    assert reports, "no slot reported"
    slot = reports[0]
    gap = scene.get("gap_m", 2.5)
    rel = compose(inverse(true), slot.array)
    assert abs(rel[0]) < 0.05          # centred between the neighbours' facing sides
    assert abs(rel[1]) < 0.035         # the kerb line from the objects' sides (or the wall)
    assert abs(math.remainder(rel[2], 2 * math.pi)) < math.radians(1.0)
    # Never longer than the gap (the plan trusts it); harsh noise may read it shorter.
    assert gap - (0.07 if noise == "harsh" else 0.045) <= slot.length_m <= gap + 0.02
    assert slot.depth_m == pytest.approx(1.0, abs=0.02)   # the free floor, not the boxes
    expected = 0.02 if noise == "harsh" else 0.01
    assert det.range_noise_m == pytest.approx(expected, rel=0.3)


def test_a_slot_just_below_the_acceptance_length_is_not_reported() -> None:
    reports, _, _ = _search("none", 0, kerb_wall=True, gap_m=1.30)
    assert reports == []


def test_accept_length_refuses_a_non_length() -> None:
    det = ScanGapsDetector()
    with pytest.raises(ValueError, match="positive length"):
        det.accept_length(math.inf)
    det.accept_length(1.4)
    assert det.min_parkable_length_m == 1.4
