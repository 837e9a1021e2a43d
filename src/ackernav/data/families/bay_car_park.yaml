# Car parks of perpendicular (90 deg) and angled (60, 45 deg) bays with parked neighbours and
# free bays. The free bays are slots whose frame has x across the bay and +y from its back to
# the aisle; metadata.factors.layout says they are bays. docs/scenes.md.
name: bay_car_park
generator: bays
description: rows of 1.0-1.3 x 1.8-2.6 m bays, perpendicular or at 60 or 45 deg, along a
  2.6-5.0 m aisle, 0-3 free bays a row, mixed neighbours, back wall or none
layout: {perpendicular: 1, angled_60: 1, angled_45: 1}
rows: {right: 1, left: 1, both: 1}
target_side: {right: 1, left: 1}
aisle_width_m: [2.6, 5.0]
bay_width_m: [1.0, 1.3]
bay_depth_m: [1.8, 2.6]
bays_per_row: [4, 10]
free_bays: [0, 3]
neighbours: {car: 4, van: 1, short_box: 1, motorbike: 1, bin: 1, pillar: 1}
kerb_offset_m: [0.0, 0.3]
side_margin_m: [0.05, 0.2]
max_protrusion_m: 0.2
kerb: {wall: 2, none: 1}
kerb_thickness_m: [0.1, 0.2]
row_shift_m: [-1.5, 1.5]
start_along_m: [-3.0, 1.0]
start_yaw_deg: [-10.0, 10.0]
start_margin_m: 0.35
