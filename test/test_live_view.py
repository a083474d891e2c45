"""The live_view node in its own process, driven by a real Foxglove WebSocket client.

The test process publishes ``/clock`` and ``/odom`` on an isolated domain and subscribes to
``/goal_pose`` (volatile, as the planner's volatile reader). A WebSocket client
(``foxglove_ws_client``, the ``websockets`` package) subscribes to ``/odom`` and decodes the
CDR with ``mcap_ros2`` from the advertised ``ros2msg`` schema, publishes goals in CDR (encoded
by rosbags) and JSON, then garbage: each bad client channel is warned of once, the node stays
up and a good goal still arrives. SIGINT and SIGTERM end the node with exit code 0.
"""

import json
import math
import os
import re
import signal
import socket
import time

import pytest

from foxglove_ws_client import FoxgloveClient, pose_stamped_cdr
from fuzzy_apf_nav.ros.bag import BagWriter, ros2msg_definition
from ros_helpers import ManagedProcess, release_domain_id, reserve_domain_id, ros_env, RosTestNode

LIVE_VIEW = 'fuzzy_apf_nav.nodes.live_view'
URL_LINE = re.compile(r'live view: (ws://127\.0\.0\.1:(\d+))')
CLOCK_NS = 42 * 10**9 + 500_000_000


@pytest.fixture
def domain_id():
    """Reserve a ROS domain for this test."""
    reserved = reserve_domain_id()
    yield reserved
    release_domain_id(reserved)


def start_live_view(tmp_path, domain_id, name='live_view'):
    """Start the node on a free port; return ``(process, url)`` once it listens."""
    process = ManagedProcess(LIVE_VIEW, ros_env(tmp_path, domain_id), tmp_path / f'{name}.log',
                             params={'port': 0, 'use_sim_time': True})
    process.start()
    assert process.wait_for_output('live view: ws://', 30.0), process.output()
    return process, URL_LINE.search(process.output()).group(1)


def wait_for_log(process, pattern, timeout=15.0):
    """Wait until the node's log matches ``pattern`` (a regular expression)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if re.search(pattern, process.output()):
            return
        assert process.is_running(), process.output()
        time.sleep(0.05)
    raise AssertionError(f'no {pattern!r} in the log:\n{process.output()}')


def odometry(x, y, yaw):
    """Return a nav_msgs/Odometry at (x, y, yaw) in odom."""
    from nav_msgs.msg import Odometry

    msg = Odometry()
    msg.header.frame_id, msg.child_frame_id = 'odom', 'base_link'
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(CLOCK_NS, 10**9)
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    msg.twist.twist.linear.x = 0.75
    return msg


def test_definition_is_the_bags_schema(tmp_path):
    """ros2msg_definition gives exactly the schema text an MCAP bag of BagWriter holds."""
    from mcap.reader import make_reader

    with BagWriter(tmp_path / 'bag', {'/odom': ('nav_msgs/msg/Odometry', None)}):
        pass
    [mcap_file] = (tmp_path / 'bag').glob('*.mcap')
    with mcap_file.open('rb') as stream:
        [schema] = make_reader(stream).get_summary().schemas.values()
    assert schema.encoding == 'ros2msg'
    assert schema.data.decode() == ros2msg_definition('nav_msgs/Odometry')
    text = ros2msg_definition('geometry_msgs/msg/PoseStamped')
    assert text.startswith('std_msgs/Header header\ngeometry_msgs/Pose pose\n')
    assert '=' * 80 + '\nMSG: geometry_msgs/Quaternion\n' in text


def test_json_goals_set_fields_and_refuse_unknown_keys():
    """A JSON goal sets fields recursively; Foxglove's seq and nsec are taken; typos refused."""
    from fuzzy_apf_nav.nodes.live_view import decode_goal

    goal = decode_goal('json', json.dumps({
        'header': {'seq': 0, 'stamp': {'sec': 3, 'nsec': 7}, 'frame_id': 'odom'},
        'pose': {'position': {'x': 1, 'y': -2.5}, 'orientation': {'w': 1}}}).encode())
    assert (goal.pose.position.x, goal.pose.position.y, goal.header.frame_id) == (1.0, -2.5,
                                                                                  'odom')
    assert (goal.header.stamp.sec, goal.header.stamp.nanosec, goal.pose.orientation.w) == (3, 7,
                                                                                           1.0)
    for bad, reason in (({'pose': {'positon': {}}}, 'pose.positon: no such field'),
                        ({'pose': {'position': {'x': 'one'}}}, 'pose.position.x: expected a num'),
                        ({'header': {'frame_id': 5}}, 'header.frame_id: expected a string'),
                        ({'pose': 3}, 'pose: expected an object'), ([1, 2], 'message: expected')):
        with pytest.raises(ValueError, match=re.escape(reason)):
            decode_goal('json', json.dumps(bad).encode())
    for garbage in (b'{not json', b'\xff\xfe'):
        with pytest.raises(ValueError, match='bad JSON'):
            decode_goal('json', garbage)


