"""Range sensors and the simulation loop: hand-computed readings, events, metrics, determinism."""

from dataclasses import replace
import math
import time

import numpy as np
import pytest

from fuzzy_apf_nav.robot.body import RobotParams
from fuzzy_apf_nav.robot.sensors import default_sensors, RangeSensorParams
from sim_world.range_sensing import read_range
from sim_world.simulation import Simulation
from sim_world import geometry
from sim_world.world import Circle, load_world, obstacles_at, Polygon, Pose2D, world_from_dict

P = RobotParams()
FRONT, LEFT, RIGHT = default_sensors()


def world(obstacles=(), start=(0.0, 0.0, 0.0), goal=(50.0, 0.0, 0.3), time_limit=120.0,
          **keys):
    """Build a world from plain values (and further world ``keys``) through the loader."""
    return world_from_dict({
        'name': 'test',
        'start': dict(zip(('x', 'y', 'yaw'), start)),
        'goal': dict(zip(('x', 'y', 'tolerance'), goal)),
        'time_limit': time_limit,
        'obstacles': list(obstacles), **keys})


def circle(x, y, r, motion=None):
    """Return a circle obstacle document."""
    document = {'shape': 'circle', 'center': [x, y], 'radius': r}
    if motion:
        document['motion'] = motion
    return document


# ---------------------------------------------------------------- sensors

def test_default_sensors_are_the_architecture_table():
    """Front 0, left +pi/3, right -pi/3; 60 degrees wide, 0.02-3.0 m, 9 rays."""
    assert [(s.name, s.mount_angle) for s in default_sensors()] == [
        ('front', 0.0), ('left', math.pi / 3), ('right', -math.pi / 3)]
    for sensor in default_sensors():
        assert (sensor.fov, sensor.min_range, sensor.max_range, sensor.rays) == (
            pytest.approx(math.pi / 3), 0.02, 3.0, 9)


def test_front_reading_of_a_disc_ahead():
    """Disc at (2, 0) r 0.5, robot at the origin facing +x: rim at 0.2, surface at 1.5."""
    disc = Circle(center=(2.0, 0.0), radius=0.5)
    reading = read_range(FRONT, (0.0, 0.0, 0.0), 0.2, [disc])
    assert reading == float(np.float32(1.3))
    assert math.isinf(read_range(LEFT, (0.0, 0.0, 0.0), 0.2, [disc]))


def test_side_readings_of_a_wall_use_the_nearest_edge_ray():
    """Wall x = 1.2: front reads 1.0; the left cone's lowest ray (30 deg) reads 1.1 / cos 30."""
    wall = Polygon(points=((1.2, -5.0), (2.0, -5.0), (2.0, 5.0), (1.2, 5.0)))
    pose = (0.0, 0.0, 0.0)
    rim_x = 0.2 * math.cos(math.pi / 3)
    expected_side = (1.2 - rim_x) / math.cos(math.pi / 6)
    assert read_range(FRONT, pose, 0.2, [wall]) == pytest.approx(1.0, abs=1e-7)
    assert read_range(LEFT, pose, 0.2, [wall]) == pytest.approx(expected_side, abs=1e-6)
    assert read_range(RIGHT, pose, 0.2, [wall]) == pytest.approx(expected_side, abs=1e-6)


def test_reading_follows_the_robot_pose():
    """The same disc seen by a robot elsewhere and rotated: a pure rigid transform."""
    yaw = 2.0
    x, y = 3.0, -1.0
    centre = (x + 2.0 * math.cos(yaw), y + 2.0 * math.sin(yaw))
    disc = Circle(center=centre, radius=0.5)
    assert read_range(FRONT, (x, y, yaw), 0.2, [disc]) == pytest.approx(1.3, abs=1e-6)


def test_nearest_obstacle_wins():
    """Two discs ahead: the reading is the nearer surface."""
    far = Circle(center=(2.5, 0.0), radius=0.3)
    near = Circle(center=(1.0, 0.0), radius=0.3)
    assert read_range(FRONT, (0.0, 0.0, 0.0), 0.2, [far, near]) == pytest.approx(
        1.0 - 0.3 - 0.2, abs=1e-6)
    assert read_range(FRONT, (0.0, 0.0, 0.0), 0.2, [far]) == pytest.approx(
        2.5 - 0.3 - 0.2, abs=1e-6)


