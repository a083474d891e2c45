"""World files: loading, every validation error, obstacle motion in time, the shipped worlds."""

import copy
import math

import numpy as np
import pytest

from sim_world import geometry
from sim_world.generator import free_path
from sim_world.world import (Circle, load_world, motion_position, Motion, obstacle_at, Polygon,
                             world_from_dict, world_names, world_path, WorldError)

VALID = {
    'name': 'w',
    'description': 'a test world',
    'start': {'x': 0.0, 'y': 0.0, 'yaw': 1.0},
    'goal': {'x': 6.0, 'y': 14.0, 'tolerance': 0.3},
    'time_limit': 60.0,
    'obstacles': [
        {'shape': 'circle', 'center': [2.0, 5.0], 'radius': 0.8},
        {'shape': 'polygon', 'points': [[4, 8], [5, 8], [5, 9], [4, 9]]},
        {'shape': 'circle', 'center': [7, 4], 'radius': 0.4,
         'motion': {'waypoints': [[7, 4], [2, 4]], 'speed': 0.5, 'loop': True}},
    ],
}


def mutated(change):
    """Return a deep copy of the valid document with ``change(document)`` applied."""
    document = copy.deepcopy(VALID)
    change(document)
    return document


def test_valid_document_gives_the_dataclasses():
    """Every value of the design card's example lands in its field."""
    world = world_from_dict(VALID)
    assert (world.start.x, world.start.y, world.start.yaw) == (0.0, 0.0, 1.0)
    assert (world.goal.x, world.goal.y, world.goal.tolerance) == (6.0, 14.0, 0.3)
    assert world.time_limit == 60.0
    assert world.obstacles[0] == Circle(center=(2.0, 5.0), radius=0.8)
    assert world.obstacles[1] == Polygon(points=((4.0, 8.0), (5.0, 8.0), (5.0, 9.0), (4.0, 9.0)))
    assert world.obstacles[2].motion == Motion(waypoints=((7.0, 4.0), (2.0, 4.0)), speed=0.5,
                                               loop=True)
    assert world.bounds is None


def test_optional_keys_default():
    """Description defaults to empty, time_limit to 120 s."""
    world = world_from_dict(mutated(lambda d: (d.pop('description'), d.pop('time_limit'))))
    assert world.description == ''
    assert world.time_limit == 120.0


def test_exact_message_format():
    """The message names the file, the key path and the expectation, then what was found."""
    document = mutated(lambda d: d['obstacles'][2].__setitem__('radius', -1))
    with pytest.raises(WorldError) as caught:
        world_from_dict(document, path='worlds/x.yaml')
    assert str(caught.value) == ('worlds/x.yaml: obstacles[2].radius: '
                                 'expected a positive number, got -1')
    assert caught.value.key == 'obstacles[2].radius'
    assert caught.value.path == 'worlds/x.yaml'


def _set(path, value):
    """Return a change setting the nested key ``path`` (a tuple) to ``value``."""
    def change(document):
        target = document
        for step in path[:-1]:
            target = target[step]
        target[path[-1]] = value
    return change


def _delete(path):
    """Return a change removing the nested key ``path``."""
    def change(document):
        target = document
        for step in path[:-1]:
            target = target[step]
        del target[path[-1]]
    return change


