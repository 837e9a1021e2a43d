"""Swept contacts: nothing thin is passed through between physics steps, and the swept test
agrees with dense sampling of the arc (never free where it hits, never far from it)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, box

from ackernav.geometry.footprint import Footprint
from ackernav.geometry.se2 import Pose2D
from ackernav.robot import load_profile
from ackernav.robot.interface import SteerCommand, Twist
from ackernav.sim import CollisionChecker, Contact, SimInfo, SimOptions, Simulator
from ackernav.sim.vehicle import arc
from ackernav.world.model import Agent, Obstacle, World
from tests.sim.conftest import make_lot

PROFILE = load_profile("hunter2")
FP = PROFILE.footprint
DT = 0.01
FAR = Obstacle("far_wall", "wall", box(200.0, 0.0, 201.0, 1.0))


def open_world(*extra: Obstacle, agents: tuple[Agent, ...] = ()) -> World:
    return World("open", "", (-10.0, -10.0, 10.0, 10.0), (FAR, *extra), agents=agents,
                 start=Pose2D(0.0, 0.0, 0.0))


def corner_at(pose: tuple[float, float, float], corner: tuple[float, float]) -> np.ndarray:
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.array([pose[0] + c * corner[0] - s * corner[1],
                     pose[1] + s * corner[0] + c * corner[1]])


# The fastest turn: full speed, full steering, one physics step. Turning left, the front
# right corner bulges out of both the start and the end footprint by millimetres.
DS = PROFILE.max_speed_mps * DT
DYAW = DS / PROFILE.min_turning_radius_m
START = (0.0, 0.0, 0.0)
END = arc(*START, DS, DYAW)
FRONT_RIGHT = (FP.front_m, -FP.width_m / 2.0)
MID_CORNER = corner_at(arc(*START, DS / 2.0, DYAW / 2.0), FRONT_RIGHT)
THIN = {
    "pole": Obstacle("pole", "circle", Point(*MID_CORNER), 0.0005),  # 1 mm thick
    "post": Obstacle("post", "box", box(*(MID_CORNER - 0.0005), *(MID_CORNER + 0.0005))),
}


@pytest.mark.parametrize("name", sorted(THIN))
def test_thin_obstacle_at_a_turning_corner(name: str) -> None:
    ob = THIN[name]
    checker = CollisionChecker(open_world(ob), FP)
    for pose in (START, END):  # both ends of the step are clear by millimetres
        assert not checker.collides(pose)
        assert ob.distance(FP.polygon_at(pose)) > 0.003
    dense = [ob.distance(FP.polygon_at(arc(*START, f * DS, f * DYAW))) <= 0.0
             for f in np.linspace(0.0, 1.0, 101)]
    assert any(dense)  # yet the corner passes through it
    assert checker.sweep_collides(START, DS, DYAW)
    assert checker.item_names(checker.sweep_items(START, DS, DYAW)) == {name}
    assert not checker.sweep_collides(START, 0.4 * DS, 0.4 * DYAW)  # not reached yet
    assert not checker.sweep_collides(START, -DS, -DYAW)  # backing away misses


def drive(world: World, steps: int) -> tuple[list[np.ndarray], list[tuple[int, Contact]]]:
    """Full speed, full left steering, one physics step per call: poses and contacts."""
    sim = Simulator(world, PROFILE, SimOptions(noise="none"))
    sim.reset(0)
    poses = [sim.true_pose.as_array()]
    contacts = []
    for k in range(steps):
        _, info = sim.step(SteerCommand(PROFILE.max_speed_mps, 1.0), DT)
        poses.append(info.true_pose.as_array())
        contacts.extend((k, c) for c in info.contacts)
    return poses, contacts


def test_simulator_stops_at_a_thin_pole_passed_between_steps() -> None:
    poses, contacts = drive(open_world(), 250)
    k = 220  # at full speed and steering by now
    p0, p1 = poses[k], poses[k + 1]
    ds = math.hypot(*(p1[:2] - p0[:2]))
    assert ds == pytest.approx(DS, rel=1e-3) and not contacts
    dyaw = (p1[2] - p0[2] + math.pi) % (2 * math.pi) - math.pi
    spot = corner_at(arc(*p0, ds / 2, dyaw / 2), FRONT_RIGHT)
    pole = Obstacle("pole", "circle", Point(*spot), 0.0005)
    for p in (p0, p1):
        assert pole.distance(FP.polygon_at(p)) > 0.003  # end poses alone never see it
    poses, contacts = drive(open_world(pole), 250)
    assert [(k_, c.obstacle, c.kind) for k_, c in contacts][:1] == [(k, "pole", "circle")]
    c = contacts[0][1]
    assert k * DT < c.time_s < (k + 1) * DT
    assert math.dist(c.point, spot) < 0.002
    stop = poses[k + 1]
    assert 0.0 < pole.distance(FP.polygon_at(stop)) < 1e-4  # last collision-free fraction
    assert all(pole.distance(FP.polygon_at(p)) > 0.0 for p in poses)  # never through it


def test_pedestrian_crossing_a_corner_between_steps() -> None:
    # A 1 cm ball at 4 m/s cuts the standing robot's front-left corner in one step.
    corner = np.array([FP.front_m, FP.width_m / 2.0])
    d = np.array([1.0, -1.0]) / math.sqrt(2.0)
    cut = corner - 0.003  # the path passes 4 mm inside the corner
    speed, r = 4.0, 0.005
    a = tuple(cut - 0.5 * speed * DT * d)
    walker = Agent("ball", (a, tuple(cut + 5.0 * d)), speed, r)
    world = open_world(agents=(walker,))
    checker = CollisionChecker(world, FP)
    for t in (0.0, DT):
        assert not checker.collides(START, t)
        centre = Point(walker.position(t))
        assert centre.distance(FP.polygon_at(START)) > r + 0.005
    sim = Simulator(world, PROFILE, SimOptions(noise="none", agents_yield=False))
    sim.reset(0)
    _, info = sim.step(Twist(0.0, 0.0), DT)
    # it first touches the left side, when its centre is r from it
    t_touch = (a[1] - corner[1] - r) / (speed * -d[1])
    (c,) = info.contacts
    assert (c.obstacle, c.kind, c.robot_side) == ("ball", "agent", "left")
    assert t_touch - 0.5e-3 < c.time_s <= t_touch  # early by at most agent_sweep_tol_m
    assert c.point[1] == pytest.approx(corner[1])
    assert c.point[0] == pytest.approx(walker.position(t_touch)[0], abs=2e-3)


def test_agent_walking_into_the_stopped_robot_within_the_step() -> None:
    # The robot stops on a wall within a step; a 2 mm ball then cuts its rear-left corner
    # before the step ends and is gone by the next one.
    wall = Obstacle("wall", "wall", box(FP.front_m + 0.004, -1.0, FP.front_m + 0.1, 1.0))

    def run(world: World) -> tuple[int, SimInfo, np.ndarray]:
        sim = Simulator(world, PROFILE, SimOptions(noise="none", agents_yield=False))
        sim.reset(0)
        for k in range(30):
            _, info = sim.step(Twist(1.0, 0.0), DT)
            if info.contacts:
                return k, info, sim.true_pose.as_array()
        raise AssertionError("no contact")

    k, info, stop = run(open_world(wall))
    (c,) = info.contacts
    assert c.obstacle == "wall" and (k + 1) * DT - c.time_s > 0.004
    t_cross = 0.5 * (c.time_s + (k + 1) * DT)
    corner = corner_at(tuple(stop), (-FP.rear_m, FP.width_m / 2.0))
    d = np.array([1.0, 1.0]) / math.sqrt(2.0)  # in behind the robot, out past its left side
    cut = corner + np.array([0.002, -0.002])
    speed, lead = 4.0, 0.1
    ball = Agent("ball", (tuple(cut - lead * d), tuple(cut + 5.0 * d)), speed, 0.001,
                 start_delay_s=t_cross - lead / speed)
    for t in (k * DT, (k + 1) * DT):  # clear of the robot at both ends of the step
        assert Point(ball.position(t)).distance(FP.polygon_at(stop)) > 0.003
    k2, info, stop2 = run(open_world(wall, agents=(ball,)))
    assert k2 == k and np.array_equal(stop2, stop)
    got = {c.obstacle: c for c in info.contacts}
    assert got.keys() == {"wall", "ball"}
    assert got["ball"].kind == "agent" and got["ball"].robot_side in ("back", "left")


# Property: the swept test against dense sampling of the arc ------------------------------
LOT = make_lot()
STATIC = CollisionChecker(LOT, FP)
SWEPT = CollisionChecker(make_lot(with_agent=True), FP)
WALKER_R = SWEPT.world.agents[0].radius_m
SAMPLES = 1500


def grown(margin: float) -> CollisionChecker:
    fp = Footprint(FP.length_m + 2 * margin, FP.width_m + 2 * margin, FP.rear_m + margin)
    return CollisionChecker(LOT, fp)


def agent_gap(poses: np.ndarray, centres: np.ndarray, fp: Footprint) -> np.ndarray:
    """Exact distance from each pose's footprint to an agent centre."""
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    dx, dy = centres[:, 0] - poses[:, 0], centres[:, 1] - poses[:, 1]
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    ex = np.maximum.reduce([-fp.rear_m - lx, np.zeros_like(lx), lx - fp.front_m])
    ey = np.maximum(np.abs(ly) - fp.width_m / 2, 0.0)
    return np.hypot(ex, ey)


