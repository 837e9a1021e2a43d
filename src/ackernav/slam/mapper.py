"""Graph SLAM front end (Karto / slam_toolbox style): every scan is matched against a local
map of recent keyframes; keyframes (by travel distance and heading) become pose-graph
vertices linked by scan-match edges; loop closures found by spatial search are verified by
matching against a submap and the graph is re-optimised with a robust kernel; the map is
log-odds ray casting from the optimised poses."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ackernav.config import opt
from ackernav.geometry.se2 import compose, relative, transform_points
from ackernav.maps.grid import GridGeometry, OccupancyGrid
from ackernav.robot.interface import LaserScan
from ackernav.slam import _kernels as kern
from ackernav.slam.pose_graph import (
    PoseGraph,
    PoseGraphOptions,
    edge_errors,
    kernel_weight,
    optimize,
)
from ackernav.slam.scan_matcher import (
    LikelihoodGrid,
    ScanMatcher,
    ScanMatcherOptions,
    downsample_points,
    scan_points,
)

__all__ = ["Mapper", "MapperOptions", "fuse_gaussians"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class MapperOptions:
    """Keyframing, loop closure and map settings (slam_toolbox names where they exist;
    ``minimum_travel_distance`` in metres, ``minimum_travel_heading`` in radians)."""

    minimum_travel_distance: float = opt(0.5, ge=0.0, le=10.0)
    minimum_travel_heading: float = opt(0.5, ge=0.0, le=math.pi)
    max_laser_range_m: float = opt(20.0, gt=0.0, le=100.0)
    min_laser_range_m: float = opt(0.05, ge=0.0, le=10.0)
    scan_buffer_size: int = opt(10, ge=1, le=200, doc="keyframes in the local map")
    link_match_minimum_response_fine: float = opt(0.1, ge=0.0, le=1.0)
    do_loop_closing: bool = opt(True)
    loop_search_maximum_distance: float = opt(4.0, gt=0.0, le=100.0)
    loop_minimum_travel_m: float = opt(10.0, ge=0.0, doc="travel between the two keyframes")
    loop_match_minimum_response_fine: float = opt(0.6, ge=0.0, le=1.0)
    loop_search_window_m: float = opt(1.5, gt=0.0, le=20.0)
    loop_search_window_rad: float = opt(0.35, gt=0.0, le=math.pi)
    loop_search_window_per_m: float = opt(0.01, ge=0.0, le=1.0,
                                          doc="xy window (and search distance) growth per "
                                          "metre travelled since the last closure")
    loop_search_window_max_m: float = opt(8.0, gt=0.0, le=50.0, doc="xy window cap")
    loop_submap_keyframes: int = opt(6, ge=1, le=100, doc="keyframes each side")
    loop_submap_max_keyframes: int = opt(40, ge=1, le=1000,
                                         doc="nearest old keyframes added for a wide window")
    loop_check_every: int = opt(2, ge=1, le=1000, doc="try closures every N keyframes")
    loop_ambiguity_radius_m: float = opt(1.0, ge=0.0, le=20.0,
                                         doc="a second peak this far from the best is another "
                                         "place (0: no ambiguity test)")
    loop_ambiguity_ratio: float = opt(0.85, gt=0.0, le=1.0,
                                      doc="reject a closure whose second peak reaches this "
                                      "share of its response (a repetitive corridor)")
    loop_ambiguity_window_m: float = opt(0.0, ge=0.0, le=50.0,
                                         doc="half-width of the second-peak search about the "
                                         "guess (0: the match window); the old map covers it")
    loop_reject_window_edge: bool = opt(True, doc="reject a closure whose best shift lies on "
                                        "the border of the search window")
    loop_min_kernel_weight: float = opt(0.0, ge=0.0, le=1.0,
                                        doc="after optimising, drop a new closure the robust "
                                        "kernel weighs below this (the graph disagrees)")
    odometry_sigma_m: float = opt(0.1, gt=0.0, doc="fallback edge std when a match fails")
    odometry_sigma_rad: float = opt(0.05, gt=0.0)
    fuse_odometry: bool = opt(True, doc="weigh each match against the odometry prediction")
    odometry_noise_distance_fraction: float = opt(0.05, ge=0.0, le=1.0,
                                                  doc="xy std per metre of increment")
    odometry_noise_rad_per_m: float = opt(0.035, ge=0.0, le=1.0, doc="yaw std per metre")
    odometry_noise_rad_per_rad: float = opt(0.05, ge=0.0, le=1.0, doc="yaw std per radian")
    odometry_noise_floor_m: float = opt(0.002, gt=0.0, le=1.0, doc="minimum xy std per scan")
    odometry_noise_floor_rad: float = opt(0.001, gt=0.0, le=1.0, doc="minimum yaw std per scan")
    # FR079 with 5 % / 2 deg per m odometry: RPE 0.028 m / 0.63 deg with scale 1 and match
    # floors 1 cm / 0.003 rad, 0.022 m / 0.53 deg with 0.25 and 3 cm / 0.01 rad (odometry
    # alone 0.022 m / 0.52 deg): matches against one local map share its error, so they are
    # floored higher and the carried prior lower, which lets the white odometry weigh in
    fused_covariance_floor_scale: float = opt(0.25, ge=0.0, le=100.0,
                                              doc="carried variance >= this x match floor")
    resolution_m: float = opt(0.05, gt=0.0, le=1.0, doc="output map resolution")
    log_odds_hit: float = opt(0.85, gt=0.0)
    log_odds_miss: float = opt(-0.4, lt=0.0)
    matcher: ScanMatcherOptions = opt(ScanMatcherOptions(covariance_floor_m=0.03,
                                                         covariance_floor_rad=0.01))
    # DCS width 30 (phi 900): closures are verified before they enter, so a true one whose
    # correction is large against its tight match covariance must still pull (width 3: MIT
    # corridor ATE 3.1 m with no wrong closure accepted, width 30: 1.4 m)
    graph: PoseGraphOptions = opt(PoseGraphOptions(robust_kernel="dcs", max_iterations=20,
                                                   robust_kernel_width=30.0,
                                                   relative_tolerance=1e-6))


def fuse_gaussians(mean_a: FloatArray, cov_a: FloatArray, mean_b: FloatArray,
                   cov_b: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Information-weighted fusion of two pose estimates ``(x, y, yaw)`` (yaw difference
    wrapped): mean and covariance of their product."""
    ia = np.linalg.inv(cov_a)
    ib = np.linalg.inv(cov_b)
    cov = np.linalg.inv(ia + ib)
    diff = mean_b - mean_a
    diff[2] = (diff[2] + math.pi) % (2.0 * math.pi) - math.pi
    mean = mean_a + cov @ ib @ diff
    mean[2] = (mean[2] + math.pi) % (2.0 * math.pi) - math.pi
    return mean, 0.5 * (cov + cov.T)


