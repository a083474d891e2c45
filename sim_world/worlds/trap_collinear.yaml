name: trap_collinear
description: >-
  Local minimum of the paper's Fig. 3: start, obstacle and goal on one line (x = 0), the robot
  facing the goal, so the classic APF's attraction and repulsion are collinear and cancel. The
  obstacle is a disc with a 2 m wall square to the line on its near side: a disc alone lets the
  classic APF slide off sideways (the three cones see it asymmetrically as the robot turns),
  the flat face holds the forces collinear, and classic and modified APF stop in front of it.
start: {x: 0.0, y: 0.0, yaw: 1.5707963267948966}
goal: {x: 0.0, y: 8.0, tolerance: 0.3}
time_limit: 60.0
bounds: {x_min: -5.0, x_max: 5.0, y_min: -2.0, y_max: 11.0}
obstacles:
  - {shape: circle, center: [0.0, 4.0], radius: 0.5}
  - {shape: segment, points: [[-1.0, 3.5], [1.0, 3.5]], thickness: 0.1}
