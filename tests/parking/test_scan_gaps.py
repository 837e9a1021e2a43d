"""ScanGapsDetector on scans of the real simulator driving down the public_parking aisle."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from numpy.typing import NDArray

from ackernav.geometry.se2 import compose, inverse
from ackernav.parking.detection import DetectedSlot
from ackernav.parking.scan_gaps import ScanGapsDetector, _blocked, _body, _bridge, _runs
from ackernav.robot.interface import SteerCommand
from ackernav.robot.profile import load_profile
from ackernav.sim import SimOptions, Simulator
from ackernav.world import World, load_world
from ackernav.world.indoor import public_parking

PROFILE = load_profile("hunter2")


@dataclass
class Drive:
    """What one straight drive reported: (odom pose at the report, slot) per report."""

    world: World
    origin: NDArray[np.float64]
    reports: list[tuple[NDArray[np.float64], DetectedSlot]]
    detector: ScanGapsDetector
    final_odom: NDArray[np.float64]

    def to_odom(self, world_pose: NDArray[np.float64]) -> NDArray[np.float64]:
        return compose(inverse(self.origin), world_pose)


def _drive(world: World, max_steps: int, stop_on_first: bool = True) -> Drive:
    sim = Simulator(world, PROFILE, SimOptions(noise="none"))
    obs, _ = sim.reset(0)
    det = ScanGapsDetector(sides=("right",))
    reports: list[tuple[NDArray[np.float64], DetectedSlot]] = []
    for _ in range(max_steps):
        for scan in obs.scans:
            for slot in det.update(scan, obs.odom.pose):
                reports.append((obs.odom.pose, slot))
        if reports and stop_on_first:
            break
        obs, _ = sim.step(SteerCommand(0.5, 0.0), 0.05)
    return Drive(world, sim.odom_origin.as_array(), reports, det, obs.odom.pose)


@pytest.fixture(scope="module")
def free_drive() -> Drive:
    return _drive(load_world("public_parking"), 300)


@pytest.fixture(scope="module")
def first_occupied_drive() -> Drive:
    return _drive(load_world("public_parking_first_occupied"), 700)


def _check_slot(drive: Drive, slot: DetectedSlot, name: str) -> None:
    true = next(s for s in drive.world.slots if s.name == name)
    t = drive.to_odom(true.pose.as_array())
    assert math.hypot(slot.pose.x - t[0], slot.pose.y - t[1]) < 0.03
    assert abs(math.remainder(slot.pose.yaw - t[2], 2 * math.pi)) < math.radians(1.0)
    # Ends and depth from the faces' mean hit positions, not from whole cells.
    assert slot.length_m == pytest.approx(true.length_m, abs=0.03)
    assert slot.depth_m == pytest.approx(true.depth_m, abs=0.02)
    assert slot.side == "right"
    assert slot.detector == "scan_gaps"


def test_first_free_right_slot_matches_the_true_slot(free_drive: Drive) -> None:
    assert free_drive.reports, "no slot reported in 15 s of driving"
    pose, slot = free_drive.reports[0]
    _check_slot(free_drive, slot, "right_0")
    # Reported before the robot has passed the slot's centre (it can still park from here).
    centre = free_drive.to_odom(free_drive.world.slots[0].pose.as_array())
    assert pose[0] < centre[0]
    # The row frame follows the aisle (the robot drives straight along it).
    frame = free_drive.detector.frame
    assert frame is not None
    assert abs(frame[2]) < math.radians(0.5)


def test_estimate_keeps_the_reported_slot(free_drive: Drive) -> None:
    est = free_drive.detector.estimate()
    _, slot = free_drive.reports[0]
    near = [s for s in est if math.hypot(s.pose.x - slot.pose.x, s.pose.y - slot.pose.y) < 0.1]
    assert len(near) == 1
    assert near[0].sigma[0] > 0.0 and near[0].sigma[1] > 0.0


def test_no_slot_where_the_whole_row_is_occupied() -> None:
    world = public_parking(occupied_right=range(6))
    drive = _drive(world, 660, stop_on_first=False)   # past the end of the row
    assert drive.reports == []
    row_end = drive.to_odom(np.array([20.1, 2.3, 0.0]))  # far end of the last separator
    assert drive.final_odom[0] > row_end[0]
    assert drive.detector.frame is not None


def test_first_free_slot_when_the_first_is_occupied(first_occupied_drive: Drive) -> None:
    assert first_occupied_drive.reports
    _, slot = first_occupied_drive.reports[0]
    _check_slot(first_occupied_drive, slot, "right_1")


def test_second_slot_reported_before_the_robot_passes_it(first_occupied_drive: Drive) -> None:
    # The kerb is the deepest strong line, not the parked car's face in front of it.
    pose, _ = first_occupied_drive.reports[0]
    slot1 = next(s for s in first_occupied_drive.world.slots if s.name == "right_1")
    centre = first_occupied_drive.to_odom(slot1.pose.as_array())
    assert pose[0] < centre[0]


def test_runs_and_bridge() -> None:
    m = np.array([0, 1, 1, 0, 0, 1, 0, 1, 1, 1], bool)
    assert _runs(m) == [(1, 3), (5, 6), (7, 10)]
    assert _runs(np.zeros(4, bool)) == []
    # Gaps of at most 2 cells between true cells are filled; the ends are not.
    assert _bridge(m, 2).tolist() == [False] + [True] * 9
    assert _bridge(m, 1).tolist() == [False, True, True, False, False, True, True, True, True,
                                      True]
    assert _bridge(m, 0).tolist() == m.tolist()


def test_lone_hits_do_not_block() -> None:
    # Hits in front of the kerb per column: one hit with empty neighbours is range noise;
    # two hits, or one next to a hit column (an obstacle's edge), block.
    hits = np.array([0, 1, 0, 0, 2, 0, 1, 3, 5, 1, 0, 1], dtype=np.int64)
    none = np.zeros_like(hits)
    assert np.flatnonzero(_blocked(hits, none, 0.05)).tolist() == [4, 6, 7, 8, 9]
    assert not _blocked(np.zeros(3, dtype=np.int64), np.zeros(3, dtype=np.int64), 0.05).any()


def test_blocking_needs_a_fraction_of_the_column_hits() -> None:
    # Range noise is a fixed fraction of the beams that reached the kerb, however many scans
    # were fed: 3 hits in front of 400 on the kerb do not block, 3 in front of 20 do, and so
    # does an obstacle that hides the kerb.
    front = np.array([3, 3, 0, 3, 3, 0, 30, 40], dtype=np.int64)
    kerb = np.array([400, 400, 400, 20, 20, 400, 0, 500], dtype=np.int64)
    assert np.flatnonzero(_blocked(front, kerb, 0.05)).tolist() == [3, 4, 6, 7]
    # Feeding twice the scans changes nothing.
    assert _blocked(2 * front, 2 * kerb, 0.05).tolist() == _blocked(front, kerb, 0.05).tolist()


def test_front_cells_follow_a_kerb_that_drifts_across_cells() -> None:
    # A kerb line 0.4 deg off the row frame moves four cells over 12 m; its range noise
    # (sigma 1 cm) would spill into the first front cell where it has moved towards the
    # track. Aligned on the local kerb line, the kerb stays at offset 0 and the front empty.
    det = ScanGapsDetector(sides=("left",))
    o = det.options
    rng = np.random.default_rng(3)
    x = rng.uniform(0.0, 12.0, 200_000)
    y = 2.5 + math.tan(math.radians(0.4)) * x + rng.normal(0.0, 0.01, x.size)
    ix = np.floor((x + o.behind_m) / o.cell_m).astype(np.int64)
    iy = np.floor((y + o.max_lateral_m) / o.cell_m).astype(np.int64)
    np.add.at(det._hits, (ix, iy), 1)
    np.add.at(det._ysum, (ix, iy), y.astype(np.float32))
    det._cols_hit = [int(ix.min()), int(ix.max()) + 1]
    k = int(np.argmax(det._hits.sum(axis=0)))
    raw_front = int(det._hits[:, k - 40:k - 2].sum())
    hits, ysum, _ = det._aligned(k, -40, 3)
    assert raw_front > 2000
    assert int(hits[:, :38].sum()) == 0
    assert int(hits.sum()) >= x.size - 5  # all but 4-sigma outliers behind the kerb
    got = ysum.sum(axis=1, dtype=np.float64)
    assert got.sum() == pytest.approx(float(y.sum()), rel=1e-4)


def test_incremental_kerb_summaries_match_the_hit_grid(first_occupied_drive: Drive) -> None:
    det = first_occupied_drive.detector
    seen = det._hits > 0
    cols = seen[:, 1:-1] | seen[:, :-2] | seen[:, 2:]
    np.testing.assert_array_equal(det._seen3_cols[1:-1], cols.sum(axis=0))
    assert det._seen3_cols[0] == 0 and det._seen3_cols[-1] == 0
    np.testing.assert_array_equal(det._lat_hits, det._hits.sum(axis=0))


def test_short_slots_estimated_only_on_request(free_drive: Drive) -> None:
    det = free_drive.detector
    long_only = det.estimate()
    assert all(s.length_m >= det.options.min_length_m for s in long_only)
    # Asking for any length finds at least the same slots (the lot has no shorter gaps).
    assert len(det.estimate(min_length_m=0.5)) >= len(long_only)
    assert det.estimate(min_length_m=5.0) == []


def test_update_without_report_only_accumulates() -> None:
    world = load_world("public_parking")
    sim = Simulator(world, PROFILE, SimOptions(noise="none"))
    obs, _ = sim.reset(0)
    quiet, loud = ScanGapsDetector(sides=("right",)), ScanGapsDetector(sides=("right",))
    reported = 0
    for _ in range(200):
        for scan in obs.scans:
            assert quiet.update(scan, obs.odom.pose, report=False) == []
            reported += len(loud.update(scan, obs.odom.pose))
        obs, _ = sim.step(SteerCommand(0.5, 0.0), 0.05)
    assert reported >= 1
    assert quiet.reported == []
    np.testing.assert_array_equal(quiet._hits, loud._hits)
    assert quiet.estimate() == loud.estimate()


def test_points_near_are_mean_hit_positions(free_drive: Drive) -> None:
    det = free_drive.detector
    # The kerb face of the first right slot, in the odometry frame.
    true = next(s for s in free_drive.world.slots if s.name == "right_0")
    kerb = free_drive.to_odom(true.pose.as_array() + np.array([0.0, -true.depth_m / 2, 0.0]))
    pts = det.points_near(kerb[:2], 0.3)
    assert len(pts) > 5
    assert np.all(np.hypot(*(pts - kerb[:2]).T) < 0.3)
    # Kerb-face hits lie on the face (no cell quantisation across it).
    on_face = pts[np.abs(pts[:, 1] - kerb[1]) < 0.05]
    assert len(on_face) > 5
    assert float(np.median(np.abs(on_face[:, 1] - kerb[1]))) < 0.006
    assert det.points_near(np.array([500.0, 500.0]), 1.0).shape == (0, 2)


def _feed_row_points(det: ScanGapsDetector, x: NDArray[np.float64], y: NDArray[np.float64]
                     ) -> None:
    """Hits at row-frame (x, y) through the detector's own accumulation (row frame = odom)."""
    from ackernav.parking._kernels import accumulate_hits

    o = det.options
    det._frame = np.zeros(3)
    ix = np.floor((x + o.behind_m) / o.cell_m).astype(np.int64)
    iy = np.floor((y + o.max_lateral_m) / o.cell_m).astype(np.int64)
    det._cols_hit = [int(ix.min()), int(ix.max()) + 1]
    accumulate_hits(det._hits, det._xsum, det._ysum, det._seen3, det._seen3_cols,
                    det._lat_hits, ix, iy, x.astype(np.float32), y.astype(np.float32))


