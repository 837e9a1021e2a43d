"""The simulated slot search's truth side: which scene slots the laser has swept past."""

from __future__ import annotations

import numpy as np

from ackernav.evaluation.detection import passed_slot
from ackernav.world import load_world


def test_a_slot_is_passed_once_the_side_laser_swept_its_far_end() -> None:
    world = load_world("public_parking")
    slot = next(s for s in world.slots if s.name == "right_1")
    far_end = slot.pose.x + slot.length_m / 2
    # The robot drives along +x in the aisle: passed when its base is 0.3 m short of the far
    # end or beyond it.
    assert not passed_slot(slot, np.array([far_end - 0.5, 4.3, 0.0]))
    assert passed_slot(slot, np.array([far_end - 0.2, 4.3, 0.0]))
    assert passed_slot(slot, np.array([far_end + 3.0, 4.3, 0.0]))
    # Driving the other way (facing -x) past it, it lies ahead: not passed.
    assert not passed_slot(slot, np.array([far_end + 3.0, 4.3, np.pi]))
