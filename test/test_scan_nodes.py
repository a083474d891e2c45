"""The planner and the fuzzy controller reading a sensor_msgs/LaserScan (``sensor_input``).

Three node processes share one domain, each in its own namespace, started once for the module:
``/p`` the planner and ``/f`` the fuzzy controller with ``sensor_input: scan``, ``/r`` the fuzzy
controller with the default ``ranges``. The test process feeds them ticks (odometry, a goal or
a setpoint, the scan or the three ranges, all stamped with the tick) and reads what they
publish and log. Synthetic scans: REP 117 values are read as such (all ``+inf``, all NaN, one
ray, a full circle); malformed ones (no ranges, ``angle_max < angle_min``, another frame, ...)
are refused with one log line per episode and their tick gets a zero setpoint and a zero
``cmd_vel``. A full-circle scan of a wall ahead moves the fuzzy controller as the three Range
messages of the same wall do. The ``both`` pairing and the message checks are tested on nodes
in this process.
"""

import math
import re

from geometry_msgs.msg import PoseStamped, Twist, Vector3Stamped
from hypothesis import given, HealthCheck, settings, strategies as st
from nav_msgs.msg import Odometry
import numpy as np
import pytest
import rclpy
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import LaserScan, Range

from fuzzy_apf_nav.robot.scan import sensor_topics
from fuzzy_apf_nav.ros.node_tools import (laser_scan_refusal, LATCHED_QOS, RELIABLE_QOS,
                                          SENSOR_QOS, ScanReader)
from ros_helpers import (ManagedProcess, release_domain_id, reserve_domain_id, ros_env,
                         RosTestNode)
from tick_messages import desired, odom, range_msg, set_stamp, TICK

pytestmark = pytest.mark.ros

SENSORS = ('front', 'left', 'right')
#: The scanner of the tests: the simulator's default ``sensors.scan.*`` (full circle, 360 rays).
RAYS, RANGE_MIN, RANGE_MAX = 360, 0.05, 3.5
#: The nodes of the module: namespace -> (module, parameters).
NODES = {
    'p': ('fuzzy_apf_nav.nodes.planner', {'sensor_input': 'scan'}),
    'f': ('fuzzy_apf_nav.nodes.fuzzy_controller', {'sensor_input': 'scan'}),
    'r': ('fuzzy_apf_nav.nodes.fuzzy_controller', {}),
}
SETPOINT = (0.5, 0.0)
GOAL = (5.0, 0.0)


def laser(t_ns, ranges, angle_min=-math.pi, increment=None, angle_max=None, frame='scan',
          range_min=RANGE_MIN, range_max=RANGE_MAX):
    """Return a LaserScan stamped ``t_ns``; by default a full circle of ``len(ranges)`` rays.

    ``increment`` defaults to ``2 pi / rays`` (0 for one ray), ``angle_max`` to the last ray's
    angle ``angle_min + (rays - 1) * increment``.
    """
    rays = len(ranges)
    if increment is None:
        increment = 2.0 * math.pi / rays if rays > 1 else 0.0
    msg = set_stamp(LaserScan(), t_ns)
    msg.header.frame_id = frame
    msg.angle_min, msg.angle_increment = float(angle_min), float(increment)
    msg.angle_max = float(angle_min + max(rays - 1, 0) * increment if angle_max is None
                          else angle_max)
    msg.range_min, msg.range_max = float(range_min), float(range_max)
    msg.ranges = [float(r) for r in ranges]
    return msg


def wall_ranges(distance, normal=0.0, rays=RAYS):
    """Return the full-circle ranges from the robot's centre of a wall ``distance`` away.

    The wall is the line ``x cos(normal) + y sin(normal) = distance`` in base_link.
    """
    angles = -math.pi + np.arange(rays) * (2.0 * math.pi / rays)
    cos = np.cos(angles - normal)
    ranges = np.full(rays, math.inf)
    ahead = cos > 1e-9
    ranges[ahead] = distance / cos[ahead]
    return np.where(ranges <= RANGE_MAX, ranges, math.inf)


