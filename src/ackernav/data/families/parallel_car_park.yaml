# Parallel car parks: every factor the issue names, over its whole range. Keys and their
# meaning: docs/scenes.md ("Generated scene families"). Lengths in metres, angles in degrees.
name: parallel_car_park
generator: parallel
description: parallel slots 1.45-2.6 x 0.8-1.3 m on one side or both of a 2.6-5.0 m aisle,
  kerb wall or none, separators or none, mixed neighbours at mixed kerb offsets
rows: {right: 1, left: 1, both: 1}
target_side: {right: 1, left: 1}
aisle_width_m: [2.6, 5.0]
slot_length_m: [1.45, 2.6]
slot_depth_m: [0.8, 1.3]
free_slots: [0, 3]
neighbours_per_row: [2, 6]
neighbours: {car: 3, van: 1, short_box: 1, motorbike: 1, bin: 1, pillar: 1}
neighbour_gap_m: [0.2, 0.8]
kerb_offset_m: [0.0, 0.3]
max_protrusion_m: 0.2
kerb: {wall: 1, none: 1}
kerb_thickness_m: [0.1, 0.2]
separators: {present: 1, none: 1}
separator_thickness_m: [0.05, 0.1]
separator_depth_fraction: [0.6, 1.0]
far_side: {wall: 1, open: 1}
row_shift_m: [-1.5, 1.5]
start_along_m: [-3.0, 1.0]
start_yaw_deg: [-10.0, 10.0]
start_margin_m: 0.35
car_length_m: [1.6, 2.1]
car_depth_m: [0.8, 0.95]
van_length_m: [2.2, 2.6]
van_depth_m: [0.95, 1.1]
short_box_length_m: [1.0, 1.3]
short_box_depth_m: [0.6, 0.9]
motorbike_length_m: [0.9, 1.1]
motorbike_depth_m: [0.3, 0.45]
bin_size_m: [0.5, 0.7]
pillar_diameter_m: [0.4, 0.6]
