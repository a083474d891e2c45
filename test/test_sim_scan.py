"""The simulated laser scan: ray layout, ranges against analytic geometry, REP 117, noise.

Every range is checked against a distance worked out by hand (a ray leaving a known point in
a known direction, meeting a wall's face or a disc), not against the ray caster itself; the
per-obstacle reference ``geometry.ray_distances`` checks the vectorised caster on a cluttered
world. The node's LaserScan is tested in test_sim_node.py.
"""

from dataclasses import replace
import math

import numpy as np
import pytest

from fuzzy_apf_nav.robot.scan import scan_angles
from fuzzy_apf_nav.robot.sensors import ScanParams
from sim_world import geometry
from sim_world.generator import generate_world
from sim_world.range_sensing import scan_origin, scan_ray_angles
from sim_world.simulation import Simulation
from sim_world.world import world_from_dict

SCAN = ScanParams(enabled=True)
#: The inner faces of the test box: x in [-X, X], y in [-Y, Y].
X, Y = 2.0, 1.5


def world(obstacles=(), start=(0.0, 0.0, 0.0), **keys):
    """Build a world from plain values through the loader (goal far away)."""
    return world_from_dict({
        'name': 'scan_test', 'start': dict(zip(('x', 'y', 'yaw'), start)),
        'goal': {'x': 50.0, 'y': 50.0, 'tolerance': 0.3}, 'time_limit': 100.0,
        'obstacles': list(obstacles), **keys})


def box_walls(thickness=0.2):
    """Four walls whose inner faces are x = +-X, y = +-Y (long enough to close the corners)."""
    h = 0.5 * thickness
    return [
        {'shape': 'segment', 'points': [[X + h, -Y - 0.3], [X + h, Y + 0.3]],
         'thickness': thickness},
        {'shape': 'segment', 'points': [[-X - h, -Y - 0.3], [-X - h, Y + 0.3]],
         'thickness': thickness},
        {'shape': 'segment', 'points': [[-X - 0.3, Y + h], [X + 0.3, Y + h]],
         'thickness': thickness},
        {'shape': 'segment', 'points': [[-X - 0.3, -Y - h], [X + 0.3, -Y - h]],
         'thickness': thickness}]


def box_exit_distance(px, py, angle):
    """Return the distance from (px, py) inside the box to its inner faces along ``angle``."""
    ux, uy = math.cos(angle), math.sin(angle)
    found = []
    if ux > 1e-12:
        found.append((X - px) / ux)
    if ux < -1e-12:
        found.append((-X - px) / ux)
    if uy > 1e-12:
        found.append((Y - py) / uy)
    if uy < -1e-12:
        found.append((-Y - py) / uy)
    return min(found)


def disc_distance(px, py, angle, cx, cy, r):
    """Return the distance from (px, py) outside the disc to it along ``angle`` (inf: miss).

    The ray makes the angle ``theta`` with the direction to the centre at distance ``d``: it
    meets the circle when ``d sin(theta) <= r``, first at ``d cos(theta) - sqrt(r^2 - (d
    sin(theta))^2)``.
    """
    d = math.hypot(cx - px, cy - py)
    theta = angle - math.atan2(cy - py, cx - px)
    across = d * math.sin(theta)
    if abs(across) > r or math.cos(theta) <= 0.0:
        return math.inf
    return d * math.cos(theta) - math.sqrt(r * r - across * across)


def close_to_float32(readings, expected):
    """Assert float32 ``readings`` equal ``expected`` (float64) to within one float32 step."""
    expected = np.asarray(expected, dtype=float)
    assert readings.dtype == np.float32
    assert np.all(np.isfinite(readings) == np.isfinite(expected))
    finite = np.isfinite(expected)
    spacing = np.spacing(np.float32(expected[finite])).astype(float)
    assert np.all(np.abs(readings[finite].astype(float) - expected[finite]) <= spacing)
    assert np.all(readings[~finite] == expected[~finite])


