name: paper_static
description: >-
  Static environment of the paper's Fig. 10: from (0, 0) to (6, 14) past three discs, each of
  which blocks the straight line from start to goal.
start: {x: 0.0, y: 0.0, yaw: 1.0}
goal: {x: 6.0, y: 14.0, tolerance: 0.3}
time_limit: 120.0
bounds: {x_min: -2.0, x_max: 9.0, y_min: -2.0, y_max: 16.0}
obstacles:
  - {shape: circle, center: [2.0, 5.0], radius: 0.8}
  - {shape: circle, center: [4.2, 9.6], radius: 0.7}
  - {shape: circle, center: [5.3, 12.3], radius: 0.5}
