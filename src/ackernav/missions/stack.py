"""Assemble the navigation stack for one simulated robot: simulator, static map, global and
local costmaps, planner, controller, navigator and pose source. Missions reuse it.

The navigator's pose (:meth:`NavStack.navigation_pose`): the pose source's
(``make_pose_source``) through :class:`ackernav.navigation.navigation_pose.NavigationPose`
(scan-to-map refinement, smoothed ``map -> odom``), the same object a robot's mission drives
on (``NavParts.nav_pose``); both off is stock Nav2 (the thesis baseline)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ackernav.config import opt
from ackernav.errors import ConfigError
from ackernav.geometry.se2 import Pose2D
from ackernav.maps.costmap import CostmapOptions, GlobalCostmap, LocalCostmap
from ackernav.maps.footprint_cost import footprint_cost
from ackernav.maps.grid import Costmap2D, OccupancyGrid
from ackernav.maps.raster import rasterize_world
from ackernav.navigation.dynamic_obstacles import DynamicObstacleTracker
from ackernav.navigation.navigation_pose import NavigationPose
from ackernav.navigation.navigator import Navigator, NavigatorOptions
from ackernav.navigation.pose_smoother import MapOdomSmoother, PoseSmootherOptions
from ackernav.navigation.scan_refiner import ScanPoseRefiner, ScanRefinerOptions
from ackernav.robot.interface import Observation
from ackernav.robot.profile import RobotProfile
from ackernav.sim import SimInfo, SimOptions, Simulator
from ackernav.world.model import World

__all__ = ["POSE_SOURCES", "NavParts", "NavStack", "StackOptions", "build_navigation",
           "build_stack"]

POSE_SOURCES = ("ground_truth", "odometry", "amcl")


@dataclass(frozen=True)
class StackOptions:
    """Which controller, preset, pose source and noise; costmap and planner overrides."""

    controller: str = opt("rpp", choices=("rpp", "mppi"))
    preset: str | None = opt(None)
    pose_source: str = opt("odometry", choices=POSE_SOURCES)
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
    perturb_start: bool = opt(True)
    track_moving_obstacles: bool = opt(True)
    # The navigator's pose: the pose source's refined by matching each scan to the static
    # map (AMCL's cloud mean is 0.05-0.5 m off, more than the margin in a 0.95 m door), then
    # map -> odom smoothed (corrections spread over about a second). Both ``enabled: false``
    # is stock Nav2: the controller sees the localiser's every correction.
    scan_refiner: ScanRefinerOptions = opt(ScanRefinerOptions())
    pose_smoother: PoseSmootherOptions = opt(PoseSmootherOptions())


@dataclass
class NavStack:
    """Everything one trial needs, wired together."""

    world: World
    profile: RobotProfile
    sim: Simulator
    static_map: OccupancyGrid
    navigator: Navigator
    options: StackOptions
    pose_source: Any
    laser_mount: NDArray[np.float64]
    nominal_speed_mps: float
    nav_pose: NavigationPose
    extras: dict[str, Any] = field(default_factory=dict)

    def estimate(self, obs: Observation, info: SimInfo) -> NDArray[np.float64]:
        """Pose estimate in the map frame from the configured pose source."""
        return np.asarray(self.pose_source.update(obs, info), dtype=float)

    def navigation_pose(self, obs: Observation, info: SimInfo,
                        dt_s: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(smoothed pose for the navigator, raw estimate), both in the map frame, after a
        tick of ``dt_s`` seconds."""
        raw = self.estimate(obs, info)
        return self.nav_pose.update(raw, self.map_to_odom, obs, dt_s), raw

    @property
    def refiner(self) -> ScanPoseRefiner | None:
        """The scan-to-map refiner of the navigator's pose (None: off)."""
        return self.nav_pose.refiner

    @property
    def smoother(self) -> MapOdomSmoother:
        """The ``map -> odom`` smoother of the navigator's pose."""
        return self.nav_pose.smoother

    @property
    def map_to_odom(self) -> NDArray[np.float64]:
        """The current map -> odom transform of the pose source."""
        return np.asarray(self.pose_source.map_to_odom, dtype=float)

    @property
    def navigation_map_to_odom(self) -> NDArray[np.float64]:
        """The map -> odom the navigator's pose used last (refined and smoothed)."""
        return self.nav_pose.map_to_odom


