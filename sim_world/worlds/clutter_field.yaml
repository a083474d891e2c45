name: clutter_field
description: >-
  A cluttered field of 30 discs and convex polygons in a walled 12 m x 12 m square, start and goal
  at opposite corners; generate_world(seed=4, density=0.12, size_range=(0.25, 0.6), area=(12, 12)),
  rounded to mm.
start: {x: 0.5, y: 0.5, yaw: 0.785}
goal: {x: 11.5, y: 11.5, tolerance: 0.3}
time_limit: 240.0
bounds: {x_min: 0.0, x_max: 12.0, y_min: 0.0, y_max: 12.0, walls: true}
obstacles:
  - {shape: circle, center: [6.136, 11.715], radius: 0.58}
  - {shape: circle, center: [4.518, 9.623], radius: 0.463}
  - {shape: circle, center: [6.527, 10.827], radius: 0.555}
  - {shape: circle, center: [9.467, 11.81], radius: 0.401}
  - {shape: polygon, points: [[11.109, 2.72], [10.614, 2.381], [11.094, 1.546], [11.735, 2.076]]}
  - {shape: circle, center: [11.503, 4.199], radius: 0.425}
  - {shape: polygon, points: [[8.036, 11.535], [7.687, 11.702], [7.267, 11.338], [7.441, 10.918],
    [7.877, 10.877]]}
  - {shape: circle, center: [9.248, 2.289], radius: 0.492}
  - {shape: polygon, points: [[2.219, 2.992], [1.792, 2.932], [2.319, 2.393]]}
  - {shape: circle, center: [9.843, 3.311], radius: 0.438}
  - {shape: circle, center: [11.669, 5.154], radius: 0.372}
  - {shape: circle, center: [10.838, 4.74], radius: 0.585}
  - {shape: polygon, points: [[1.663, 5.086], [1.198, 5.231], [0.76, 4.656], [1.019, 4.248],
    [1.433, 4.193], [1.82, 4.662]]}
  - {shape: polygon, points: [[8.609, 6.5], [8.27, 6.563], [8.127, 6.305], [8.393, 6.046], [8.655,
    6.215]]}
  - {shape: circle, center: [0.761, 2.702], radius: 0.466}
  - {shape: polygon, points: [[5.973, 1.676], [5.39, 1.311], [6.104, 1.155]]}
  - {shape: polygon, points: [[4.251, 9.377], [3.656, 9.507], [3.384, 8.993], [3.833, 8.572],
    [4.364, 9.053]]}
  - {shape: circle, center: [9.859, 7.574], radius: 0.534}
  - {shape: circle, center: [6.022, 10.781], radius: 0.35}
  - {shape: polygon, points: [[10.437, 4.459], [9.797, 4.314], [9.914, 3.745], [10.421, 3.724]]}
  - {shape: circle, center: [7.607, 9.249], radius: 0.374}
  - {shape: circle, center: [1.019, 11.278], radius: 0.526}
  - {shape: polygon, points: [[2.596, 6.98], [2.223, 6.254], [3.346, 6.25]]}
  - {shape: circle, center: [11.158, 9.282], radius: 0.385}
  - {shape: polygon, points: [[1.274, 11.322], [0.799, 11.625], [0.372, 11.407], [0.361, 10.811],
    [0.676, 10.591], [1.157, 10.718]]}
  - {shape: polygon, points: [[3.496, 6.111], [3.004, 5.8], [3.224, 5.403], [3.596, 5.436]]}
  - {shape: polygon, points: [[0.57, 8.463], [0.383, 8.578], [-0.217, 8.245], [-0.21, 7.992],
    [0.332, 7.673], [0.608, 7.844]]}
  - {shape: polygon, points: [[9.343, 1.816], [8.721, 1.94], [8.445, 1.412], [8.66, 1.061], [9.21,
    1.037], [9.465, 1.527]]}
  - {shape: polygon, points: [[10.087, 3.147], [9.486, 2.964], [9.635, 2.264], [10.365, 2.514]]}
  - {shape: polygon, points: [[10.693, 3.653], [10.173, 3.419], [10.502, 3.227]]}
