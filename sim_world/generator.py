"""Seeded random cluttered worlds with a guaranteed free path, and the free-path check itself.

``generate_world(seed, density, size_range, area)`` scatters circles and convex polygons over a
rectangular area between a start at its lower-left and a goal at its upper-right corner. The
same seed gives the same world. The result always has a free path: after placing the obstacles,
a grid search (:func:`free_path`) looks for a path of the robot's centre that keeps the whole
disc (plus a margin) clear; while none exists, the obstacle nearest the straight start-goal line
is removed and the search runs again. Suites of seeded worlds (``generate_suite``) feed the
benchmarks.

:func:`free_path` works on any world: a 4-connected grid of cells of ``cell`` metres over the
bounds, a cell free when the signed distance of its centre to every obstacle (at time ``t``)
exceeds ``robot_radius + margin``; breadth-first from the start cell to the goal cell.
"""

from collections import deque
from dataclasses import replace
import math

import numpy as np

from fuzzy_apf_nav.robot.body import RobotParams
from sim_world import geometry
from sim_world.world import (bounds_walls, Circle, extent, Goal, obstacles_at, Polygon, Pose2D,
                             World)

#: Default robot radius the free path is checked for: the robot description's.
ROBOT_RADIUS = RobotParams.radius
#: Obstacle shapes of :func:`generate_world`.
SHAPES = ('mixed', 'circles')


def _grid(bounds, cell):
    """Return the cell centres ``xs``, ``ys`` covering ``bounds``."""
    return (np.arange(bounds['x_min'], bounds['x_max'] + 1e-9, cell),
            np.arange(bounds['y_min'], bounds['y_max'] + 1e-9, cell))


def blocked_cells(obstacles, xs, ys, clearance):
    """Return, per obstacle, ``(rows, cols, mask)``: the cells of its window it blocks.

    A cell is blocked when the signed distance of its centre to the obstacle is at most
    ``clearance``; only the window of the obstacle's bounding box widened by ``clearance`` is
    measured (no cell outside can be blocked).
    """
    cell_x, cell_y = xs[1] - xs[0], ys[1] - ys[0]
    blocked = []
    for obstacle in obstacles:
        x_min, x_max, y_min, y_max = extent(obstacle)
        i0 = max(int(math.floor((x_min - clearance - xs[0]) / cell_x)), 0)
        i1 = min(int(math.ceil((x_max + clearance - xs[0]) / cell_x)) + 1, len(xs))
        j0 = max(int(math.floor((y_min - clearance - ys[0]) / cell_y)), 0)
        j1 = min(int(math.ceil((y_max + clearance - ys[0]) / cell_y)) + 1, len(ys))
        if i0 >= i1 or j0 >= j1:
            blocked.append((slice(0, 0), slice(0, 0), np.zeros((0, 0), dtype=bool)))
            continue
        grid_x, grid_y = np.meshgrid(xs[i0:i1], ys[j0:j1])
        points = np.column_stack([grid_x.ravel(), grid_y.ravel()])
        mask = geometry.signed_distances(points, obstacle) <= clearance
        blocked.append((slice(j0, j1), slice(i0, i1), mask.reshape(grid_x.shape)))
    return blocked


def occupancy(world, robot_radius=ROBOT_RADIUS, margin=0.05, cell=0.1, t=0.0):
    """Return ``(free, xs, ys)``: the boolean grid ``free[j, i]`` at ``(xs[i], ys[j])``."""
    xs, ys = _grid(world.bounds, cell)
    free = np.ones((len(ys), len(xs)), dtype=bool)
    for rows, cols, mask in blocked_cells(obstacles_at(world.obstacles, t), xs, ys,
                                          robot_radius + margin):
        free[rows, cols] &= ~mask
    return free, xs, ys


