"""The simulator node as a real process: pause, resume, reset, ground truth, parameters, real time.

Each test starts ``sim_world.simulator_node`` on a domain of its own and talks to it from a test
node: services are called, wheel commands sent, published ticks collected.
"""

import time

import pytest

from ros_helpers import RosTestNode

pytestmark = pytest.mark.ros

SIM = 'sim_world.simulator_node'


def stamp_s(header):
    """Return a header's stamp in seconds."""
    return header.stamp.sec + header.stamp.nanosec * 1e-9


class SimulatorProbe:
    """Subscriptions to the simulator's ticks, a wheel command publisher and service clients."""

    def __init__(self, ros):
        """Subscribe to the tick topics on ``ros`` (a RosTestNode) and create the clients."""
        from geometry_msgs.msg import PoseStamped
        from nav_msgs.msg import Odometry
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import JointState, Range
        from std_srvs.srv import Trigger

        from fuzzy_apf_nav.ros.node_tools import RELIABLE_QOS, SENSOR_QOS

        self.ros = ros
        self.odom, self.truth, self.clock = [], [], []
        self.ranges = {'front': [], 'left': [], 'right': []}
        node = ros.node
        node.create_subscription(Odometry, '/odom', self.odom.append, RELIABLE_QOS)
        node.create_subscription(PoseStamped, '/ground_truth/pose', self.truth.append,
                                 RELIABLE_QOS)
        node.create_subscription(Clock, '/clock', self.clock.append, RELIABLE_QOS)
        for name, store in self.ranges.items():
            node.create_subscription(Range, f'/range/{name}', store.append, SENSOR_QOS)
        self.command = node.create_publisher(JointState, '/wheel_command', RELIABLE_QOS)
        self.clients = {name: node.create_client(Trigger, f'/sim/{name}')
                        for name in ('pause', 'resume', 'reset')}
        self.trigger = Trigger

    def ready(self, timeout=20.0):
        """Wait until the services and the wheel command subscription are matched."""
        return self.ros.spin_until(
            lambda: all(c.service_is_ready() for c in self.clients.values())
            and self.command.get_subscription_count() > 0
            and self.ros.node.count_publishers('/odom') > 0, timeout)

    def call(self, name):
        """Call ``/sim/<name>`` and return the response (sent again if no reply comes)."""
        response = self.ros.call(self.clients[name], self.trigger.Request(), timeout_sec=10.0)
        assert response is not None, f'/sim/{name} did not answer'
        return response

    def send(self, t, u_left, u_right):
        """Publish a wheel command stamped ``t`` seconds."""
        from sensor_msgs.msg import JointState
        msg = JointState()
        msg.header.stamp.sec, nanosec = divmod(int(round(t * 1e9)), 1_000_000_000)
        msg.header.stamp.nanosec = nanosec
        msg.name = ['left_wheel_joint', 'right_wheel_joint']
        msg.effort = [float(u_left), float(u_right)]
        self.command.publish(msg)

    def wait_odom(self, count, timeout=10.0):
        """Spin until ``count`` odometry messages have arrived."""
        return self.ros.spin_until(lambda: len(self.odom) >= count, timeout)


def test_pause_resume_reset_and_ground_truth(ros_processes):
    """Paused: no tick. Resume: tick 0. A command advances; paused it does not. Reset: t=0."""
    process = ros_processes(SIM, params={'world': 'paper_static', 'start_paused': True})
    with RosTestNode(ros_processes.domain_id) as ros:
        probe = SimulatorProbe(ros)
        assert probe.ready(), process.output()
        ros.spin_for(0.5)
        assert probe.odom == [] and probe.clock == []
        assert probe.call('resume').success
        assert probe.wait_odom(1)
        first = probe.odom[0]
        assert stamp_s(first.header) == 0.0
        assert (first.pose.pose.position.x, first.pose.pose.position.y) == (0.0, 0.0)
        probe.send(0.0, 6.0, 6.0)
        assert probe.wait_odom(2)
        assert stamp_s(probe.odom[1].header) == pytest.approx(0.05, abs=1e-9)
        assert probe.odom[1].pose.pose.position.x > 0.0
        assert probe.call('pause').success
        probe.send(0.05, 6.0, 6.0)
        ros.spin_for(0.5)
        assert len(probe.odom) == 2, 'advanced while paused'
        assert probe.call('resume').success
        probe.send(0.05, 6.0, 6.0)
        assert probe.wait_odom(3)
        assert stamp_s(probe.odom[2].header) == pytest.approx(0.10, abs=1e-9)
        assert probe.call('reset').success
        assert probe.wait_odom(4)
        again = probe.odom[3]
        assert stamp_s(again.header) == 0.0
        assert (again.pose.pose.position.x, again.pose.pose.position.y) == (0.0, 0.0)
        assert ros.spin_until(lambda: len(probe.truth) >= 4, 5.0)
        for odom, truth in zip(probe.odom, probe.truth):
            assert truth.header.frame_id == 'odom'
            assert stamp_s(truth.header) == stamp_s(odom.header)
            assert truth.pose == odom.pose.pose


