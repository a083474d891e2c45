"""Each node in its own process: its topics carry the contract's types, and it answers inputs.

The test process is the second participant: it checks the node's publishers and subscriptions
through graph introspection, then feeds it one tick of inputs and waits for its output.
"""

import math

from geometry_msgs.msg import PoseStamped, Twist, TwistStamped, Vector3Stamped
from nav_msgs.msg import Odometry
import pytest
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, Range

from fuzzy_apf_nav.ros.node_tools import LATCHED_QOS, RELIABLE_QOS, SENSOR_QOS
from ros_helpers import RosTestNode
from tick_messages import desired, joints, odom, range_msg, TICK, tick_of, twist

pytestmark = pytest.mark.ros

#: As in the graph: the nodes' clock is simulated time (no /clock here, so it stays at 0 and
#: the input watchdog judges staleness from the message stamps this test sends).
SIM_TIME = {'use_sim_time': True}

CONTRACTS = {
    'planner': {
        'module': 'fuzzy_apf_nav.nodes.planner',
        'subscribes': {'/odom': 'nav_msgs/msg/Odometry', '/range/front': 'sensor_msgs/msg/Range',
                       '/range/left': 'sensor_msgs/msg/Range',
                       '/range/right': 'sensor_msgs/msg/Range',
                       '/goal_pose': 'geometry_msgs/msg/PoseStamped'},
        'publishes': {'/apf/desired_velocity': 'geometry_msgs/msg/Vector3Stamped'},
    },
    'fuzzy_controller': {
        'module': 'fuzzy_apf_nav.nodes.fuzzy_controller',
        'subscribes': {'/apf/desired_velocity': 'geometry_msgs/msg/Vector3Stamped',
                       '/odom': 'nav_msgs/msg/Odometry', '/range/front': 'sensor_msgs/msg/Range',
                       '/range/left': 'sensor_msgs/msg/Range',
                       '/range/right': 'sensor_msgs/msg/Range'},
        'publishes': {'/cmd_vel': 'geometry_msgs/msg/Twist'},
    },
    'pid_controller': {
        'module': 'fuzzy_apf_nav.nodes.pid_controller',
        'subscribes': {'/cmd_vel': 'geometry_msgs/msg/Twist',
                       '/joint_states': 'sensor_msgs/msg/JointState'},
        'publishes': {'/wheel_command': 'sensor_msgs/msg/JointState'},
    },
    'simulator': {
        'module': 'sim_world.simulator_node',
        'subscribes': {'/wheel_command': 'sensor_msgs/msg/JointState'},
        'publishes': {'/clock': 'rosgraph_msgs/msg/Clock', '/odom': 'nav_msgs/msg/Odometry',
                      '/range/front': 'sensor_msgs/msg/Range',
                      '/range/left': 'sensor_msgs/msg/Range',
                      '/range/right': 'sensor_msgs/msg/Range',
                      '/joint_states': 'sensor_msgs/msg/JointState',
                      '/sim/status': 'diagnostic_msgs/msg/DiagnosticArray'},
    },
}


def graph_of(node, name):
    """(publishers, subscriptions) of node ``name`` as {topic: type}."""
    pubs = dict((t, types[0]) for t, types in
                node.get_publisher_names_and_types_by_node(name, '/'))
    subs = dict((t, types[0]) for t, types in
                node.get_subscriber_names_and_types_by_node(name, '/'))
    return pubs, subs


def wait_for_contract(ros, name):
    """Spin until node ``name`` shows every topic of its contract; return what it shows."""
    contract = CONTRACTS[name]
    seen = {}

    def complete():
        try:
            seen['graph'] = graph_of(ros.node, name)
        except Exception:  # the node is not discovered yet
            return False
        pubs, subs = seen['graph']
        return (all(pubs.get(t) == k for t, k in contract['publishes'].items())
                and all(subs.get(t) == k for t, k in contract['subscribes'].items()))

    assert ros.spin_until(complete, 90.0), f'{name} shows {seen.get("graph")}'
    return seen['graph']


def collect(ros, msg_type, topic, qos=RELIABLE_QOS):
    """Subscribe ``topic`` in the test node; return the list messages are appended to."""
    received = []
    ros.node.create_subscription(msg_type, topic, received.append, qos)
    return received