@pytest.mark.parametrize('change, message', [
    (_set(('colour',), 'red'), "w.yaml: colour: expected one of the keys name, start, goal, "
     "obstacles, description, time_limit, bounds, stop_on_collision, stall_time, stall_radius, "
     "got the unknown key 'colour'"),
    (_delete(('name',)), 'w.yaml: name: expected a value, got nothing (the key is missing)'),
    (_delete(('start',)), 'w.yaml: start: expected a value, got nothing'),
    (_delete(('goal',)), 'w.yaml: goal: expected a value, got nothing'),
    (_delete(('obstacles',)), 'w.yaml: obstacles: expected a value, got nothing'),
    (_set(('name',), 3), 'w.yaml: name: expected a non-empty string, got 3'),
    (_set(('description',), ['x']), "w.yaml: description: expected a string, got ['x']"),
    (_set(('start',), [0, 0, 1]), 'w.yaml: start: expected a mapping, got [0, 0, 1]'),
    (_set(('start', 'z'), 0.0), "w.yaml: start.z: expected one of the keys x, y, yaw, got the "
     "unknown key 'z'"),
    (_delete(('start', 'yaw')), 'w.yaml: start.yaw: expected a value, got nothing'),
    (_set(('start', 'x'), 'zero'), "w.yaml: start.x: expected a finite number, got 'zero'"),
    (_set(('start', 'x'), True), 'w.yaml: start.x: expected a finite number, got True'),
    (_set(('start', 'y'), math.nan), 'w.yaml: start.y: expected a finite number, got nan'),
    (_set(('goal', 'tolerance'), 0), 'w.yaml: goal.tolerance: expected a positive number, got 0'),
    (_set(('time_limit',), -5), 'w.yaml: time_limit: expected a positive number, got -5'),
    (_set(('obstacles',), {'a': 1}), "w.yaml: obstacles: expected a list of obstacles, got "
     "{'a': 1}"),
    (_set(('obstacles', 0), 'circle'), "w.yaml: obstacles[0]: expected a mapping with a shape, "
     "got 'circle'"),
    (_delete(('obstacles', 0, 'shape')), 'w.yaml: obstacles[0].shape: expected circle, '
     'polygon or segment, got nothing'),
    (_set(('obstacles', 0, 'shape'), 'ellipse'), "w.yaml: obstacles[0].shape: expected circle, "
     "polygon or segment, got 'ellipse'"),
    (_set(('obstacles', 0, 'radius'), -1), 'w.yaml: obstacles[0].radius: expected a positive '
     'number, got -1'),
    (_delete(('obstacles', 0, 'radius')), 'w.yaml: obstacles[0].radius: expected a value, got '
     'nothing'),
    (_set(('obstacles', 0, 'points'), [[0, 0]]), "w.yaml: obstacles[0].points: expected one of "
     "the keys shape, center, radius, motion, got the unknown key 'points'"),
    (_set(('obstacles', 0, 'center'), [1, 2, 3]), 'w.yaml: obstacles[0].center: expected a point '
     '[x, y], got [1, 2, 3]'),
    (_set(('obstacles', 0, 'center'), [1, 'b']), "w.yaml: obstacles[0].center[1]: expected a "
     "finite number, got 'b'"),
    (_set(('obstacles', 1, 'points'), [[0, 0], [1, 0]]), 'w.yaml: obstacles[1].points: expected '
     'a list of at least 3 points [x, y], got [[0, 0], [1, 0]]'),
    (_set(('obstacles', 1, 'points'), [[0, 0], [1, 1], [2, 2]]), 'w.yaml: obstacles[1].points: '
     'expected a polygon of non-zero area, got [[0, 0], [1, 1], [2, 2]]'),
    (_set(('obstacles', 1, 'points'), [[0, 0], [2, 2], [2, 0], [0, 1]]), 'w.yaml: '
     'obstacles[1].points: expected a simple polygon (edges meet only at shared vertices), got '
     'edges 0 and 2 touching or crossing'),
    (_set(('obstacles', 1, 'points'), [[0, 0], [1, 0], [1, 0], [0, 1]]), 'w.yaml: '
     'obstacles[1].points: expected a simple polygon (edges meet only at shared vertices), got '
     'edges 1 and 2 touching or crossing'),
    (_set(('obstacles', 1, 'points'), [[0, 0], [2, 0], [2, 2], [1, 0], [0, 2]]), 'w.yaml: '
     'obstacles[1].points: expected a simple polygon'),
    (_set(('obstacles', 0), {'shape': 'segment', 'points': [[0, 1], [1, 2]], 'thickness': -0.1}),
     'w.yaml: obstacles[0].thickness: expected a number >= 0, got -0.1'),
    (_set(('obstacles', 0), {'shape': 'segment', 'points': [[0, 1], [0, 1]]}),
     'w.yaml: obstacles[0].points: expected two different points, got [[0, 1], [0, 1]]'),
    (_set(('obstacles', 0), {'shape': 'segment', 'points': [[0, 1]]}),
     'w.yaml: obstacles[0].points: expected two points [[x, y], [x, y]], got [[0, 1]]'),
    (_set(('obstacles', 0), {'shape': 'segment', 'points': [[0, 1], [2, 'a']]}),
     "w.yaml: obstacles[0].points[1][1]: expected a finite number, got 'a'"),
    (_set(('obstacles', 0), {'shape': 'segment', 'points': [[-1, 0], [1, 0]], 'thickness': 0.2}),
     'w.yaml: start: expected a point outside every obstacle, got (0.0, 0.0), inside '
     'obstacles[0]'),
    (_set(('obstacles', 0, 'motion'), {'velocity': [1, 0], 'bounce': True}),
     'w.yaml: obstacles[0].motion.bounce: expected world bounds to bounce in (the key bounds), '
     'got no bounds'),
    (_set(('obstacles', 0, 'motion'), {'velocity': [1, 0], 'speed': 1}),
     "w.yaml: obstacles[0].motion.speed: expected one of the keys velocity, bounce, got the "
     "unknown key 'speed'"),
    (_set(('obstacles', 0, 'motion'), {'velocity': 1}),
     'w.yaml: obstacles[0].motion.velocity: expected a point [x, y], got 1'),
    (_set(('stop_on_collision',), 'no'),
     "w.yaml: stop_on_collision: expected true or false, got 'no'"),
    (_set(('stall_time',), 0), 'w.yaml: stall_time: expected a positive number, got 0'),
    (_set(('stall_time',), 'soon'), "w.yaml: stall_time: expected a positive number, got 'soon'"),
    (_set(('stall_radius',), -0.5),
     'w.yaml: stall_radius: expected a positive number, got -0.5'),
    (_set(('bounds',), {'x_min': -1, 'x_max': 8, 'y_min': -1, 'y_max': 16, 'walls': 1}),
     'w.yaml: bounds.walls: expected true or false, got 1'),
    (_set(('obstacles', 2, 'motion', 'speed'), 0), 'w.yaml: obstacles[2].motion.speed: expected '
     'a positive number, got 0'),
    (_set(('obstacles', 2, 'motion', 'loop'), 'yes'), "w.yaml: obstacles[2].motion.loop: "
     "expected true or false, got 'yes'"),
    (_set(('obstacles', 2, 'motion', 'waypoints'), [[7, 4]]), 'w.yaml: '
     'obstacles[2].motion.waypoints: expected a list of at least 2 points [x, y], got [[7, 4]]'),
    (_set(('obstacles', 2, 'motion', 'waypoints'), [[7, 4], [7, 4]]), 'w.yaml: '
     'obstacles[2].motion.waypoints: expected waypoints that are not all the same point'),
    (_set(('obstacles', 2, 'motion', 'fast'), 1), "w.yaml: obstacles[2].motion.fast: expected "
     "one of the keys waypoints, speed, loop, got the unknown key 'fast'"),
    (_set(('start',), {'x': 2.0, 'y': 5.5, 'yaw': 0.0}), 'w.yaml: start: expected a point '
     'outside every obstacle, got (2.0, 5.5), inside obstacles[0]'),
    (_set(('goal',), {'x': 4.5, 'y': 8.5, 'tolerance': 0.1}), 'w.yaml: goal: expected a point '
     'outside every obstacle, got (4.5, 8.5), inside obstacles[1]'),
    (_set(('bounds',), {'x_min': 0, 'x_max': 10, 'y_min': 0}), 'w.yaml: bounds.y_max: expected '
     'a value, got nothing'),
    (_set(('bounds',), {'x_min': 0, 'x_max': -1, 'y_min': 0, 'y_max': 20}), 'w.yaml: '
     'bounds.x_max: expected a number greater than x_min, got -1'),
    (_set(('bounds',), {'x_min': 0, 'x_max': 5, 'y_min': 0, 'y_max': 20}), 'w.yaml: goal: '
     'expected a point inside bounds, got (6.0, 14.0)'),
])
def test_each_validation_error(change, message):
    """Every fault is refused with a message naming its key and the expectation."""
    with pytest.raises(WorldError) as caught:
        world_from_dict(mutated(change), path='w.yaml')
    assert str(caught.value).startswith(message)


