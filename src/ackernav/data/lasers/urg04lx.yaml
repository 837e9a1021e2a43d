# Hokuyo URG-04LX, the thesis's CoppeliaSim model (CoppeliaSim's Hokuyo URG-04LX model, thesis
# section 4.3; Hokuyo URG-04LX datasheet).
name: urg04lx
description: Hokuyo URG-04LX (about 240 deg, 682 beams, 10 Hz, 0.02-5.6 m)
angle_min_rad: -2.0862
angle_max_rad: 2.0923
angle_increment_rad: 0.0061359
beams: 682
scan_period_s: 0.1
range_min_m: 0.02
range_max_m: 5.6