class TickFeeder:
    """Publish one tick of a node's inputs at a time, as the simulator and the other nodes would.

    ``inputs`` names what to feed: 'odom', 'ranges' (the three, nothing in range), 'joints'
    (still wheels), 'desired' (the setpoint vector given as ``desired=(x, y)``) and 'cmd_vel'
    (a Twist of ``cmd=(v, omega)``).
    """

    def __init__(self, ros, inputs, desired=(1.0, 0.0), cmd=(0.5, 0.0)):
        """Create the publishers of ``inputs`` on ``ros``'s node."""
        self.ros, self.desired, self.cmd = ros, desired, cmd
        node = ros.node
        self.pubs = {}
        if 'joints' in inputs:
            self.pubs['joints'] = node.create_publisher(JointState, '/joint_states', RELIABLE_QOS)
        if 'desired' in inputs:
            self.pubs['desired'] = node.create_publisher(Vector3Stamped, '/apf/desired_velocity',
                                                         RELIABLE_QOS)
        if 'odom' in inputs:
            self.pubs['odom'] = node.create_publisher(Odometry, '/odom', RELIABLE_QOS)
        if 'ranges' in inputs:
            self.pubs['ranges'] = [node.create_publisher(Range, f'/range/{n}', SENSOR_QOS)
                                   for n in ('front', 'left', 'right')]
        if 'cmd_vel' in inputs:
            self.pubs['cmd_vel'] = node.create_publisher(Twist, '/cmd_vel', RELIABLE_QOS)
        self.k = 0

    def feed(self):
        """Publish the next tick's inputs; return its index."""
        self.k += 1
        t_ns = self.k * TICK
        if 'joints' in self.pubs:
            self.pubs['joints'].publish(joints(t_ns))
        if 'desired' in self.pubs:
            self.pubs['desired'].publish(desired(t_ns, *self.desired))
        if 'odom' in self.pubs:
            self.pubs['odom'].publish(odom(t_ns))
        for pub in self.pubs.get('ranges', ()):
            pub.publish(range_msg(t_ns))
        if 'cmd_vel' in self.pubs:
            self.pubs['cmd_vel'].publish(twist(*self.cmd))
        return self.k

    def until(self, done, max_ticks=40):
        """Feed ticks, spinning a quarter second after each, until ``done()``; return the last."""
        self.ros.spin_for(1.0)
        while self.k < max_ticks and not done():
            self.feed()
            self.ros.spin_for(0.25)
        return self.k


def test_planner_publishes_setpoint_toward_goal(ros_processes):
    """With a goal straight ahead and nothing sensed, the setpoint points at the goal."""
    ros_processes('fuzzy_apf_nav.nodes.planner')
    with RosTestNode(ros_processes.domain_id) as ros:
        wait_for_contract(ros, 'planner')
        out = collect(ros, Vector3Stamped, '/apf/desired_velocity')
        goal = PoseStamped()
        goal.header.frame_id = 'odom'
        goal.pose.position.x, goal.pose.position.y = 0.0, 5.0
        ros.node.create_publisher(PoseStamped, '/goal_pose', LATCHED_QOS).publish(goal)
        TickFeeder(ros, ('odom', 'ranges')).until(lambda: any(m.vector.y > 0 for m in out))
        moving = [m for m in out if math.hypot(m.vector.x, m.vector.y) > 0]
        assert moving, f'no setpoint toward the goal in {len(out)} messages'
        heading = math.atan2(moving[-1].vector.y, moving[-1].vector.x)
        assert heading == pytest.approx(math.pi / 2, abs=1e-6)
        assert moving[-1].header.frame_id == 'odom'


def test_planner_warns_once_per_sensor_of_another_cone(ros_processes):
    """Configured for 0.5 rad cones, fed the simulator's pi/3 ones: one warning per sensor."""
    narrow = {f'sensors.{name}.fov': 0.5 for name in ('front', 'left', 'right')}
    node = ros_processes('fuzzy_apf_nav.nodes.planner', params=narrow)
    with RosTestNode(ros_processes.domain_id) as ros:
        wait_for_contract(ros, 'planner')
        out = collect(ros, Vector3Stamped, '/apf/desired_velocity')
        TickFeeder(ros, ('odom', 'ranges')).until(lambda: len(out) >= 5)
        assert len(out) >= 5, f'{len(out)} setpoints'
    lines = [line for line in node.output().splitlines() if 'describes another cone' in line]
    assert sorted(line.split('range/')[1].split()[0] for line in lines) == [
        'front', 'left', 'right'], node.output()
    assert 'field_of_view 1.047 rad' in lines[0] and "the node's fov 0.5" in lines[0]


