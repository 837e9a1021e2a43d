"""Outdoor areas: buildings and trees inside the area, start and goal apart in free space."""

from __future__ import annotations

import math

from ackernav.robot.profile import load_profile
from ackernav.world.generate import generate_scene


def test_areas_poses_and_counts() -> None:
    fp = load_profile("hunter2").footprint
    for seed in range(10):
        w = generate_scene("outdoor", seed)
        f = w.metadata["factors"]
        r = w.route("main")
        assert math.hypot(r.goal.x - r.start.x, r.goal.y - r.start.y) >= 15.0
        for pose in (r.start, r.goal):
            poly = fp.polygon_at(pose.as_array())
            assert w.is_free(poly, clearance_m=0.49)
        trees = [o for o in w.obstacles if o.is_circle]
        assert len(trees) == f["trees"] <= 50
        assert all(0.15 <= t.radius_m <= 0.5 for t in trees)
        assert 1 <= f["buildings"] <= 5
