"""Assemble the navigation stack of one robot on a static map: global and local costmaps,
planner, controller, navigator and pose source. Every mission builds it the same way,
whatever the robot (simulator, CAN, ROS 2).

The navigator's pose (:meth:`NavParts.navigation_pose`): the pose source's
(``make_pose_source``) through :class:`ackernav.navigation.navigation_pose.NavigationPose`
(scan-to-map refinement, smoothed ``map -> odom``); both off is stock Nav2 (the thesis
baseline)."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.errors import ConfigError
from ackernav.geometry.se2 import Pose2D
from ackernav.maps.costmap import CostmapOptions, GlobalCostmap, LocalCostmap
from ackernav.maps.footprint_cost import footprint_cost
from ackernav.maps.grid import Costmap2D, OccupancyGrid
from ackernav.navigation.dynamic_obstacles import DynamicObstacleTracker
from ackernav.navigation.navigation_pose import NavigationPose
from ackernav.navigation.navigator import Navigator, NavigatorOptions
from ackernav.navigation.pose_smoother import MapOdomSmoother, PoseSmootherOptions
from ackernav.navigation.scan_refiner import ScanPoseRefiner, ScanRefinerOptions
from ackernav.robot.interface import Observation
from ackernav.robot.profile import RobotProfile

__all__ = ["POSE_SOURCES", "NavParts", "PoseSourceAdapter", "StackOptions",
           "build_navigation", "stack_options"]

POSE_SOURCES = ("ground_truth", "odometry", "amcl")


@dataclass(frozen=True)
class StackOptions:
    """Which controller, preset, pose source and noise; costmap and planner overrides."""

    controller: str = opt("rpp", choices=("rpp", "mppi"))
    preset: str | None = opt(None)
    pose_source: str = opt("amcl", choices=POSE_SOURCES)
    noise: str = opt("default", choices=("default", "none", "harsh"))
    map_resolution_m: float = opt(0.05, gt=0.0, le=1.0)
    # A wide, gentle inflation centres paths in doors 0.1 m wider than the robot (Nav2's
    # tuning advice); the thesis preset uses 0.5 m.
    inflation_radius_m: float = opt(1.0, ge=0.0, le=5.0)
    cost_scaling_factor: float = opt(3.0, ge=0.0, le=100.0)
    local_size_m: float = opt(9.0, ge=3.0, le=50.0)
    # A beam with no return clears its ray to the raytrace range (Nav2's inf_is_valid). Out
    # in a park most beams return nothing, so with Nav2's default (false) a walker's trail
    # stays marked and the planner steers round a wall that is not there. NaN (a dropped
    # beam) never clears. Stock Nav2 (the thesis preset): false.
    inf_is_valid: bool = opt(True)
    planner_overrides: tuple[tuple[str, Any], ...] = opt(())
    controller_overrides: tuple[tuple[str, Any], ...] = opt(())
    amcl_overrides: tuple[tuple[str, Any], ...] = opt(())
    navigator: NavigatorOptions = opt(NavigatorOptions())
    # The thesis set the initial pose by hand in RViz: 0.2 m and 5 deg standard deviations
    # (AMCL's initial cloud; the odometry source starts at the given pose as is).
    initial_pose_sigma: tuple[float, float, float] = opt((0.2, 0.2, math.radians(5.0)))
    track_moving_obstacles: bool = opt(True)
    # The navigator's pose: the pose source's refined by matching each scan to the static
    # map (AMCL's cloud mean is 0.05-0.5 m off, more than the margin in a 0.95 m door), then
    # map -> odom smoothed (corrections spread over about a second). Both ``enabled: false``
    # is stock Nav2: the controller sees the localiser's every correction.
    scan_refiner: ScanRefinerOptions = opt(ScanRefinerOptions())
    pose_smoother: PoseSmootherOptions = opt(PoseSmootherOptions())


class PoseSourceAdapter:
    """A :mod:`ackernav.localization.pose_source` source behind the missions' ``update(obs)
    -> pose`` / ``reset_at(pose, obs)`` calls. ``truth`` (a callable returning the true pose)
    is needed by the debugging ``ground_truth`` source only and exists only in simulation."""

    def __init__(self, name: str, grid: OccupancyGrid, profile: RobotProfile,
                 mount: NDArray[np.float64], rng: np.random.Generator,
                 amcl: Mapping[str, Any] | None = None,
                 truth: Callable[[], Pose2D] | None = None,
                 initial_sigma: tuple[float, float, float] | None = None) -> None:
        from ackernav.config import from_mapping
        from ackernav.localization.options import AmclOptions
        from ackernav.localization.pose_source import make_pose_source

        self.name = name
        sigma = StackOptions().initial_pose_sigma if initial_sigma is None else initial_sigma
        cov = np.diag(np.square(sigma))
        options = from_mapping(AmclOptions, {"robot_model_type": "ackermann", **(amcl or {})},
                               source="stack", section="amcl_overrides")
        self._source = make_pose_source(name, truth=truth, grid=grid,
                                        profile=profile, rng=rng, laser_mount=mount,
                                        initial_covariance=cov, options=options)
        self.last: Any = None

    @property
    def map_to_odom(self) -> NDArray[np.float64]:
        """The source's map -> odom transform."""
        return np.asarray(self._source.map_to_odom, dtype=float)

    def reset_at(self, pose: Pose2D, obs: Observation) -> None:
        """Start at ``pose`` (map frame) given the observation of that moment."""
        self._source.reset(pose, obs.odom, obs.scans[-1] if obs.scans else None)

    def update(self, obs: Observation) -> NDArray[np.float64]:
        """The pose (map frame) after this tick's odometry and scans."""
        est = self._source.update(obs.odom, obs.scans)
        self.last = est
        return np.asarray(est.pose.as_array(), dtype=float)