def test_fuzzy_controller_turns_toward_setpoint(ros_processes):
    """A setpoint to the left with nothing near gives cmd_vel turning left (omega > 0)."""
    ros_processes('fuzzy_apf_nav.nodes.fuzzy_controller', params=SIM_TIME)
    with RosTestNode(ros_processes.domain_id) as ros:
        wait_for_contract(ros, 'fuzzy_controller')
        out = collect(ros, Twist, '/cmd_vel')
        TickFeeder(ros, ('desired', 'odom', 'ranges'), desired=(0.0, 1.0)).until(lambda: out)
        assert out, 'no cmd_vel'
        assert out[-1].angular.z > 0.1
        assert all(math.isfinite(v) for v in (out[-1].linear.x, out[-1].angular.z))


def test_pid_controller_answers_each_tick(ros_processes):
    """A forward cmd_vel on still wheels gives positive voltages on both, stamped with the tick."""
    ros_processes('fuzzy_apf_nav.nodes.pid_controller', params=SIM_TIME)
    with RosTestNode(ros_processes.domain_id) as ros:
        wait_for_contract(ros, 'pid_controller')
        out = collect(ros, JointState, '/wheel_command')
        last_tick = TickFeeder(ros, ('joints', 'cmd_vel')).until(lambda: out)
        assert out, 'no wheel command'
        last = out[-1]
        assert last.name == ['left_wheel_joint', 'right_wheel_joint']
        assert last.effort[0] > 0 and last.effort[1] > 0
        assert last.effort[0] == pytest.approx(last.effort[1])
        assert 1 <= tick_of(last) <= last_tick


def test_simulator_steps_in_lockstep(ros_processes):
    """The simulator publishes tick 0, then one new tick per wheel command stamped with it."""
    ros_processes('sim_world.simulator_node', params={'world': 'paper_static'})
    with RosTestNode(ros_processes.domain_id) as ros:
        wait_for_contract(ros, 'simulator')
        clocks = collect(ros, Clock, '/clock')
        odoms = collect(ros, Odometry, '/odom')
        ranges = collect(ros, Range, '/range/front', SENSOR_QOS)
        command_pub = ros.node.create_publisher(JointState, '/wheel_command', RELIABLE_QOS)
        # Tick 0 went out before we subscribed; the lockstep timeout publishes it again.
        assert ros.spin_until(lambda: odoms, 15.0), 'no tick from the simulator'
        for _ in range(5):
            tick = odoms[-1].header.stamp
            command = JointState()
            command.header.stamp = tick
            command.name = ['left_wheel_joint', 'right_wheel_joint']
            command.effort = [6.0, 6.0]
            count = len(odoms)
            command_pub.publish(command)
            assert ros.spin_until(lambda: len(odoms) > count, 10.0)
        times = [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in odoms]
        steps = [b - a for a, b in zip(times, times[1:]) if b != a]
        assert steps and all(s == pytest.approx(0.05, abs=1e-9) for s in steps)
        assert odoms[-1].pose.pose.position.x > 0.0 or odoms[-1].pose.pose.position.y > 0.0
        assert clocks and ranges


def test_cmd_vel_as_twist_stamped(ros_processes):
    """With cmd_vel_stamped on both ends, cmd_vel is a TwistStamped of the tick and is obeyed."""
    for module in ('fuzzy_apf_nav.nodes.fuzzy_controller', 'fuzzy_apf_nav.nodes.pid_controller'):
        ros_processes(module, params={'cmd_vel_stamped': True, **SIM_TIME})
    with RosTestNode(ros_processes.domain_id) as ros:
        commands = collect(ros, TwistStamped, '/cmd_vel')
        wheels = collect(ros, JointState, '/wheel_command')
        feeder = TickFeeder(ros, ('joints', 'desired', 'odom', 'ranges'))
        assert ros.spin_until(lambda: ros.node.count_subscribers('/joint_states') >= 1
                              and ros.node.count_subscribers('/odom') >= 1, 90.0)
        last_tick = feeder.until(lambda: wheels)
        assert commands and wheels, 'no stamped cmd_vel or no wheel command'
        assert commands[-1].header.frame_id == 'base_link'
        assert 1 <= tick_of(commands[-1]) <= last_tick
        assert commands[-1].twist.linear.x > 0.1
        assert wheels[-1].effort[0] > 0 and wheels[-1].effort[1] > 0