def _graph_endpoints(ros, live_view):
    """Publish /clock and /odom, subscribe /goal_pose; return them once the node serves them."""
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Odometry
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock

    node = ros.node
    reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
    clock_pub = node.create_publisher(Clock, '/clock', reliable)
    odom_pub = node.create_publisher(Odometry, '/odom', reliable)
    goals = []
    goal_sub = node.create_subscription(PoseStamped, '/goal_pose', goals.append, reliable)
    clock = Clock()
    clock.clock.sec, clock.clock.nanosec = divmod(CLOCK_NS, 10**9)
    clock_pub.publish(clock)
    odom_pub.publish(odometry(0.0, 0.0, 0.0))
    wait_for_log(live_view, r'serving /odom \(nav_msgs/msg/Odometry, RELIABLE / VOLATILE')
    wait_for_log(live_view, r'serving /clock')
    assert ros.spin_until(lambda: odom_pub.get_subscription_count() >= 1
                          and clock_pub.get_subscription_count() >= 2
                          and goal_sub.get_publisher_count() >= 1, 15.0)
    return clock_pub, odom_pub, clock, goals


def _check_odom_served(client, live_view, clock_pub, odom_pub, clock):
    """Check the /odom channel: its schema, a message decoded by mcap_ros2 at the node clock."""
    info = client.server_info
    assert 'clientPublish' in info['capabilities']
    assert info['supportedEncodings'] == ['cdr', 'json']
    channel = client.channel('/odom')
    assert (channel['encoding'], channel['schemaEncoding'],
            channel['schemaName']) == ('cdr', 'ros2msg', 'nav_msgs/msg/Odometry')
    assert channel['schema'] == ros2msg_definition('nav_msgs/msg/Odometry')
    client.subscribe('/odom')
    stream = client.messages('/odom', timeout=0.2)
    received = None
    deadline = time.monotonic() + 15.0
    while received is None and time.monotonic() < deadline:
        clock_pub.publish(clock)
        odom_pub.publish(odometry(1.5, -2.25, 0.5))
        try:
            received = next(stream)
        except AssertionError:
            stream = client.messages('/odom', timeout=0.2)
        if received is not None and received[0] == 0:
            received = None     # taken before the node's first /clock
    assert received is not None, live_view.output()
    log_time, odom = received
    assert log_time == CLOCK_NS     # the node's clock: simulated time
    assert (odom.header.frame_id, odom.child_frame_id) == ('odom', 'base_link')
    assert (odom.pose.pose.position.x, odom.pose.pose.position.y) == (1.5, -2.25)
    assert math.isclose(2 * math.atan2(odom.pose.pose.orientation.z,
                                       odom.pose.pose.orientation.w), 0.5)
    assert odom.twist.twist.linear.x == 0.75


