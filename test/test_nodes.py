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

from fuzzy_apf_nav.nodes.common import LATCHED_QOS, RELIABLE_QOS, SENSOR_QOS
from ros_helpers import RosTestNode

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


def stamped(msg, sec):
    """Stamp ``msg`` at ``sec`` seconds and return it."""
    msg.header.stamp.sec = sec
    return msg


def odometry(sec, x=0.0, y=0.0):
    """An Odometry at (x, y) facing +x."""
    msg = stamped(Odometry(), sec)
    msg.header.frame_id = 'odom'
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    msg.pose.pose.orientation.w = 1.0
    return msg


def range_msg(sec, value):
    """A Range reading of ``value`` metres."""
    msg = stamped(Range(), sec)
    msg.min_range, msg.max_range, msg.range = 0.02, 3.0, value
    return msg


def collect(ros, msg_type, topic, qos=RELIABLE_QOS):
    """Subscribe ``topic`` in the test node; return the list messages are appended to."""
    received = []
    ros.node.create_subscription(msg_type, topic, received.append, qos)
    return received


def publish_ranges(ros, sec, value=math.inf):
    """Publish all three ranges stamped ``sec``."""
    for name in ('front', 'left', 'right'):
        pub = ros.node.create_publisher(Range, f'/range/{name}', SENSOR_QOS)
        pub.publish(range_msg(sec, value))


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
        odom_pub = ros.node.create_publisher(Odometry, '/odom', RELIABLE_QOS)
        range_pubs = [ros.node.create_publisher(Range, f'/range/{n}', SENSOR_QOS)
                      for n in ('front', 'left', 'right')]
        ros.spin_for(1.0)

        def tick(sec):
            odom_pub.publish(odometry(sec))
            for pub in range_pubs:
                pub.publish(range_msg(sec, math.inf))

        sec = 1
        while sec < 40 and not any(m.vector.y > 0 for m in out):
            tick(sec)
            ros.spin_for(0.25)
            sec += 1
        moving = [m for m in out if math.hypot(m.vector.x, m.vector.y) > 0]
        assert moving, f'no setpoint toward the goal in {len(out)} messages'
        heading = math.atan2(moving[-1].vector.y, moving[-1].vector.x)
        assert heading == pytest.approx(math.pi / 2, abs=1e-6)
        assert moving[-1].header.frame_id == 'odom'


def test_fuzzy_controller_turns_toward_setpoint(ros_processes):
    """A setpoint to the left with nothing near gives cmd_vel turning left (omega > 0)."""
    ros_processes('fuzzy_apf_nav.nodes.fuzzy_controller', params=SIM_TIME)
    with RosTestNode(ros_processes.domain_id) as ros:
        wait_for_contract(ros, 'fuzzy_controller')
        out = collect(ros, Twist, '/cmd_vel')
        desired_pub = ros.node.create_publisher(Vector3Stamped, '/apf/desired_velocity',
                                                RELIABLE_QOS)
        odom_pub = ros.node.create_publisher(Odometry, '/odom', RELIABLE_QOS)
        range_pubs = [ros.node.create_publisher(Range, f'/range/{n}', SENSOR_QOS)
                      for n in ('front', 'left', 'right')]
        ros.spin_for(1.0)
        sec = 1
        while sec < 40 and not out:
            desired = stamped(Vector3Stamped(), sec)
            desired.vector.y = 1.0
            desired_pub.publish(desired)
            odom_pub.publish(odometry(sec))
            for pub in range_pubs:
                pub.publish(range_msg(sec, math.inf))
            ros.spin_for(0.25)
            sec += 1
        assert out, 'no cmd_vel'
        assert out[-1].angular.z > 0.1
        assert all(math.isfinite(v) for v in (out[-1].linear.x, out[-1].angular.z))


def test_pid_controller_answers_each_tick(ros_processes):
    """A forward cmd_vel on still wheels gives positive voltages on both, stamped with the tick."""
    ros_processes('fuzzy_apf_nav.nodes.pid_controller', params=SIM_TIME)
    with RosTestNode(ros_processes.domain_id) as ros:
        wait_for_contract(ros, 'pid_controller')
        out = collect(ros, JointState, '/wheel_command')
        cmd_pub = ros.node.create_publisher(Twist, '/cmd_vel', RELIABLE_QOS)
        joints_pub = ros.node.create_publisher(JointState, '/joint_states', RELIABLE_QOS)
        ros.spin_for(1.0)
        sec = 1
        while sec < 40 and not out:
            joints = stamped(JointState(), sec)
            joints.name = ['left_wheel_joint', 'right_wheel_joint']
            joints.velocity = [0.0, 0.0]
            joints_pub.publish(joints)
            cmd = Twist()
            cmd.linear.x = 0.5
            cmd_pub.publish(cmd)
            ros.spin_for(0.25)
            sec += 1
        assert out, 'no wheel command'
        last = out[-1]
        assert last.name == ['left_wheel_joint', 'right_wheel_joint']
        assert last.effort[0] > 0 and last.effort[1] > 0
        assert last.effort[0] == pytest.approx(last.effort[1])
        assert 1 <= last.header.stamp.sec < sec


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
        desired_pub = ros.node.create_publisher(Vector3Stamped, '/apf/desired_velocity',
                                                RELIABLE_QOS)
        odom_pub = ros.node.create_publisher(Odometry, '/odom', RELIABLE_QOS)
        joints_pub = ros.node.create_publisher(JointState, '/joint_states', RELIABLE_QOS)
        range_pubs = [ros.node.create_publisher(Range, f'/range/{n}', SENSOR_QOS)
                      for n in ('front', 'left', 'right')]
        assert ros.spin_until(lambda: ros.node.count_subscribers('/joint_states') >= 1
                              and ros.node.count_subscribers('/odom') >= 1, 90.0)
        ros.spin_for(1.0)
        sec = 1
        while sec < 40 and not wheels:
            joints = stamped(JointState(), sec)
            joints.name = ['left_wheel_joint', 'right_wheel_joint']
            joints.velocity = [0.0, 0.0]
            joints_pub.publish(joints)
            desired = stamped(Vector3Stamped(), sec)
            desired.vector.x = 1.0
            desired_pub.publish(desired)
            odom_pub.publish(odometry(sec))
            for pub in range_pubs:
                pub.publish(range_msg(sec, math.inf))
            ros.spin_for(0.25)
            sec += 1
        assert commands and wheels, 'no stamped cmd_vel or no wheel command'
        assert commands[-1].header.frame_id == 'base_link'
        assert 1 <= commands[-1].header.stamp.sec < sec
        assert commands[-1].twist.linear.x > 0.1
        assert wheels[-1].effort[0] > 0 and wheels[-1].effort[1] > 0