def test_top_level_not_a_mapping():
    """An empty or list document is refused."""
    with pytest.raises(WorldError, match='expected a mapping, got None'):
        world_from_dict(None, path='w.yaml')


def test_load_from_path_and_errors(tmp_path):
    """A file loads by path; bad YAML, a missing file and an unknown name are refused."""
    good = tmp_path / 'mine.yaml'
    good.write_text('name: mine\nstart: {x: 0, y: 0, yaw: 0}\n'
                    'goal: {x: 1, y: 1, tolerance: 0.2}\nobstacles: []\n')
    world = load_world(str(good))
    assert world.name == 'mine' and world.obstacles == ()
    assert load_world(good) == world
    broken = tmp_path / 'broken.yaml'
    broken.write_text('name: [unclosed\n')
    with pytest.raises(WorldError, match='broken.yaml: file: expected valid YAML'):
        load_world(broken)
    with pytest.raises(WorldError, match='missing.yaml: file: expected an existing world file'):
        load_world(tmp_path / 'missing.yaml')
    with pytest.raises(WorldError, match='no_such_world: file: .*paper_static'):
        load_world('no_such_world')


def test_installed_worlds_by_name():
    """Both paper worlds are installed and load by name."""
    assert {'paper_static', 'paper_dynamic'} <= set(world_names())
    assert world_path('paper_static').is_file()
    assert load_world('paper_static') == load_world(str(world_path('paper_static')))


# ---------------------------------------------------------------- motion

LOOP = Motion(waypoints=((0.0, 0.0), (4.0, 0.0), (4.0, 3.0)), speed=1.0, loop=True)
PING_PONG = Motion(waypoints=((0.0, 0.0), (4.0, 0.0), (4.0, 3.0)), speed=1.0, loop=False)


