# Outdoor areas with buildings and trees; start and goal anywhere in free space.
name: outdoor
generator: outdoor
description: open area 30-60 x 25-45 m with 1-5 buildings and 10-50 trees, start and goal
  drawn in free space at least 15 m apart
area_length_m: [30.0, 60.0]
area_width_m: [25.0, 45.0]
buildings: [1, 5]
building_size_m: [5.0, 18.0]
building_yaw_deg: [-30.0, 30.0]
trees: [10, 50]
tree_radius_m: [0.15, 0.5]
tree_spacing_m: [1.0, 3.0]
min_route_m: 15.0
start_yaw_deg: [-180.0, 180.0]
pose_clearance_m: 0.5
robot_clearance_m: 0.7