def _send_goals(client, ros, live_view, goals):
    """Send a CDR goal, a JSON goal in Foxglove spellings and a cancel; return the channels."""
    def goal_arrives(count):
        assert ros.spin_until(lambda: len(goals) >= count, 10.0), live_view.output()
        return goals[count - 1]

    # a CDR goal, the way Foxglove's Publish pose sends it
    cdr = client.advertise('/goal_pose', 'geometry_msgs/msg/PoseStamped', 'cdr')
    # (sent again until one arrives: a reliable volatile sample published before the node's
    # writer knows our reader is lost; later ones are sent once)
    for _ in range(10):
        client.publish(cdr, pose_stamped_cdr(3.25, -1.5, 'odom', stamp_ns=CLOCK_NS))
        if ros.spin_until(lambda: goals, 1.0):
            break
    goal = goal_arrives(1)
    ros.spin_for(0.2)
    del goals[1:]
    assert (goal.pose.position.x, goal.pose.position.y,
            goal.header.frame_id) == (3.25, -1.5, 'odom')
    assert (goal.header.stamp.sec, goal.header.stamp.nanosec) == (42, 500_000_000)
    # a JSON goal with Foxglove's spellings, then an empty frame (a cancel)
    as_json = client.advertise('/goal_pose', 'geometry_msgs/PoseStamped', 'json')
    client.publish(as_json, {
        'header': {'seq': 0, 'stamp': {'sec': 1, 'nsec': 2}, 'frame_id': 'odom'},
        'pose': {'position': {'x': -0.5, 'y': 4, 'z': 0},
                 'orientation': {'x': 0, 'y': 0, 'z': 0, 'w': 1}}})
    goal = goal_arrives(2)
    assert (goal.pose.position.x, goal.pose.position.y,
            goal.header.frame_id) == (-0.5, 4.0, 'odom')
    client.publish(cdr, pose_stamped_cdr(0.0, 0.0, ''))
    assert goal_arrives(3).header.frame_id == ''
    return cdr, as_json, goal_arrives


def _send_garbage(client, cdr, as_json):
    """Send garbage twice each on bad and good channels; return the bad channels by kind."""
    bad = {'unknown_key': client.advertise('/goal_pose', 'geometry_msgs/msg/PoseStamped',
                                           'json'),
           'wrong_schema': client.advertise('/goal_pose', 'std_msgs/msg/String', 'cdr'),
           'other_topic': client.advertise('/cmd_vel', 'geometry_msgs/msg/Twist', 'cdr'),
           'wrong_encoding': client.advertise('/goal_pose', 'geometry_msgs/msg/PoseStamped',
                                              'protobuf')}
    for _ in range(2):
        client.publish(cdr, b'\xff' + os.urandom(43))
        client.publish(cdr, b'\x00\x01\x00\x00' + os.urandom(9))
        client.publish(as_json, b'{"pose": ')
        client.publish(bad['unknown_key'], {'pose': {'positon': {'x': 1.0}}})
        client.publish(bad['wrong_schema'], b'\x00\x01\x00\x00\x03\x00\x00\x00ab\x00')
        client.publish(bad['other_topic'], os.urandom(52))
        client.publish(bad['wrong_encoding'], os.urandom(8))
        client.publish(4242, b'\x00\x01\x00\x00')
        client.send_text('not json at all')
        client.send_binary(b'\x09' + os.urandom(12))
    client.drain(0.5)
    return bad


def _check_warned_once_per_channel(log, channels, statuses):
    """Every bad client channel is warned of once, and the clients got a status of it."""
    warnings = [line for line in log.splitlines() if line.startswith('[WARN]')]

    def warned_once(text):
        hits = [line for line in warnings if text in line]
        assert len(hits) == 1, (text, hits, log)
        return hits[0]

    assert 'expected geometry_msgs/msg/PoseStamped in cdr' in warned_once(
        f"channel {channels['cdr']} on /goal_pose: message dropped")
    assert 'bad JSON' in warned_once(
        f"channel {channels['as_json']} on /goal_pose: message dropped")
    assert 'pose.positon: no such field' in warned_once(
        f"channel {channels['unknown_key']} on /goal_pose: message dropped")
    assert "schema 'std_msgs/msg/String'" in warned_once(
        f"channel {channels['wrong_schema']} on /goal_pose: refused")
    assert "topic '/cmd_vel' not accepted" in warned_once(
        f"channel {channels['other_topic']} on /cmd_vel: refused")
    assert "encoding 'protobuf'" in warned_once(
        f"channel {channels['wrong_encoding']} on /goal_pose: refused")
    warned_once('unknown channel: 4242')
    assert sum('channel' in line for line in warnings) == 7, warnings
    assert any('message dropped' in status for status in statuses), statuses


