# The passenger car of TPCAP (Trajectory Planning Competition for Automated Parking, IEEE
# ITSC 2022): body figures from the competition's published vehicle (wheelbase 2.8 m, front
# overhang 0.96 m, rear overhang 0.929 m, width 1.942 m); limits as the published follow-up
# work uses them (steering 0.7 rad, 2.5 m/s, 1.0 m/s^2, steering rate 0.5 rad/s).
# base_link = rear-axle midpoint on the ground. Not given by TPCAP, typical of a compact
# car and read by no planner: track, wheels, height, mass, the inner-wheel limit (set so
# the central limit binds) and the laser mount (front bumper centre).
name: tpcap_car
description: TPCAP benchmark car (4.689 m x 1.942 m, R_min 3.32 m; central steering limit binds)
wheelbase_m: 2.800
track_m: 1.600
wheel_radius_m: 0.320
tyre_width_m: 0.205
front_overhang_m: 0.960
rear_overhang_m: 0.929
length_m: 4.689
width_m: 1.942
height_m: 1.500
mass_kg: 1500.0
max_central_steer_rad: 0.700
max_inner_steer_rad: 0.900
max_speed_mps: 2.5
command_timeout_s: 0.5
laser_mount:
  x_m: 3.700
  y_m: 0.0
  z_m: 0.500
  yaw_rad: 0.0
actuators:
  max_steer_rate_radps: 0.5
  steer_time_constant_s: 0.1
  max_accel_mps2: 1.0