def wall_cones(distance, normal=0.0, radius=0.2, half=math.pi / 6):
    """Return what the three default cones read of that wall, from their origins on the rim.

    The front cone's nearest return is the wall's foot (``normal`` within the cone); a side
    cone, mounted at +-60 degrees, sees the wall first along its edge nearer the normal.
    """
    readings = {}
    for name, mount in (('front', 0.0), ('left', 2.0 * half), ('right', -2.0 * half)):
        gap = distance - radius * math.cos(mount - normal)
        off = max(0.0, abs(normal - mount) - half)
        readings[name] = gap / math.cos(off)
    return readings


#: The wall's normal in the comparison: 0.15 rad left of the heading, so that the left cone
#: reads nearer than the right one and the turn's side is no tie.
WALL_NORMAL = 0.15


#: The malformed scans: name -> (scan of tick ``t``, text of the refusal's log line).
REFUSED = {
    'empty': (lambda t: laser(t, []), 'expected at least one range'),
    'angle_max below angle_min': (
        lambda t: laser(t, [1.0] * 10, angle_min=0.5, increment=-0.1, angle_max=-0.4),
        'angle_max'),
    'another frame': (lambda t: laser(t, [math.inf] * RAYS, frame='laser'),
                      "frame 'laser', expected 'scan'"),
    'increment zero with several rays': (lambda t: laser(t, [1.0] * 10, increment=0.0),
                                         'angle_increment'),
    'ranges not fitting the angles': (
        lambda t: laser(t, [1.0] * 10, angle_min=-0.5, increment=0.01, angle_max=0.5),
        'not at angle_max'),
    'range_min above range_max': (lambda t: laser(t, [1.0] * 10, range_min=4.0),
                                  'range_min'),
    'non-finite angle': (lambda t: laser(t, [1.0] * 10, angle_min=math.nan), 'finite angles'),
}
#: Scans the nodes read (REP 117): name -> (scan of tick ``t``, the fuzzy controller's speed:
#: the setpoint's, zero, or None: any finite one).
READABLE = {
    'all inf': (lambda t: laser(t, [math.inf] * RAYS), SETPOINT[0]),
    'all NaN': (lambda t: laser(t, [math.nan] * RAYS), 0.0),
    'one ray': (lambda t: laser(t, [3.0], angle_min=0.0), SETPOINT[0]),
    'all -inf': (lambda t: laser(t, [-math.inf] * RAYS), None),
}


#: A tick not answered within TICK_RESEND_S wall seconds is published again, TICK_SENDS times.
TICK_RESEND_S = 2.0
TICK_SENDS = 10