@pytest.mark.ros
def test_live_view_serves_odom_and_takes_goals(tmp_path, domain_id):
    """Subscribe and decode /odom; CDR and JSON goals reach /goal_pose; garbage is warned once."""
    live_view, url = start_live_view(tmp_path, domain_id)
    try:
        with RosTestNode(domain_id, 'live_view_test') as ros:
            clock_pub, odom_pub, clock, goals = _graph_endpoints(ros, live_view)
            with FoxgloveClient(url) as client:
                _check_odom_served(client, live_view, clock_pub, odom_pub, clock)
                cdr, as_json, goal_arrives = _send_goals(client, ros, live_view, goals)
                channels = {'cdr': cdr, 'as_json': as_json,
                            **_send_garbage(client, cdr, as_json)}
                # still serving, and a good goal on the channel that sent garbage arrives
                client.publish(cdr, pose_stamped_cdr(-2.0, 0.75, 'odom'))
                goal = goal_arrives(4)
                assert (goal.pose.position.x, goal.pose.position.y) == (-2.0, 0.75)
                assert live_view.is_running()
                odom_pub.publish(odometry(2.0, 1.0, 0.0))
                assert client.raw_message('/odom', 10.0)
                statuses = [status['message'] for status in client.statuses]
            ros.spin_for(0.2)
            assert len(goals) == 4, [(g.pose.position.x, g.header.frame_id) for g in goals]
        _check_warned_once_per_channel(live_view.output(), channels, statuses)
    finally:
        code = live_view.stop()
    assert code == 0, live_view.output()
    assert 'live view: server stopped' in live_view.output()
    assert 'Traceback' not in live_view.output()
    with socket.socket() as probe:
        assert probe.connect_ex(('127.0.0.1', int(url.rsplit(':', 1)[1]))) != 0


@pytest.mark.ros
def test_sigterm_stops_the_server(tmp_path, domain_id):
    """SIGTERM stops the server (the port is free again) and the node exits 0."""
    live_view, url = start_live_view(tmp_path, domain_id)
    port = int(url.rsplit(':', 1)[1])
    with FoxgloveClient(url) as client:
        assert client.server_info['name'] == 'fuzzy_apf_nav live_view'
    live_view.send_signal(signal.SIGTERM)
    assert live_view.wait(10.0) == 0, live_view.output()
    live_view.stop()
    with socket.socket() as probe:
        assert probe.connect_ex(('127.0.0.1', port)) != 0


@pytest.mark.ros
def test_ctrl_c_as_it_begins_to_listen_exits_0(tmp_path, domain_id):
    """A Ctrl-C a few milliseconds after the server listens (the node still being built)
    ends the node with exit code 0, three times out of three. Before, 7 of 12 such stops
    ended by SIGINT (-2), with no traceback: the Ctrl-C had come inside a string ``exec``."""
    for attempt in range(3):
        live_view = ManagedProcess(LIVE_VIEW, ros_env(tmp_path, domain_id),
                                   tmp_path / f'live_view_{attempt}.log',
                                   params={'port': 0, 'use_sim_time': True})
        live_view.start()
        try:
            deadline = time.monotonic() + 30.0
            while 'live view: ws://' not in live_view.output():
                assert live_view.is_running() and time.monotonic() < deadline, \
                    live_view.output()
                time.sleep(0.002)
            time.sleep(0.005 * attempt)
        finally:
            code = live_view.stop()
        assert code == 0, (attempt, live_view.output())
