# Offices: rooms in a row joined by doors 0.9-1.2 m, furniture along the walls.
name: office
generator: office
description: 2-4 rooms 5-9 x 4-8 m in a row, each joined to the next by a 0.9-1.2 m door,
  furniture against the walls
rooms: [2, 4]
room_length_m: [5.0, 9.0]
room_width_m: [4.0, 8.0]
door_width_m: [0.9, 1.2]
door_shift_m: [-1.5, 1.5]
furniture_per_room: [0, 3]
furniture_size_m: [0.5, 2.0]
wall_thickness_m: [0.1, 0.2]
turn_radius_m: 1.6
door_run_m: 1.2
start_yaw_deg: [-10.0, 10.0]
robot_clearance_m: 0.42