@pytest.mark.parametrize('surface, expected', [
    (3.5, math.inf),             # beyond max_range
    (3.0, 3.0),                  # exactly max_range is still a reading
    (2.5, 2.5),
    (0.03, 0.03),
    (0.01, -math.inf),           # closer than min_range
])
def test_rep117_values(surface, expected):
    """REP 117: +inf beyond max_range, -inf below min_range; float32 values between."""
    wall = Polygon(points=((0.2 + surface, -5.0), (9.0, -5.0), (9.0, 5.0), (0.2 + surface, 5.0)))
    reading = read_range(FRONT, (0.0, 0.0, 0.0), 0.2, [wall])
    if math.isinf(expected):
        assert reading == expected
    else:
        assert reading == float(np.float32(reading))
        assert reading == pytest.approx(expected, abs=1e-6)


def test_empty_world_reads_plus_infinity_and_embedded_sensor_minus_infinity():
    """Nothing around: +inf. A rim inside an obstacle: -inf."""
    assert read_range(FRONT, (0.0, 0.0, 0.0), 0.2, []) == math.inf
    blob = Circle(center=(0.3, 0.0), radius=0.2)
    assert read_range(FRONT, (0.0, 0.0, 0.0), 0.2, [blob]) == -math.inf


def test_narrow_obstacle_between_rays_is_missed():
    """9 rays over 60 deg are 7.5 deg apart: a thin post between two rays is not seen."""
    single = RangeSensorParams('probe', rays=1)
    post = Circle(center=(0.2 + 2.0 * math.cos(0.065), 2.0 * math.sin(0.065)), radius=0.01)
    assert math.isinf(read_range(FRONT, (0.0, 0.0, 0.0), 0.2, [post]))
    assert math.isinf(read_range(single, (0.0, 0.0, 0.0), 0.2, [post]))
    on_axis = Circle(center=(2.2, 0.0), radius=0.01)
    assert read_range(single, (0.0, 0.0, 0.0), 0.2, [on_axis]) == pytest.approx(1.99, abs=1e-6)


# ---------------------------------------------------------------- simulation

def test_initial_state_and_trajectory():
    """Time 0 at the start pose; one trajectory entry per tick, the start included."""
    sim = Simulation(world(start=(1.0, 2.0, 0.5)))
    assert sim.time == 0.0 and sim.outcome == 'running'
    assert sim.pose() == (1.0, 2.0, 0.5)
    assert sim.odometry() == (1.0, 2.0, 0.5, 0.0, 0.0)
    for _ in range(3):
        sim.step(1.0, 1.0)
    assert sim.time == pytest.approx(0.15)
    assert len(sim.trajectory) == 4
    assert sim.trajectory[0] == (0.0, 1.0, 2.0, 0.5)
    assert sim.trajectory[-1] == (sim.time,) + sim.pose()
    assert sim.wheel_speeds()[0] == pytest.approx(K_U(1.0, 0.15))


def K_U(u, t):
    """Analytic wheel speed from rest under a constant voltage."""
    return P.motor_gain * u * (1.0 - math.exp(-t / P.motor_time_constant))


def test_control_period_must_be_a_multiple_of_physics_dt():
    """A period of 0.0512 s is 10.24 physics steps: refused."""
    with pytest.raises(ValueError, match='control_period'):
        Simulation(world(), control_period=0.0512)


def travelled(u, t):
    """Analytic distance from rest driving straight: r K u (t - tau (1 - exp(-t / tau)))."""
    tau = P.motor_time_constant
    return P.wheel_radius * P.motor_gain * u * (t - tau * (1.0 - math.exp(-t / tau)))


def test_goal_reached_at_the_analytic_time():
    """Goal 1.7 m within 0.3 m ahead: reached at the first physics step past 1.4 m travelled."""
    sim = Simulation(world(goal=(1.7, 0.0, 0.3)))
    while sim.outcome == 'running':
        sim.step(6.0, 6.0)
    t = sim.metrics()['time_to_goal_s']
    assert sim.outcome == 'reached'
    assert travelled(6.0, t) >= 1.4 > travelled(6.0, t - P.physics_dt)
    metrics = sim.metrics()
    assert metrics['path_length_m'] == pytest.approx(travelled(6.0, t), rel=1e-9)
    assert metrics['sim_time_s'] == t and metrics['collisions'] == 0
    frozen = (sim.time, sim.pose(), len(sim.trajectory))
    sim.step(12.0, -12.0)
    assert (sim.time, sim.pose(), len(sim.trajectory)) == frozen