class Graph:
    """The module's three nodes, the test node that feeds them and what they published."""

    def __init__(self, ros, processes):
        """Create the publishers and subscriptions of every namespace on ``ros``'s node."""
        self.ros, self.processes, self.k = ros, processes, 0
        node = ros.node
        self.setpoints, self.commands = [], {'f': [], 'r': []}
        self.readers = [node.create_subscription(Vector3Stamped, '/p/apf/desired_velocity',
                                                 self.setpoints.append, RELIABLE_QOS)]
        for ns, out in self.commands.items():
            self.readers.append(node.create_subscription(Twist, f'/{ns}/cmd_vel', out.append,
                                                         RELIABLE_QOS))
        self.odom = {ns: node.create_publisher(Odometry, f'/{ns}/odom', RELIABLE_QOS)
                     for ns in NODES}
        self.scan = {ns: node.create_publisher(LaserScan, f'/{ns}/scan', SENSOR_QOS)
                     for ns in NODES}
        self.desired = {ns: node.create_publisher(Vector3Stamped, f'/{ns}/apf/desired_velocity',
                                                  RELIABLE_QOS) for ns in ('f', 'r')}
        self.ranges = {name: node.create_publisher(Range, f'/r/range/{name}', SENSOR_QOS)
                       for name in SENSORS}
        self.goal = node.create_publisher(PoseStamped, '/p/goal_pose', LATCHED_QOS)

    def connected(self):
        """Tell whether every node subscribes what it reads and the test node hears it.

        Counted on the test node's own endpoints (each one's matched peers), not in its view of
        the graph: a reliable reader gets only what was written after its writer matched it.
        """
        writers = ([self.odom[ns] for ns in NODES] + [self.scan[ns] for ns in ('p', 'f')]
                   + list(self.ranges.values()) + list(self.desired.values()) + [self.goal])
        return (all(writer.get_subscription_count() >= 1 for writer in writers)
                and all(reader.get_publisher_count() >= 1 for reader in self.readers))

    def send_goal(self):
        """Give the planner the goal straight ahead; wait until it logs taking it.

        Sent again every TICK_RESEND_S until taken, as the launcher does: the planner's reader
        is volatile, so a goal written before that reader matched is not replayed to it.
        """
        for _ in range(TICK_SENDS):
            self.goal.publish(goal_pose())
            if self.ros.spin_until(lambda: 'goal (5.00, 0.00)' in self.log('p'), TICK_RESEND_S):
                return
        assert 'goal (5.00, 0.00)' in self.log('p'), self.log('p')

    def log(self, ns):
        """Return everything node ``ns`` printed so far."""
        return self.processes[ns].output()

    def tick(self, scan, cones=None, ranges_scan=None, setpoint=SETPOINT):
        """Feed one tick to all three nodes; return (setpoint, cmd_vel of f, cmd_vel of r).

        ``scan(t)`` makes the scan of ``/p`` and ``/f``, ``cones`` the readings of ``/r``'s
        three ranges (None: nothing in range), ``ranges_scan(t)`` a scan for ``/r/scan``,
        which it must not read. Waits until each node answered the tick.
        """
        self.k += 1
        t = self.k * TICK
        counts = {ns: len(out) for ns, out in self.commands.items()}

        def publish():
            for ns in ('f', 'r'):
                self.desired[ns].publish(desired(t, *setpoint))
            for ns in NODES:
                self.odom[ns].publish(odom(t))
            for ns in ('p', 'f'):
                self.scan[ns].publish(scan(t))
            for name in SENSORS:
                self.ranges[name].publish(range_msg(t, (cones or {}).get(name, math.inf)))
            if ranges_scan is not None:
                self.scan['r'].publish(ranges_scan(t))

        def answered():
            return (any(m.header.stamp == odom(t).header.stamp for m in self.setpoints)
                    and all(len(out) > counts[ns] for ns, out in self.commands.items()))
        # As the lockstep simulator does: a tick not answered is published again (a best-effort
        # scan sent before the node's reader matched this writer is dropped for good).
        for _ in range(TICK_SENDS):
            publish()
            if self.ros.spin_until(answered, TICK_RESEND_S):
                break
        assert answered(), (
            f'tick {self.k} not answered: setpoints {[m.header.stamp for m in self.setpoints]}, '
            f'commands {counts} -> {dict((ns, len(out)) for ns, out in self.commands.items())}')
        setpoint_msg = next(m for m in self.setpoints if m.header.stamp == odom(t).header.stamp)
        return setpoint_msg, self.commands['f'][-1], self.commands['r'][-1]

    def free_ticks(self, count):
        """Feed ``count`` ticks of free space (an all-inf scan, nothing in range)."""
        for _ in range(count):
            answer = self.tick(lambda t: laser(t, [math.inf] * RAYS))
        return answer


