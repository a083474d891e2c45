"""An interactive session, for real: ``fuzzy-apf-nav session`` driven the way ROS users drive it.

One session process (the whole graph, in real time) on a world with a 6 s time
limit and a wall 3.5 m ahead. The test joins its domain and, as ``ros2 topic pub --once``,
RViz2's "2D Goal Pose" and Foxglove publish (reliable, volatile, depth 1 or 10):

1. waits 12 s simulated with no goal (at 4x real time, set live): the robot stays idle;
2. sends goal 1, which is reached;
3. sends four bad goals (frame ``map``, NaN, inf, a point of the wall where the robot's map
   holds a return: the front cone's return from a wall straight ahead goes on its edge):
   each is refused, logged once, and changes nothing;
4. sends goal 2 and, while it is under way, goal 3: goal 2 ends ``preempted``, goal 3 is
   reached;
5. sends goal 4, stops the robot with an emergency stop from a volatile publisher (as
   ``ros2 topic pub /emergency_stop``) and releases it, then cancels goal 4 with an empty
   frame, then goal 5 by the ``/cancel_goal`` service: each ends ``cancelled`` and the robot
   comes to rest;
6. sends goal 6 beyond the arena's wall: it ends ``timeout`` 6 s after its arrival and the
   session calls it off, so the robot stops;
7. drives it from Foxglove alone: a real WebSocket client of the live view (served on a free
   port, ``foxglove_ws_client``) decodes ``/odom`` and ``/sim/status`` from the advertised
   ``ros2msg`` schemas, clicks goal 7 as the 3D panel's "Publish pose" does (a client channel
   on ``/goal_pose``, CDR), sees the robot reach it, sends garbage (bytes that are no CDR,
   JSON of another shape), then goal 8 in JSON, reached too;
8. Ctrl-C: exit 0, ``summary.json`` lists the eight goals with their outcomes, the bag is
   finalized and holds every goal message sent.
"""

from contextlib import contextmanager
import json
import math
from pathlib import Path
import signal
import subprocess
import sys
import time

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
import pytest
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Bool
from std_srvs.srv import Trigger

from foxglove_ws_client import FoxgloveClient, pose_stamped_cdr
from fuzzy_apf_nav.ros.bag import read_bag_rosbags
from fuzzy_apf_nav.ros.node_tools import RELIABLE_QOS
from ros_helpers import (release_domain_id, reserve_domain_id, ros_env, RosTestNode,
                         sigint_default, SimStatus)

pytestmark = [pytest.mark.ros, pytest.mark.e2e, pytest.mark.realtime]

WORLD = """\
name: session_wall
description: open floor, a wall 3.5 m ahead of the start
start: {x: 0.0, y: 0.0, yaw: 0.0}
goal: {x: 2.5, y: 0.0, tolerance: 0.25}
time_limit: 6.0
bounds: {x_min: -1.5, x_max: 4.5, y_min: -3.0, y_max: 3.0, walls: true}
obstacles:
  - {shape: segment, points: [[3.5, -2.5], [3.5, 2.5]], thickness: 0.2}
"""
#: Simulated seconds per wall second of the session.
RATE = 1.0


def interactive(command, env, log_path):
    """Start ``command`` with SIGINT at its default (as from a terminal); return the Popen."""
    log = open(log_path, 'wb')
    return subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL, preexec_fn=sigint_default)


@contextmanager
def running_session(tmp_path, *options):
    """Run ``fuzzy-apf-nav session`` on :data:`WORLD` with ``options``; always end it.

    Yields ``(process, run folder, output file, domain id)`` once it printed that it is ready.
    """
    world = tmp_path / 'session_wall.yaml'
    world.write_text(WORLD)
    run_dir, out = tmp_path / 'run', tmp_path / 'session.out'
    domain = reserve_domain_id()
    proc = interactive([sys.executable, '-m', 'fuzzy_apf_nav.cli', 'session', str(world),
                        '--run-dir', str(run_dir), '--domain-id', str(domain), *options],
                       ros_env(tmp_path, domain), out)
    try:
        deadline = time.monotonic() + 180.0
        while 'ready' not in out.read_text() and proc.poll() is None \
                and time.monotonic() < deadline:
            time.sleep(0.1)
        assert 'ready' in out.read_text() and proc.poll() is None, out.read_text()
        yield proc, run_dir, out, domain
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        release_domain_id(domain)


