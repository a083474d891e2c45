name: corridor
description: >-
  A narrow corridor: two 6 m walls 1.0 m apart (0.9 m free between their faces, 0.25 m each side
  of the 0.4 m robot), a funnel at the entry, the goal just past the exit and off the axis.
start: {x: 0.0, y: 0.0, yaw: 0.0}
goal: {x: 10.0, y: 0.8, tolerance: 0.3}
time_limit: 60.0
bounds: {x_min: -1.5, x_max: 11.5, y_min: -3.0, y_max: 3.0, walls: true}
obstacles:
  - {shape: segment, points: [[3.0, -0.5], [9.0, -0.5]], thickness: 0.1}
  - {shape: segment, points: [[3.0, 0.5], [9.0, 0.5]], thickness: 0.1}
  - {shape: segment, points: [[1.5, -2.0], [3.0, -0.5]], thickness: 0.1}
  - {shape: segment, points: [[1.5, 2.0], [3.0, 0.5]], thickness: 0.1}
