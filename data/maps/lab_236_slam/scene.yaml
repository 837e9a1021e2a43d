# The lab as a user would simulate it: the Nav2 map their robot made of it (SLAM, in the
# frame of the mapping drive's first pose) plus boxes and walkers that are not on the map.
name: lab_236_slam
description: lab 2.3.6 from its SLAM map (raster walls), boxes in room A and the corridor, walkers in both rooms
raster_walls:
  map: lab_236_slam.yaml
obstacles:
  - {type: box, name: corridor_box, center: [2.0, 12.0], size_m: [0.5, 0.5]}
  - {type: box, name: room_box, center: [2.2, 1.4], size_m: [0.4, 0.4]}
agents:
  - {name: walker, path: [[5.0, 19.0], [5.0, 22.5]], speed_mps: 0.6, radius_m: 0.3}
  - {name: visitor, path: [[4.6, -1.2], [4.6, 2.4]], speed_mps: 0.5, radius_m: 0.3}
start: [0.0, 0.0, 0.0]
goals:
  room_a_desk: [3.0, 3.5, 1.5707963267948966]
  room_b: [0.5, 24.0, 3.141592653589793]
routes:
  lab_route:
    start: [0.0, 0.0, 0.0]
    goal: [0.5, 24.0, 3.141592653589793]
    waypoints: [[2.5, 0.0, 1.5707963267948966], [2.5, 24.0, 3.141592653589793]]
    description: room A, the corridor past the box, room B (the built-in lab_route in the map frame)
