"""Segments, walls, bouncing motion, noise, reset, the generator, ``world check`` and ``show``."""

from dataclasses import replace
import math

import numpy as np
import pytest

from sim_world import geometry
from sim_world.generator import free_path, generate_world, world_to_dict
from sim_world.dynamics import DiffDriveRobot
from fuzzy_apf_nav.robot.body import RobotParams
from fuzzy_apf_nav.robot.sensors import RangeSensorParams
from sim_world.simulation import Simulation
from sim_world.world import (bounds_walls, Circle, Drift, load_world, motion_offset, obstacle_at,
                             Segment, world_from_dict)
from fuzzy_apf_nav.harness.world_cli import main as world_main

WALL = Segment(start=(0.0, 0.0), end=(4.0, 0.0), thickness=0.2)
LINE = Segment(start=(0.0, 0.0), end=(0.0, 2.0))


def document(obstacles, **extra):
    """Return a world document from (0, 0) facing +x to a far goal with these obstacles."""
    doc = {'name': 't', 'start': {'x': 0.0, 'y': 0.0, 'yaw': 0.0},
           'goal': {'x': 20.0, 'y': 0.0, 'tolerance': 0.3}, 'obstacles': obstacles}
    doc.update(extra)
    return doc


@pytest.mark.parametrize('point, expected', [
    ((2.0, 1.0), 0.9), ((2.0, -0.05), -0.05), ((5.0, 0.0), 0.9), ((-3.0, 4.0), 4.9),
    ((4.0, 0.1), 0.0)])
def test_capsule_signed_distance(point, expected):
    """Distance to the segment minus half the thickness: sides, ends, inside, on the boundary."""
    assert geometry.signed_distance(point, WALL) == pytest.approx(expected)


@pytest.mark.parametrize('origin, direction, expected', [
    ((2.0, 2.0), (0.0, -1.0), 1.9),                      # onto the upper side
    ((7.0, 0.0), (-1.0, 0.0), 2.9),                      # onto the rounded end
    ((2.0, 2.0), (0.0, 1.0), math.inf),                  # away
    ((-1.0, 1.0), (1.0, 0.0), 1.0),                      # a thin line, crossed
    ((1.0, 0.0), (0.0, 1.0), 0.0),                       # starting inside
])
def test_segment_ray_casts(origin, direction, expected):
    """Hand-computed ray distances to a thick wall and a zero-thickness line."""
    shape = LINE if origin == (-1.0, 1.0) else WALL
    assert geometry.ray_distance(origin, np.array(direction), shape) == pytest.approx(expected)


def test_capsule_closest_point_is_on_the_boundary():
    """The closest boundary point lies at signed distance 0 and nearest the query."""
    for point in [(2.0, 1.0), (5.0, 1.0), (-0.5, -0.5), (2.0, 0.05)]:
        c = geometry.closest_point(point, WALL)
        assert geometry.signed_distance(c, WALL) == pytest.approx(0.0, abs=1e-12)
        assert math.dist(c, point) == pytest.approx(abs(geometry.signed_distance(point, WALL)))


@pytest.mark.parametrize('gap, collides', [(1e-6, False), (-1e-6, True)])
def test_grazing_contact_with_a_wall(gap, collides):
    """A robot driving along a wall: contact exactly when its disc reaches the wall's face."""
    y = 0.2 + 0.05 + gap  # robot radius + half thickness
    world = world_from_dict(document([{'shape': 'segment', 'points': [[-1.0, y], [5.0, y]],
                                       'thickness': 0.1}]))
    sim = Simulation(world)
    for _ in range(40):
        sim.step(6.0, 6.0)
    assert (sim.outcome == 'collided') == collides
    if collides:
        assert sim.contact_point[1] == pytest.approx(0.2 + gap, abs=1e-9)


def test_bounds_walls_stop_the_robot():
    """With ``walls: true`` driving straight at the +x bound collides 0.2 m before it."""
    world = world_from_dict(document([], bounds={'x_min': -1, 'x_max': 3, 'y_min': -2,
                                                 'y_max': 2, 'walls': True},
                                     goal={'x': 2.0, 'y': 1.5, 'tolerance': 0.1}))
    assert len(world.obstacles) == 4
    sim = Simulation(world)
    while sim.outcome == 'running':
        sim.step(8.0, 8.0)
    assert sim.outcome == 'collided'
    assert sim.contact_point == pytest.approx((3.0, 0.0))
    assert sim.pose()[0] == pytest.approx(2.8, abs=0.01)


def test_stop_on_collision_false_counts_and_continues():
    """The world's ``stop_on_collision: false``: contacts counted, the run goes on."""
    obstacles = [{'shape': 'circle', 'center': [1.0, 0.0], 'radius': 0.1}]
    world = world_from_dict(document(obstacles, stop_on_collision=False))
    sim = Simulation(world)
    for _ in range(60):
        sim.step(8.0, 8.0)
    assert sim.outcome == 'running' and sim.collisions == 1


def test_bouncing_disc_reflects_at_the_bounds():
    """A disc at x=1 (r 0.5) moving +1 m/s in [0, 4] turns at x=3.5 and comes back."""
    world = world_from_dict(document(
        [{'shape': 'circle', 'center': [1.0, 3.0], 'radius': 0.5,
          'motion': {'velocity': [1.0, 0.0], 'bounce': True}}],
        goal={'x': 3.0, 'y': 0.0, 'tolerance': 0.3},
        bounds={'x_min': 0.0, 'x_max': 4.0, 'y_min': -1.0, 'y_max': 4.0}))
    disc = world.obstacles[0]
    assert isinstance(disc.motion, Drift)
    for t, x in [(0.0, 1.0), (2.0, 3.0), (2.5, 3.5), (3.0, 3.0), (5.5, 0.5), (6.0, 1.0),
                 (13.0, 2.0)]:
        assert obstacle_at(disc, t).center == pytest.approx((x, 3.0))


