"""The world's true obstacles as points: their outlines, and the nearest point of each.

:func:`outline_points` is the one rule by which an obstacle's outline becomes points, with two
samplings: ``'boundary'`` walks each boundary every ``spacing`` (what the report draws and
feeds the potential field), ``'grid'`` keeps the points of a ``spacing`` grid lying on the
surfaces (a perfect sensed map, as the planner's map gives points).

``PlannerConfig.obstacle_source: map`` and ``escape_source: map`` replace what the range
sensors gave with the truth, to measure what the sensed map costs. :class:`TrueObstacles` is
the object ``PlannerStep(truth=...)`` takes.
"""

import math

import numpy as np

from sim_world import geometry
from sim_world.world import extent, obstacles_at, segment_outline

#: The samplings of :func:`outline_points`.
SAMPLINGS = ('boundary', 'grid')


def true_obstacle_points(world, position, t):
    """Return the closest point of each of the world's obstacles at time ``t``.

    The bounds walls are among ``world.obstacles`` (``load_world`` and ``generate_world`` put
    them there), so each wall gives one point, as every other obstacle does.
    """
    obstacles = obstacles_at(world.obstacles, t)
    points = [geometry.closest_point(tuple(position), o) for o in obstacles]
    return np.array(points, dtype=float).reshape(-1, 2)


def outline_points(obstacles, spacing, sampling='boundary'):
    """Return points on the outlines of ``obstacles``, shape ``(N, 2)``, obstacle by obstacle.

    ``sampling='boundary'``: points every ``spacing`` along each boundary (a circle at least 8,
    evenly; a polygon or a capsule edge by edge from each corner; a zero-thickness segment its
    centre line, both ends included). ``sampling='grid'``: the points of a grid of pitch
    ``spacing`` over each obstacle's box lying within ``spacing / 2`` of its surface.
    """
    if sampling == 'boundary':
        chunks = [_boundary_points(obstacle, spacing) for obstacle in obstacles]
        return np.asarray([p for chunk in chunks for p in chunk], dtype=float).reshape(-1, 2)
    if sampling == 'grid':
        return np.concatenate([np.zeros((0, 2))]
                              + [_grid_points(obstacle, spacing) for obstacle in obstacles])
    raise ValueError(f'sampling: expected one of {", ".join(SAMPLINGS)}, got {sampling!r}')


def _boundary_points(obstacle, spacing):
    """Return the list of ``(x, y)`` every ``spacing`` along one obstacle's boundary."""
    if geometry.is_circle(obstacle):
        count = max(8, int(math.ceil(2 * math.pi * obstacle.radius / spacing)))
        angles = np.linspace(0.0, 2 * math.pi, count, endpoint=False)
        return list(zip(obstacle.center[0] + obstacle.radius * np.cos(angles),
                        obstacle.center[1] + obstacle.radius * np.sin(angles)))
    if geometry.is_segment(obstacle):
        corners = np.asarray(segment_outline(obstacle), dtype=float)
        closed = len(corners) > 2  # a wall of zero thickness is its centre line
    else:
        corners, closed = np.asarray(obstacle.points, dtype=float), True
    points = []
    ends = np.roll(corners, -1, axis=0) if closed else corners[1:]
    for start, end in zip(corners, ends):
        count = max(1, int(math.ceil(np.hypot(*(end - start)) / spacing)))
        for k in range(count):
            points.append(tuple(start + (end - start) * k / count))
    if not closed:
        points.append(tuple(corners[-1]))
    return points


def _grid_points(obstacle, spacing):
    """Return the ``spacing`` grid points within ``spacing / 2`` of one obstacle's surface."""
    x_min, x_max, y_min, y_max = extent(obstacle)
    xs = np.arange(x_min - spacing, x_max + 1.5 * spacing, spacing)
    ys = np.arange(y_min - spacing, y_max + 1.5 * spacing, spacing)
    grid_x, grid_y = np.meshgrid(xs, ys)
    points = np.column_stack([grid_x.ravel(), grid_y.ravel()])
    near = np.abs(geometry.signed_distances(points, obstacle)) <= 0.5 * spacing
    return points[near]


def true_surface_points(obstacles, spacing=0.05):
    """Return the escape's stand-in for a perfect map (``PlannerConfig.escape_source: map``).

    :func:`outline_points` with the ``'grid'`` sampling: the path is searched from points as
    the sensed map gives them, here placed where the surfaces are.
    """
    return outline_points(obstacles, spacing, 'grid')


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