def foxglove_position(odom):
    """Return (x, y) of an /odom decoded from the live view."""
    return odom.pose.pose.position.x, odom.pose.pose.position.y


def foxglove_outcome(client, number, outcome, seconds):
    """Read /sim/status from the live view until goal ``number`` has ``outcome``; return it."""
    seen = None
    for _, status in client.messages('/sim/status', timeout=seconds):
        seen = {s.name: s.message for s in status.status}.get(f'goal {number}')
        if seen == outcome:
            break
    return seen


class Session(SimStatus):
    """The test's view of a session: status, odometry, goal publishers."""

    def __init__(self, ros):
        """Subscribe the status and odometry."""
        super().__init__(ros)
        self.odom = None
        ros.node.create_subscription(Odometry, '/odom', self.on_odom, RELIABLE_QOS)
        #: RViz2's "2D Goal Pose" publisher: reliable, volatile, depth 10, kept for the session
        self.rviz = ros.node.create_publisher(PoseStamped, '/goal_pose', QoSProfile(
            depth=10, reliability=ReliabilityPolicy.RELIABLE))

    def on_odom(self, msg):
        """Keep the latest odometry."""
        self.odom = msg

    def set_rate(self, factor):
        """Set the simulator's ``real_time_factor`` live (the parameter service, as ros2 param)."""
        client = self.ros.node.create_client(SetParameters, '/simulator/set_parameters')
        value = Parameter('real_time_factor', value=float(factor)).to_parameter_msg()
        [result] = self.ros.call(client, SetParameters.Request(parameters=[value])).results
        assert result.successful, result.reason

    def position(self):
        """Return the robot's (x, y)."""
        p = self.odom.pose.pose.position
        return p.x, p.y

    def speed(self):
        """Return the robot's |v| + |omega| from odometry."""
        twist = self.odom.twist.twist
        return abs(twist.linear.x) + abs(twist.angular.z)

    def sim_time(self):
        """Return the simulated time of the latest status (s)."""
        return self.simulator.get('sim_time_s') or 0.0

    def pose(self, x, y, frame='odom'):
        """Return a goal message."""
        msg = PoseStamped()
        msg.header.frame_id = frame
        msg.pose.position.x, msg.pose.position.y = float(x), float(y)
        msg.pose.orientation.w = 1.0
        return msg

    def pub_once(self, msg):
        """Publish as ``ros2 topic pub --once`` does: a new volatile depth-1 publisher."""
        pub = self.ros.node.create_publisher(
            PoseStamped, '/goal_pose', QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE))
        assert self.ros.spin_until(lambda: pub.get_subscription_count() >= 2, 20.0)
        pub.publish(msg)
        self.ros.spin_for(0.3)
        self.ros.node.destroy_publisher(pub)

    def wait_goal(self, number, outcome, seconds):
        """Spin until goal ``number`` has ``outcome``; return its record."""
        self.ros.spin_until(lambda: self.goals.get(number, {}).get('outcome') == outcome,
                            seconds)
        return self.goals.get(number, {})

    def wait_driven(self, number, metres, seconds=30.0):
        """Spin until goal ``number`` is under way and has driven ``metres``."""
        assert self.ros.spin_until(
            lambda: self.goals.get(number, {}).get('outcome') == 'running'
            and (self.goals[number].get('path_m') or 0.0) > metres, seconds), self.goals


