# A street: no kerb wall in most draws (only the parked objects are visible to the laser),
# no separators, cars and vans mostly, rows on both sides. docs/scenes.md.
name: street
generator: parallel
description: unmarked street, parked cars, vans, motorbikes and bins along the kerb (a kerb
  wall in a third of the draws), slots between them 1.45-2.6 m
rows: {both: 3, right: 1, left: 1}
aisle_width_m: [3.0, 5.0]
slot_length_m: [1.45, 2.6]
slot_depth_m: [0.8, 1.3]
free_slots: [0, 2]
neighbours_per_row: [3, 6]
neighbours: {car: 5, van: 2, short_box: 1, motorbike: 1, bin: 1}
neighbour_gap_m: [0.3, 0.9]
kerb_offset_m: [0.0, 0.3]
kerb: {none: 2, wall: 1}
separators: none
far_side: open
start_along_m: [-3.0, 1.0]
start_yaw_deg: [-10.0, 10.0]