@pytest.fixture(scope='module')
def graph(tmp_path_factory):
    """Start the module's nodes once; yield a :class:`Graph` connected to them."""
    base = tmp_path_factory.mktemp('scan_nodes')
    domain = reserve_domain_id()
    env = ros_env(base, domain)
    processes = {ns: ManagedProcess(module, env, base / f'{ns}.log',
                                    params={'use_sim_time': True, **params},
                                    ros_args=['-r', f'__ns:=/{ns}'])
                 for ns, (module, params) in NODES.items()}
    try:
        for process in processes.values():
            process.start()
        with RosTestNode(domain, 'scan_nodes_test') as ros:
            graph = Graph(ros, processes)
            assert ros.spin_until(graph.connected, 90.0), {
                ns: p.output() for ns, p in processes.items()}
            graph.send_goal()
            graph.free_ticks(2)
            yield graph
    finally:
        for process in processes.values():
            process.stop()
        release_domain_id(domain)


def moves(setpoint):
    """Tell whether a setpoint asks for motion toward the goal straight ahead."""
    return setpoint.vector.x > 0.05 and math.isfinite(setpoint.vector.y)


def is_zero(twist):
    """Tell whether a cmd_vel commands no motion."""
    return twist.linear.x == 0.0 and twist.angular.z == 0.0


def count(text, pattern):
    """Return how many lines of ``text`` contain ``pattern``."""
    return sum(pattern in line for line in text.splitlines())


def test_scan_nodes_subscribe_the_scan_and_the_ranges_node_does_not(graph):
    """``scan``: /scan (LaserScan) and no ranges; ``ranges``: the three ranges and no /scan."""
    node = graph.ros.node
    for ns, name in (('p', 'planner'), ('f', 'fuzzy_controller'), ('r', 'fuzzy_controller')):
        # The fixture waited for the topics, not for every node's name: Fast DDS may tell the
        # node's own announcement up to its announcement period (3 s) later.
        assert graph.ros.spin_until(
            lambda: (name, f'/{ns}') in node.get_node_names_and_namespaces(), 20.0), (ns, name)
        subs = dict((t, types[0]) for t, types in
                    node.get_subscriber_names_and_types_by_node(name, f'/{ns}'))
        if ns == 'r':
            assert f'/{ns}/scan' not in subs
            assert all(subs.get(f'/r/range/{s}') == 'sensor_msgs/msg/Range' for s in SENSORS)
        else:
            assert subs.get(f'/{ns}/scan') == 'sensor_msgs/msg/LaserScan', subs
            assert not any('/range/' in topic for topic in subs), subs


@pytest.mark.parametrize('case', sorted(REFUSED))
def test_malformed_scans_are_refused_once_and_stop_the_robot(graph, case):
    """A malformed scan: one log line naming it per episode, zero setpoint and cmd_vel, no crash.

    The next valid scan ends the episode (logged once) and the nodes move again.
    """
    make, reason = REFUSED[case]
    graph.free_ticks(1)
    before = {ns: count(graph.log(ns), 'scan refused') for ns in ('p', 'f')}
    for _ in range(3):
        setpoint, command, ranges_command = graph.tick(make)
        assert (setpoint.vector.x, setpoint.vector.y) == (0.0, 0.0)
        assert is_zero(command)
        assert ranges_command.linear.x > 0.1          # the ranges node reads no scan
    setpoint, command, _ = graph.free_ticks(1)
    assert moves(setpoint) and command.linear.x > 0.1
    graph.ros.spin_for(0.3)
    for ns in ('p', 'f'):
        log = graph.log(ns)
        lines = [line for line in log.splitlines() if 'scan refused' in line]
        assert len(lines) == before[ns] + 1, log
        assert reason in lines[-1], lines[-1]
        assert log.rstrip().splitlines()[-1].endswith('scan: fault over, resuming'), log
        assert graph.processes[ns].is_running()