def _pairs(mapping: Mapping[str, Any] | None) -> tuple[tuple[str, Any], ...]:
    return tuple(sorted((mapping or {}).items()))


@dataclass
class NavParts:
    """The navigation pieces of a stack, robot-agnostic: map, navigator, (unreset) pose
    source, laser mount, the controller's nominal speed and the navigator's pose pipeline
    (``nav_pose``: None where the navigator drives on the pose source's pose as is)."""

    static_map: OccupancyGrid
    navigator: Navigator
    pose_source: PoseSourceAdapter
    laser_mount: NDArray[np.float64]
    nominal_speed_mps: float
    nav_pose: NavigationPose | None = None

    def navigation_pose(self, obs: Observation, dt_s: float
                        ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(pose the navigator drives on, the pose source's raw estimate), both in the map
        frame, after a tick of ``dt_s`` seconds."""
        raw = self.pose_source.update(obs)
        if self.nav_pose is None:
            return raw, raw
        return self.nav_pose.update(raw, self.pose_source.map_to_odom, obs, dt_s), raw

    @property
    def navigation_map_to_odom(self) -> NDArray[np.float64]:
        """The map -> odom the navigator's pose used last (refined and smoothed, or the pose
        source's where ``nav_pose`` is None)."""
        if self.nav_pose is None:
            return self.pose_source.map_to_odom
        return np.asarray(self.nav_pose.map_to_odom, dtype=float)


def build_navigation(grid: OccupancyGrid, profile: RobotProfile, options: StackOptions,
                     seed: int, robot_pose: Pose2D,
                     truth: Callable[[], Pose2D] | None = None) -> NavParts:
    """Costmaps, planner, controller, navigator and (unreset) pose source on ``grid`` for a
    robot near ``robot_pose`` (map frame). ``truth`` only for the ``ground_truth`` source."""
    from ackernav.control import make_controller
    from ackernav.planning import make_planner

    o = options
    fp = profile.footprint
    cm_opts = CostmapOptions(resolution=o.map_resolution_m, width_m=o.local_size_m,
                             height_m=o.local_size_m, inflation_radius=o.inflation_radius_m,
                             cost_scaling_factor=o.cost_scaling_factor,
                             inf_is_valid=o.inf_is_valid)
    global_cm = GlobalCostmap(cm_opts, grid, fp)
    local_cm = LocalCostmap(cm_opts, fp, frame_id="map", robot_pose=robot_pose.as_array())
    planner_over = dict(o.planner_overrides)
    # Doors 0.1 m wider than the robot need the search on the costmap's own 5 cm cells
    # (the planner's default of 2x2-cell nodes is tuned for Nav2's open-map benchmark).
    planner_over.setdefault("node_cell_factor", 1)
    planner_over.setdefault("heuristic_weight", 1.2)
    planner = make_planner("hybrid_astar", profile, planner_over)
    ctrl_over = dict(o.controller_overrides)
    if o.controller == "rpp":
        ctrl_over.setdefault("inflation_cost_scaling_factor", o.cost_scaling_factor)
    if o.controller == "mppi":
        ctrl_over.setdefault("CostCritic", {"inflation_radius": o.inflation_radius_m,
                                            "cost_scaling_factor": o.cost_scaling_factor})
    if o.controller == "rpp" and o.preset is None:
        # The collision monitor checks the exact footprint against raw scan points; RPP's own
        # costmap-cell look-ahead reports doors 0.1 m wider than the robot as blocked.
        ctrl_over.setdefault("use_collision_detection", False)
    rng = np.random.default_rng(seed + 7919)
    controller = make_controller(o.controller, profile, o.preset, ctrl_over, rng=rng)
    nav_opts = o.navigator

    def fcost(costmap: Costmap2D, poses: NDArray[np.float64]) -> NDArray[np.uint8]:
        return footprint_cost(costmap, fp, poses)

    dynamic = DynamicObstacleTracker(grid) if o.track_moving_obstacles else None
    navigator = Navigator(profile, planner, controller, global_cm, local_cm, fcost, nav_opts,
                          dynamic)
    m = profile.laser_mount
    mount = np.array([m.x_m, m.y_m, m.yaw_rad])
    if o.pose_source not in POSE_SOURCES:  # pragma: no cover - guarded by the options record
        raise ConfigError(f"pose_source: unknown {o.pose_source!r}; one of {POSE_SOURCES}")
    if o.pose_source == "ground_truth" and truth is None:
        raise ConfigError("pose_source: 'ground_truth' exists only in the simulator; use "
                          "odometry or amcl on a robot")
    source = PoseSourceAdapter(o.pose_source, grid, profile, mount,
                               np.random.default_rng(seed + 104729), dict(o.amcl_overrides),
                               truth, o.initial_pose_sigma)
    speed = float(getattr(getattr(controller, "options", None), "desired_linear_vel",
                          getattr(getattr(controller, "options", None), "vx_max", 0.5)))
    refiner = (ScanPoseRefiner(grid, o.scan_refiner) if o.scan_refiner.enabled
               and o.pose_source != "ground_truth" else None)
    # The ground truth is the debugging reference: the navigator sees it unsmoothed.
    smooth = (o.pose_smoother if o.pose_source != "ground_truth"
              else replace(o.pose_smoother, enabled=False))
    nav_pose = NavigationPose(refiner, MapOdomSmoother(smooth), mount)
    return NavParts(grid, navigator, source, mount, speed, nav_pose)


def stack_options(**kw: Any) -> StackOptions:
    """StackOptions from keyword arguments with mapping-valued overrides."""
    from ackernav.config import from_mapping

    for key in ("planner_overrides", "controller_overrides", "amcl_overrides"):
        if key in kw and not isinstance(kw[key], tuple):
            kw[key] = _pairs(kw[key])
    nested = {"navigator": NavigatorOptions, "pose_smoother": PoseSmootherOptions,
              "scan_refiner": ScanRefinerOptions}
    for key, cls in nested.items():
        if isinstance(kw.get(key), Mapping):
            kw[key] = from_mapping(cls, kw[key], source="stack_options", section=key)
    return StackOptions(**kw)
