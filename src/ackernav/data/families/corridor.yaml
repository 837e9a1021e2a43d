# Indoor corridors with doors 0.9-1.2 m into side rooms and clutter along the walls.
name: corridor
generator: corridor
description: straight corridor 1.8-3.0 m wide, 12-30 m long, doors 0.9-1.2 m into rooms,
  boxes and bins against its walls
corridor_length_m: [12.0, 30.0]
corridor_width_m: [1.8, 3.0]
doors_per_side: [0, 4]
door_width_m: [0.9, 1.2]
room_depth_m: [2.5, 5.0]
clutter: [0, 4]
clutter_size_m: [0.3, 0.8]
wall_thickness_m: [0.1, 0.2]
start_yaw_deg: [-10.0, 10.0]
robot_clearance_m: 0.42
