image: lab_236_slam.pgm
mode: trinary
resolution: 0.05
origin: [-2.024100704044725, -3.0271878821749545, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
