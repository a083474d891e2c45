name: paper_dynamic
description: >-
  Dynamic environment after the paper's Fig. 11: from (0, 0) to (8, 14) among static discs and
  polygons, with three discs moving across the straight line from start to goal.
start: {x: 0.0, y: 0.0, yaw: 1.0}
goal: {x: 8.0, y: 14.0, tolerance: 0.3}
time_limit: 150.0
bounds: {x_min: -2.0, x_max: 11.0, y_min: -2.0, y_max: 16.0}
obstacles:
  - {shape: circle, center: [3.0, 5.0], radius: 0.6}
  - {shape: polygon, points: [[5.5, 9.0], [6.5, 9.0], [6.5, 10.0], [5.5, 10.0]]}
  - {shape: polygon, points: [[1.5, 9.0], [3.0, 9.0], [2.2, 10.5]]}
  - {shape: polygon, points: [[8.5, 6.0], [10.0, 6.0], [10.0, 8.5], [9.5, 8.5], [9.5, 6.5],
                              [8.5, 6.5]]}
  - {shape: circle, center: [-1.0, 3.5], radius: 0.4,
     motion: {waypoints: [[-1.0, 3.5], [4.0, 3.5]], speed: 0.4, loop: false}}
  - {shape: circle, center: [1.5, 7.0], radius: 0.45,
     motion: {waypoints: [[1.5, 7.0], [6.5, 7.0]], speed: 0.5, loop: false}}
  - {shape: circle, center: [7.0, 10.5], radius: 0.35,
     motion: {waypoints: [[7.0, 10.5], [7.0, 13.5], [5.5, 12.0]], speed: 0.3, loop: true}}