def test_sensor_parameters_reach_the_messages(ros_processes):
    """``sensors.*`` parameters: the front cone's limits on the wire, left every 2nd tick."""
    params = {'world': 'paper_static', 'sensors.front.max_range': 1.5,
              'sensors.front.fov': 0.5, 'sensors.left.publish_every': 2}
    process = ros_processes(SIM, params=params)
    with RosTestNode(ros_processes.domain_id) as ros:
        probe = SimulatorProbe(ros)
        assert probe.ready(), process.output()
        assert probe.wait_odom(1), process.output()
        for k in range(4):
            probe.send(stamp_s(probe.odom[-1].header), 0.0, 0.0)
            assert probe.wait_odom(k + 2)
        ros.spin_for(0.3)
        front = probe.ranges['front'][-1]
        assert (front.max_range, front.field_of_view) == (1.5, pytest.approx(0.5))
        ticks = {round(stamp_s(m.header) / 0.05) for m in probe.ranges['left']}
        assert ticks and all(k % 2 == 0 for k in ticks), ticks
        assert len({round(stamp_s(m.header) / 0.05) for m in probe.ranges['right']}) >= 4


def test_out_of_range_parameter_is_refused(ros_processes):
    """A motor constant outside its range ends the node with exit code 2 and the reason."""
    process = ros_processes(SIM, params={'motor.max_voltage': -1.0})
    assert process.wait(30.0) == 2
    assert 'motor.max_voltage' in process.output()


@pytest.mark.realtime
def test_real_time_mode_never_runs_ahead_of_the_factor(ros_processes):
    """Real time at factor 4 with no wheel commands: the clock runs, never faster than 4x.

    The upper bound is exact (ticks are due by the wall clock); the lower bound is loose since
    a loaded machine may fall behind.
    """
    factor = 4.0
    process = ros_processes(SIM, params={'world': 'paper_static', 'lockstep': False,
                                         'real_time_factor': factor, 'start_paused': True})
    with RosTestNode(ros_processes.domain_id) as ros:
        probe = SimulatorProbe(ros)
        assert probe.ready(), process.output()
        started = time.monotonic()
        assert probe.call('resume').success
        ros.spin_for(2.0)
        probe.call('pause')
        wall = time.monotonic() - started
        ros.spin_for(0.2)
        simulated = max(stamp_s(m.header) for m in probe.odom)
        assert simulated <= factor * wall + 0.05
        assert simulated >= 0.25 * factor * 2.0


def drive_for(ros, probe, seconds, lag):
    """For ``seconds`` of wall time, answer each new tick with (6 V, 6 V) stamped ``lag``
    seconds before it (None: unstamped); return the last odometry's forward speed (m/s)."""
    answered = len(probe.odom)
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        ros.spin_once(0.005)
        if len(probe.odom) > answered:
            answered = len(probe.odom)
            tick = stamp_s(probe.odom[-1].header)
            probe.send(0.0 if lag is None else tick - lag, 6.0, 6.0)
    return probe.odom[-1].twist.twist.linear.x


@pytest.mark.realtime
def test_a_real_time_wheel_command_ages_from_the_tick_it_answers(ros_processes):
    """Real time: commands answering the latest tick drive the robot. The same commands
    stamped a second before it (computed by a controller a second behind its inputs) are
    replaced by zero volts, however often they arrive, with one warning; when fresh ones come
    back it says so once. Unstamped ones (``ros2 topic pub``) age from their arrival: they
    drive."""
    process = ros_processes(SIM, params={'world': 'paper_static', 'lockstep': False,
                                         'real_time_factor': 2.0, 'start_paused': True})
    with RosTestNode(ros_processes.domain_id) as ros:
        probe = SimulatorProbe(ros)
        assert probe.ready(), process.output()
        assert probe.call('resume').success
        assert drive_for(ros, probe, 1.0, lag=0.0) > 0.2, process.output()
        assert abs(drive_for(ros, probe, 1.5, lag=1.0)) < 0.01, process.output()
        assert drive_for(ros, probe, 1.0, lag=0.0) > 0.2
        assert abs(drive_for(ros, probe, 1.0, lag=1.0)) < 0.01
        assert drive_for(ros, probe, 1.0, lag=None) > 0.2
        probe.call('pause')
    output = process.output()
    assert output.count('its controllers lag), zero volts') == 2, output
    assert output.count('resuming') == 2, output


MARKER_WORLD = """\
name: marker_world
start: {x: 0.0, y: 0.0, yaw: 0.0}
goal: {x: 8.0, y: 0.0, tolerance: 0.3}
time_limit: 30.0
bounds: {x_min: -2.0, x_max: 10.0, y_min: -5.0, y_max: 5.0}
obstacles:
  - {shape: circle, center: [3.0, 2.0], radius: 0.5}
  - {shape: polygon, points: [[5.0, -3.0], [6.0, -3.0], [5.5, -2.0]]}
  - {shape: circle, center: [4.0, 4.0], radius: 0.3, motion: {velocity: [0.0, 0.0]}}
  - {shape: circle, center: [1.0, -4.0], radius: 0.3, motion: {velocity: [0.5, 0.0]}}
"""