def test_drift_without_bounce_is_a_straight_line():
    """Without bounce the translation is velocity times time, unbounded."""
    assert motion_offset(Drift(velocity=(0.5, -0.25)), 10.0) == (5.0, -2.5)


def test_motor_noise_is_seeded_and_off_by_default():
    """Same seed, same noisy path; another seed, another path; zero noise, the exact model."""
    def path(**params):
        robot = DiffDriveRobot(RobotParams(**params))
        for _ in range(200):
            robot.step(6.0, 6.0, 0.005)
        return robot.pose()
    assert path(voltage_noise=1.0, noise_seed=3) == path(voltage_noise=1.0, noise_seed=3)
    assert path(voltage_noise=1.0, noise_seed=3) != path(voltage_noise=1.0, noise_seed=4)
    assert path(voltage_noise=1.0) != path()
    assert path()[1] == 0.0


def test_sensor_noise_is_seeded_per_step_and_reset_restarts_everything():
    """Noisy readings repeat after reset and do not depend on how often they are read."""
    world = world_from_dict(document([{'shape': 'circle', 'center': [1.5, 0.0], 'radius': 0.3}]))
    sensors = (RangeSensorParams('front', noise=0.05),)
    sim = Simulation(world, robot=RobotParams(voltage_noise=0.5, noise_seed=1), sensors=sensors)
    readings = []
    for _ in range(5):
        readings.append(sim.ranges()['front'])
        sim.ranges()
        sim.step(3.0, 3.0)
    pose = sim.pose()
    clean = 1.5 - 0.3 - 0.2
    assert readings[0] != pytest.approx(clean, abs=1e-6)
    assert readings[0] == pytest.approx(clean, abs=0.25)
    sim.reset()
    again = []
    for _ in range(5):
        again.append(sim.ranges()['front'])
        sim.step(3.0, 3.0)
    assert again == readings and sim.pose() == pose


def test_generated_worlds_are_seeded_valid_and_passable():
    """Same seed same world; the YAML form loads back equal; a free path exists."""
    first = generate_world(5, density=0.3, area=(8.0, 8.0))
    assert first == generate_world(5, density=0.3, area=(8.0, 8.0))
    assert first != generate_world(6, density=0.3, area=(8.0, 8.0))
    assert len(first.obstacles) > 20
    assert world_from_dict(world_to_dict(first)) == first
    stalling = replace(first, stall_time=15.0, stall_radius=0.4)
    assert world_from_dict(world_to_dict(stalling)) == stalling
    path = free_path(first)
    assert path is not None
    points = np.array(path)
    for obstacle in first.obstacles:
        assert np.all(geometry.signed_distances(points, obstacle) > 0.2)


def test_circle_worlds_hold_discs_only_and_refuse_unknown_shapes(tmp_path, capsys):
    """``shapes='circles'``: every obstacle but the bounds walls is a disc of the size range."""
    world = generate_world(2, density=0.12, size_range=(0.1, 0.2), area=(6.0, 6.0),
                           shapes='circles')
    discs = [o for o in world.obstacles if o not in bounds_walls(world.bounds)]
    assert len(discs) > 40
    assert all(isinstance(o, Circle) and 0.1 <= o.radius <= 0.2 for o in discs)
    assert 'circles' in world.description and free_path(world) is not None
    mixed = generate_world(2, density=0.12, size_range=(0.1, 0.2), area=(6.0, 6.0))
    assert any(not isinstance(o, Circle) for o in mixed.obstacles)
    with pytest.raises(ValueError, match='shapes'):
        generate_world(2, shapes='squares')
    out = tmp_path / 'posts.yaml'
    assert world_main(['generate', '2', '--shapes', 'circles', '--density', '0.12', '--size',
                       '0.1', '0.2', '--area', '6', '6', '--out', str(out)]) == 0
    assert load_world(str(out)).obstacles == world.obstacles


def test_free_path_finds_none_through_a_closed_wall():
    """A wall across the whole arena leaves no path."""
    world = world_from_dict(document(
        [{'shape': 'segment', 'points': [[2.0, -3.0], [2.0, 3.0]], 'thickness': 0.1}],
        goal={'x': 4.0, 'y': 0.0, 'tolerance': 0.3},
        bounds={'x_min': -1, 'x_max': 5, 'y_min': -3, 'y_max': 3, 'walls': True}))
    assert free_path(world) is None


def test_world_check_and_show(tmp_path, capsys):
    """``check``: ok and 0, or the message and 2 without a traceback; ``show`` writes a PNG."""
    assert world_main(['check', 'corridor']) == 0
    assert capsys.readouterr().out.strip() == 'ok'
    bad = tmp_path / 'bad.yaml'
    bad.write_text('name: bad\nstart: {x: 0, y: 0, yaw: 0}\ngoal: {x: 1, y: 1, tolerance: -1}\n'
                   'obstacles: []\n')
    assert world_main(['check', str(bad)]) == 2
    err = capsys.readouterr().err
    assert 'bad.yaml: goal.tolerance: expected a positive number, got -1' in err
    assert 'Traceback' not in err
    assert world_main(['check', str(tmp_path / 'missing.yaml')]) == 2
    out = tmp_path / 'c.png'
    assert world_main(['show', 'corridor', '--out', str(out)]) == 0
    assert out.stat().st_size > 5000
