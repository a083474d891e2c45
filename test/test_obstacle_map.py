"""The sensed obstacle map: insertion on the cone axis, ray clearing, expiry and bounded size."""

import math

import pytest

from fuzzy_apf_nav.core.obstacle_map import MapParams, ObstacleMap

FOV = math.pi / 3
FRONT = 0.0


def update(grid, pose, reading, t, mount=FRONT):
    """Fold one front reading (m from the rim) into ``grid``."""
    return grid.update(pose, [(mount, reading)], t, robot_radius=0.2, fov=FOV, max_range=3.0)


def test_return_is_placed_on_the_cone_axis():
    grid = ObstacleMap()
    assert update(grid, (1.0, 2.0, math.pi / 2), 1.3, 0.0)
    (x, y), = grid.points()
    assert x == pytest.approx(1.0) and y == pytest.approx(2.0 + 0.2 + 1.3)


def test_free_reading_clears_points_inside_the_cone_only():
    grid = ObstacleMap()
    update(grid, (0.0, 0.0, 0.0), 1.0, 0.0)                       # point at x = 1.2
    update(grid, (0.0, 0.0, 0.0), 1.0, 0.0, mount=math.pi / 2)    # point at y = 1.2, off-cone
    version = grid.version
    update(grid, (0.0, 0.0, 0.0), math.inf, 0.1)                  # front sees nothing now
    assert grid.version > version
    points = grid.points().tolist()
    assert len(points) == 1 and points[0][1] == pytest.approx(1.2)


def test_reading_farther_than_a_point_clears_it_nearer_keeps_it():
    grid = ObstacleMap(MapParams(clear_margin=0.1))
    update(grid, (0.0, 0.0, 0.0), 1.0, 0.0)
    update(grid, (0.0, 0.0, 0.0), 0.5, 0.1)        # something nearer: the far point stays
    assert len(grid) == 2
    update(grid, (0.0, 0.0, 0.0), 2.0, 0.2)        # sees past both: both cleared, one added
    assert len(grid) == 1 and grid.points()[0][0] == pytest.approx(2.2)


def test_unseen_points_expire_and_size_is_bounded():
    grid = ObstacleMap(MapParams(ttl=1.0, max_points=5))
    for k in range(10):
        update(grid, (0.0, float(k), math.pi), 0.5, 0.01 * k)     # points at distinct cells
    assert len(grid) == 5
    update(grid, (50.0, 50.0, 0.0), math.nan, 5.0)
    assert len(grid) == 0


def test_invalid_and_too_close_readings():
    grid = ObstacleMap()
    update(grid, (0.0, 0.0, 0.0), math.nan, 0.0)
    assert len(grid) == 0
    update(grid, (0.0, 0.0, 0.0), -math.inf, 0.0)                 # on the rim
    assert grid.points()[0][0] == pytest.approx(0.2)


def test_parameters_are_checked():
    with pytest.raises(ValueError, match='ttl'):
        MapParams(ttl=0.0)
    with pytest.raises(ValueError, match='max_points'):
        MapParams(max_points=0)