@pytest.mark.parametrize('case', sorted(READABLE))
def test_rep117_scans_are_read(graph, case):
    """All +inf, all NaN, one ray, all -inf: read, not refused; commands as REP 117 says.

    Nothing in range, or one return 3 m ahead: the setpoint and cmd_vel of free space. NaN is
    an invalid reading: no map point (the setpoint moves on), but a cone a NaN ray crosses
    reads an obstacle at the rim: the fuzzy controller stops. -inf of a scanner at the centre
    (closer than range_min: inside the body) adds no point: read, finite commands.
    """
    make, speed = READABLE[case]
    graph.free_ticks(1)
    before = {ns: count(graph.log(ns), 'scan refused') for ns in ('p', 'f')}
    for _ in range(2):
        setpoint, command, _ = graph.tick(make)
    assert all(math.isfinite(v) for v in (setpoint.vector.x, setpoint.vector.y,
                                          command.linear.x, command.angular.z))
    assert moves(setpoint)
    if speed is not None:
        assert command.linear.x == pytest.approx(speed, abs=0.05 if speed else 1e-6)
    graph.free_ticks(1)
    for ns in ('p', 'f'):
        assert count(graph.log(ns), 'scan refused') == before[ns], graph.log(ns)


def test_wall_in_a_scan_moves_the_fuzzy_controller_as_three_ranges_do(graph):
    """A full-circle scan of a wall 0.6 m ahead and three cones' readings of it: one cmd_vel.

    The wall's normal is 0.15 rad to the left: the cones read about 0.40 m ahead, 0.51 m left
    and 0.67 m right; the scan's sectors read the same within one ray's spacing, so both
    controllers slow down and turn (right, away from the nearer side) alike. The fuzzy inputs
    of both are compared by their commands after a lead-in of free space long enough for the
    approach alarm (1 s hold) to be quiet in both.
    """
    _, free, _ = graph.free_ticks(25)
    walls = []
    for distance in (0.7, 0.6):
        _, command, ranges_command = graph.tick(
            lambda t, d=distance: laser(t, wall_ranges(d, WALL_NORMAL)),
            cones=wall_cones(distance, WALL_NORMAL),
            ranges_scan=lambda t: laser(t, []))
        walls.append((command, ranges_command))
    command, ranges_command = walls[-1]
    assert command.linear.x < free.linear.x - 0.1 and command.angular.z < -0.3
    for scan_cmd, range_cmd in walls:
        assert scan_cmd.linear.x == pytest.approx(range_cmd.linear.x, abs=0.03)
        assert scan_cmd.angular.z == pytest.approx(range_cmd.angular.z, abs=0.08)
    assert 'scan' not in graph.log('r').replace('sensor_input', '')


# --- in this process: the both pairing and the message checks ----------------------------------

def goal_pose():
    """Return the goal straight ahead, in odom."""
    goal = PoseStamped()
    goal.header.frame_id = 'odom'
    goal.pose.position.x, goal.pose.position.y = GOAL
    goal.pose.orientation.w = 1.0
    return goal


@pytest.fixture
def both_nodes():
    """Yield a planner and a fuzzy controller with ``sensor_input: both``, in this process."""
    from fuzzy_apf_nav.nodes.fuzzy_controller import FuzzyController
    from fuzzy_apf_nav.nodes.planner import Planner

    domain = reserve_domain_id()
    rclpy.init(args=['--ros-args', '-p', 'use_sim_time:=true', '-p', 'sensor_input:=both'],
               domain_id=domain, signal_handler_options=SignalHandlerOptions.NO)
    nodes = []
    try:
        for cls in (Planner, FuzzyController):
            node = cls()
            node.sent = []
            original = node.pub.publish
            node.pub.publish = lambda msg, n=node, o=original: (n.sent.append(msg), o(msg))
            nodes.append(node)
        yield nodes
    finally:
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
        release_domain_id(domain)