# ---------------------------------------------------------------- parameters and ray layout

def test_scan_params_defaults_and_refusals():
    """The agreed defaults; bad values are refused naming what was wrong."""
    scan = ScanParams()
    assert (scan.enabled, scan.mount_x, scan.mount_y, scan.mount_angle, scan.rays,
            scan.min_range, scan.max_range, scan.noise, scan.publish_every, scan.frame_id) == (
        False, 0.0, 0.0, 0.0, 360, 0.05, 3.5, 0.0, 1, 'scan')
    assert scan.fov == pytest.approx(2.0 * math.pi)
    refused = (({'rays': 0}, 'rays'), ({'min_range': 2.0, 'max_range': 1.0}, 'min_range <'),
               ({'min_range': 1.0, 'max_range': 1.0}, 'min_range <'), ({'fov': 7.0}, 'fov'),
               ({'frame_id': ''}, 'frame_id'), ({'noise': -0.1}, 'noise'),
               ({'publish_every': 0}, 'publish_every'), ({'enabled': 1}, 'enabled'))
    for keys, text in refused:
        with pytest.raises(ValueError, match=text):
            ScanParams(**keys)


@pytest.mark.parametrize('fov, rays, expected', [
    (2.0 * math.pi, 4, [-math.pi, -math.pi / 2, 0.0, math.pi / 2]),
    (math.pi / 2, 5, [-math.pi / 4, -math.pi / 8, 0.0, math.pi / 8, math.pi / 4]),
    (math.pi, 1, [0.0]),
    (2.0 * math.pi, 1, [-math.pi]),
])
def test_ray_angles_per_the_convention(fov, rays, expected):
    """Full circle: -pi + k 2pi/n; narrower: evenly over the fov, ends included; one ray: 0."""
    scan = ScanParams(enabled=True, fov=fov, rays=rays)
    assert scan_ray_angles(scan, 0.0) == pytest.approx(expected, abs=1e-12)
    assert scan_ray_angles(replace(scan, mount_angle=0.5), 1.0) == pytest.approx(
        np.asarray(expected) + 1.5, abs=1e-12)


def test_each_ray_looks_where_its_angle_says():
    """A small post at world angle phi is seen by the one ray whose world angle is phi."""
    yaw, mount_angle, rays = 0.7, -0.4, 72
    scan = ScanParams(enabled=True, rays=rays, mount_angle=mount_angle, max_range=5.0)
    for k in (0, 5, 36, 71):
        phi = yaw + mount_angle - math.pi + k * 2.0 * math.pi / rays
        post = {'shape': 'circle', 'center': [2.0 * math.cos(phi), 2.0 * math.sin(phi)],
                'radius': 0.02}
        readings = Simulation(world([post], start=(0.0, 0.0, yaw)), scan=scan).scan()
        assert np.flatnonzero(np.isfinite(readings)).tolist() == [k]
        assert readings[k] == pytest.approx(1.98, abs=1e-6)


# ---------------------------------------------------------------- ranges against geometry

@pytest.mark.parametrize('start, mount', [
    ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
    ((0.3, -0.4, 0.9), (0.12, -0.05, 0.3)),
    ((-1.1, 0.7, -2.5), (-0.1, 0.08, math.pi)),
])
def test_ranges_inside_a_box_are_the_distances_to_its_faces(start, mount):
    """Each ray reads the distance from the mount point to the box face it meets."""
    mount_x, mount_y, mount_angle = mount
    scan = ScanParams(enabled=True, rays=360, max_range=6.0, mount_x=mount_x,
                      mount_y=mount_y, mount_angle=mount_angle)
    sim = Simulation(world(box_walls(), start=start), scan=scan)
    x, y, yaw = start
    px = x + math.cos(yaw) * mount_x - math.sin(yaw) * mount_y
    py = y + math.sin(yaw) * mount_x + math.cos(yaw) * mount_y
    assert scan_origin(scan, start) == pytest.approx([px, py], abs=1e-12)
    angles = yaw + mount_angle + scan_angles(scan)
    close_to_float32(sim.scan(), [box_exit_distance(px, py, a) for a in angles])


