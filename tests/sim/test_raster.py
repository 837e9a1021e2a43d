"""Raster walls in the simulator: the laser against a slab test of every occupied square,
contacts against shapely on the same squares, a drive into a wall."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely.geometry import Point

from ackernav.maps.grid import GridGeometry, OccupancyGrid
from ackernav.maps.mapfile import save_map
from ackernav.robot import load_profile
from ackernav.robot.interface import Twist
from ackernav.robot.laser import LaserProfile, load_laser
from ackernav.robot.profile import LaserMount
from ackernav.sim.collision import CollisionChecker
from ackernav.sim.laser import LaserSimulator
from ackernav.sim.options import SimOptions
from ackernav.sim.simulator import Simulator
from ackernav.sim.vehicle import arc
from ackernav.world.model import World
from ackernav.world.scene_file import scene_from_mapping

RES = 0.05
ORIGIN = (-1.0, -0.5)


def map_cells(seed: int = 0, height: int = 120, width: int = 200) -> np.ndarray:
    """A room: border walls, blocks of all sizes, single cells, an unknown patch (-1)."""
    rng = np.random.default_rng(seed)
    data = np.zeros((height, width), np.int8)
    data[[0, -1], :] = 100
    data[:, [0, -1]] = 100
    for _ in range(25):
        r, c = rng.integers(3, height - 12), rng.integers(3, width - 12)
        data[r:r + rng.integers(1, 9), c:c + rng.integers(1, 9)] = 100
    data[rng.random((height, width)) < 0.002] = 100
    data[40:50, 150:160] = -1
    return data


def write_map(tmp_path: Path, data: np.ndarray, name: str = "room") -> Path:
    g = GridGeometry(data.shape[1], data.shape[0], RES, ORIGIN[0], ORIGIN[1])
    path = tmp_path / f"{name}.yaml"
    save_map(OccupancyGrid(g, data), path)
    return path


def raster_world(tmp_path: Path, extra: dict | None = None, **walls: object) -> World:
    path = write_map(tmp_path, map_cells())
    doc = {"name": "room", "raster_walls": {"map": path.name, **walls}, **(extra or {})}
    scene = tmp_path / "scene.yaml"
    scene.write_text("name: room\n")  # the loader resolves the map beside the scene file
    return scene_from_mapping(doc, str(scene))


def slab_ranges(world: World, origin: np.ndarray, dirs: np.ndarray) -> np.ndarray:
    """Nearest entry t >= 0 of each ray into any occupied closed square (inf: none)."""
    walls = world.raster_walls
    assert walls is not None
    rows, cols = np.nonzero(walls.occupied)
    x0 = walls.origin_x_m + cols * walls.resolution_m
    y0 = walls.origin_y_m + rows * walls.resolution_m
    x1 = walls.origin_x_m + (cols + 1) * walls.resolution_m
    y1 = walls.origin_y_m + (rows + 1) * walls.resolution_m
    out = np.full(dirs.shape[0], np.inf)
    for i, (dx, dy) in enumerate(dirs):
        near, far = np.full(x0.size, -np.inf), np.full(x0.size, np.inf)
        for lo, hi, o, d in ((x0, x1, origin[0], dx), (y0, y1, origin[1], dy)):
            if d == 0.0:
                inside = (lo <= o) & (o <= hi)
                near = np.where(inside, near, np.inf)
                continue
            a, b = (lo - o) / d, (hi - o) / d
            near, far = np.maximum(near, np.minimum(a, b)), np.minimum(far, np.maximum(a, b))
        ok = (far >= near) & (far >= 0.0)
        if ok.any():
            out[i] = max(float(near[ok].min()), 0.0)
    return out


def free_poses(world: World, n: int, seed: int) -> np.ndarray:
    checker = CollisionChecker(world, load_profile().footprint)
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = world.bounds
    out = []
    while len(out) < n:
        p = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(-math.pi, math.pi)])
        if not checker.collides(p):
            out.append(p)
    return np.array(out)


@pytest.mark.parametrize("laser_name", ["utm30lx", "urg04lx"])
def test_laser_is_exact_to_the_cells(tmp_path: Path, laser_name: str) -> None:
    world = raster_world(tmp_path)
    prof, laser = load_profile(), load_laser(laser_name)
    sim = LaserSimulator(world, prof.laser_mount, laser)
    poses = free_poses(world, 6, 1)
    got = sim.ranges(poses)
    worst = 0.0
    for pose, row in zip(poses, got, strict=True):
        lp = sim.laser_poses(pose)
        a = laser.angles()
        c, s = math.cos(lp[2]), math.sin(lp[2])  # the kernel's rotation of the beam table
        dirs = np.stack([np.cos(a) * c - np.sin(a) * s, np.sin(a) * c + np.cos(a) * s], 1)
        ref = slab_ranges(world, lp, dirs)
        ref[ref > laser.range_max_m] = np.inf
        ref[ref < laser.range_min_m] = -np.inf
        assert np.array_equal(np.isfinite(row), np.isfinite(ref))
        assert np.array_equal(row[~np.isfinite(row)], ref[~np.isfinite(ref)])
        fin = np.isfinite(ref)
        assert fin.mean() > 0.5  # the room's walls are in range
        worst = max(worst, float(np.abs(row[fin] - ref[fin]).max()))
    assert worst < 1e-9


def test_cones_change_nothing(tmp_path: Path) -> None:
    world = raster_world(tmp_path)
    prof, laser = load_profile(), load_laser("utm30lx")
    poses = free_poses(world, 8, 2)
    one = LaserSimulator(world, prof.laser_mount, laser, cone_beams=1).ranges(poses)
    for cone in (2, 16, 64):
        many = LaserSimulator(world, prof.laser_mount, laser, cone_beams=cone).ranges(poses)
        assert np.array_equal(one, many)


def test_beam_along_a_grid_line_touches_both_rows(tmp_path: Path) -> None:
    data = np.zeros((40, 80), np.int8)
    data[19, 60] = 100  # below the line y = ORIGIN + 20 RES, which the beam runs along
    data[20, 70] = 100  # above it, farther
    world = scene_from_mapping({"raster_walls": {"map": str(write_map(tmp_path, data))}},
                               "<scene>")
    laser = LaserProfile("three", -math.pi / 2, math.pi / 2, math.pi / 2, 3, 0.025, 0.0, 30.0)
    assert laser.angles()[1] == 0.0
    sim = LaserSimulator(world, LaserMount(0.0, 0.0, 0.0, 0.0), laser)
    y = ORIGIN[1] + 20 * RES
    assert (y - ORIGIN[1]) / RES == 20.0  # exactly on the line
    x = ORIGIN[0] + 10.3 * RES
    row = sim.ranges(np.array([[x, y, 0.0]]))[0]
    assert row[1] == pytest.approx(ORIGIN[0] + 60 * RES - x, abs=1e-12)


def test_objects_and_agents_join_the_walls(tmp_path: Path) -> None:
    extra = {"obstacles": [{"type": "box", "name": "crate", "center": [5.0, 3.0],
                            "size_m": [0.6, 0.6]}],
             "agents": [{"name": "walker", "path": [[3.0, 1.5], [3.0, 4.0]],
                         "speed_mps": 0.8}]}
    both = raster_world(tmp_path, extra)
    walls_only = raster_world(tmp_path)
    prof, laser = load_profile(), load_laser("utm30lx")
    poses = np.array([[1.5, 2.8, 0.0], [7.0, 3.0, math.pi]])
    got = LaserSimulator(both, prof.laser_mount, laser).ranges(poses, 0.7)
    walls = LaserSimulator(walls_only, prof.laser_mount, laser).ranges(poses, 0.7)
    vec = World("v", "", both.bounds, tuple(o for o in both.obstacles if o.kind != "map"),
                agents=both.agents)
    objects = LaserSimulator(vec, prof.laser_mount, laser).ranges(poses, 0.7)
    assert np.array_equal(got, np.minimum(walls, objects))
    assert (objects < walls).any() and (walls < objects).any()


def touching_tiles(world: World, geom: shapely.Geometry) -> set[str]:
    return {ob.name for ob in world.obstacles if ob.kind == "map" and ob.geometry.intersects(geom)}


def test_contacts_at_a_pose_match_shapely(tmp_path: Path) -> None:
    world = raster_world(tmp_path)
    fp = load_profile().footprint
    checker = CollisionChecker(world, fp)
    rng = np.random.default_rng(4)
    x0, y0, x1, y1 = world.bounds
    seen = 0
    for _ in range(300):
        pose = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(-3.2, 3.2)])
        want = touching_tiles(world, fp.polygon_at(pose))
        assert checker.hit_names(pose) == want
        seen += bool(want)
    assert 30 < seen < 300


def test_swept_contacts_are_conservative_and_tight(tmp_path: Path) -> None:
    world = raster_world(tmp_path)
    fp = load_profile().footprint
    checker = CollisionChecker(world, fp)
    poses = free_poses(world, 200, 5)
    rng = np.random.default_rng(6)
    samples, hits = 200, 0
    for pose in poses:
        ds, dyaw = rng.uniform(-0.6, 0.6), rng.uniform(-2.0, 2.0)
        got = checker.item_names(checker.sweep_items(pose, ds, dyaw))
        path = [np.array(arc(*pose, f * ds, f * dyaw)) for f in np.linspace(0, 1, samples + 1)]
        dense = set().union(*(touching_tiles(world, fp.polygon_at(p)) for p in path))
        assert dense <= got
        reach = abs(ds) + abs(dyaw) * fp.circumscribed_radius_base_m
        swept = shapely.union_all([fp.polygon_at(p) for p in path]).buffer(reach / samples)
        assert got <= touching_tiles(world, swept)
        hits += bool(got)
    assert hits > 20


def test_driving_into_a_wall_stops_with_a_contact(tmp_path: Path) -> None:
    data = np.zeros((60, 120), np.int8)
    data[:, 100:104] = 100  # a wall across the corridor at x = 4.0 .. 4.2
    world = scene_from_mapping({"raster_walls": {"map": str(write_map(tmp_path, data))},
                                "start": [1.0, 1.0, 0.0]}, "<scene>")
    sim = Simulator(world, load_profile(), SimOptions(noise="none"))
    sim.reset(0)
    contacts = []
    for _ in range(80):
        _, info = sim.step(Twist(0.8, 0.0), 0.1)
        contacts += info.contacts
    assert contacts and contacts[0].obstacle.startswith("walls@") and contacts[0].kind == "map"
    fp = load_profile().footprint
    front = sim.true_pose.x + fp.front_m
    wall_x = ORIGIN[0] + 100 * RES
    assert wall_x - 1e-3 < front <= wall_x + 1e-9  # stopped at the wall, not through it
    assert contacts[0].robot_side == "front"
    assert Point(contacts[0].point).x == pytest.approx(wall_x, abs=0.01)
