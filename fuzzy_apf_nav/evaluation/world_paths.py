"""A world's shortest collision-free path for the robot's disc: the bench's reference length.

:func:`shortest_path_length` on a world's true (static, time 0) obstacles is what a run's path
length is compared with (``path_ratio``), by the grid A* and string pulling of
``additions/shortest_path.py`` on the world's occupancy grid (``sim_world.generator``).
``python -m fuzzy_apf_nav.evaluation.world_paths WORLD`` prints it.
"""

import argparse
import math
import sys

from fuzzy_apf_nav.additions.shortest_path import astar, Grid, path_length, smooth
from sim_world.generator import occupancy, ROBOT_RADIUS
from sim_world.world import load_world


def world_grid(world, robot_radius=ROBOT_RADIUS, margin=0.0, cell=0.05, t=0.0):
    """Return the :class:`Grid` of ``world`` at time ``t`` for a disc of ``robot_radius``."""
    free, xs, ys = occupancy(world, robot_radius=robot_radius, margin=margin, cell=cell, t=t)
    return Grid(free, xs[0], ys[0], xs[1] - xs[0])


def shortest_path(world, robot_radius=ROBOT_RADIUS, margin=0.0, cell=0.05):
    """Return the smoothed shortest start -> goal path of ``world`` (list of (x, y)) or None.

    The path ends at the goal's centre (the run may stop at the tolerance circle, which the
    caller can account for by subtracting the tolerance).
    """
    grid = world_grid(world, robot_radius, margin, cell)
    start, goal = (world.start.x, world.start.y), (world.goal.x, world.goal.y)
    path = smooth(grid, astar(grid, start, goal))
    if path is None:
        return None
    return [start] + path[1:-1] + [goal]


def shortest_path_length(world, robot_radius=ROBOT_RADIUS, margin=0.0, cell=0.05):
    """Return the length (m) of :func:`shortest_path`, or ``inf`` when none exists."""
    path = shortest_path(world, robot_radius, margin, cell)
    return math.inf if path is None else path_length(path)


def main(argv=None):
    """Print the shortest collision-free path length of each world named on the command line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('worlds', nargs='+', help='world names or YAML files')
    parser.add_argument('--radius', type=float, default=ROBOT_RADIUS, help='robot radius (m)')
    parser.add_argument('--cell', type=float, default=0.05, help='grid cell (m)')
    args = parser.parse_args(argv)
    for name in args.worlds:
        world = load_world(name)
        length = shortest_path_length(world, args.radius, cell=args.cell)
        straight = math.hypot(world.goal.x - world.start.x, world.goal.y - world.start.y)
        print(f'{world.name}: shortest collision-free path {length:.3f} m '
              f'(straight line {straight:.3f} m, robot radius {args.radius} m)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