def test_ranges_of_a_disc_are_the_analytic_distances():
    """A disc off to the side: hit rays read the chord's near end, the others +inf."""
    cx, cy, r = 1.5, 0.8, 0.4
    scan = ScanParams(enabled=True, rays=720, fov=math.pi, max_range=3.5, mount_x=0.1)
    start = (0.2, -0.1, 0.3)
    sim = Simulation(world([{'shape': 'circle', 'center': [cx, cy], 'radius': r}],
                           start=start), scan=scan)
    px, py = scan_origin(scan, start)
    angles = start[2] + scan_angles(scan)
    expected = [disc_distance(px, py, a, cx, cy, r) for a in angles]
    assert sum(math.isfinite(e) for e in expected) > 20
    close_to_float32(sim.scan(), expected)


def test_rep117_limits():
    """Beyond max_range +inf, closer than min_range -inf, nothing at all +inf."""
    scan = ScanParams(enabled=True, rays=8, min_range=0.3, max_range=1.0)
    assert np.all(Simulation(world(), scan=scan).scan() == np.inf)
    far = {'shape': 'circle', 'center': [1.5, 0.0], 'radius': 0.2}      # surface at 1.3
    assert np.all(Simulation(world([far]), scan=scan).scan() == np.inf)
    near = {'shape': 'circle', 'center': [0.35, 0.0], 'radius': 0.1}    # surface at 0.25
    readings = Simulation(world([near]), scan=scan).scan()
    ahead = int(np.argmin(np.abs(scan_angles(scan))))
    assert readings[ahead] == -np.inf
    assert np.all(np.delete(readings, ahead) == np.inf)
    edge = {'shape': 'circle', 'center': [0.9, 0.0], 'radius': 0.1}     # surface at 0.8
    assert Simulation(world([edge]), scan=scan).scan()[ahead] == np.float32(0.8)


def test_a_mount_inside_an_obstacle_reads_minus_infinity():
    """The mount point inside a post: every ray reads 0 before REP 117, so -inf."""
    post = {'shape': 'circle', 'center': [0.5, 0.0], 'radius': 0.1}
    scan = ScanParams(enabled=True, rays=16, mount_x=0.5)
    readings = Simulation(world([post]), scan=scan).scan()
    assert np.all(readings == -np.inf)


def test_a_moving_obstacle_is_seen_where_it_is_at_the_tick():
    """After some ticks the scan equals a static world with the disc where it stands now."""
    motion = {'waypoints': [[1.0, -1.0], [1.0, 1.0]], 'speed': 0.5, 'loop': False}
    disc = {'shape': 'circle', 'center': [1.0, -1.0], 'radius': 0.3, 'motion': motion}
    scan = ScanParams(enabled=True, rays=180)
    sim = Simulation(world([disc], stop_on_collision=False), scan=scan)
    for _ in range(20):
        sim.step(0.0, 0.0)
    moved = sim.obstacles_now()[0]
    assert moved.center[1] > -1.0 + 0.4
    cx, cy = moved.center
    angles = scan_angles(scan)
    close_to_float32(sim.scan(), [disc_distance(0.0, 0.0, a, cx, cy, 0.3) for a in angles])


