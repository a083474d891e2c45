"""The window of space the cones have seen empty (additions/free_space.py) and its users."""

import math
import warnings

import numpy as np
import pytest

from fuzzy_apf_nav.additions.escape import Escape, EscapeParams
from fuzzy_apf_nav.additions.free_space import FreeSpace
from fuzzy_apf_nav.additions.sensed_map import MapParams, ObstacleMap

HALF = math.pi / 6.0          # half of a 60 degree cone


def seen_at(space, *points):
    """Return the last-seen times of ``points`` as a list."""
    return space.last_seen(np.array(points, dtype=float)).tolist()


def test_a_cone_marks_the_cells_closer_than_its_reach_and_nothing_else():
    space = FreeSpace(size=10.0, cell=0.1)
    space.mark([((0.0, 0.0), 0.0, 2.0)], HALF, 3.0)        # along +x, 2 m
    near, edge, beyond, outside, behind = seen_at(
        space, (1.0, 0.0), (1.5, 0.8), (2.3, 0.0), (1.0, 1.0), (-0.5, 0.0))
    assert near == 3.0 and edge == 3.0                       # on the axis, and 28 degrees off
    assert beyond == outside == behind == -math.inf          # past the reach, off the cone
    space.mark([((0.0, 0.0), 0.0, 2.0)], HALF, 4.5)
    assert seen_at(space, (1.0, 0.0)) == [4.5]               # the last time it was seen
    assert seen_at(space, (1e12, 0.0), (math.nan, 0.0)) == [-math.inf, -math.inf]


def test_the_window_follows_the_robot_and_forgets_what_it_leaves():
    space = FreeSpace(size=40.0, cell=0.1)
    space.mark([((0.0, 0.0), 0.0, 2.0)], HALF, 1.0)
    space.mark([((12.0, 0.0), 0.0, 2.0)], HALF, 2.0)        # past a quarter: re-centred
    assert seen_at(space, (1.0, 0.0), (13.0, 0.0)) == [1.0, 2.0]   # both still inside
    space.mark([((40.0, 0.0), 0.0, 2.0)], HALF, 3.0)
    assert seen_at(space, (1.0, 0.0), (13.0, 0.0), (41.0, 0.0)) == [-math.inf, -math.inf, 3.0]
    space.mark([((math.nan, 0.0), 0.0, 2.0)], HALF, 4.0)    # a non-finite pose marks nothing
    assert seen_at(space, (41.0, 0.0)) == [3.0]


def test_a_pose_too_far_off_for_a_cell_index_marks_nothing_and_warns_nothing():
    """The planner fuzz test drives poses like 1e300 m: no cell index can hold them."""
    space = FreeSpace(size=40.0, cell=0.1)
    space.mark([((0.0, 0.0), 0.0, 2.0)], HALF, 1.0)
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        space.mark([((1e300, 0.0), 0.0, 2.0)], HALF, 2.0)
        space.mark_disc((0.0, -1e300), 0.2, 2.0)
        space.mark_disc((math.inf, 0.0), 0.2, 2.0)
    assert seen_at(space, (1.0, 0.0), (1e300, 0.0)) == [1.0, -math.inf]


def test_the_robot_footprint_counts_as_seen():
    space = FreeSpace(size=10.0, cell=0.1)
    space.mark_disc((1.0, 1.0), 0.2, 5.0)
    assert seen_at(space, (1.0, 1.0), (1.15, 1.0), (1.0, 1.4)) == [5.0, 5.0, -math.inf]


def test_the_map_records_what_its_cones_saw_empty():
    """``ObstacleMap.update`` marks each cone up to its reading less ``clear_margin`` (to
    ``max_range`` for +inf) and the robot's footprint; a -inf reading marks nothing."""
    grid = ObstacleMap(MapParams())
    readings = [(0.0, 1.0), (math.pi / 3, math.inf), (-math.pi / 3, -math.inf)]
    grid.update((0.0, 0.0, 0.0), readings, 2.0, robot_radius=0.2, fov=math.pi / 3,
                max_range=3.0)
    front = seen_at(grid.seen, (0.2 + 0.85, 0.0), (0.2 + 0.95, 0.0))
    assert front == [2.0, -math.inf]                         # the return's 0.1 m is not seen
    left = (0.1 + 2.5 * math.cos(math.pi / 3), 0.17 + 2.5 * math.sin(math.pi / 3))
    right = (0.1 + 1.0 * math.cos(math.pi / 3), -0.17 - 1.0 * math.sin(math.pi / 3))
    assert seen_at(grid.seen, left, right, (0.0, 0.0)) == [2.0, -math.inf, 2.0]
    assert ObstacleMap(MapParams(free_window=0.0)).seen is None


