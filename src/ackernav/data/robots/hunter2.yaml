# AgileX Hunter 2.0, figures from the AgileX Hunter 2.0 user manual (spec sheet), its CAN
# protocol V2 sheet and the hunter_ros2 driver. base_link = rear-axle midpoint on the ground.
name: hunter2
description: AgileX Hunter 2.0 (spec sheet figures; central steering limit binds)
wheelbase_m: 0.650
track_m: 0.605
wheel_radius_m: 0.165
tyre_width_m: 0.140
front_overhang_m: 0.165
rear_overhang_m: 0.165
length_m: 0.980
width_m: 0.745
height_m: 0.380
mass_kg: 72.0
max_central_steer_rad: 0.461     # max_steer_angle_central in hunter_ros2
max_inner_steer_rad: 0.576       # CAN range +-576 mrad
max_speed_mps: 1.5               # CAN valid range
command_timeout_s: 0.5           # 0x111 timeout
laser_mount:                     # thesis 4.2: (0.216, 0, 0.305) from the body centre
  x_m: 0.541
  y_m: 0.0
  z_m: 0.305
  yaw_rad: 0.0
actuators:                       # not published by AgileX: docs/conventions.md assumptions
  max_steer_rate_radps: 1.0
  steer_time_constant_s: 0.1
  max_accel_mps2: 1.0