def _pillar_corridor(stray: bool) -> list[DetectedSlot]:
    # The ETSI corridor's right side: wall 3.25 m from the track, round pillars (r 0.25 m)
    # 1.0 m off it, so a 3.0 x 1.0 m slot between them; the pillars' faces seen all round.
    rng = np.random.default_rng(5)
    wall_y, r, centres = -3.25, 0.25, (2.0, 5.5)
    xs = [rng.uniform(-1.0, 9.0, 60_000)]
    ys = [wall_y + rng.normal(0.0, 0.01, 60_000)]
    for cx in centres:
        a = rng.uniform(-math.pi, math.pi, 20_000)
        xs.append(cx + r * np.cos(a))
        ys.append(wall_y + 1.0 + r + r * np.sin(a))
        if stray:  # one wall hit 7 cm off the wall behind the pillar (the noise tail)
            xs.append(np.array([cx]))
            ys.append(np.array([wall_y + 0.07]))
    det = ScanGapsDetector(sides=("right",))
    _feed_row_points(det, np.concatenate(xs), np.concatenate(ys))
    return det.estimate()


@pytest.mark.parametrize("stray", [False, True])
def test_stray_wall_hit_behind_a_pillar_keeps_its_near_face(stray: bool) -> None:
    # A single wall-noise hit behind each pillar once made them "touch the kerb": the depth
    # became their far face (1.5 m) and the planned manoeuvre parked 0.24 m towards the aisle
    # (in the corridor trials). The pillar is its main group of hits: depth 1.0 m either way.
    slots = _pillar_corridor(stray)
    assert len(slots) == 1
    s = slots[0]
    assert s.depth_m == pytest.approx(1.0, abs=0.03)
    assert s.length_m == pytest.approx(3.0, abs=0.05)
    assert s.pose.x == pytest.approx(3.75, abs=0.03)
    assert s.pose.y == pytest.approx(-3.25 + 0.5, abs=0.03)
    assert s.reach_m == pytest.approx(1.5, abs=0.05)


def test_body_keeps_the_main_group_of_hits() -> None:
    prof = np.array([1, 0, 0, 0, 0, 3, 5, 0, 4, 2, 0, 0, 0, 0, 0, 1], dtype=np.int64)
    # Gaps of 1 cell join; the lone hits 4 cells and more away are dropped.
    assert _body(prof, 2).tolist() == [0] * 5 + [3, 5, 0, 4, 2] + [0] * 6
    assert _body(prof, 0).tolist() == [0] * 5 + [3, 5] + [0] * 9
    assert _body(np.zeros(4, dtype=np.int64), 5).tolist() == [0, 0, 0, 0]
