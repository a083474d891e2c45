"""Shortest collision-free path: exact on simple geometry, and the paper_static ratio target."""

import math

import numpy as np
import pytest

from fuzzy_apf_nav.core.closed_loop import run_world
from fuzzy_apf_nav.core.shortest_path import (astar, Grid, main, path_length,
                                              shortest_path_length, smooth)
from sim_world.world import load_world, world_from_dict


def test_open_grid_gives_the_straight_line():
    grid = Grid(np.ones((41, 41), dtype=bool), 0.0, 0.0, 0.1)
    path = smooth(grid, astar(grid, (0.0, 0.0), (4.0, 3.0)))
    assert path_length(path) == pytest.approx(5.0, abs=1e-9)


def test_path_around_a_disc_is_near_the_tangent_arc_length():
    world = world_from_dict({
        'name': 'disc', 'description': '', 'start': {'x': 0.0, 'y': 0.0, 'yaw': 0.0},
        'goal': {'x': 6.0, 'y': 0.0, 'tolerance': 0.3}, 'time_limit': 10.0,
        'bounds': {'x_min': -1.0, 'x_max': 7.0, 'y_min': -3.0, 'y_max': 3.0},
        'obstacles': [{'shape': 'circle', 'center': [3.0, 0.0], 'radius': 0.8}]})
    r, a = 1.0, 3.0                       # inflated radius, distance of each end to the centre
    tangent = math.sqrt(a * a - r * r)
    exact = 2 * tangent + 2 * r * (math.pi / 2 - math.acos(r / a))
    length = shortest_path_length(world, robot_radius=0.2)
    assert exact - 1e-6 <= length <= exact * 1.02


def test_no_path_is_infinite():
    world = world_from_dict({
        'name': 'closed', 'description': '', 'start': {'x': 0.0, 'y': 0.0, 'yaw': 0.0},
        'goal': {'x': 4.0, 'y': 0.0, 'tolerance': 0.3}, 'time_limit': 10.0,
        'bounds': {'x_min': -1.0, 'x_max': 5.0, 'y_min': -2.0, 'y_max': 2.0},
        'obstacles': [{'shape': 'polygon',
                       'points': [[2.0, -3.0], [2.5, -3.0], [2.5, 3.0], [2.0, 3.0]]}]})
    assert shortest_path_length(world) == math.inf


def test_paper_static_path_against_the_shortest(capsys):
    """fuzzy_apf with the graph's PID gains: at most 1.10 x the shortest path (issue 4)."""
    from fuzzy_apf_nav.bench import wheel_gains
    world = load_world('paper_static')
    shortest = shortest_path_length(world)
    run = run_world(world, controller='fuzzy_apf', wheel_gains=wheel_gains()).metrics
    print(f"paper_static: fuzzy_apf {run['path_length_m']:.3f} m, shortest {shortest:.3f} m, "
          f"ratio {run['path_length_m'] / shortest:.3f}")
    assert run['outcome'] == 'reached'
    assert run['path_length_m'] <= 1.10 * shortest      # 1.065 measured, docs/navigation.md
    main(['paper_static'])
    assert 'shortest collision-free path' in capsys.readouterr().out