def test_timeout_at_the_time_limit():
    """Standing still for the whole limit ends in a timeout at exactly that time."""
    sim = Simulation(world(time_limit=1.0))
    for _ in range(30):
        sim.step(0.0, 0.0)
    assert sim.outcome == 'timeout'
    assert sim.time == pytest.approx(1.0)
    assert sim.metrics()['time_to_goal_s'] is None
    assert len(sim.trajectory) == 21


def test_a_stall_ends_the_run_as_a_timeout_after_stall_time():
    """Standing still: stalled timeout at stall_time; without the key, only time_limit ends it."""
    sim = Simulation(world(time_limit=10.0, stall_time=1.5))
    while sim.outcome == 'running':
        sim.step(0.0, 0.0)
    assert sim.outcome == 'timeout' and sim.metrics()['stalled'] is True
    assert sim.time == pytest.approx(1.5)
    plain = Simulation(world(time_limit=2.0))
    while plain.outcome == 'running':
        plain.step(0.0, 0.0)
    assert plain.time == pytest.approx(2.0) and plain.metrics()['stalled'] is False


def test_turning_in_place_stalls_and_driving_on_does_not():
    """Spinning stays within the radius (stalls); a straight drive leaves it (times out)."""
    spin = Simulation(world(time_limit=10.0, stall_time=2.0, stall_radius=0.3))
    while spin.outcome == 'running':
        spin.step(3.0, -3.0)
    assert spin.metrics()['stalled'] and spin.time == pytest.approx(2.0)
    assert math.hypot(*spin.pose()[:2]) < 0.3
    drive = Simulation(world(time_limit=4.0, stall_time=2.0, stall_radius=0.3))
    while drive.outcome == 'running':
        drive.step(2.0, 2.0)
    assert drive.outcome == 'timeout' and not drive.metrics()['stalled']
    assert drive.time == pytest.approx(4.0)


def test_the_stall_clock_restarts_when_the_robot_leaves_the_radius():
    """Drive 2 s (over a metre), then stand: the stall comes 2 s after the robot settled."""
    sim = Simulation(world(time_limit=20.0, stall_time=2.0, stall_radius=0.3))
    for _ in range(40):
        sim.step(6.0, 6.0)
    while sim.outcome == 'running':
        sim.step(0.0, 0.0)
    assert sim.metrics()['stalled'] and math.hypot(*sim.pose()[:2]) > 1.0
    end = np.array(sim.pose()[:2])
    # the anchor lies within 0.3 m of the resting point, so it was set after the robot was
    # last 0.6 m away from there, and no later than the robot came to rest (its coast is short)
    last_far = max(t for t, x, y, _ in sim.trajectory if np.hypot(*(end - (x, y))) > 0.6)
    assert last_far + 2.0 <= sim.time <= 2.0 + 2.0 + 0.5


@pytest.mark.parametrize('offset, collides', [(-0.001, True), (0.001, False)])
def test_grazing_collision(offset, collides):
    """Driving along y = 0 past a disc whose gap to the robot's disc is +-1 mm."""
    radius = 0.3
    sim = Simulation(world([circle(3.0, P.radius + radius + offset, radius)],
                           goal=(6.0, 0.0, 0.3)))
    while sim.outcome == 'running':
        sim.step(8.0, 8.0)
    metrics = sim.metrics()
    if collides:
        # The run ends at the first physics step in contact, before the deepest point.
        assert offset <= metrics['min_clearance_m'] < 0.0
        assert sim.outcome == 'collided' and metrics['collisions'] == 1
        x, y = sim.contact_point
        assert math.hypot(x - 3.0, y - (P.radius + radius + offset)) == pytest.approx(radius)
        assert metrics['time_to_goal_s'] is None
    else:
        assert metrics['min_clearance_m'] == pytest.approx(offset, abs=2e-5)
        assert sim.outcome == 'reached' and metrics['collisions'] == 0


def test_collision_with_a_polygon_records_the_contact_point():
    """Drive into a wall at x = 2: contact once the centre passes x = 1.8, point on the face."""
    wall = {'shape': 'polygon', 'points': [[2, -1], [3, -1], [3, 1], [2, 1]]}
    sim = Simulation(world([wall], goal=(5.0, 3.0, 0.3)))
    while sim.outcome == 'running':
        sim.step(6.0, 6.0)
    assert sim.outcome == 'collided'
    assert 1.8 - 0.01 < sim.pose()[0] < 1.8 + 0.01
    assert sim.contact_point == pytest.approx((2.0, 0.0), abs=1e-12)


