# Parameters of the ackernav ROS 2 node (ROS 2 parameters-file layout, as
# `--ros-args --params-file` reads it). Start it with
#   pip install 'ackernav[ros2]'    (or source a ROS 2 Jazzy/Humble setup.bash)
#   ackernav ros2 node config/ros2_node.yaml
# Every key is optional except one of scene / map_file; unknown keys, wrong types and
# out-of-range values are errors naming this file and the key (see docs/real_robot.md).
ackernav:
  ros__parameters:
    # Mission
    profile: hunter2              # robot profile name or YAML (laser_mount comes from here)
    scene: etsi_corridor          # built-in scene or scene file: map, parking rows, aisle goal
    # map_file: lab.yaml          # or a Nav2 map (goals only: parking needs a scene)
    initial_pose: [1.7, 3.45, 0.0] # x, y, yaw of base_link in the map at start-up
    pose_source: amcl             # amcl | odometry
    controller: rpp               # rpp | mppi
    desired_linear_vel: 0.3       # m/s, the thesis's navigation speed
    inflation_radius_m: 0.5       # the thesis's inflation
    park_side: right              # side for /park requests given as x,y,yaw,length,depth
    park_method: planned          # planned (ours) | scripted (thesis)
    max_time_s: 300.0             # wall-clock seconds per request
    seed: 0
    warm_up: true                 # compile the kernels before accepting requests
    # Topics (hunter_ros2: /cmd_vel in, /odom out; urg_node: /scan)
    scan_topic: /scan
    odom_topic: /odom
    tf_topic: /tf
    tf_static_topic: /tf_static
    cmd_vel_topic: /cmd_vel
    plan_topic: /plan
    amcl_pose_topic: /amcl_pose
    goal_topic: /goal_pose        # geometry_msgs/PoseStamped, RViz's "2D Goal Pose"
    park_topic: /park             # std_msgs/String: right | left | slot name | x,y,yaw,length,depth
    status_topic: /ackernav/status  # std_msgs/String (latched): state, summaries, errors as JSON
    map_to_odom_topic: /ackernav/map_to_odom  # map -> odom as TransformStamped without tf2_msgs
    # Frames: urg_node's laser_frame_id and the static transform base_link -> laser_link
    map_frame_id: map
    odom_frame_id: odom
    base_frame_id: base_link
    laser_frame_id: laser_link
    mount_tolerance_m: 0.02       # tf mount vs the profile's laser_mount
    mount_tolerance_rad: 0.02
    command_period_s: 0.05        # /cmd_vel period (20 Hz, wall clock)
    command_hold_s: 0.1           # a command is repeated this long past its step, then zero
    max_catch_up_s: 0.25          # late steps catch up on the schedule up to this much
    zero_tail_s: 0.5              # zero commands after a mission before /cmd_vel goes quiet
    graph_check_period_s: 1.0     # topic types checked this often
    flush_timeout_s: 0.2          # wait for the last zero command's acks on stop
    wait_for_odom_s: 5.0
