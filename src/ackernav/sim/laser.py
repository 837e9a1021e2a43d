"""The simulated laser: exact ray casting of the World (agents included), noise, dropouts.

Every beam is intersected exactly with the oriented polygon edges and circles near the laser
(``sim/_kernels.py``) and, where the scene has raster walls, with their occupied cells as
closed squares (``sim/_raster_kernels.py``: a traversal that crosses free blocks in one step
and the last cells one at a time); the nearer hit wins. A scan is taken from one pose (no
motion skew within a sweep).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ackernav.geometry.se2 import compose
from ackernav.robot.interface import LaserScan
from ackernav.robot.laser import LaserProfile
from ackernav.robot.profile import LaserMount
from ackernav.sim._kernels import scan_ranges
from ackernav.sim._raster_kernels import raster_scan
from ackernav.sim.noise import NoiseProfile
from ackernav.sim.raster import raster_geometry
from ackernav.sim.scene import scene_geometry
from ackernav.world.model import World

__all__ = ["LaserSimulator"]


class LaserSimulator:
    """Casts the beams of ``laser_profile`` mounted at ``mount`` on base_link in ``world``."""

    def __init__(self, world: World, mount: LaserMount, laser_profile: LaserProfile,
                 cell_m: float = 2.0, cone_beams: int = 16) -> None:
        self.world = world
        self.laser = laser_profile
        self.mount = np.array([mount.x_m, mount.y_m, mount.yaw_rad])
        self._geom = scene_geometry(world, cell_m)
        self._raster = raster_geometry(world)
        self._cone = max(1, int(cone_beams))  # beams that cross the raster's free space as one
        a = laser_profile.angles()
        self._beam_cs = np.ascontiguousarray(np.stack([np.cos(a), np.sin(a)], axis=1))
        self._lp = np.array([laser_profile.angle_min_rad, laser_profile.angle_increment_rad,
                             laser_profile.range_max_m, laser_profile.range_min_m])

    def laser_poses(self, poses_base: ArrayLike) -> NDArray[np.float64]:
        """``laser_link`` poses in the world of base_link poses ``(..., 3)``."""
        return compose(np.asarray(poses_base, dtype=float), self.mount)

    #: Seconds each agent has waited (set by the Simulator when pedestrians yield).
    agent_wait_s: NDArray[np.float64] | None = None

    def agent_circles(self, t_s: float) -> NDArray[np.float64]:
        """The moving agents at ``t_s``, each delayed by the time it has waited."""
        if not self.world.agents:
            return np.zeros((0, 3))
        if self.agent_wait_s is None:
            return self.world.agent_circles(t_s)
        return self.world.agent_circles_at(t_s - self.agent_wait_s)

    def ranges(self, poses: ArrayLike, t_s: float = 0.0) -> NDArray[np.float64]:
        """Exact noise-free ranges ``(N, beams)`` from base_link poses ``(N, 3)`` at ``t_s``:
        +inf beyond range_max, -inf closer than range_min."""
        lp = np.ascontiguousarray(self.laser_poses(np.asarray(poses, dtype=float).reshape(-1, 3)))
        out = np.empty((lp.shape[0], self.laser.beams))
        g = self._geom
        agents = np.ascontiguousarray(self.agent_circles(t_s))
        if self._raster is None:
            scan_ranges(lp, self._beam_cs, self._lp, g.segments, g.circles, agents,
                        g.cell_start, g.cell_items, g.grid, out)
            return out
        raster_scan(lp, self._beam_cs, self._lp, self._raster.cheb, self._raster.grid,
                    self._cone, out)
        if g.item_count or agents.shape[0]:  # objects and agents besides the walls
            vec = np.empty_like(out)
            scan_ranges(lp, self._beam_cs, self._lp, g.segments, g.circles, agents,
                        g.cell_start, g.cell_items, g.grid, vec)
            np.minimum(out, vec, out=out)  # +-inf mark the same order as the ranges
        return out

    def scan(self, pose_base: ArrayLike, t_s: float, rng: np.random.Generator | None = None,
             noise: NoiseProfile | None = None) -> LaserScan:
        """One LaserScan from base_link ``pose_base`` at ``t_s``; noise needs ``rng``."""
        r = self.ranges(np.asarray(pose_base, dtype=float).reshape(1, 3), t_s)[0]
        lp = self.laser
        if rng is not None and noise is not None:
            jitter = rng.normal(0.0, 1.0, r.size) * noise.laser_range_sigma_m
            drop = rng.random(r.size) < noise.laser_dropout_rate
            hit = np.isfinite(r)
            r[hit] += jitter[hit]
            r[hit & (r > lp.range_max_m)] = np.inf
            r[hit & (r < lp.range_min_m)] = -np.inf
            r[drop] = np.nan
        return LaserScan(
            stamp_ns=round(t_s * 1e9), angle_min=lp.angle_min_rad, angle_max=lp.angle_max_rad,
            angle_increment=lp.angle_increment_rad, time_increment=lp.time_increment_s,
            scan_time=lp.scan_period_s, range_min=lp.range_min_m, range_max=lp.range_max_m,
            ranges=r.astype(np.float32))