def test_vectorised_scan_equals_the_per_obstacle_reference():
    """On a cluttered generated world every ray equals ``geometry.ray_distances``'s nearest."""
    generated = generate_world(3, density=0.3, size_range=(0.2, 0.5), area=(10.0, 10.0))
    scan = ScanParams(enabled=True, rays=360, max_range=100.0, min_range=0.0)
    sim = Simulation(replace(generated, stop_on_collision=False), scan=scan)
    for _ in range(15):
        sim.step(3.0, 2.0)
    pose = sim.pose()
    origin = scan_origin(scan, pose)
    angles = scan_ray_angles(scan, pose[2])
    directions = np.column_stack([np.cos(angles), np.sin(angles)])
    reference = np.full(len(angles), np.inf)
    for obstacle in sim.obstacles_now():
        reference = np.minimum(reference, geometry.ray_distances(origin, directions, obstacle))
    assert np.isfinite(reference).sum() > 100
    close_to_float32(sim.scan(), reference)


@pytest.mark.parametrize('fov, rays', [(2.0 * math.pi, 720), (2.0 * math.pi, 7),
                                       (4.71238898038469, 270), (6.2, 500),
                                       (math.pi / 3, 9), (1.0, 2), (1.0, 1), (0.0, 5)])
def test_fan_cast_equals_every_ray_against_every_primitive(fov, rays):
    """The scan's culled fan gives the dense caster's numbers within range, any layout."""
    generated = generate_world(5, density=0.35, size_range=(0.15, 0.6), area=(8.0, 8.0),
                               shapes='mixed')
    scan = ScanParams(enabled=True, fov=fov, rays=rays, max_range=3.0)
    sim = Simulation(replace(generated, stop_on_collision=False), scan=scan)
    scene = sim._scene
    rng = np.random.default_rng(7)
    hits = 0
    for _ in range(25):
        pose = (float(rng.uniform(-1.0, 9.0)), float(rng.uniform(-1.0, 9.0)),
                float(rng.uniform(-math.pi, math.pi)))
        origin = scan_origin(scan, pose)
        angles = scan_ray_angles(scan, pose[2])
        directions = np.column_stack([np.cos(angles), np.sin(angles)])
        args = (sim._offset_x, sim._offset_y), sim.bounding_circles_now(), sim.obstacles_now()
        fan = scene.fan_distances(origin, angles, scan.max_range, *args)
        dense = scene.ray_distances([origin], [directions], [scan.max_range], *args)[0]
        within = dense <= scan.max_range
        assert np.array_equal(fan[within], dense[within])
        assert np.all(fan[~within] > scan.max_range)
        hits += int(np.sum(within))
    assert hits >= 5 * rays


# ---------------------------------------------------------------- noise, caching, defaults

def test_noise_is_seeded_per_step_and_independent_of_reads():
    """Same seed and step: same draws however often read; finite returns move, inf stays."""
    wall = {'shape': 'segment', 'points': [[1.0, -0.5], [1.0, 0.5]], 'thickness': 0.1}
    noisy = ScanParams(enabled=True, rays=90, noise=0.01)
    clean = Simulation(world([wall]), scan=replace(noisy, noise=0.0)).scan()
    first = Simulation(world([wall]), scan=noisy)
    second = Simulation(world([wall]), scan=noisy)
    second.ranges()
    second.scan()
    second.scan()
    assert np.array_equal(first.scan(), second.scan())
    finite = np.isfinite(clean)
    assert finite.sum() >= 5
    assert np.all(first.scan()[~finite] == np.inf)
    assert not np.array_equal(first.scan()[finite], clean[finite])
    assert np.max(np.abs(first.scan()[finite] - clean[finite])) < 0.1
    first.step(0.0, 0.0)
    second.step(0.0, 0.0)
    after = first.scan()
    assert np.array_equal(after, second.scan())
    assert not np.array_equal(after[finite], Simulation(world([wall]), scan=noisy).scan()[finite])
    first.reset()
    assert np.array_equal(first.scan(), Simulation(world([wall]), scan=noisy).scan())


