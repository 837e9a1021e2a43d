# Hokuyo UTM-30LX, the thesis's real sensor (Hokuyo UTM-30LX datasheet; thesis section 4.2).
name: utm30lx
description: Hokuyo UTM-30LX (270 deg, 1081 beams, 40 Hz, 0.1-30 m)
angle_min_rad: -2.356194
angle_max_rad: 2.356194
angle_increment_rad: 0.0043633
beams: 1081
scan_period_s: 0.025
range_min_m: 0.1
range_max_m: 30.0