@pytest.mark.parametrize('side', [1.0, -1.0])
def test_the_escape_goes_round_through_space_it_has_seen(side):
    """A wall across the way with equal routes round both ends: priced ``unknown_cost`` times
    where nothing was seen empty, the path takes the end whose side the cones have looked at;
    priced alike (``unknown_cost`` 1) the two ends are a tie and the choice stays the same
    for both sides."""
    wall = np.array([[2.0, y] for y in np.arange(-1.0, 1.01, 0.1)])
    seen = FreeSpace(size=20.0, cell=0.1)
    seen.mark_disc((2.0, side * 1.8), 1.6, 0.0)             # the space round one end
    escape = Escape(EscapeParams(unknown_cost=2.0))
    escape.target((0.0, 0.0), (5.0, 0.0), wall, 0.0, seen)
    assert escape.state == 'escape'
    assert all(side * v[1] > -0.05 for v in escape.path)    # round the seen end only
    assert max(side * v[1] for v in escape.path) > 1.0
    flat = Escape(EscapeParams(unknown_cost=1.0))
    flat.target((0.0, 0.0), (5.0, 0.0), wall, 0.0, seen)
    unseen = Escape(EscapeParams(unknown_cost=2.0))
    unseen.target((0.0, 0.0), (5.0, 0.0), wall, 0.0)
    assert flat.path == unseen.path                          # tie-break alike: nothing seen


@pytest.mark.parametrize('value', [0.5, math.nan, math.inf])
def test_unknown_cost_is_refused_below_one_or_not_finite(value):
    with pytest.raises(ValueError, match='unknown_cost'):
        EscapeParams(unknown_cost=value)


def sampled_cells(space, cones, half):
    """Return the flat cells a cone sampling of ``FreeSpace.mark``'s text falls in (a reference).

    Each cone sampled point by point: rays no more than a cell apart at the reach, points half a
    cell apart along them, in the window ``space`` has after the marks.
    """
    cells = set()
    for (ox, oy), bearing, reach in cones:
        count = max(3, int(math.ceil(2.0 * half * reach / space.cell)) + 1)
        angles = bearing + np.linspace(-half, half, count)
        for c, s in zip(np.cos(angles).tolist(), np.sin(angles).tolist()):
            for radius in np.arange(0.5 * space.cell, reach, 0.5 * space.cell).tolist():
                i = math.floor((ox + radius * c - space.origin[0]) / space.cell)
                j = math.floor((oy + radius * s - space.origin[1]) / space.cell)
                if 0 <= i < space.count and 0 <= j < space.count:
                    cells.add(j * space.count + i)
    return cells


def test_mark_sets_exactly_the_cells_of_the_sampled_cones():
    """The array marking (all cones at once, in place) marks the cells of the point-by-point
    sampling, none more, as the window moves (random cones, some past its edge)."""
    rng = np.random.default_rng(7)
    space = FreeSpace(size=8.0, cell=0.1)
    for tick in range(12):
        x, y, yaw = rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(-4.0, 4.0)
        cones = [((x + 0.2 * math.cos(yaw + m), y + 0.2 * math.sin(yaw + m)), yaw + m,
                  rng.uniform(0.05, 3.0)) for m in (0.0, 2 * HALF, -2 * HALF)]
        space.mark(cones, HALF, float(tick))
        marked = set(np.flatnonzero(space.times.ravel() == tick).tolist())
        assert marked == sampled_cells(space, [c for c in cones if c[2] > space.cell], HALF)


def test_last_seen_grid_is_last_seen_of_the_grid_points():
    space = FreeSpace(size=6.0, cell=0.1)
    space.mark([((0.0, 0.0), 0.3, 2.5)], HALF, 1.0)
    space.mark_disc((0.4, -0.2), 0.2, 2.0)
    xs = -4.0 + 0.1 * np.arange(90)                 # beyond the window on both sides
    ys = -3.5 + 0.1 * np.arange(70)
    gx, gy = np.meshgrid(xs, ys)
    expected = space.last_seen(np.column_stack([gx.ravel(), gy.ravel()])).reshape(gx.shape)
    assert np.array_equal(space.last_seen_grid(xs, ys), expected)
    assert np.all(FreeSpace(6.0, 0.1).last_seen_grid(xs, ys) == -math.inf)   # not placed