@pytest.mark.parametrize('t, expected', [
    (0.0, (0.0, 0.0)), (2.0, (2.0, 0.0)), (4.0, (4.0, 0.0)), (5.5, (4.0, 1.5)),
    (7.0, (4.0, 3.0)),
    (9.5, (4.0 - 0.8 * 2.5, 3.0 - 0.6 * 2.5)),   # on the closing hypotenuse (length 5)
    (12.0, (0.0, 0.0)), (14.0, (2.0, 0.0)), (-1.0, (0.8, 0.6))])
def test_loop_motion(t, expected):
    """A loop runs 4 + 3 + 5 = 12 m round and round at 1 m/s."""
    assert motion_position(LOOP, t) == pytest.approx(expected)


@pytest.mark.parametrize('t, expected', [
    (0.0, (0.0, 0.0)), (5.5, (4.0, 1.5)), (7.0, (4.0, 3.0)), (8.0, (4.0, 2.0)),
    (10.0, (4.0, 0.0)), (12.0, (2.0, 0.0)), (14.0, (0.0, 0.0)), (16.0, (2.0, 0.0))])
def test_ping_pong_motion(t, expected):
    """Ping-pong runs the 7 m polyline forth and back: period 14 s."""
    assert motion_position(PING_PONG, t) == pytest.approx(expected)


def test_obstacle_at_translates_the_shape():
    """A moving shape is translated by p(t) - waypoints[0]; static ones are unchanged."""
    circle = Circle(center=(1.0, 1.0), radius=0.5,
                    motion=Motion(waypoints=((1.0, 1.0), (1.0, 5.0)), speed=0.5))
    moved = obstacle_at(circle, 3.0)
    assert moved.center == pytest.approx((1.0, 2.5))
    assert moved.radius == 0.5 and moved.motion is None
    square = Polygon(points=((0, 0), (1, 0), (1, 1), (0, 1)),
                     motion=Motion(waypoints=((0.5, 0.5), (3.5, 0.5)), speed=2.0))
    moved = obstacle_at(square, 1.0)
    assert np.allclose(moved.points, [(2, 0), (3, 0), (3, 1), (2, 1)])
    # At 2.5 s it has run 5 m of the 3 m track: out and 2 m back, so 1 m from the start.
    assert np.allclose(obstacle_at(square, 2.5).points, [(1, 0), (2, 0), (2, 1), (1, 1)])
    static = Circle(center=(3.0, 3.0), radius=1.0)
    assert obstacle_at(static, 42.0) is static


# ---------------------------------------------------------------- the shipped worlds

def _segment_distance(point, start, end):
    """Distance from ``point`` to the segment ``start -> end``."""
    nearest = geometry.closest_point_on_segment(point, start, end)
    return math.hypot(nearest[0] - point[0], nearest[1] - point[1])


def test_paper_static_matches_the_paper():
    """Start (0, 0) yaw 1, goal (6, 14) within 0.3, three discs each on the straight line."""
    world = load_world('paper_static')
    assert (world.start.x, world.start.y, world.start.yaw) == (0.0, 0.0, 1.0)
    assert (world.goal.x, world.goal.y, world.goal.tolerance) == (6.0, 14.0, 0.3)
    assert world.time_limit == 120.0
    assert len(world.obstacles) == 3
    for obstacle in world.obstacles:
        assert isinstance(obstacle, Circle)
        gap = _segment_distance(obstacle.center, (0.0, 0.0), (6.0, 14.0))
        assert gap < obstacle.radius, 'the straight line from start to goal must hit it'


@pytest.mark.parametrize('name', ['paper_static', 'paper_dynamic', 'corridor', 'clutter_field'])
def test_shipped_worlds_have_a_free_path(name):
    """A 0.2 m disc can get from start to goal (with margin) in the obstacles of time 0."""
    assert free_path(load_world(name), robot_radius=0.2) is not None


def test_paper_dynamic_moving_obstacles_cross_the_path_but_spare_start_and_goal():
    """Each moving disc crosses the start-goal line at some time, never covering start or goal."""
    world = load_world('paper_dynamic')
    assert (world.start.x, world.start.y, world.goal.x, world.goal.y) == (0.0, 0.0, 8.0, 14.0)
    moving = [o for o in world.obstacles if o.motion is not None]
    assert 2 <= len(moving) <= 3
    for obstacle in moving:
        gaps_to_line, gaps_to_ends = [], []
        for t in np.arange(0.0, 60.0, 0.1):
            c = obstacle_at(obstacle, t).center
            gaps_to_line.append(_segment_distance(c, (0, 0), (8, 14)) - obstacle.radius)
            gaps_to_ends.append(min(math.hypot(c[0], c[1]), math.hypot(c[0] - 8, c[1] - 14))
                                - obstacle.radius)
        assert min(gaps_to_line) < 0.0
        assert min(gaps_to_ends) > 0.2 + world.goal.tolerance
