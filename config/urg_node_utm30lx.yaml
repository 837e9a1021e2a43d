# urg_node (ROS 2 Humble) for the thesis's Hokuyo UTM-30LX on USB, in ackernav's frames:
#   ros2 run urg_node urg_node_driver --ros-args --params-file config/urg_node_utm30lx.yaml
# 270 deg field of view (+-2.356194 rad), 1081 beams of 0.0043633 rad, 40 Hz, 0.1-30 m.
# For the URG-04LX use angle_min: -2.0862, angle_max: 2.0923 (about 240 deg, 10 Hz, 5.6 m).
urg_node:
  ros__parameters:
    serial_port: /dev/ttyACM0
    serial_baud: 115200          # ignored by USB-ACM devices, kept for completeness
    laser_frame_id: laser_link   # ackernav's laser_frame_id; the mount is the profile's
    angle_min: -2.356194
    angle_max: 2.356194
    publish_intensity: false
    publish_multiecho: false
    calibrate_time: false