def test_moving_obstacle_hits_a_standing_robot_at_the_analytic_time():
    """Disc r 0.3 from x = -3 at 0.5 m/s: touches the 0.2 m robot when its centre is at -0.5."""
    motion = {'waypoints': [[-3.0, 0.0], [3.0, 0.0]], 'speed': 0.5, 'loop': False}
    sim = Simulation(world([circle(-3.0, 0.0, 0.3, motion)], goal=(0.0, 5.0, 0.3)))
    sim.step(0.0, 0.0)
    assert sim.obstacles_now()[0].center == pytest.approx((-3.0 + 0.5 * 0.05, 0.0))
    while sim.outcome == 'running':
        sim.step(0.0, 0.0)
    assert sim.outcome == 'collided'
    assert 5.0 - 1e-9 < sim.time <= 5.0 + P.physics_dt + 1e-9
    assert sim.contact_point == pytest.approx((-0.2, 0.0), abs=0.01)


def test_ranges_see_moving_obstacles_at_the_current_time():
    """A disc approaching the front sensor: the reading shrinks by speed * elapsed time."""
    motion = {'waypoints': [[3.5, 0.0], [1.0, 0.0]], 'speed': 1.0, 'loop': False}
    sim = Simulation(world([circle(3.5, 0.0, 0.5, motion)], goal=(0.0, 5.0, 0.3)))
    assert sim.ranges()['front'] == pytest.approx(3.5 - 0.5 - 0.2, abs=1e-6)
    for _ in range(10):
        sim.step(0.0, 0.0)
    readings = sim.ranges()
    assert readings['front'] == pytest.approx(3.5 - 0.5 - 0.5 - 0.2, abs=1e-6)
    assert set(readings) == {'front', 'left', 'right'}


def test_contact_episodes_counted_once_each_when_not_stopping():
    """Driving through two separate discs with stop_on_collision=False: two collisions."""
    sim = Simulation(world([circle(2.0, 0.0, 0.3), circle(4.0, 0.0, 0.3)], goal=(6.0, 0.0, 0.3)),
                     stop_on_collision=False)
    while sim.outcome == 'running':
        sim.step(8.0, 8.0)
    assert sim.outcome == 'reached'
    assert sim.metrics()['collisions'] == 2
    assert [round(x, 6) for _, x, _ in sim.contacts] == [1.7, 3.7]


def test_straight_drive_in_paper_static_collides():
    """Facing the goal and driving straight, the robot hits the first disc of paper_static."""
    base = load_world('paper_static')
    heading = math.atan2(base.goal.y, base.goal.x)
    sim = Simulation(world([circle(*o.center, o.radius) for o in base.obstacles],
                           start=(0.0, 0.0, heading), goal=(6.0, 14.0, 0.3)))
    while sim.outcome == 'running':
        sim.step(6.0, 6.0)
    assert sim.outcome == 'collided'
    x, y = sim.contact_point
    assert math.hypot(x - 2.0, y - 5.0) == pytest.approx(0.8)


def ranges_driven(sim):
    """Steer like a toy reactive controller: away from the nearer side, slower near obstacles."""
    readings = sim.ranges()
    front = min(readings['front'], 3.0) if readings['front'] > 0 else 0.0
    left = min(readings['left'], 3.0) if readings['left'] > 0 else 0.0
    right = min(readings['right'], 3.0) if readings['right'] > 0 else 0.0
    base = 2.0 + 2.0 * front
    turn = 2.0 * (left - right)
    return base - turn, base + turn


def test_deterministic_runs_and_speed_report():
    """Two runs of the dynamic world with the same controller are identical."""
    results = []
    for _ in range(2):
        sim = Simulation(load_world('paper_dynamic'))
        started = time.perf_counter()
        for _ in range(400):
            sim.step(*ranges_driven(sim))
        elapsed = time.perf_counter() - started
        results.append((sim.trajectory, sim.metrics(), sim.ranges(), sim.wheel_angles()))
    assert results[0] == results[1]
    assert len(results[0][0]) > 50
    print(f'\npaper_dynamic: {len(sim.trajectory) - 1} control ticks (with 3 range reads each) '
          f'in {elapsed:.3f} s = {(len(sim.trajectory) - 1) * sim.substeps / elapsed:.0f} '
          'physics steps per second')


