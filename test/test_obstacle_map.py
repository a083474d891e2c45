"""The sensed obstacle map: insertion on the cone axis, ray clearing, expiry and bounded size."""

import math

import pytest

from fuzzy_apf_nav.additions.sensed_map import MapParams, ObstacleMap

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


def test_unconfirmed_points_expire_after_the_brief_ttl():
    """A cell of fewer than confirm_hits returns goes after brief_ttl; a confirmed one stays."""
    grid = ObstacleMap(MapParams(ttl=10.0, confirm_hits=3, brief_ttl=1.0))
    for k in range(3):                                            # three returns in one cell
        update(grid, (0.0, 0.0, 0.0), 1.0, 0.01 * k)
    update(grid, (0.0, 0.0, math.pi / 2), 1.0, 0.05)              # one return, at y = 1.2
    assert len(grid) == 2
    update(grid, (50.0, 50.0, 0.0), math.nan, 1.0)                # 0.95 s unseen: both kept
    assert len(grid) == 2
    update(grid, (50.0, 50.0, 0.0), math.nan, 1.1)                # 1.05 s: the single one goes
    (x, y), = grid.points()
    assert x == pytest.approx(1.2) and y == pytest.approx(0.0)
    update(grid, (50.0, 50.0, 0.0), math.nan, 10.1)               # 10.08 s: the confirmed too
    assert len(grid) == 0
    for hits in (0, 1):                                           # off: every point gets ttl
        grid = ObstacleMap(MapParams(ttl=10.0, confirm_hits=hits, brief_ttl=1.0))
        update(grid, (0.0, 0.0, 0.0), 1.0, 0.0)
        update(grid, (50.0, 50.0, 0.0), math.nan, 5.0)
        assert len(grid) == 1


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


def offsets_deg(readings):
    """``return_offsets`` of (mount deg, range) readings with 60 degree cones, in degrees."""
    from fuzzy_apf_nav.additions.sensed_map import return_offsets
    rad = [(math.radians(m), r) for m, r in readings]
    return [round(math.degrees(o)) for o in return_offsets(rad, FOV, 0.05)]


def test_return_placement_follows_the_neighbouring_cones():
    """Corridor, head-on wall and a lone obstacle ahead: the rules of the module text."""
    # Corridor: the sides read the walls close, the front reads the walls at its edges.
    front, left, right = offsets_deg([(0, 0.87), (60, 0.33), (-60, 0.33)])
    assert abs(front) == 30                      # on an edge, not in the corridor's middle
    assert (left, right) == (30, -30)            # the side cones' outer edges: beside
    # Head-on wall: the front reads nearest, the sides see the wall at their inner edges.
    assert offsets_deg([(0, 0.5), (60, 0.69), (-60, 0.69)]) == [0, -30, 30]
    # A lone obstacle ahead: front on its axis, nothing to the sides.
    assert offsets_deg([(0, 1.0), (60, math.inf), (-60, math.inf)])[0] == 0


def test_axis_placement_keeps_the_corridor_return_in_the_middle():
    grid = ObstacleMap(MapParams(placement='axis', free_memory=0.0))
    readings = [(0.0, 0.87), (math.pi / 3, 0.33), (-math.pi / 3, 0.33)]
    grid.update((0.0, 0.0, 0.0), readings, 0.0, robot_radius=0.2, fov=FOV, max_range=3.0)
    assert any(abs(y) < 1e-9 and x > 1.0 for x, y in grid.points())
    grid = ObstacleMap(MapParams(free_memory=0.0))
    grid.update((0.0, 0.0, 0.0), readings, 0.0, robot_radius=0.2, fov=FOV, max_range=3.0)
    assert not any(abs(y) < 0.3 for x, y in grid.points())     # nothing between the walls


def test_return_avoids_cells_seen_empty():
    """A cell a cone saw empty a moment ago is refused: the return goes on the next free ray.

    The memory is off by default (docs/navigation.md says why); this is the opt-in behaviour.
    """
    first = (0.0, 0.0, math.radians(15.0))        # its front cone: -15..45 deg, empty to 3 m
    origin = (0.2 * math.cos(first[2]), 0.2 * math.sin(first[2]))
    grid = ObstacleMap(MapParams(free_memory=10.0))
    update(grid, first, math.inf, 0.0)
    update(grid, (0.0, 0.0, 0.0), 1.0, 0.05)                      # cone -30..30 deg, 1 m
    (x, y), = grid.points()
    assert math.hypot(x - 0.2, y) == pytest.approx(1.0)           # 1 m from the sensor
    bearing = math.degrees(math.atan2(y - origin[1], x - origin[0]))
    assert bearing < -15.0 or bearing > 45.0                      # outside what was seen empty
    forgetful = ObstacleMap()
    update(forgetful, first, math.inf, 0.0)
    update(forgetful, (0.0, 0.0, 0.0), 1.0, 0.05)
    (x, y), = forgetful.points()
    assert y == pytest.approx(0.0)                                # without memory: the axis


def test_new_map_parameters_are_checked():
    for bad in ({'placement': 'middle'}, {'edge_tolerance': -0.1}, {'free_memory': math.nan},
                {'confirm_hits': -1}, {'confirm_hits': 2.5}, {'confirm_hits': True},
                {'brief_ttl': 0.0}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            MapParams(**bad)
