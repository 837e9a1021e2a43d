"""Bay car parks: perpendicular and angled bays, free bays empty and in range, neighbours
inside their bays, the bays behind the front line."""

from __future__ import annotations

import math

from shapely.geometry import Polygon

from ackernav.world.gen_bays import LAYOUTS
from ackernav.world.generate import generate_scene


def test_bays_are_valid_free_and_at_their_angle() -> None:
    layouts = set()
    free = 0
    for seed in range(30):
        w = generate_scene("bay_car_park", seed)
        f = w.metadata["factors"]
        layouts.add(f["layout"])
        assert f["bay_angle_deg"] == LAYOUTS[f["layout"]]
        half = f["aisle_width_m"] / 2
        for row in w.parking_rows:
            for s in row.slots:
                free += 1
                assert 1.0 <= s.length_m <= 1.3 and 1.8 <= s.depth_m <= 2.6
                # The bay's axis (+y of its frame) makes the layout's angle with the aisle.
                axis = s.pose.yaw + math.pi / 2
                angle = math.degrees(math.acos(abs(math.cos(axis))))
                assert abs(angle - f["bay_angle_deg"]) < 1e-6
                poly = s.polygon()
                ys = [y for _, y in poly.exterior.coords]
                if row.side == "right":
                    assert max(ys) <= -half + 1e-9 and s.pose.y < 0
                else:
                    assert min(ys) >= half - 1e-9 and s.pose.y > 0
                inner = poly.buffer(-1e-6)
                assert all(w.obstacles[k].distance(inner) > 0 for k in w.obstacles_near(inner))
        for ob in w.obstacles:
            if ob.kind == "parked" and isinstance(ob.geometry, Polygon):
                assert ob.geometry.is_valid and ob.geometry.area > 0.05
    assert layouts == set(LAYOUTS) and free > 15