@dataclass
class _Keyframe:
    points: FloatArray          # base-frame points (downsampled) for matching
    ranges: NDArray[np.float32]
    angle_min: float
    angle_increment: float
    travel_m: float


@dataclass
class _State:
    graph: PoseGraph = field(default_factory=PoseGraph)
    keyframes: list[_Keyframe] = field(default_factory=list)
    scan_kf: list[int] = field(default_factory=list)
    scan_rel: list[FloatArray] = field(default_factory=list)
    loops: list[tuple[int, int]] = field(default_factory=list)
    loop_log: list[dict[str, float]] = field(default_factory=list)
    loop_rejected: dict[str, int] = field(default_factory=lambda: {
        "ambiguous": 0, "window_edge": 0, "inconsistent": 0})
    last_odom: FloatArray | None = None
    last_pose: FloatArray | None = None
    last_cov: FloatArray | None = None
    travel_m: float = 0.0
    since_kf_m: float = 0.0
    since_kf_rad: float = 0.0
    local: LikelihoodGrid | None = None
    matches: int = 0
    failed_matches: int = 0


class Mapper:
    """Incremental SLAM: ``add_scan`` per scan, then ``optimize``, ``poses``, ``build_grid``."""

    def __init__(self, options: MapperOptions | None = None,
                 laser_offset: ArrayLike = (0.0, 0.0, 0.0)) -> None:
        self.options = options or MapperOptions()
        self.laser_offset = np.asarray(laser_offset, dtype=float).reshape(3)
        self.matcher = ScanMatcher(self.options.matcher)
        self._s = _State()

    # ----------------------------------------------------------------- accessors
    @property
    def num_keyframes(self) -> int:
        """Keyframes (graph vertices) so far."""
        return len(self._s.keyframes)

    @property
    def loop_closures(self) -> list[tuple[int, int]]:
        """Accepted loop closures as (old keyframe, new keyframe)."""
        return list(self._s.loops)

    @property
    def keyframe_scans(self) -> list[int]:
        """Index (in the order added) of the scan that made each keyframe."""
        sk = np.asarray(self._s.scan_kf, dtype=np.int64)
        return [int(i) for i in np.searchsorted(sk, np.arange(len(self._s.keyframes)))]

    @property
    def graph(self) -> PoseGraph:
        """The pose graph of keyframes (live; copy before changing it)."""
        return self._s.graph

    @property
    def keyframe_poses(self) -> FloatArray:
        """Current keyframe pose estimates ``(K, 3)``."""
        return self._s.graph.poses.copy()

    @property
    def stats(self) -> dict[str, int]:
        """Counts: scans, keyframes, loop closures, failed matches, closures rejected (by
        reason: ambiguous, window_edge, inconsistent)."""
        s = self._s
        return {"scans": len(s.scan_kf), "keyframes": len(s.keyframes),
                "loop_closures": len(s.loops), "failed_matches": s.failed_matches,
                **{f"loops_rejected_{k}": v for k, v in s.loop_rejected.items()}}

    def poses(self) -> FloatArray:
        """Pose estimate ``(N, 3)`` of every scan added (base frame)."""
        s = self._s
        if not s.scan_kf:
            return np.zeros((0, 3))
        kf = s.graph.poses[np.asarray(s.scan_kf)]
        return compose(kf, np.asarray(s.scan_rel))

    # ----------------------------------------------------------------- input
    def add_scan(self, scan: LaserScan, odom_pose: ArrayLike) -> FloatArray:
        """Add one scan with the odometry pose at its time; returns its pose estimate."""
        o, s = self.options, self._s
        odom = np.asarray(odom_pose, dtype=float).reshape(3)
        pts = scan_points(scan.ranges, scan.angle_min, scan.angle_increment,
                          max(o.min_laser_range_m, scan.range_min),
                          min(o.max_laser_range_m, scan.range_max))
        pts = transform_points(self.laser_offset, pts) if pts.size else pts.reshape(0, 2)
        if s.last_odom is None or s.last_pose is None:
            self._add_keyframe(scan, pts, odom.copy(), None, None)
            s.last_odom, s.last_pose = odom, odom.copy()
            s.last_cov = np.diag([o.matcher.covariance_floor_m ** 2,
                                  o.matcher.covariance_floor_m ** 2,
                                  o.matcher.covariance_floor_rad ** 2])
            return odom.copy()
        inc = relative(s.last_odom, odom)
        dist = math.hypot(inc[0], inc[1])
        s.travel_m += dist
        s.since_kf_m += dist
        s.since_kf_rad += abs(float(inc[2]))
        predicted = compose(s.last_pose, inc)
        pose, cov = self._track(pts, predicted, self._prior_cov(inc))
        is_kf = (s.since_kf_m >= o.minimum_travel_distance
                 or s.since_kf_rad >= o.minimum_travel_heading)
        if is_kf:
            self._add_keyframe(scan, pts, pose, cov, predicted)
        else:
            kf = len(s.keyframes) - 1
            s.scan_kf.append(kf)
            s.scan_rel.append(relative(s.graph.poses[kf], pose))
        s.last_odom = odom
        s.last_pose = self.poses()[-1]
        return s.last_pose.copy()

    def _prior_cov(self, inc: FloatArray) -> FloatArray | None:
        """Covariance (world frame) of the odometry prediction: the last pose's plus the
        increment's noise (std proportional to its length and turn), or None if not fusing."""
        o, s = self.options, self._s
        if not o.fuse_odometry or s.last_cov is None or s.last_pose is None:
            return None
        d = math.hypot(inc[0], inc[1])
        sxy = max(o.odometry_noise_distance_fraction * d, o.odometry_noise_floor_m)
        syaw = max(o.odometry_noise_rad_per_m * d + o.odometry_noise_rad_per_rad
                   * abs(float(inc[2])), o.odometry_noise_floor_rad)
        c, si = math.cos(s.last_pose[2]), math.sin(s.last_pose[2])
        rot = np.array([[c, -si, 0.0], [si, c, 0.0], [0.0, 0.0, 1.0]])
        q = rot @ np.diag([sxy ** 2, sxy ** 2, syaw ** 2]) @ rot.T
        return np.asarray(s.last_cov + q)

    def _track(self, pts: FloatArray, predicted: FloatArray, prior: FloatArray | None
               ) -> tuple[FloatArray, FloatArray]:
        o, s = self.options, self._s
        odo_cov = np.diag([o.odometry_sigma_m ** 2, o.odometry_sigma_m ** 2,
                           o.odometry_sigma_rad ** 2])
        if s.local is None:
            s.local = self._grid_of(range(max(0, len(s.keyframes) - o.scan_buffer_size),
                                          len(s.keyframes)))
        res = self.matcher.match(s.local, pts, predicted,
                                 min_response=o.link_match_minimum_response_fine)
        if res is None:
            s.failed_matches += 1
            s.last_cov = prior if prior is not None else odo_cov
            return predicted, s.last_cov
        s.matches += 1
        if prior is None:
            s.last_cov = res.covariance
            return res.pose, res.covariance
        pose, cov = fuse_gaussians(predicted, prior, res.pose, res.covariance)
        # successive matches against one local map are not independent: keep the carried
        # uncertainty at least at the match floor so that odometry bias cannot pile up
        f = o.matcher
        floor = np.array([f.covariance_floor_m ** 2, f.covariance_floor_m ** 2,
                          f.covariance_floor_rad ** 2]) * o.fused_covariance_floor_scale
        s.last_cov = cov + np.diag(np.maximum(floor - np.diag(cov), 0.0))
        return pose, cov

    def _grid_of(self, indices: range | list[int], extra_margin_m: float = 0.0
                 ) -> LikelihoodGrid:
        s = self._s
        chunks = [transform_points(s.graph.poses[k], s.keyframes[k].points) for k in indices]
        world = np.concatenate(chunks) if chunks else np.zeros((0, 2))
        return self.matcher.build_grid(world, extra_margin_m)

    def _add_keyframe(self, scan: LaserScan, pts: FloatArray, pose: FloatArray,
                      cov: FloatArray | None, predicted: FloatArray | None) -> None:
        o, s = self.options, self._s
        kf = _Keyframe(downsample_points(pts, o.matcher.point_spacing_m), scan.ranges.copy(),
                       scan.angle_min, scan.angle_increment, s.travel_m)
        k = s.graph.add_vertex(pose)
        s.keyframes.append(kf)
        s.scan_kf.append(k)
        s.scan_rel.append(np.zeros(3))
        s.since_kf_m = 0.0
        s.since_kf_rad = 0.0
        if k > 0 and cov is not None:
            prev = s.graph.poses[k - 1]
            meas = relative(prev, pose)
            c, si = math.cos(prev[2]), math.sin(prev[2])
            rot = np.array([[c, si, 0.0], [-si, c, 0.0], [0.0, 0.0, 1.0]])
            info = np.linalg.inv(rot @ cov @ rot.T)
            s.graph.add_edge(k - 1, k, meas, 0.5 * (info + info.T))
        s.local = None
        if o.do_loop_closing and k > 0 and k % o.loop_check_every == 0 and self._close_loop(k):
            self._optimize_new_closure()

    # ----------------------------------------------------------------- loops
    def _close_loop(self, k: int) -> bool:
        o, s = self.options, self._s
        poses = s.graph.poses
        travel = np.array([kf.travel_m for kf in s.keyframes])
        d = np.hypot(poses[:k, 0] - poses[k, 0], poses[:k, 1] - poses[k, 1])
        # drift grows with the travel since the last correction: widen the window with it so
        # that the true place is inside it (and a repetitive one is seen as ambiguous)
        since = travel[k] - (travel[s.loops[-1][1]] if s.loops else 0.0)
        window_m = min(o.loop_search_window_m + o.loop_search_window_per_m * since,
                       max(o.loop_search_window_max_m, o.loop_search_window_m))
        wide_m = max(window_m, o.loop_ambiguity_window_m)
        reach = o.loop_search_maximum_distance + wide_m - o.loop_search_window_m
        ok = (d <= reach) & (travel[k] - travel[:k] >= o.loop_minimum_travel_m)
        if not np.any(ok):
            return False
        cand = int(np.flatnonzero(ok)[np.argmin(d[ok])])
        if d[cand] > o.loop_search_maximum_distance + window_m - o.loop_search_window_m:
            return False
        lo = max(0, cand - o.loop_submap_keyframes)
        hi = min(k, cand + o.loop_submap_keyframes + 1)
        hi = min(hi, int(np.searchsorted(travel, travel[k] - o.loop_minimum_travel_m)) + 1)
        members = set(range(lo, max(hi, cand + 1)))
        if wide_m > o.loop_search_window_m:
            # a wide window needs the old map all across it: the nearest old keyframes
            near = np.flatnonzero(ok)[np.argsort(d[ok], kind="stable")]
            members.update(int(i) for i in near[:o.loop_submap_max_keyframes])
        grid = self._grid_of(sorted(members), extra_margin_m=wide_m)
        res = self.matcher.match(grid, s.keyframes[k].points, poses[k], window_m=window_m,
                                 window_rad=o.loop_search_window_rad,
                                 min_response=o.loop_match_minimum_response_fine,
                                 ambiguity_radius_m=o.loop_ambiguity_radius_m,
                                 ambiguity_ratio=o.loop_ambiguity_ratio,
                                 ambiguity_window_m=o.loop_ambiguity_window_m or None)
        if res is None:
            return False
        meas = relative(poses[cand], res.pose)
        corr = relative(relative(poses[cand], poses[k]), meas)
        s.loop_log.append({"cand": cand, "k": k, "resp": res.response,
                           "second": res.second_response,
                           "corr_m": math.hypot(corr[0], corr[1]), "corr_rad": abs(corr[2]),
                           "travel": travel[k] - travel[cand]})
        if res.second_response >= o.loop_ambiguity_ratio * res.response > 0.0:
            s.loop_rejected["ambiguous"] += 1
            return False
        if o.loop_reject_window_edge and res.at_window_edge:
            s.loop_rejected["window_edge"] += 1
            return False
        c, si = math.cos(poses[cand][2]), math.sin(poses[cand][2])
        rot = np.array([[c, si, 0.0], [-si, c, 0.0], [0.0, 0.0, 1.0]])
        info = np.linalg.inv(rot @ res.covariance @ rot.T)
        s.graph.add_edge(cand, k, meas, 0.5 * (info + info.T), robust=True)
        s.loops.append((cand, k))
        return True

    def _optimize_new_closure(self) -> None:
        """Optimise with the closure just added; if the robust kernel then weighs it below
        ``loop_min_kernel_weight`` the rest of the graph contradicts it: remove it and keep
        the poses from before (a switched-off constraint is no constraint)."""
        s, o = self._s, self.options
        before = s.graph.poses.copy()
        result = optimize(s.graph, o.graph)
        e = edge_errors(result.poses, s.graph)[-1]
        c2 = float(e @ s.graph.information[-1] @ e)
        weight = float(kernel_weight(np.array([c2]), o.graph.robust_kernel,
                                     o.graph.robust_kernel_width)[0])
        if weight < o.loop_min_kernel_weight:
            s.graph.remove_last_edge()
            s.graph.poses = before
            s.loops.pop()
            s.loop_rejected["inconsistent"] += 1
        else:
            s.graph.poses = result.poses
        s.local = None

    def _optimize(self) -> None:
        s = self._s
        result = optimize(s.graph, self.options.graph)
        s.graph.poses = result.poses
        s.local = None

    def optimize(self) -> None:
        """Run the pose-graph optimiser over every edge so far (call after the last scan)."""
        self._optimize()
        if self._s.scan_kf:
            self._s.last_pose = self.poses()[-1]

    # ----------------------------------------------------------------- map
    def build_grid(self, resolution_m: float | None = None, margin_m: float = 1.0
                   ) -> OccupancyGrid:
        """Log-odds occupancy grid by ray casting every keyframe from its optimised pose."""
        o, s = self.options, self._s
        res = resolution_m or o.resolution_m
        poses = s.graph.poses
        ends_all, hits_all, origins = [], [], []
        for k, kf in enumerate(s.keyframes):
            r = kf.ranges.astype(float)
            a = kf.angle_min + np.arange(r.size) * kf.angle_increment
            valid = ~np.isnan(r) & (r >= o.min_laser_range_m)
            hit = valid & np.isfinite(r) & (r <= o.max_laser_range_m)
            valid = hit  # beams without a return do not clear space (glass, open doors)
            rr = r[valid]
            aa = a[valid]
            local = transform_points(self.laser_offset,
                                     np.stack([rr * np.cos(aa), rr * np.sin(aa)], axis=1))
            sensor = compose(poses[k], self.laser_offset)
            ends_all.append(transform_points(poses[k], local))
            hits_all.append(hit[valid])
            origins.append(sensor[:2])
        if not ends_all:
            geo = GridGeometry(1, 1, res, 0.0, 0.0)
            return OccupancyGrid(geo, np.full((1, 1), -1, np.int8))
        hit_pts = np.concatenate([e[h] for e, h in zip(ends_all, hits_all, strict=True)]
                                 + [np.asarray(origins)])
        lo = hit_pts.min(axis=0) - margin_m
        hi = hit_pts.max(axis=0) + margin_m
        w = int(math.ceil((hi[0] - lo[0]) / res))
        h = int(math.ceil((hi[1] - lo[1]) / res))
        geo = GridGeometry(w, h, res, float(lo[0]), float(lo[1]))
        logodds = np.zeros((h, w), dtype=np.float32)
        for ends, hits, origin in zip(ends_all, hits_all, origins, strict=True):
            cells = np.ascontiguousarray(geo.world_to_cell(ends))
            r0, c0 = geo.world_to_cell(origin)
            kern.raycast_logodds(logodds, int(r0), int(c0), cells, np.ascontiguousarray(hits),
                              o.log_odds_miss, o.log_odds_hit, -4.0, 4.0)
        prob = 1.0 - 1.0 / (1.0 + np.exp(logodds.astype(float)))
        data = np.round(prob * 100.0).astype(np.int8)
        data[logodds == 0.0] = -1
        return OccupancyGrid(geo, data)