def boundary_point(edge: int, e: float) -> tuple[np.ndarray, np.ndarray]:
    """A point of the footprint's boundary in base_link, and its outward normal."""
    corners = FP.corners()
    p0, p1 = corners[edge], corners[(edge + 1) % 4]
    d = (p1 - p0) / np.hypot(*(p1 - p0))
    return p0 + e * (p1 - p0), np.array([d[1], -d[0]])


def lot_point(k: int, t: float) -> np.ndarray:
    """A point on static item k of the lot: along edge k, or round circle k."""
    segs, circles = LOT.segments, LOT.circles
    if k < len(segs):
        return segs[k, :2] + t * (segs[k, 2:] - segs[k, :2])
    cx, cy, r = circles[k - len(segs)]
    return np.array([cx + r * math.cos(2 * math.pi * t), cy + r * math.sin(2 * math.pi * t)])


@settings(max_examples=100, deadline=None)
@given(st.integers(0, len(LOT.segments) + len(LOT.circles) - 1), st.floats(0.0, 1.0),
       st.integers(0, 3), st.floats(0.0, 1.0), st.floats(-math.pi, math.pi),
       st.floats(0.0, 1.0), st.sampled_from([0.03, 0.3, 1.5]), st.floats(-1.0, 1.0),
       st.floats(-1.0, 1.0), st.floats(-0.02, 0.02), st.floats(-0.02, 0.02),
       st.integers(0, 3), st.floats(0.0, 1.0), st.floats(-0.02, 0.05),
       st.floats(-0.5, 0.5), st.floats(-0.5, 0.5))
