name: trap_gnron
description: >-
  GNRON (goal non-reachable with obstacle nearby, the paper's Fig. 4): the goal lies 0.45 m in
  front of a wall, well inside its influence distance, so the classic repulsion holds the robot
  short of the goal.
start: {x: 0.0, y: 0.0, yaw: 1.5707963267948966}
goal: {x: 0.0, y: 6.0, tolerance: 0.3}
time_limit: 60.0
bounds: {x_min: -5.0, x_max: 5.0, y_min: -2.0, y_max: 9.0}
obstacles:
  - {shape: polygon, points: [[-1.5, 6.45], [1.5, 6.45], [1.5, 6.95], [-1.5, 6.95]]}
