# lab_236 rebuilt from its exact 5 cm raster (ackernav map export lab_236): the walls are the
# map's cells, so the 0.95 m doors are 0.90 m; a box in the corridor and a walker in room B
# are added, as a user adds what their map does not have.
name: lab_236_exact_raster
description: lab 2.3.6 from its exact 5 cm raster (raster walls), a box in the corridor, a walker in room B
raster_walls: {map: lab_236_exact.yaml}
obstacles:
  - {type: box, name: corridor_box, center: [12.0, 5.0], size_m: [0.5, 0.5]}
agents:
  - {name: walker, path: [[22.0, 2.0], [25.5, 2.0]], speed_mps: 0.6}
routes:
  lab_route:
    start: [3.0, 7.0, -1.5707963267948966]
    goal: [27.0, 6.5, 1.5707963267948966]
    waypoints: [[3.0, 4.5, 0.0], [27.0, 4.5, 1.5707963267948966]]
    description: the built-in lab_route