class _PoseSourceAdapter:
    """A :mod:`ackernav.localization.pose_source` source behind the stack's ``update(obs,
    info) -> pose`` / ``reset_at(pose, obs)`` calls (the ground truth comes from ``info``)."""

    def __init__(self, name: str, grid: OccupancyGrid, profile: RobotProfile,
                 mount: NDArray[np.float64], rng: np.random.Generator,
                 amcl: Mapping[str, Any] | None = None) -> None:
        from ackernav.config import from_mapping
        from ackernav.localization.options import AmclOptions
        from ackernav.localization.pose_source import make_pose_source

        self.name = name
        self._truth: Pose2D | None = None
        # The thesis set the initial pose by hand in RViz: 0.2 m and 5 deg standard deviations.
        cov = np.diag([0.04, 0.04, math.radians(5.0) ** 2])
        options = from_mapping(AmclOptions, {"robot_model_type": "ackermann", **(amcl or {})},
                               source="stack", section="amcl_overrides")
        self._source = make_pose_source(name, truth=self._true_pose, grid=grid,
                                        profile=profile, rng=rng, laser_mount=mount,
                                        initial_covariance=cov, options=options)
        self.last: Any = None

    def _true_pose(self) -> Pose2D:
        if self._truth is None:
            raise ConfigError("pose_source ground_truth: no true pose yet (simulation only)")
        return self._truth

    @property
    def map_to_odom(self) -> NDArray[np.float64]:
        """The source's map -> odom transform."""
        return np.asarray(self._source.map_to_odom, dtype=float)

    def reset_at(self, pose: Pose2D, obs: Observation, info: SimInfo | None = None) -> None:
        """Start at ``pose`` (map frame) given the observation of that moment."""
        if info is not None:
            self._truth = info.true_pose
        self._source.reset(pose, obs.odom, obs.scans[-1] if obs.scans else None)

    def update(self, obs: Observation, info: SimInfo | None) -> NDArray[np.float64]:
        """The pose (map frame) after this tick's odometry and scans."""
        if info is not None:
            self._truth = info.true_pose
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
    pose_source: Any
    laser_mount: NDArray[np.float64]
    nominal_speed_mps: float
    nav_pose: NavigationPose | None = None


def build_navigation(grid: OccupancyGrid, profile: RobotProfile, options: StackOptions,
                     seed: int, robot_pose: Pose2D) -> NavParts:
    """Costmaps, planner, controller, navigator and pose source on ``grid`` for a robot near
    ``robot_pose`` (map frame); everything :func:`build_stack` builds except the simulator."""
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
    source = _PoseSourceAdapter(o.pose_source, grid, profile, mount,
                                np.random.default_rng(seed + 104729),
                                dict(o.amcl_overrides))
    speed = float(getattr(getattr(controller, "options", None), "desired_linear_vel",
                          getattr(getattr(controller, "options", None), "vx_max", 0.5)))
    refiner = (ScanPoseRefiner(grid, o.scan_refiner) if o.scan_refiner.enabled
               and o.pose_source != "ground_truth" else None)
    # The ground truth is the debugging reference: the navigator sees it unsmoothed.
    smooth = (o.pose_smoother if o.pose_source != "ground_truth"
              else replace(o.pose_smoother, enabled=False))
    nav_pose = NavigationPose(refiner, MapOdomSmoother(smooth), mount)
    return NavParts(grid, navigator, source, mount, speed, nav_pose)


def build_stack(world: World, profile: RobotProfile, options: StackOptions, seed: int,
                start: Pose2D | None = None) -> tuple[NavStack, Observation, SimInfo]:
    """Build and reset the stack for one trial; returns it with the first observation."""
    o = options
    sim = Simulator(world, profile, SimOptions(noise=o.noise))
    nominal = start or world.start_pose
    obs, info = sim.reset(seed, start=nominal, perturb_start=o.perturb_start)
    grid = rasterize_world(world, o.map_resolution_m)
    parts = build_navigation(grid, profile, o, seed, nominal)
    source = parts.pose_source
    # Odometry starts from the exactly known (perturbed) start; AMCL from the nominal one
    # with the by-hand covariance; the ground truth ignores it.
    source.reset_at(nominal if o.pose_source == "amcl" else sim.odom_origin, obs, info)
    nav_pose = parts.nav_pose
    if nav_pose is None:  # pragma: no cover - build_navigation always builds one
        raise ConfigError("build_navigation: no navigation pose pipeline")
    stack = NavStack(world, profile, sim, grid, parts.navigator, o, source, parts.laser_mount,
                     parts.nominal_speed_mps, nav_pose)
    return stack, obs, info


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