def _cell(xs, ys, x, y):
    """Return the grid index ``(j, i)`` nearest to ``(x, y)``."""
    return (int(np.clip(round((y - ys[0]) / (ys[1] - ys[0])), 0, len(ys) - 1)),
            int(np.clip(round((x - xs[0]) / (xs[1] - xs[0])), 0, len(xs) - 1)))


def search(free, xs, ys, start_xy, goal_xy):
    """Return the cell centres of a 4-connected path through ``free`` cells, or ``None``.

    Breadth first; the start and goal cells count as free (the robot may stand closer than the
    margin there).
    """
    start, goal = _cell(xs, ys, *start_xy), _cell(xs, ys, *goal_xy)
    free = free.copy()
    free[start] = free[goal] = True
    previous = {start: None}
    queue = deque([start])
    while queue:
        here = queue.popleft()
        if here == goal:
            path = []
            while here is not None:
                path.append((float(xs[here[1]]), float(ys[here[0]])))
                here = previous[here]
            return path[::-1]
        j, i = here
        for nj, ni in ((j + 1, i), (j - 1, i), (j, i + 1), (j, i - 1)):
            if 0 <= nj < free.shape[0] and 0 <= ni < free.shape[1] and free[nj, ni] \
                    and (nj, ni) not in previous:
                previous[(nj, ni)] = here
                queue.append((nj, ni))
    return None


def free_path(world, robot_radius=ROBOT_RADIUS, margin=0.05, cell=0.1, t=0.0):
    """Return the list of ``(x, y)`` cell centres of a free path start -> goal, or ``None``."""
    free, xs, ys = occupancy(world, robot_radius, margin, cell, t)
    return search(free, xs, ys, (world.start.x, world.start.y), (world.goal.x, world.goal.y))


def _random_obstacle(rng, x, y, size):
    """Return a circle or a convex polygon (3 to 6 vertices) of radius ``size`` about (x, y)."""
    if rng.random() < 0.5:
        return Circle(center=(x, y), radius=size)
    count = int(rng.integers(3, 7))
    spacing = 2.0 * math.pi / count
    # vertices on the circle at increasing angles: a convex polygon
    angles = rng.uniform(0.0, spacing) + spacing * (
        np.arange(count) + rng.uniform(-0.3, 0.3, count))
    return Polygon(points=tuple((x + size * math.cos(a), y + size * math.sin(a))
                                for a in angles))


def _blocking_index(obstacles, start, goal):
    """Return the index of the obstacle nearest the straight start-goal line (to remove)."""
    a, b = np.array([start.x, start.y]), np.array([goal.x, goal.y])
    samples = a + np.linspace(0.0, 1.0, 200)[:, None] * (b - a)
    gaps = [float(np.min(geometry.signed_distances(samples, o))) for o in obstacles]
    return int(np.argmin(gaps))