def test_moving_polygon_contact_point_is_on_the_moved_face():
    """A 1 m square sliding down at 1 m/s onto a standing robot: its lower face reaches y = 0.2."""
    square = {'shape': 'polygon', 'points': [[-0.5, 2.0], [0.5, 2.0], [0.5, 3.0], [-0.5, 3.0]],
              'motion': {'waypoints': [[0.0, 2.0], [0.0, -5.0]], 'speed': 1.0}}
    sim = Simulation(world([square], goal=(5.0, 0.0, 0.3)))
    while sim.outcome == 'running':
        sim.step(0.0, 0.0)
    assert sim.outcome == 'collided'
    assert 1.8 - 1e-9 < sim.time <= 1.8 + P.physics_dt + 1e-9
    x, y = sim.contact_point
    assert x == pytest.approx(0.0, abs=1e-12)
    assert y == pytest.approx(2.0 - sim.time, abs=1e-9)


def test_min_clearance_equals_brute_force_over_every_physics_step():
    """The bounding-circle shortcut changes nothing: compare with checking every obstacle.

    Driving straight through paper_dynamic without stopping at contacts passes near, into and
    away from obstacles, static and moving.
    """
    base = load_world('paper_dynamic')
    sim = Simulation(replace(base, start=Pose2D(0.0, 0.0, 1.05)), control_period=P.physics_dt,
                     stop_on_collision=False)
    for _ in range(4000):
        sim.step(8.0, 8.0)
    brute_force = min(
        min(geometry.signed_distance((x, y), o) for o in obstacles_at(base.obstacles, t))
        for t, x, y, _ in sim.trajectory) - P.radius
    assert sim.metrics()['min_clearance_m'] == brute_force
    assert sim.metrics()['collisions'] >= 2


@pytest.mark.parametrize('name', ['clutter', 'dynamic', 'trap_u', 'corridor'])
def test_ray_scene_reads_as_the_per_obstacle_reference(name):
    """Simulation.ranges (all primitives at once) equals read_range obstacle by obstacle.

    Random poses, some inside obstacles (reading 0 there, -inf on the wire), and for the
    dynamic world at several times, so that moving obstacles' primitives are displaced.
    """
    from fuzzy_apf_nav.evaluation import suites
    world = {'clutter': lambda: suites.clutter_world(5),
             'dynamic': lambda: suites.dynamic_world(1002)}.get(name, lambda: load_world(name))()
    sim = Simulation(world, stop_on_collision=False)
    rng = np.random.default_rng(11)
    (x0, x1), (y0, y1) = (world.bounds['x_min'], world.bounds['x_max']), \
        (world.bounds['y_min'], world.bounds['y_max'])
    compared = inside = 0
    for tick in range(40):
        for _ in range(10):
            pose = (float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)),
                    float(rng.uniform(-math.pi, math.pi)))
            sim.robot.x, sim.robot.y, sim.robot.yaw = pose
            sim._ranges = None
            got = sim.ranges()
            for index, sensor in enumerate(sim.sensors):
                expected = read_range(sensor, pose, sim.params.radius, sim.obstacles_now(),
                                      (sim.params.noise_seed, sim.physics_steps, index))
                assert got[sensor.name] == expected, (pose, sensor.name)
                compared += 1
                inside += expected == -math.inf
        sim.step(0.0, 0.0)
    assert compared == 1200 and inside > 0


def test_clearance_and_contacts_equal_an_exact_check_at_every_physics_step():
    """The simulator skips its exact checks while the odometer says no obstacle can have come
    closer than the least clearance so far; its least clearance and contact episodes must
    still equal those of measuring every obstacle exactly after every physics step."""
    from fuzzy_apf_nav.evaluation.suites import clutter_world
    world = clutter_world(4)
    robot = RobotParams()
    sim = Simulation(world, robot=robot, control_period=robot.physics_dt,
                     stop_on_collision=False)
    rng = np.random.default_rng(3)
    voltages = (6.0, 6.0)
    exact, inside, episodes = math.inf, False, 0
    for step in range(6000):
        if step % 150 == 0:                       # a new random drive every 0.75 s
            voltages = tuple(rng.uniform(-4.0, 12.0, 2))
        sim.step(*voltages)
        x, y = sim.robot.x, sim.robot.y
        clearance = min(geometry.signed_distance((x, y), o) for o in world.obstacles) \
            - robot.radius
        exact = min(exact, clearance)
        if clearance < 0.0 and not inside:
            episodes += 1
        inside = clearance < 0.0
        assert sim.min_clearance == exact, f'step {step}'
        if sim.outcome != 'running':
            break
    assert sim.collisions == episodes and episodes > 0       # the drive does touch things