def test_both_waits_for_the_ranges_and_the_scan(both_nodes):
    """``both``: a tick is computed once the three ranges and the scan of its stamp are in.

    The fuzzy controller reads the nearer of cone and scan sector: a wall only the scan sees
    slows it as the scan alone would. A refused scan stops the tick as with ``scan``. The
    input is wired at start: changing it on the running node is refused.
    """
    planner, fuzzy = both_nodes
    planner.on_goal(goal_pose())
    for k in range(2):
        t = (k + 1) * TICK
        scan = laser(t, wall_ranges(0.6)) if k == 0 else laser(t, [])
        fuzzy.on_input('desired', desired(t, *SETPOINT))
        for node in (planner, fuzzy):
            node.on_input('odom', odom(t))
            for name in SENSORS:
                node.on_input(name, range_msg(t))
        assert len(planner.sent) == k and len(fuzzy.sent) == k
        planner.on_scan(scan)
        fuzzy.on_scan(scan)
        assert len(planner.sent) == k + 1 and len(fuzzy.sent) == k + 1
    assert 0.0 < fuzzy.sent[0].linear.x < SETPOINT[0] - 0.1
    assert abs(fuzzy.sent[0].angular.z) > 0.3
    assert math.hypot(planner.sent[0].vector.x, planner.sent[0].vector.y) > 0.1
    assert (fuzzy.sent[1].linear.x, fuzzy.sent[1].angular.z) == (0.0, 0.0)
    assert (planner.sent[1].vector.x, planner.sent[1].vector.y) == (0.0, 0.0)
    assert planner.faults.active.get('scan', '').startswith('scan refused')
    for node in (planner, fuzzy):          # wired at start: a live change is refused
        result = node.set_parameters([rclpy.parameter.Parameter('sensor_input', value='scan')])
        assert not result[0].successful and 'read at start only' in result[0].reason
        assert node.get_parameter('sensor_input').value == 'both'


ANY_FLOAT32 = st.floats(allow_nan=True, allow_infinity=True, width=32)