def test_sweep_is_conservative_and_tight(k: int, t: float, edge: int, e: float, yaw: float,
                                         f: float, scale: float, a: float, b: float,
                                         ox: float, oy: float, agent_edge: int, ae: float,
                                         agent_gap_m: float, ax: float, ay: float) -> None:
    # Built round a near contact: at fraction f of the motion a footprint boundary point
    # lies within 2 cm of a point of the lot, and the walker about that near another.
    ds, dyaw = scale * a, 2.0 * scale * b  # physics-step sized, long, and beyond pi/2
    body, _ = boundary_point(edge, e)
    c, s = math.cos(yaw), math.sin(yaw)
    target = lot_point(k, t) + np.array([ox, oy])
    at = (target[0] - c * body[0] + s * body[1], target[1] - s * body[0] - c * body[1], yaw)
    x, y, yaw0 = arc(*at, -f * ds, -f * dyaw)
    pose = np.array([x, y, yaw0])
    body, normal = boundary_point(agent_edge, ae)
    centre = body + (WALKER_R + agent_gap_m * scale) * normal
    move = np.array([ax, ay]) * scale
    a0 = np.array([[at[0] + c * centre[0] - s * centre[1] - f * move[0],
                    at[1] + s * centre[0] + c * centre[1] - f * move[1], WALKER_R]])
    a1 = a0 + np.array([[move[0], move[1], 0.0]])
    got = SWEPT.item_names(SWEPT.sweep_items(pose, ds, dyaw, a0, a1))
    fs = np.linspace(0.0, 1.0, SAMPLES + 1)
    poses = np.array([arc(x, y, yaw0, g * ds, g * dyaw) for g in fs])
    centres = a0[0, :2] + fs[:, None] * move
    dense = set().union(*(STATIC.hit_names(p) for p in poses))
    if (agent_gap(poses, centres, FP) <= WALKER_R).any():
        dense.add("walker")
    assert dense <= got  # conservative: whatever a sample touches, the sweep touches
    reach = abs(ds) + abs(dyaw) * FP.circumscribed_radius_base_m
    # Tight to the samples' spacing plus the agents' tolerance; a walker part's midpoint and
    # grown radius may add up to one tolerance more on a turn in place (a known slack).
    margin = (reach + float(np.hypot(*move))) / SAMPLES + 2.0 * SWEPT.agent_tol_m
    near = set().union(*(grown(margin).hit_names(p) for p in poses)) if got else set()
    if (agent_gap(poses, centres, FP) <= WALKER_R + margin).any():
        near.add("walker")
    assert got <= near  # tight: every swept contact is within a sample's reach of one


@settings(max_examples=150, deadline=None)
@given(st.floats(-math.pi, math.pi), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0),
       st.integers(0, 3), st.floats(0.0, 1.0), st.floats(1e-6, 1e-3), st.booleans())
def test_sweep_finds_a_pole_anywhere_on_a_corner_path(yaw: float, a: float, b: float,
                                                     corner: int, f: float, r: float,
                                                     square: bool) -> None:
    # A pole (or a square post) over one corner at one instant of a physics-step sized
    # motion: the sweep finds it however thin and wherever on the corner's path it stands.
    ds, dyaw = DS * a, 2.0 * DYAW * b
    pose = (0.0, 0.0, yaw)
    at = arc(*pose, f * ds, f * dyaw)
    spot = corner_at(at, tuple(FP.corners()[corner]))
    out = spot - np.array(at[:2])  # base_link to the corner points out of the footprint
    spot = spot + 0.5 * r * out / np.hypot(*out)
    ob = (Obstacle("pole", "box", box(*(spot - r), *(spot + r))) if square
          else Obstacle("pole", "circle", Point(*spot), r))
    checker = CollisionChecker(open_world(ob), FP)
    assert checker.collides(at)
    assert checker.sweep_collides(pose, ds, dyaw)