def test_scan_returns_a_copy_and_follows_the_ticks():
    """Changing the returned array changes nothing; a step gives the new pose's scan."""
    wall = {'shape': 'segment', 'points': [[1.5, -3.0], [1.5, 3.0]], 'thickness': 0.1}
    scan = ScanParams(enabled=True, rays=4)
    sim = Simulation(world([wall]), scan=scan)
    readings = sim.scan()
    readings[:] = 0.0
    assert sim.scan()[2] == np.float32(1.45)
    for _ in range(10):
        sim.step(4.0, 4.0)
    assert sim.scan()[2] == np.float32(1.45 - sim.pose()[0])


def test_without_a_scan_nothing_changes():
    """No scan (or one not enabled): scan() is None; the cones and the run are unchanged."""
    post = {'shape': 'circle', 'center': [1.2, 0.3], 'radius': 0.2}
    plain = Simulation(world([post]))
    off = Simulation(world([post]), scan=ScanParams())
    on = Simulation(world([post]), scan=SCAN)
    assert plain.scan() is None and off.scan() is None
    for _ in range(30):
        for sim in (plain, off, on):
            sim.ranges()
            sim.step(2.0, 2.5)
        on.scan()
    assert plain.ranges() == off.ranges() == on.ranges()
    assert plain.trajectory == off.trajectory == on.trajectory
    assert plain.metrics() == on.metrics()


# ---------------------------------------------------------------- TF of the scan frame

def test_scan_transform_and_live_tf_static_hold_the_mount():
    """base_link -> frame_id at (mount_x, mount_y), yaw mount_angle; in /tf_static when on."""
    from fuzzy_apf_nav.robot.sensors import default_sensors
    from fuzzy_apf_nav.ros.tf_frames import scan_transform
    from sim_world.live_tf import LiveTF
    from test_live_tf import FakeNode, FakeTFMessage

    scan = ScanParams(enabled=True, mount_x=0.1, mount_y=-0.05, mount_angle=0.3,
                      frame_id='laser')
    transform = scan_transform(scan)
    assert (transform.parent, transform.child) == ('base_link', 'laser')
    assert transform.translation == (0.1, -0.05, 0.0)
    assert transform.yaw == pytest.approx(0.3, abs=1e-12)
    assert transform.apply(1.0, 0.0) == pytest.approx(
        (0.1 + math.cos(0.3), -0.05 + math.sin(0.3)), abs=1e-12)
    for given, frames in ((scan, ['range_front', 'range_left', 'range_right', 'laser']),
                          (replace(scan, enabled=False), ['range_front', 'range_left',
                                                          'range_right']),
                          (None, ['range_front', 'range_left', 'range_right'])):
        node = FakeNode()
        LiveTF(node, 0.2, default_sensors(), tf_message=FakeTFMessage, scan=given)
        [static] = node.sent['/tf_static']
        assert [t.child_frame_id for t in static.transforms] == frames
    node = FakeNode()
    LiveTF(node, 0.2, default_sensors(), tf_message=FakeTFMessage, scan=scan)
    [static_msg] = node.sent['/tf_static']
    laser = static_msg.transforms[-1]
    t, r = laser.transform.translation, laser.transform.rotation
    assert (t.x, t.y, t.z, r.x, r.y, r.z, r.w) == transform.translation + transform.rotation


# ---------------------------------------------------------------- the simulator node

NODE_SCAN = {'sensors.scan.enabled': True, 'sensors.scan.rays': 270,
             'sensors.scan.fov': 4.71238898038469, 'sensors.scan.mount_x': 0.05,
             'sensors.scan.mount_y': -0.02, 'sensors.scan.mount_angle': 0.2,
             'sensors.scan.min_range': 0.1, 'sensors.scan.max_range': 3.0,
             'sensors.scan.publish_every': 2, 'sensors.scan.frame_id': 'laser'}


def stamp_s(header):
    """Return a header's stamp in seconds."""
    return header.stamp.sec + header.stamp.nanosec * 1e-9


