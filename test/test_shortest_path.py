"""Shortest collision-free path: exact on simple geometry, and the paper_static ratio target."""

import math

import numpy as np
import pytest

from fuzzy_apf_nav.harness.closed_loop import run_world
from fuzzy_apf_nav.additions.shortest_path import astar, cheapest_path, Grid, path_length, smooth
from fuzzy_apf_nav.evaluation.world_paths import main, shortest_path_length
from sim_world.world import load_world, world_from_dict


def test_open_grid_gives_the_straight_line():
    grid = Grid(np.ones((41, 41), dtype=bool), 0.0, 0.0, 0.1)
    path = smooth(grid, astar(grid, (0.0, 0.0), (4.0, 3.0)))
    assert path_length(path) == pytest.approx(5.0, abs=1e-9)


def test_cheapest_path_with_unit_prices_is_as_long_as_astar():
    free = np.ones((60, 60), dtype=bool)
    free[10:50, 30] = False                              # a wall with ways round both ends
    grid = Grid(free, 0.0, 0.0, 0.1)
    cheap = cheapest_path(grid, np.ones(free.shape), (1.0, 3.0), (5.0, 3.0))
    shortest = astar(grid, (1.0, 3.0), (5.0, 3.0))
    assert path_length(cheap) == pytest.approx(path_length(shortest), abs=1e-9)
    assert all(grid.free[grid.index(*v)] for v in cheap)
    free[:, 30] = False                                  # now closed from edge to edge
    assert cheapest_path(Grid(free, 0.0, 0.0, 0.1), np.ones(free.shape),
                         (1.0, 3.0), (5.0, 3.0)) is None


def test_cheapest_path_pays_a_detour_to_avoid_a_pricey_strip():
    """A strip priced 10 per metre across the straight way: the path goes round it where the
    way round is cheaper (2 x 1.5 m extra at price 1 < 0.6 m across at price 10 - 0.6)."""
    free = np.ones((41, 61), dtype=bool)
    cost = np.ones(free.shape)
    cost[5:36, 28:34] = 10.0                             # x 2.8..3.3, y 0.5..3.5
    grid = Grid(free, 0.0, 0.0, 0.1)
    path = cheapest_path(grid, cost, (0.5, 2.0), (5.5, 2.0))
    assert not any(cost[grid.index(*v)] > 1.0 for v in path)
    assert max(abs(v[1] - 2.0) for v in path) >= 1.5     # round an end of the strip


def test_smoothing_with_clearance_does_not_cut_closer_than_the_path():
    """Round a corner: plain string pulling hugs the obstacle; with the clearance field the
    shortcut keeps the least clearance the grid path had."""
    free = np.ones((50, 50), dtype=bool)
    free[20:50, 20:30] = False                           # a block above the straight way
    grid = Grid(free, 0.0, 0.0, 0.1)
    from scipy import ndimage
    clearance = ndimage.distance_transform_edt(free) * 0.1
    wide = np.where(clearance > 0.5, 1.0, 5.0)           # keep 0.5 m off if it can
    path = cheapest_path(grid, wide, (0.5, 4.5), (4.5, 4.5))
    least = min(grid.segment_min(a, b, clearance) for a, b in zip(path, path[1:]))
    pulled = smooth(grid, path, clearance)
    assert path_length(pulled) <= path_length(path) + 1e-9
    for a, b in zip(pulled, pulled[1:]):
        assert grid.segment_min(a, b, clearance) >= least - 1e-9
    assert min(grid.segment_min(a, b, clearance) for a, b in zip(
        smooth(grid, path), smooth(grid, path)[1:])) < least   # without it: closer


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
    from fuzzy_apf_nav.evaluation.navigation_bench import wheel_gains
    world = load_world('paper_static')
    shortest = shortest_path_length(world)
    run = run_world(world, controller='fuzzy_apf', wheel_gains=wheel_gains()).metrics
    print(f"paper_static: fuzzy_apf {run['path_length_m']:.3f} m, shortest {shortest:.3f} m, "
          f"ratio {run['path_length_m'] / shortest:.3f}")
    assert run['outcome'] == 'reached'
    assert run['path_length_m'] <= 1.10 * shortest      # 1.048 measured, docs/navigation.md
    main(['paper_static'])
    assert 'shortest collision-free path' in capsys.readouterr().out


def moves_graph(free, cost):
    """Return the grid graph of ``cheapest_path``'s text built move by move (a reference)."""
    from scipy.sparse import coo_matrix
    rows, cols = free.shape
    edges = []
    for j in range(rows):
        for i in range(cols):
            for dj in (-1, 0, 1):
                for di in (-1, 0, 1):
                    nj, ni = j + dj, i + di
                    if not (dj or di) or not (0 <= nj < rows and 0 <= ni < cols):
                        continue
                    if not (free[j, i] and free[nj, ni]):
                        continue
                    if dj and di and not (free[nj, i] and free[j, ni]):
                        continue
                    step = math.sqrt(2.0) if dj and di else 1.0
                    edges.append((j * cols + i, nj * cols + ni,
                                  step * 0.5 * (cost[j, i] + cost[nj, ni])))
    source, target, weight = zip(*edges)
    return coo_matrix((weight, (source, target)), shape=(rows * cols,) * 2).tocsr()


def test_grid_graph_is_the_move_by_move_graph_in_sorted_order():
    """The same matrix, bit for bit and in the same (sorted) order of each row's moves, so
    Dijkstra scans the moves alike and breaks ties alike."""
    from fuzzy_apf_nav.additions.shortest_path import grid_graph
    rng = np.random.default_rng(3)
    free = rng.random((13, 17)) > 0.3
    cost = 1.0 + 4.0 * rng.random(free.shape)
    graph, expected = grid_graph(free, cost), moves_graph(free, cost)
    for name in ('indptr', 'indices', 'data'):
        assert np.array_equal(getattr(graph, name), getattr(expected, name)), name


def pulled_one_by_one(grid, path, clearance):
    """Return ``smooth``'s string pulling with one sight check at a time (a reference)."""
    along = [clearance[grid.index(*v)] for v in path]

    def in_sight(k, far):
        j, i = grid.segment_cells(path[k], path[far])
        return bool(np.all(grid.free[j, i])) and (
            np.min(clearance[j, i]) >= min(along[k:far + 1]) - 1e-9)

    out, k = [path[0]], 0
    while k < len(path) - 1:
        far = k + 1
        while far + 1 < len(path) and in_sight(k, far + 1):
            far += 1
        out.append(path[far])
        k = far
    return out


def test_smooth_checks_sight_as_one_check_at_a_time_would():
    """Cluttered grids, paths through them: the block-wise checks keep the same vertices."""
    from scipy import ndimage
    rng = np.random.default_rng(5)
    for _ in range(6):
        free = ndimage.binary_opening(rng.random((60, 60)) > 0.12)
        grid = Grid(free, 0.0, 0.0, 0.1)
        clearance = ndimage.distance_transform_edt(free) * 0.1
        cost = 1.0 + np.clip(0.5 - clearance, 0.0, None) * 10.0
        path = cheapest_path(grid, cost, (0.3, 0.3), (5.6, 5.5))
        if path is None:
            continue
        assert smooth(grid, path, clearance) == pulled_one_by_one(grid, path, clearance)