@settings(max_examples=80, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_fuzz_scans_never_crash_the_nodes(both_nodes, data):
    """Random LaserScan fields (any float32, any length, any frame): never an exception.

    Every setpoint and command published is finite, and each tick is answered once.
    """
    planner, fuzzy = both_nodes
    if planner.goal is None:
        planner.on_goal(goal_pose())
    draw = data.draw
    t = (len(planner.sent) + 1) * TICK
    msg = set_stamp(LaserScan(), t)
    msg.header.frame_id = draw(st.sampled_from(('scan', 'laser', '')))
    msg.angle_min, msg.angle_max, msg.angle_increment, msg.range_min, msg.range_max = (
        draw(st.one_of(ANY_FLOAT32, st.sampled_from((-math.pi, 0.0, 0.01, math.pi))))
        for _ in range(5))
    msg.ranges = draw(st.lists(ANY_FLOAT32, max_size=40))
    count = (len(planner.sent), len(fuzzy.sent))
    fuzzy.on_input('desired', desired(t, *SETPOINT))
    for node in (planner, fuzzy):
        node.on_input('odom', odom(t))
        for name in SENSORS:
            node.on_input(name, range_msg(t))
        node.on_scan(msg)
    assert (len(planner.sent), len(fuzzy.sent)) == (count[0] + 1, count[1] + 1)
    assert all(math.isfinite(v) for v in (planner.sent[-1].vector.x, planner.sent[-1].vector.y,
                                          fuzzy.sent[-1].linear.x, fuzzy.sent[-1].angular.z))


def test_sensor_topics_of_each_input():
    """ranges: the three cones; scan: the scan alone; both: all four; anything else refused."""
    assert sensor_topics('ranges') == SENSORS
    assert sensor_topics('scan') == ('scan',)
    assert sensor_topics('both') == SENSORS + ('scan',)
    with pytest.raises(ValueError, match='sensor_input'):
        sensor_topics('lidar')


def test_scan_reader_keeps_rep117_values_and_the_mount():
    """The Scan holds the ranges as float64 (inf, -inf, NaN kept), limits, angles and mount."""
    read = ScanReader('laser_link', (0.1, -0.05, 0.3))
    scan, reason = read(laser(0, [math.inf, -math.inf, math.nan, 1.25], frame='laser_link'))
    assert reason == ''
    assert scan.ranges.dtype == np.float64 and len(scan.ranges) == 4
    assert scan.ranges[0] == math.inf and scan.ranges[1] == -math.inf
    assert math.isnan(scan.ranges[2]) and scan.ranges[3] == 1.25
    assert (scan.angle_min, scan.angle_increment) == (-math.pi, pytest.approx(math.pi / 2))
    assert (scan.range_min, scan.range_max) == (pytest.approx(RANGE_MIN), RANGE_MAX)
    assert scan.mount == (0.1, -0.05, 0.3)
    scan, reason = read(laser(0, [1.0], frame='scan'))
    assert scan is None and reason.startswith("frame 'scan', expected 'laser_link'")


def test_laser_scan_refusals_name_what_is_wrong():
    """Each malformed scan's reason names its field; a driver's count off by one is taken.

    Some drivers give ``angle_max`` one increment past the last ray (``angle_min + n *
    angle_increment``): accepted, as is a single ray whose angle_max is its angle_min.
    """
    for case, (make, reason) in REFUSED.items():
        text = laser_scan_refusal(make(0), 'scan')
        assert re.search(re.escape(reason), text), (case, text)
    step = 2.0 * math.pi / RAYS
    past_the_end = laser(0, [1.0] * RAYS, angle_min=0.0, increment=step,
                         angle_max=RAYS * step)
    assert laser_scan_refusal(past_the_end, 'scan') == ''
    assert laser_scan_refusal(laser(0, [1.0], angle_min=0.3), 'scan') == ''
    assert laser_scan_refusal(laser(0, [1.0], angle_min=0.3, angle_max=0.9), 'scan') != ''
    wider = laser(0, [1.0] * 800, angle_min=-math.pi, increment=0.01)
    assert 'full turn' in laser_scan_refusal(wider, 'scan')


class _Held:
    """A held message: a name and the period a scan says it comes at (s)."""

    def __init__(self, name, period):
        self.name, self.period = name, period


def test_a_held_scan_serves_the_ticks_until_the_next_is_due():
    """StampedInputs with a held scan: ticks between scans take the last one, a tick at which
    the next is due waits for it, one stamped after the tick ends the wait; no period: due at
    every tick; before the first scan nothing is computed."""
    from fuzzy_apf_nav.ros.node_tools import StampedInputs

    ms = 1_000_000
    inputs = StampedInputs(('odom', 'scan'), held=('scan',))
    inputs.put('odom', 'odom0', 0)
    assert inputs.take() is None                           # no scan yet
    first = _Held('s0', 0.2)
    inputs.put('scan', first, 0)
    assert inputs.take() == (0, {'odom': 'odom0', 'scan': first})
    for t in (50, 100, 150):                               # the scan of t = 0 serves them
        inputs.put('odom', f'odom{t}', t * ms)
        stamp, got = inputs.take()
        assert stamp == t * ms and got['scan'].name == 's0'
    inputs.put('odom', 'odom200', 200 * ms)
    assert inputs.take() is None                           # the scan of t = 200 ms is due
    inputs.put('scan', _Held('s200', 0.2), 200 * ms)
    assert inputs.take()[1]['scan'].name == 's200'
    inputs.put('odom', 'odom400', 400 * ms)                # due, but one after it came first
    inputs.put('scan', _Held('s410', 0.2), 410 * ms)
    assert inputs.take()[1]['scan'].name == 's200'
    unknown = StampedInputs(('odom', 'scan'), held=('scan',))
    unknown.put('scan', _Held('s0', 0.0), 0)
    unknown.put('odom', 'odom', 50 * ms)
    assert unknown.take() is None                          # no period: one every tick
    unknown.put('scan', _Held('s50', 0.0), 50 * ms)
    assert unknown.take()[1]['scan'].name == 's50'
