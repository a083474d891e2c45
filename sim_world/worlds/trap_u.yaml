name: trap_u
description: >-
  U-shaped obstacle of the paper's Fig. 5: a 3 m wide, 3 m deep U open toward the start, the
  goal straight behind its closed end; the potential field has a minimum inside the U.
start: {x: 0.0, y: 0.0, yaw: 1.5707963267948966}
goal: {x: 0.0, y: 9.0, tolerance: 0.3}
time_limit: 90.0
bounds: {x_min: -6.0, x_max: 6.0, y_min: -2.0, y_max: 12.0}
obstacles:
  - {shape: segment, points: [[-1.5, 3.0], [-1.5, 6.0]], thickness: 0.1}
  - {shape: segment, points: [[1.5, 3.0], [1.5, 6.0]], thickness: 0.1}
  - {shape: segment, points: [[-1.5, 6.0], [1.5, 6.0]], thickness: 0.1}