def obstacle_ids(array):
    """Return the ids of the ``obstacles`` namespace in a MarkerArray, sorted."""
    return sorted(m.id for m in array.markers if m.ns == 'obstacles')


def test_static_markers_are_latched_and_moving_ones_sent_when_they_move(
        ros_processes, tmp_path):
    """``markers/static``: once, to a late transient-local subscriber too; ``markers``: movers.

    Obstacles 0 and 1 are static, 2 has a motion of zero speed (it never moves), 3 moves: the
    latched array holds 0, 1 and the goal, once; ``markers`` (every 2nd tick) draws 2 once, in
    its first array, and 3 in every array.
    """
    from visualization_msgs.msg import MarkerArray
    from fuzzy_apf_nav.ros.node_tools import LATCHED_QOS, RELIABLE_QOS

    world = tmp_path / 'marker_world.yaml'
    world.write_text(MARKER_WORLD)
    process = ros_processes(SIM, params={'world': str(world), 'start_paused': True})
    with RosTestNode(ros_processes.domain_id) as ros:
        probe = SimulatorProbe(ros)
        assert probe.ready(), process.output()
        ros.spin_for(0.5)                          # the static array went out long ago
        static, dynamic = [], []
        ros.node.create_subscription(MarkerArray, '/markers/static', static.append, LATCHED_QOS)
        markers = ros.node.create_subscription(MarkerArray, '/markers', dynamic.append,
                                               RELIABLE_QOS)
        assert ros.spin_until(lambda: static and markers.get_publisher_count() > 0, 10.0)
        probe.call('resume')
        assert probe.wait_odom(1), process.output()
        for k in range(6):
            probe.send(stamp_s(probe.odom[-1].header), 0.0, 0.0)
            assert probe.wait_odom(k + 2), process.output()
        assert ros.spin_until(lambda: len(dynamic) >= 4, 5.0), len(dynamic)
        ros.spin_for(0.3)
    assert len(static) == 1
    assert obstacle_ids(static[0]) == [0, 1]
    assert {m.ns for m in static[0].markers} == {'obstacles', 'obstacle_fill', 'goal'}
    assert [obstacle_ids(array) for array in dynamic] == [[2, 3]] + [[3]] * (len(dynamic) - 1)
    assert all({'robot', 'sensors', 'path'} <= {m.ns for m in array.markers}
               for array in dynamic)


def test_tick_0_waits_until_the_listed_writers_matched_their_readers(ros_processes):
    """``start_subscribers``: no tick while a listed writer lacks a reader; tick 0 once it has
    one, and the late reader gets it."""
    from geometry_msgs.msg import PoseStamped
    from fuzzy_apf_nav.ros.node_tools import RELIABLE_QOS

    process = ros_processes(SIM, params={'world': 'paper_static', 'start_paused': True,
                                         'start_subscribers': '/odom=1,/ground_truth/pose=2'})
    with RosTestNode(ros_processes.domain_id) as ros:
        probe = SimulatorProbe(ros)
        assert probe.ready(), process.output()
        assert probe.call('resume').success
        ros.spin_for(1.5)
        assert probe.clock == [] and probe.odom == [], 'tick 0 came before its readers'
        late = []
        ros.node.create_subscription(PoseStamped, '/ground_truth/pose', late.append,
                                     RELIABLE_QOS)
        assert ros.spin_until(lambda: late and probe.odom, 20.0), process.output()
        assert stamp_s(late[0].header) == 0.0 and stamp_s(probe.odom[0].header) == 0.0
        assert 'short of their readers' not in process.output()


def test_tick_0_starts_after_start_timeout_with_the_writers_named(ros_processes):
    """A reader that never comes: tick 0 after ``start_timeout``, one warning naming it."""
    process = ros_processes(SIM, params={'world': 'paper_static', 'start_paused': True,
                                         'start_subscribers': '/ground_truth/pose=3',
                                         'start_timeout': 0.5})
    with RosTestNode(ros_processes.domain_id) as ros:
        probe = SimulatorProbe(ros)
        assert probe.ready(), process.output()
        assert probe.call('resume').success
        asked = time.monotonic()
        assert probe.wait_odom(1), process.output()
        assert time.monotonic() - asked >= 0.5
        assert ros.spin_until(lambda: 'short of their readers' in process.output(), 5.0)
        assert '/ground_truth/pose (1/3 matched)' in process.output()


@pytest.mark.parametrize('value, said', [('odom=1', "got 'odom=1'"),
                                         ('/odom=two', "got '/odom=two'"),
                                         ('/cmd_vel=1', 'does not publish /cmd_vel')])
def test_a_bad_start_subscribers_is_refused_naming_it(ros_processes, value, said):
    """A relative name, a count that is not whole, a topic it does not write: exit 2."""
    process = ros_processes(SIM, params={'world': 'paper_static', 'start_subscribers': value})
    assert process.wait(60.0) == 2, process.output()
    assert 'start_subscribers' in process.output() and said in process.output()