@pytest.mark.ros
def test_simulator_node_publishes_the_scan_of_the_simulation(ros_processes):
    """LaserScan on /scan every 2nd tick: fields per the convention, ranges = Simulation.scan."""
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import JointState, LaserScan

    from fuzzy_apf_nav.ros.node_tools import RELIABLE_QOS, SENSOR_QOS
    from ros_helpers import RosTestNode
    from sim_world.world import load_world

    process = ros_processes('sim_world.simulator_node',
                            params={'world': 'clutter_field', **NODE_SCAN})
    with RosTestNode(ros_processes.domain_id) as ros:
        scans, odom = [], []
        ros.node.create_subscription(LaserScan, '/scan', scans.append, SENSOR_QOS)
        ros.node.create_subscription(Odometry, '/odom', odom.append, RELIABLE_QOS)
        command = ros.node.create_publisher(JointState, '/wheel_command', RELIABLE_QOS)
        assert ros.spin_until(lambda: command.get_subscription_count() > 0 and odom, 30.0), \
            process.output()
        for k in range(4):
            msg = JointState(name=['left_wheel_joint', 'right_wheel_joint'],
                             effort=[3.0, 4.0])
            msg.header.stamp = odom[-1].header.stamp
            command.publish(msg)
            assert ros.spin_until(lambda: len(odom) >= k + 2, 10.0), process.output()
        assert ros.spin_until(lambda: len({round(stamp_s(s.header) / 0.05) for s in scans})
                              >= 2, 10.0), process.output()
    scan = ScanParams(**{key.split('.')[-1]: value for key, value in NODE_SCAN.items()})
    sim = Simulation(load_world('clutter_field'), scan=scan)
    expected = {0: sim.scan()}
    for tick in range(1, 5):
        sim.step(3.0, 4.0)
        expected[tick] = sim.scan()
    angles = scan_angles(scan)
    seen = set()
    for msg in scans:
        tick = round(stamp_s(msg.header) / 0.05)
        assert tick % 2 == 0 and stamp_s(msg.header) == pytest.approx(0.05 * tick, abs=1e-9)
        seen.add(tick)
        assert msg.header.frame_id == 'laser'
        assert msg.angle_min == pytest.approx(angles[0], abs=1e-6)
        assert msg.angle_max == pytest.approx(angles[-1], abs=1e-6)
        assert msg.angle_increment == pytest.approx(angles[1] - angles[0], abs=1e-7)
        assert (msg.range_min, msg.range_max) == (pytest.approx(0.1), pytest.approx(3.0))
        assert msg.scan_time == pytest.approx(0.1) and msg.time_increment == 0.0
        ranges = np.asarray(msg.ranges, dtype=np.float32)
        assert np.array_equal(ranges, expected[tick])
        assert np.isfinite(ranges).any()
    assert {0, 2} <= seen


@pytest.mark.ros
def test_simulator_without_scan_has_no_scan_topic_and_refuses_a_bad_one(ros_processes):
    """Default: no /scan publisher. min_range >= max_range: exit 2 naming the scan."""
    from ros_helpers import RosTestNode

    process = ros_processes('sim_world.simulator_node', params={'world': 'paper_static'})
    with RosTestNode(ros_processes.domain_id) as ros:
        assert ros.spin_until(lambda: ros.node.count_publishers('/odom') > 0, 30.0), \
            process.output()
        ros.spin_for(0.5)
        assert ros.node.count_publishers('/scan') == 0
    bad = ros_processes('sim_world.simulator_node',
                        params={'sensors.scan.enabled': True, 'sensors.scan.min_range': 4.0})
    assert bad.wait(30.0) == 2
    assert 'sensors.scan' in bad.output() and 'min_range' in bad.output()


# ---------------------------------------------------------------- the recorder

