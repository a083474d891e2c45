"""Parity when the simulator publishes a tick again: the graph still equals the in-process loop.

The four nodes of a run (simulator, planner, fuzzy controller, pid controller) run as their own
processes with the launcher's parameters (``harness.graph``), but the simulator takes its wheel
commands from ``wheel_command/relayed``: this test relays the pid controller's
``wheel_command`` there, and

- **drops** the first wheel command of tick :data:`DROPPED` (the simulator times out after
  ``step_timeout`` and publishes the tick again; the pid controller answers it with the
  command it sent, the fuzzy controller sends no second ``cmd_vel``);
- **holds back** the one of tick :data:`DELAYED` until the simulator has published that tick
  again, then passes it on (an answer that comes late rather than never: a loaded machine).

The ``/odom`` of the first :data:`TICKS` ticks (each tick's copies identical, counted once) and
every ``cmd_vel`` must be ``run_world``'s poses and commands, compared as floats, not to a
tolerance: before the fix the fuzzy controller's copy of tick 5's ``cmd_vel`` became tick 6's
command and the trajectory left the in-process one in the 4th digit (issue 4, issue 29).
"""

import json

from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from fuzzy_apf_nav.basics.kinematics import quaternion_from_yaw
from fuzzy_apf_nav.basics.resources import config_file
from fuzzy_apf_nav.harness.closed_loop import run_world
from fuzzy_apf_nav.harness.graph import graph_parameters, NODES, params_files, parameter_text
from fuzzy_apf_nav.ros.node_tools import LATCHED_QOS, stamp_ns
from fuzzy_apf_nav.tuning.tune_pid import load_gains
from ros_helpers import RosTestNode
from sim_world.world import load_world

pytestmark = pytest.mark.ros

WORLD = 'paper_static'
#: Ticks compared; the tick whose wheel command is dropped, and the one held back.
TICKS, DROPPED, DELAYED = 60, 5, 30
#: Wall seconds the simulator waits for a wheel command before publishing the tick again.
STEP_TIMEOUT = 0.3
#: Deep enough that the test never loses a message it checks.
DEEP_QOS = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE)
#: What must be matched before the first tick: topic -> subscriptions (the test's among them).
READY = {'/odom': 3, '/range/front': 2, '/joint_states': 1, '/apf/desired_velocity': 1,
         '/cmd_vel': 2, '/wheel_command': 1, '/wheel_command/relayed': 1, '/goal_pose': 1}


def start_graph(start):
    """Start the four nodes as the launcher would, the simulator reading the relayed topic."""
    world = load_world(WORLD)
    nodes = ('simulator', 'planner', 'fuzzy_controller', 'pid_controller')
    params = graph_parameters('fuzzy_apf', WORLD, world.goal.tolerance, nodes=nodes)
    params['simulator'].update(start_paused=True, step_timeout=STEP_TIMEOUT)
    for name in nodes:
        ros_args = []
        for path in params_files(name):
            ros_args += ['--params-file', str(path)]
        for key, value in params[name].items():
            ros_args += ['-p', f'{key}:={parameter_text(value)}']
        if name == 'simulator':
            ros_args += ['-r', 'wheel_command:=wheel_command/relayed']
        start(NODES[name][0], ros_args=ros_args)


class Relay:
    """The test between the pid controller and the simulator; it also records /odom, cmd_vel."""

    def __init__(self, ros):
        """Subscribe and publish on the test node of ``ros``."""
        self.odom, self.copies, self.commands = {}, 0, []
        self.held, self.dropped = None, False
        self.out = ros.node.create_publisher(JointState, '/wheel_command/relayed', DEEP_QOS)
        ros.node.create_subscription(JointState, '/wheel_command', self.on_wheels, DEEP_QOS)
        ros.node.create_subscription(Odometry, '/odom', self.on_odom, DEEP_QOS)
        ros.node.create_subscription(Twist, '/cmd_vel', self.on_cmd, DEEP_QOS)

    def tick(self, msg):
        """Return the tick index of a message of this 20 Hz run."""
        return round(stamp_ns(msg.header) / 50_000_000)

    def on_wheels(self, msg):
        """Pass a wheel command on, but drop tick DROPPED's first and hold DELAYED's back."""
        if self.tick(msg) == DROPPED and not self.dropped:
            self.dropped = True
            return
        if self.tick(msg) == DELAYED and self.held is None:
            self.held = msg
            return
        self.out.publish(msg)

    def on_odom(self, msg):
        """Keep each tick's pose once; a copy must equal it. Release the held command."""
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        row = (stamp_ns(msg.header), p.x, p.y, q.z, q.w)
        tick = self.tick(msg)
        if tick in self.odom:
            assert self.odom[tick] == row, f'two different /odom at tick {tick}'
            self.copies += 1
            if tick == DELAYED and self.held is not None:
                self.out.publish(self.held)
                self.held = False
        self.odom[tick] = row

    def on_cmd(self, msg):
        """Keep every cmd_vel as (v, omega)."""
        self.commands.append((msg.linear.x, msg.angular.z))


def drive(ros, relay):
    """Wait for the graph, give the goal, resume the simulator; spin until TICKS are in."""
    node = ros.node
    assert ros.spin_until(lambda: all(node.count_subscribers(t) >= n for t, n in READY.items()),
                          120.0), {t: node.count_subscribers(t) for t in READY}
    goal = PoseStamped()
    goal.header.frame_id = 'odom'
    world = load_world(WORLD)
    goal.pose.position.x, goal.pose.position.y = float(world.goal.x), float(world.goal.y)
    goal.pose.orientation.w = 1.0
    node.create_publisher(PoseStamped, '/goal_pose', LATCHED_QOS).publish(goal)
    taken = []
    node.create_subscription(PoseStamped, '/apf/goal',
                             lambda msg: taken.append(msg.header.frame_id), LATCHED_QOS)
    assert ros.spin_until(lambda: 'odom' in taken, 60.0), 'the planner did not take the goal'
    ros.spin_for(2.0)     # every node matches every endpoint (the launcher's settle)
    assert ros.call(node.create_client(Trigger, '/sim/resume'), Trigger.Request()).success
    assert ros.spin_until(lambda: len(relay.odom) > TICKS, 120.0), sorted(relay.odom)[-3:]


def test_a_tick_published_again_leaves_the_graph_on_the_in_process_trajectory(ros_processes):
    """Drop one wheel command, hold one back: poses and cmd_vel still equal run_world's."""
    start_graph(ros_processes)
    with RosTestNode(ros_processes.domain_id, 'relay') as ros:
        relay = Relay(ros)
        drive(ros, relay)
        ros.spin_for(0.2)
    record = run_world(load_world(WORLD), controller='fuzzy_apf', max_ticks=TICKS,
                       wheel_gains=load_gains(config_file('pid_gains')))
    assert relay.dropped and relay.held is False, 'the relay never dropped or held one'
    assert relay.copies >= 2, f'{relay.copies} ticks published again, expected two'
    expected = []
    for t, x, y, yaw in record.poses[:TICKS]:
        qz, qw = quaternion_from_yaw(yaw)[2:]
        expected.append((round(t * 1e9), x, y, qz, qw))
    graph = [relay.odom[k] for k in range(TICKS)]
    first = next((k for k in range(TICKS) if graph[k] != expected[k]), None)
    assert first is None, json.dumps({'tick': first, 'graph': graph[first],
                                      'in_process': expected[first]})
    assert relay.commands[:TICKS] == [tuple(c) for c in record.commands[:TICKS]]