def test_session_takes_goal_after_goal_from_volatile_publishers(tmp_path):
    """Idle past the time limit, then reached, refused, preempted and cancelled goals."""
    with running_session(tmp_path, '--live', '127.0.0.1:0', '--realtime', str(RATE)) as (
            proc, run_dir, out, domain):
        with RosTestNode(domain) as ros:
            session = Session(ros)

            # 1. no goal: idle past twice the world's time limit (at 4x, set live)
            session.set_rate(4.0)
            assert ros.spin_until(lambda: session.sim_time() > 12.0, 60.0), session.simulator
            session.set_rate(RATE)
            assert session.simulator['outcome'] == 'idle' and session.goals == {}
            start = session.position()
            assert math.hypot(*start) < 0.01

            # 2. goal 1, by ros2 topic pub --once
            session.pub_once(session.pose(2.5, 0.0))
            first = session.wait_goal(1, 'reached', 30.0)
            assert first.get('outcome') == 'reached', session.goals
            assert first['time_s'] < 6.0 and first['path_m'] > 2.0
            ros.spin_until(lambda: session.speed() < 0.02, 10.0)
            ros.spin_for(1.0)                   # facing the wall: the planner's map holds it

            # 3. bad goals: refused, logged once each, nothing changes
            for bad in (session.pose(2.0, 1.0, frame='map'), session.pose(math.nan, 0.0),
                        session.pose(1.0, math.inf), session.pose(3.4, -0.49)):
                session.rviz.publish(bad)
                ros.spin_for(0.5)
            planner_log = run_dir / 'logs' / 'planner.log'
            assert ros.spin_until(
                lambda: planner_log.read_text().count('goal refused') >= 4, 10.0), \
                planner_log.read_text()
            refusals = [line for line in planner_log.read_text().splitlines()
                        if 'goal refused' in line]
            assert len(refusals) == 4, refusals
            assert "frame 'map'" in refusals[0] and 'not finite' in refusals[1]
            assert 'not finite' in refusals[2] and 'sensed obstacle' in refusals[3]
            ros.spin_for(1.0)
            assert sorted(session.goals) == [1] and session.simulator['outcome'] == 'idle'

            # 4. goal 2 (RViz), preempted while under way by goal 3 (ros2 topic pub)
            session.rviz.publish(session.pose(0.5, 0.0))
            session.wait_driven(2, 0.3)
            session.pub_once(session.pose(1.0, 1.0))
            assert session.wait_goal(2, 'preempted', 5.0).get('outcome') == 'preempted'
            third = session.wait_goal(3, 'reached', 30.0)
            assert third.get('outcome') == 'reached', session.goals

            # 5. goal 4 cancelled by an empty frame, goal 5 by the service: the robot stops
            session.rviz.publish(session.pose(-0.5, 1.5))
            session.wait_driven(4, 0.3)
            estop = ros.node.create_publisher(Bool, '/emergency_stop', QoSProfile(
                depth=1, reliability=ReliabilityPolicy.RELIABLE))
            assert ros.spin_until(lambda: estop.get_subscription_count() >= 2, 10.0)
            estop.publish(Bool(data=True))
            assert ros.spin_until(lambda: session.speed() < 0.02, 5.0), session.odom.twist
            estop.publish(Bool(data=False))
            assert ros.spin_until(lambda: session.speed() > 0.1, 5.0)
            session.rviz.publish(session.pose(0.0, 0.0, frame=''))
            assert session.wait_goal(4, 'cancelled', 5.0).get('outcome') == 'cancelled'
            assert ros.spin_until(lambda: session.speed() < 0.02, 5.0), session.odom.twist
            rest = session.position()
            ros.spin_for(1.0)
            assert math.dist(rest, session.position()) < 0.02
            session.rviz.publish(session.pose(0.0, -1.0))
            session.wait_driven(5, 0.2)
            cancel = ros.node.create_client(Trigger, '/cancel_goal')
            assert ros.call(cancel, Trigger.Request()).success
            assert session.wait_goal(5, 'cancelled', 5.0).get('outcome') == 'cancelled'
            assert ros.spin_until(lambda: session.speed() < 0.02, 5.0)

            # 6. a goal no robot can reach: timeout from its arrival, called off, at rest
            session.rviz.publish(session.pose(5.5, 0.0))
            session.wait_driven(6, 0.2)
            sixth = session.wait_goal(6, 'timeout', 15.0)
            assert sixth.get('outcome') == 'timeout', session.goals
            assert sixth['time_s'] == pytest.approx(6.0, abs=0.06)
            assert ros.spin_until(lambda: session.speed() < 0.02, 5.0), session.odom.twist
            assert 'cancelled by a goal with an empty frame_id' in planner_log.read_text()

            # 7. goals clicked in Foxglove, through the live view
            url = out.read_text().split('live view on ')[1].split(';')[0]
            assert url.startswith('ws://127.0.0.1:') and not url.endswith(':0'), url
            with FoxgloveClient(url, timeout=20.0) as client:
                _, odom = next(client.messages('/odom', timeout=20.0))
                assert odom.header.frame_id == 'odom' and odom.child_frame_id == 'base_link'
                ros.spin_for(0.2)
                assert math.dist(foxglove_position(odom), session.position()) < 0.02
                client.unsubscribe('/odom')
                client.subscribe('/sim/status')
                goal = client.advertise('/goal_pose', 'geometry_msgs/msg/PoseStamped', 'cdr')
                client.publish(goal, pose_stamped_cdr(2.0, 0.5, 'odom'))
                assert foxglove_outcome(client, 7, 'reached', 30.0) == 'reached', session.goals
                _, odom = next(client.messages('/odom', timeout=10.0))
                assert math.dist(foxglove_position(odom), (2.0, 0.5)) < 0.3
                client.publish(goal, b'\x00\x01 not a pose')
                json_goal = client.advertise('/goal_pose', 'geometry_msgs/msg/PoseStamped',
                                             'json')
                client.publish(json_goal, {'header': {'frame_id': 'odom'}, 'speed': 3})
                client.publish(json_goal, {'header': {'frame_id': 'odom'},
                                           'pose': {'position': {'x': 0.5, 'y': -0.5},
                                                    'orientation': {'w': 1.0}}})
                assert foxglove_outcome(client, 8, 'reached', 30.0) == 'reached', session.goals
            warned = [line for line in (run_dir / 'logs' / 'live_view.log').read_text()
                      .splitlines() if 'WARN' in line and '/goal_pose' in line]
            assert len(warned) == 2, warned        # once per bad client channel

        # 8. Ctrl-C ends it: summary of every goal, bag finalized
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=60) == 0, out.read_text()
    summary = json.loads((run_dir / 'summary.json').read_text())
    assert summary['mode'] == 'session' and summary['outcome'] == 'ended'
    assert [g['outcome'] for g in summary['goals']] == [
        'reached', 'preempted', 'reached', 'cancelled', 'cancelled', 'timeout', 'reached',
        'reached'], summary['goals']
    assert [(g['x'], g['y']) for g in summary['goals']] == [
        (2.5, 0.0), (0.5, 0.0), (1.0, 1.0), (-0.5, 1.5), (0.0, -1.0), (5.5, 0.0), (2.0, 0.5),
        (0.5, -0.5)]
    assert 'goal 5 (0.00, -1.00): cancelled' in out.read_text()
    bag = read_bag_rosbags(run_dir / 'bag')
    frames = [msg.header.frame_id for _, msg in bag['/goal_pose']]
    # 8 goals, 4 refused, 2 garbage, a cancel by the test and one by the session (empty frames)
    assert frames.count('odom') >= 9 and 'map' in frames and frames.count('') >= 2, frames
    assert Path(run_dir / 'trajectory.png').is_file()