def test_recorder_defaults_record_the_scan_best_effort():
    """/scan is among the recorder's default topics, subscribed best effort (sensor data)."""
    from fuzzy_apf_nav.nodes.recorder import (DEFAULT_BEST_EFFORT_TOPICS, DEFAULT_TOPIC_TYPES,
                                              PARAMETERS)
    from fuzzy_apf_nav.basics.schema import group_parameters

    assert DEFAULT_TOPIC_TYPES['/scan'] == 'sensor_msgs/msg/LaserScan'
    assert '/scan' in DEFAULT_BEST_EFFORT_TOPICS
    names = group_parameters(PARAMETERS)
    assert {'sensors.scan.enabled', 'sensors.scan.mount_x', 'sensors.scan.mount_y',
            'sensors.scan.mount_angle', 'sensors.scan.frame_id'} <= set(names)


@pytest.mark.ros
def test_recorder_writes_the_scan_and_its_frame_into_the_bag(tmp_path, ros_processes):
    """LaserScans on /scan are recorded (best effort); /tf_static gets base_link -> laser."""
    from rclpy.qos import qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import LaserScan

    from fuzzy_apf_nav.ros.bag import message_counts, read_bag_rosbags, read_metadata
    from fuzzy_apf_nav.ros.node_tools import import_tf_message
    from ros_helpers import RosTestNode

    bag_path = tmp_path / 'bag'
    mount = {'sensors.scan.enabled': True, 'sensors.scan.mount_x': 0.1,
             'sensors.scan.mount_y': 0.02, 'sensors.scan.mount_angle': -0.4,
             'sensors.scan.frame_id': 'laser'}
    recorder = ros_processes('fuzzy_apf_nav.nodes.recorder',
                             params={'output': str(bag_path), 'topics': ['/scan'],
                                     'use_sim_time': True, **mount})
    with RosTestNode(ros_processes.domain_id) as ros:
        clock_pub = ros.node.create_publisher(
            Clock, '/clock', QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        scan_pub = ros.node.create_publisher(LaserScan, '/scan', qos_profile_sensor_data)
        assert ros.spin_until(lambda: scan_pub.get_subscription_count() >= 1
                              and clock_pub.get_subscription_count() >= 1, 20.0), \
            recorder.output()
        assert recorder.wait_for_output('/scan: 1 publisher(s) matched', 20.0), \
            recorder.output()
        clock = Clock()
        clock.clock.sec = 3
        for _ in range(3):
            clock_pub.publish(clock)
            ros.spin_for(0.1)
        for index in range(5):
            msg = LaserScan(angle_min=-1.0, angle_max=1.0, angle_increment=1.0,
                            range_min=0.05, range_max=3.5)
            msg.header.frame_id = 'laser'
            msg.ranges = [float(index), math.inf, -math.inf]
            scan_pub.publish(msg)
            ros.spin_for(0.02)
        ros.spin_for(0.5)
        recorder.send_signal(2)
        assert recorder.wait(20.0) == 0, recorder.output()
    counts = message_counts(bag_path)
    assert counts['/scan'] == 5
    offered = {entry['topic_metadata']['name']: entry['topic_metadata']['offered_qos_profiles']
               for entry in read_metadata(bag_path)['topics_with_message_count']}
    assert [p['reliability'] for p in offered['/scan']] == ['best_effort']
    messages = read_bag_rosbags(bag_path)
    assert [list(m.ranges)[0] for _, m in messages['/scan']] == [0.0, 1.0, 2.0, 3.0, 4.0]
    if import_tf_message() is None:           # synthesized: the mount from the parameters
        [(_, static)] = messages['/tf_static']
        laser = [t for t in static.transforms if t.child_frame_id == 'laser']
        assert [t.header.frame_id for t in laser] == ['base_link']
        t, r = laser[0].transform.translation, laser[0].transform.rotation
        assert (t.x, t.y, t.z) == pytest.approx((0.1, 0.02, 0.0), abs=1e-12)
        assert (r.z, r.w) == pytest.approx((math.sin(-0.2), math.cos(-0.2)), abs=1e-12)