def generate_world(seed, density=0.15, size_range=(0.2, 0.6), area=(10.0, 10.0),
                   robot_radius=ROBOT_RADIUS, margin=0.05, cell=0.1, name=None, shapes='mixed'):
    """Return a random cluttered ``World`` with a free path for a disc of ``robot_radius``.

    ``density`` is the fraction of the area covered by obstacle discs of the drawn sizes (the
    count is ``density * area / (pi * mean size^2)``); ``size_range`` bounds each obstacle's
    radius (m); ``area`` is ``(width, height)`` (m). Start ``(0.5, 0.5)`` facing the goal at
    ``(width - 0.5, height - 0.5)``; nothing is placed within ``1.0`` m of either. Bounds are the
    area, with walls. ``shapes``: ``mixed`` (circles and convex polygons, half each) or
    ``circles`` (discs only: fields of round posts).
    """
    if shapes not in SHAPES:
        raise ValueError(f'generate_world: shapes must be one of {SHAPES}, got {shapes!r}')
    low, high = size_range
    if not (0.0 < low <= high) or not 0.0 <= density < 1.0:
        raise ValueError('generate_world: expected 0 < size low <= high and 0 <= density < 1, '
                         f'got size_range={size_range!r}, density={density!r}')
    width, height = area
    rng = np.random.default_rng(seed)
    start = Pose2D(0.5, 0.5, math.atan2(height - 1.0, width - 1.0))
    goal = Goal(width - 0.5, height - 0.5, 0.3)
    mean_size = 0.5 * (low + high)
    count = int(round(density * width * height / (math.pi * mean_size ** 2)))
    obstacles = []
    for _ in range(50 * count + 1):
        if len(obstacles) >= count:
            break
        size = float(rng.uniform(low, high))
        x, y = float(rng.uniform(0.0, width)), float(rng.uniform(0.0, height))
        if min(math.hypot(x - start.x, y - start.y), math.hypot(x - goal.x, y - goal.y)) \
                < 1.0 + size + robot_radius:
            continue
        obstacles.append(Circle(center=(x, y), radius=size) if shapes == 'circles'
                         else _random_obstacle(rng, x, y, size))
    bounds = {'x_min': 0.0, 'x_max': float(width), 'y_min': 0.0, 'y_max': float(height),
              'walls': True}
    shaped = '' if shapes == 'mixed' else f', shapes={shapes!r}'
    world = World(name=name or f'generated_{seed}', description=(
        f'generate_world(seed={seed}, density={density}, size_range={tuple(size_range)}, '
        f'area={tuple(area)}{shaped})'), start=start, goal=goal,
        time_limit=10.0 * (width + height), obstacles=tuple(obstacles), bounds=bounds)
    world = replace(world, obstacles=world.obstacles + bounds_walls(bounds))
    xs, ys = _grid(bounds, cell)
    blocked = blocked_cells(world.obstacles, xs, ys, robot_radius + margin)
    kept = list(range(len(world.obstacles)))
    ends = ((start.x, start.y), (goal.x, goal.y))
    while True:
        free = np.ones((len(ys), len(xs)), dtype=bool)
        for index in kept:
            rows, cols, mask = blocked[index]
            free[rows, cols] &= ~mask
        if search(free, xs, ys, *ends) is not None:
            return replace(world, obstacles=tuple(world.obstacles[i] for i in kept))
        removable = [i for i in kept if i < len(obstacles)]
        if not removable:
            raise RuntimeError('generate_world: no free path even without obstacles '
                               f'(seed {seed})')
        kept.remove(removable[_blocking_index([world.obstacles[i] for i in removable],
                                              start, goal)])


def generate_suite(count=100, first_seed=0, **options):
    """Return ``count`` worlds of consecutive seeds (the benchmark suites)."""
    return [generate_world(first_seed + k, **options) for k in range(count)]


def world_to_dict(world):
    """Return the YAML document of ``world`` (static shapes; bounds walls folded back)."""
    walled = world.bounds and world.bounds.get('walls')
    walls = set(bounds_walls(world.bounds)) if walled else set()
    obstacles = []
    for obstacle in world.obstacles:
        if obstacle in walls:
            continue
        if geometry.is_circle(obstacle):
            obstacles.append({'shape': 'circle', 'center': list(obstacle.center),
                              'radius': obstacle.radius})
        elif geometry.is_segment(obstacle):
            obstacles.append({'shape': 'segment', 'points': [list(obstacle.start),
                                                             list(obstacle.end)],
                              'thickness': obstacle.thickness})
        else:
            obstacles.append({'shape': 'polygon', 'points': [list(p) for p in obstacle.points]})
    document = {'name': world.name, 'description': world.description,
                'start': vars(world.start), 'goal': vars(world.goal),
                'time_limit': world.time_limit, 'obstacles': obstacles}
    if world.bounds:
        document['bounds'] = dict(world.bounds)
    if not world.stop_on_collision:
        document['stop_on_collision'] = False
    if world.stall_time is not None:
        document['stall_time'] = world.stall_time
        document['stall_radius'] = world.stall_radius
    return document
