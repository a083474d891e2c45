"""The world's true obstacles as the planner's comparison modes read them (no sensing).

``PlannerConfig.obstacle_source: map`` and ``escape_source: map`` replace what the range
sensors gave with the truth, to measure what the sensed map costs. :class:`TrueObstacles` is
the object ``PlannerStep(truth=...)`` takes.
"""

import numpy as np

from sim_world import geometry
from sim_world.world import extent, obstacles_at


def true_obstacle_points(world, position, t):
    """Return the closest point of each of the world's obstacles at time ``t``.

    The bounds walls are among ``world.obstacles`` (``load_world`` and ``generate_world`` put
    them there), so each wall gives one point, as every other obstacle does.
    """
    obstacles = obstacles_at(world.obstacles, t)
    points = [geometry.closest_point(tuple(position), o) for o in obstacles]
    return np.array(points, dtype=float).reshape(-1, 2)


def true_surface_points(obstacles, spacing=0.05):
    """Return grid points (every ``spacing``) within ``spacing / 2`` of the obstacles' surfaces.

    The escape's stand-in for a perfect map (``PlannerConfig.escape_source: map``): the path
    is searched from points as the sensed map gives them, here placed where the surfaces are.
    """
    chunks = [np.zeros((0, 2))]
    for obstacle in obstacles:
        x_min, x_max, y_min, y_max = extent(obstacle)
        xs = np.arange(x_min - spacing, x_max + 1.5 * spacing, spacing)
        ys = np.arange(y_min - spacing, y_max + 1.5 * spacing, spacing)
        grid_x, grid_y = np.meshgrid(xs, ys)
        points = np.column_stack([grid_x.ravel(), grid_y.ravel()])
        near = np.abs(geometry.signed_distances(points, obstacle)) <= 0.5 * spacing
        chunks.append(points[near])
    return np.concatenate(chunks)


class TrueObstacles:
    """The true obstacles of ``world``: nearest points and surface points at a time ``t``."""

    def __init__(self, world):
        """Hold ``world`` (its bounds walls are among ``world.obstacles``)."""
        self.world = world
        self._surface = None   # (static surface points, movers)

    def nearest_points(self, position, t):
        """Return the closest point of each obstacle at ``t`` (:func:`true_obstacle_points`)."""
        return true_obstacle_points(self.world, position, t)

    def surface_points(self, t):
        """Return the surface points of every obstacle at ``t``, the static ones computed once."""
        if self._surface is None:
            obstacles = self.world.obstacles
            self._surface = (true_surface_points([o for o in obstacles if o.motion is None]),
                             [o for o in obstacles if o.motion is not None])
        static, movers = self._surface
        return np.concatenate([static, true_surface_points(obstacles_at(movers, t))])
