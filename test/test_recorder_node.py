"""The recorder node in its own process: what the graph publishes is what the bag holds.

The test process publishes on an isolated domain a sensor-QoS (best effort) Range topic, a
reliable Twist topic and ``/clock``. Messages sent before any clock must be written at the first
clock's time; later ones at the clock's current value, exactly (sim time does not interpolate).
SIGINT and SIGTERM must both finalize the bag and exit 0; bad parameters are refused. Every
bag holds /tf_static and /tf: where tf2_msgs is not importable the recorder writes them
(``tf`` auto: synthesize), so each bag here has one /tf_static message and a /tf per /odom
message that gives a transform.
"""

import math
import re
import signal

from hypothesis import given, settings, strategies as st
import pytest
import yaml

from fuzzy_apf_nav.ros.bag import message_counts, read_bag_mcap, read_bag_rosbags, read_metadata
from fuzzy_apf_nav.ros.node_tools import import_tf_message
from fuzzy_apf_nav.nodes.recorder import RecorderConfigError, resolve_tf_mode, resolve_topic_types
from fuzzy_apf_nav.ros.tf_frames import mount_transforms
from ros_helpers import ManagedProcess, release_domain_id, reserve_domain_id, ros_env, RosTestNode

RECORDER = 'fuzzy_apf_nav.nodes.recorder'
N_BEFORE_CLOCK = 3      # sent while ROS time is still 0
N_AT_FIRST_CLOCK = 7    # sent after /clock = T1
N_AT_SECOND_CLOCK = 10  # sent after /clock = T2
N = N_BEFORE_CLOCK + N_AT_FIRST_CLOCK + N_AT_SECOND_CLOCK
T1_NS = 100 * 10**9
T2_NS = 200 * 10**9 + 5 * 10**8
#: tf auto makes the recorder write /tf and /tf_static where tf2_msgs is not importable.
SYNTHESIZED_TF = import_tf_message() is None


def tf_counts(odom: int = 0) -> dict:
    """Return the /tf_static and /tf counts of a bag of ``odom`` transformable odometries."""
    if SYNTHESIZED_TF:
        return {'/tf_static': 1, '/tf': odom}
    return {'/tf_static': 0, '/tf': 0}   # recorded as published: nobody publishes them here


@pytest.fixture
def domain_id():
    """Reserve a ROS domain for this test."""
    reserved = reserve_domain_id()
    yield reserved
    release_domain_id(reserved)


def _range_value(index: int) -> float:
    """Return the range sent as message ``index`` (every fifth one is REP 117 +inf)."""
    return math.inf if index % 5 == 4 else 0.25 * index


def _publish_run(ros, recorder):
    """Publish the three phases from the test node; return once all are sent."""
    from geometry_msgs.msg import Twist
    from rclpy.qos import qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Range

    node = ros.node
    clock_pub = node.create_publisher(
        Clock, '/clock', QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    range_pub = node.create_publisher(Range, '/range/front', qos_profile_sensor_data)
    twist_pub = node.create_publisher(
        Twist, '/cmd_vel', QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
    publishers = (clock_pub, range_pub, twist_pub)
    matched = ros.spin_until(
        lambda: all(pub.get_subscription_count() >= 1 for pub in publishers)
        or not recorder.is_running(), timeout_sec=20.0)
    assert matched and recorder.is_running(), recorder.output()
    # Best-effort samples are lost until the recorder's reader knows our writer: wait for it.
    for topic in ('/range/front', '/cmd_vel'):
        assert recorder.wait_for_output(f'{topic}: 1 publisher(s) matched', 20.0), \
            recorder.output()

    def send_clock(stamp_ns):
        message = Clock()
        message.clock.sec, message.clock.nanosec = divmod(stamp_ns, 10**9)
        for _ in range(3):  # the same time again is harmless, a lost clock would not be
            clock_pub.publish(message)
            ros.spin_for(0.1)

    def send_messages(indices):
        for index in indices:
            range_msg = Range()
            range_msg.header.frame_id = 'range_front'
            range_msg.min_range, range_msg.max_range = 0.02, 3.0
            range_msg.range = _range_value(index)
            range_pub.publish(range_msg)
            twist_msg = Twist()
            twist_msg.linear.x = float(index)
            twist_msg.angular.z = -0.5 * index
            twist_pub.publish(twist_msg)
            ros.spin_for(0.005)
        ros.spin_for(0.3)

    send_messages(range(N_BEFORE_CLOCK))
    send_clock(T1_NS)
    send_messages(range(N_BEFORE_CLOCK, N_BEFORE_CLOCK + N_AT_FIRST_CLOCK))
    send_clock(T2_NS)
    send_messages(range(N_BEFORE_CLOCK + N_AT_FIRST_CLOCK, N))
    ros.spin_for(0.2)


def _expected_stamp(index: int) -> int:
    """Return the sim time at which message ``index`` must have been recorded."""
    return T1_NS if index < N_BEFORE_CLOCK + N_AT_FIRST_CLOCK else T2_NS


def test_recorder_writes_exactly_what_was_published(tmp_path, domain_id):
    """N messages of each type, stamped with sim time, and a bag finalized on SIGINT."""
    bag_path = tmp_path / 'run' / 'bag'
    params = {
        'output': str(bag_path),
        'topics': ['/range/front', '/cmd_vel'],
        'topic_types': ['sensor_msgs/msg/Range', 'geometry_msgs/msg/Twist'],
        'use_sim_time': True,
    }
    recorder = ManagedProcess(RECORDER, ros_env(tmp_path, domain_id),
                              tmp_path / 'recorder.log', params=params)
    with recorder, RosTestNode(domain_id, 'recorder_test_publisher') as ros:
        _publish_run(ros, recorder)
        recorder.send_signal(signal.SIGINT)
        exit_code = recorder.wait(timeout=20.0)
        log = recorder.output()
    assert exit_code == 0, log
    assert 'finalized' in log, log

    assert message_counts(bag_path) == {'/range/front': N, '/cmd_vel': N, **tf_counts()}
    info = read_metadata(bag_path)
    assert info['message_count'] == 2 * N + tf_counts()['/tf_static']
    assert info['starting_time']['nanoseconds_since_epoch'] == T1_NS
    assert info['duration']['nanoseconds'] == T2_NS - T1_NS
    offered = {entry['topic_metadata']['name']: entry['topic_metadata']['offered_qos_profiles']
               for entry in info['topics_with_message_count']}
    assert [profile['reliability'] for profile in offered['/range/front']] == ['best_effort']
    assert [profile['reliability'] for profile in offered['/cmd_vel']] == ['reliable']

    expected_stamps = [_expected_stamp(index) for index in range(N)]
    expected_ranges = [_range_value(index) for index in range(N)]
    for messages in (read_bag_rosbags(bag_path), read_bag_mcap(bag_path)):
        ranges = messages['/range/front']
        twists = messages['/cmd_vel']
        assert [stamp for stamp, _ in ranges] == expected_stamps
        assert [stamp for stamp, _ in twists] == expected_stamps
        # Within one stamp the order of arrival is kept, so values follow the send order.
        assert [msg.range for _, msg in ranges] == expected_ranges
        assert all(msg.header.frame_id == 'range_front' for _, msg in ranges)
        assert [msg.linear.x for _, msg in twists] == [float(i) for i in range(N)]
        assert [msg.angular.z for _, msg in twists] == [-0.5 * i for i in range(N)]


def test_recorder_refuses_an_existing_output(tmp_path, domain_id):
    """An existing output folder is never overwritten: the process exits 2 with the reason."""
    existing = tmp_path / 'taken'
    existing.mkdir()
    (existing / 'keep.txt').write_text('mine')
    recorder = ManagedProcess(RECORDER, ros_env(tmp_path, domain_id), tmp_path / 'refused.log',
                              params={'output': str(existing)})
    with recorder:
        exit_code = recorder.wait(timeout=20.0)
    assert exit_code == 2, recorder.output()
    assert 'exists already' in recorder.output()
    assert sorted(p.name for p in existing.iterdir()) == ['keep.txt']


@pytest.mark.parametrize('overrides, reason', [
    ({'tf': 'sometimes'}, 'tf: expected one of'),
    ({'robot.radius': -0.5}, 'robot.radius'),
    ({'sensors.left.mount_angle': 4.0}, 'sensors.left.mount_angle'),
    ({'topics': ['/odom', '/cmd_vel'], 'topic_types': ['nav_msgs/msg/Odometry']}, 'parallel'),
    ({'topics': ['/x'], 'topic_types': ['no_such_msgs/msg/X']}, 'cannot import no_such_msgs'),
    ({'topics': ['/x'], 'topic_types': ['std_msgs/msg/NoSuchType']}, 'has no NoSuchType'),
    ({'compresion': 'zstd'}, r'unknown parameter\(s\) compresion'),
])
def test_recorder_refuses_bad_parameters(tmp_path, domain_id, overrides, reason):
    """Each bad parameter is refused with its reason, before any bag is created."""
    from rclpy.parameter import Parameter

    from fuzzy_apf_nav.nodes.recorder import Recorder

    params = {'output': str(tmp_path / 'bag'), **overrides}
    with RosTestNode(domain_id, 'refusal_test') as ros:
        with pytest.raises(RecorderConfigError, match=reason):
            Recorder(context=ros.context, parameter_overrides=[
                Parameter(name, value=value) for name, value in params.items()])
    assert not (tmp_path / 'bag').exists()


def test_recorder_adapts_qos_and_records_a_latched_goal(tmp_path, domain_id):
    """A best-effort /odom still gets recorded; a goal latched before matching is recorded.

    By default /odom is subscribed reliable, which a best-effort publisher cannot serve: the
    recorder must notice the publisher and re-subscribe best effort. /goal_pose is subscribed
    transient local here (``transient_local_topics``), so the one goal published before the
    recorder matched arrives anyway.
    Without sim time the stamps are wall-clock times taken while the test ran. SIGTERM ends
    the recording like SIGINT: bag finalized, exit 0.
    """
    import time

    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Odometry
    from rclpy.qos import DurabilityPolicy, qos_profile_sensor_data, QoSProfile

    bag_path = tmp_path / 'bag'
    recorder = ManagedProcess(RECORDER, ros_env(tmp_path, domain_id), tmp_path / 'qos.log',
                              params={'output': str(bag_path), 'topics': ['/goal_pose', '/odom'],
                                      'transient_local_topics': ['/goal_pose']})
    wall_start = time.time_ns()
    with recorder, RosTestNode(domain_id, 'qos_test_publisher') as ros:
        goal_pub = ros.node.create_publisher(
            PoseStamped, '/goal_pose',
            QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
        goal = PoseStamped()
        goal.header.frame_id = 'odom'
        goal.pose.position.x, goal.pose.position.y = 6.0, 14.0
        goal_pub.publish(goal)
        odom_pub = ros.node.create_publisher(Odometry, '/odom', qos_profile_sensor_data)
        matched = ros.spin_until(
            lambda: odom_pub.get_subscription_count() >= 1
            and goal_pub.get_subscription_count() >= 1, timeout_sec=20.0)
        assert matched, recorder.output()
        assert recorder.wait_for_output('/odom: 1 publisher(s) matched', 20.0), recorder.output()
        for index in range(5):
            odom = Odometry()
            odom.pose.pose.position.x = 0.1 * index
            odom_pub.publish(odom)
            ros.spin_for(0.01)
        ros.spin_for(0.5)
        recorder.send_signal(signal.SIGTERM)
        exit_code = recorder.wait(timeout=20.0)
    wall_end = time.time_ns()
    assert exit_code == 0, recorder.output()
    assert 'subscribing with that instead of RELIABLE' in recorder.output()
    # these odometries name no frames, so no /tf is made of them
    assert message_counts(bag_path) == {'/goal_pose': 1, '/odom': 5, **tf_counts()}
    for messages in (read_bag_rosbags(bag_path), read_bag_mcap(bag_path)):
        [(goal_stamp, goal_msg)] = messages['/goal_pose']
        assert (goal_msg.pose.position.x, goal_msg.pose.position.y) == (6.0, 14.0)
        odom_stamps = [stamp for stamp, _ in messages['/odom']]
        assert [msg.pose.pose.position.x for _, msg in messages['/odom']] == [
            0.1 * index for index in range(5)]
        assert odom_stamps == sorted(odom_stamps)
        assert all(wall_start <= stamp <= wall_end for stamp in [goal_stamp] + odom_stamps)


def test_recorder_keeps_up_with_a_fast_reliable_stream(tmp_path, domain_id):
    """1000 messages/s for 2 s from a depth-200 reliable publisher are all recorded, in order.

    A keep-last reliable writer overwrites what the reader has not taken after 200 samples
    (0.2 s of the stream), so this holds only if the recorder takes messages faster than they
    come and never stalls for 0.2 s (rclpy's single-threaded executor managed about 2000 of
    5000 at 5000/s here; the events executor all). The rate is five times what the whole graph
    publishes (about ten topics at 20 Hz). Faster or shallower, it measured the machine: 2000/s
    with a depth of 50 (25 ms) lost 37 of 2000 in a fresh-clone run, 4000/s with a depth of 10
    lost 826 of 4000; the publisher's busy wait holds one of the two cores.
    """
    import time

    from geometry_msgs.msg import Twist
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    count, rate = 2000, 1000.0
    bag_path = tmp_path / 'bag'
    recorder = ManagedProcess(RECORDER, ros_env(tmp_path, domain_id), tmp_path / 'fast.log',
                              params={'output': str(bag_path), 'topics': ['/cmd_vel']})
    with recorder, RosTestNode(domain_id, 'fast_test_publisher') as ros:
        twist_pub = ros.node.create_publisher(
            Twist, '/cmd_vel', QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE))
        assert ros.spin_until(lambda: twist_pub.get_subscription_count() >= 1, 20.0)
        assert recorder.wait_for_output('/cmd_vel: 1 publisher(s) matched', 20.0)
        start = time.monotonic()
        for index in range(count):
            twist = Twist()
            twist.linear.x = float(index)
            twist_pub.publish(twist)
            while time.monotonic() < start + (index + 1) / rate:
                pass
        ros.spin_for(0.5)
        recorder.send_signal(signal.SIGINT)
        exit_code = recorder.wait(timeout=20.0)
    assert exit_code == 0, recorder.output()
    assert message_counts(bag_path) == {'/cmd_vel': count, **tf_counts()}
    twists = read_bag_rosbags(bag_path)['/cmd_vel']
    assert [msg.linear.x for _, msg in twists] == [float(i) for i in range(count)]


def test_resolve_topic_types_defaults_and_reasons():
    """Types come parallel to topics, or from the graph's defaults; mistakes are refused."""
    assert resolve_topic_types(['/odom', '/x'], ['', 'std_msgs/String']) == {
        '/odom': 'nav_msgs/msg/Odometry', '/x': 'std_msgs/msg/String'}
    assert resolve_topic_types(['/range/left'], None) == {'/range/left': 'sensor_msgs/msg/Range'}
    with pytest.raises(RecorderConfigError, match='parallel'):
        resolve_topic_types(['/odom', '/cmd_vel'], ['nav_msgs/msg/Odometry'])
    with pytest.raises(RecorderConfigError, match='not a graph topic'):
        resolve_topic_types(['/unknown'], [])
    with pytest.raises(RecorderConfigError, match='absolute'):
        resolve_topic_types(['odom'], [])
    with pytest.raises(RecorderConfigError, match='duplicate'):
        resolve_topic_types(['/odom', '/odom'], [])


def test_offered_qos_yaml_round_trip():
    """The rclpy sensor-data profile is written in rosbag2's form (rmw 'default' = 0 s)."""
    from rclpy.qos import qos_profile_sensor_data

    from fuzzy_apf_nav.nodes.recorder import qos_to_bag_dict

    profile = qos_to_bag_dict(qos_profile_sensor_data)
    assert yaml.safe_load(yaml.safe_dump(profile)) == {
        'history': 'keep_last', 'depth': 5, 'reliability': 'best_effort',
        'durability': 'volatile', 'deadline': {'sec': 0, 'nsec': 0},
        'lifespan': {'sec': 0, 'nsec': 0}, 'liveliness': 'system_default',
        'liveliness_lease_duration': {'sec': 0, 'nsec': 0},
        'avoid_ros_namespace_conventions': False}


def test_recorder_regex_split_zstd_and_custom_data(tmp_path, domain_id):
    """Topics picked by regex as they appear, a bag split by size, zstd chunks, custom data.

    /cmd_vel (reliable) and /range/front (best effort) match the regex and must be recorded
    in full across several files; /other does not match and must be absent. SIGINT finalizes
    the split bag: one metadata.yaml whose counts equal what was published.
    """
    from geometry_msgs.msg import Twist
    from mcap.reader import make_reader
    from rclpy.qos import qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Range
    from std_msgs.msg import String

    count = 300
    bag_path = tmp_path / 'bag'
    params = {'output': str(bag_path), 'topics_regex': '^/(cmd_vel|range/front)$',
              'compression': 'zstd', 'max_bag_size': 4000,
              'custom_data': ['world=paper_static', 'note=a=b']}
    recorder = ManagedProcess(RECORDER, ros_env(tmp_path, domain_id), tmp_path / 'regex.log',
                              params=params)
    with recorder, RosTestNode(domain_id, 'regex_test_publisher') as ros:
        twist_pub = ros.node.create_publisher(
            Twist, '/cmd_vel', QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        range_pub = ros.node.create_publisher(Range, '/range/front', qos_profile_sensor_data)
        other_pub = ros.node.create_publisher(String, '/other', 10)
        for topic in ('/cmd_vel', '/range/front'):
            assert recorder.wait_for_output(f'{topic}: 1 publisher(s) matched', 20.0), \
                recorder.output()
        for index in range(count):
            twist = Twist()
            twist.linear.x = float(index)
            twist_pub.publish(twist)
            reading = Range()
            reading.range = 0.01 * index
            range_pub.publish(reading)
            other_pub.publish(String(data='ignored'))
            ros.spin_for(0.002)
        ros.spin_for(0.5)
        recorder.send_signal(signal.SIGINT)
        exit_code = recorder.wait(timeout=20.0)
    assert exit_code == 0, recorder.output()
    assert message_counts(bag_path) == {'/cmd_vel': count, '/range/front': count,
                                        **tf_counts()}
    info = read_metadata(bag_path)
    assert len(info['relative_file_paths']) > 3
    assert sum(entry['message_count'] for entry in info['files']) == \
        2 * count + tf_counts()['/tf_static']
    assert info['custom_data'] == {'world': 'paper_static', 'note': 'a=b'}
    offered = {entry['topic_metadata']['name']: entry['topic_metadata']['offered_qos_profiles']
               for entry in info['topics_with_message_count']}
    assert [p['reliability'] for p in offered['/range/front']] == ['best_effort']
    for messages in (read_bag_rosbags(bag_path), read_bag_mcap(bag_path)):
        assert [msg.linear.x for _, msg in messages['/cmd_vel']] == [
            float(i) for i in range(count)]
        assert len(messages['/range/front']) == count
        assert '/other' not in messages
    with (bag_path / info['relative_file_paths'][0]).open('rb') as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    assert {chunk.compression for chunk in chunks} == {'zstd'}


@pytest.mark.parametrize('overrides, reason', [
    ({'topics_regex': '(unclosed'}, 'not a regular expression'),
    ({'compression': 'lz5'}, 'compression'),
    ({'custom_data': ['novalue']}, "not 'key=value'"),
])
def test_recorder_refuses_bad_bag_options(tmp_path, domain_id, overrides, reason):
    """Bad regex, compression or custom data is refused with the reason, no bag created."""
    from rclpy.parameter import Parameter

    from fuzzy_apf_nav.nodes.recorder import Recorder

    params = {'output': str(tmp_path / 'bag'), **overrides}
    with RosTestNode(domain_id, 'options_refusal_test') as ros:
        with pytest.raises(RecorderConfigError, match=reason):
            Recorder(context=ros.context, parameter_overrides=[
                Parameter(name, value=value) for name, value in params.items()])
    assert not (tmp_path / 'bag').exists()


def test_recorder_without_output_records_into_a_timestamped_folder(tmp_path, domain_id):
    """No ``output``: ``rosbag2_YYYY_MM_DD-HH_MM_SS`` in the working directory, as ros2 bag.

    The folder is named in the info line; Ctrl-C (SIGINT) finalizes it with its metadata.
    """
    workdir = tmp_path / 'cwd'
    workdir.mkdir()
    recorder = ManagedProcess(RECORDER, ros_env(tmp_path, domain_id), tmp_path / 'default.log',
                              params={'topics': ['/cmd_vel']}, cwd=str(workdir))
    with recorder:
        assert recorder.wait_for_output('recording to ', 30.0), recorder.output()
        recorder.send_signal(signal.SIGINT)
        exit_code = recorder.wait(timeout=20.0)
    log = recorder.output()
    assert exit_code == 0, log
    [folder] = list(workdir.iterdir())
    assert re.fullmatch(r'rosbag2_\d{4}_\d{2}_\d{2}-\d{2}_\d{2}_\d{2}', folder.name), folder
    assert f'recording to {folder} ' in log, log
    info = read_metadata(folder)
    assert info['relative_file_paths'] == [f'{folder.name}.mcap']
    assert message_counts(folder) == {'/cmd_vel': 0, **tf_counts()}


@pytest.mark.skipif(not SYNTHESIZED_TF, reason='tf2_msgs is importable: tf auto records /tf')
def _odometry(index, x, y, yaw):
    """Return an odom -> base_link Odometry at ``(x, y, yaw)``, stamped 7 + index s."""
    from nav_msgs.msg import Odometry

    msg = Odometry()
    msg.header.frame_id, msg.child_frame_id = 'odom', 'base_link'
    msg.header.stamp.sec, msg.header.stamp.nanosec = 7 + index, 1000 * index
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    msg.pose.pose.orientation.z = math.sin(0.5 * yaw)
    msg.pose.pose.orientation.w = math.cos(0.5 * yaw)
    return msg


def _publish_odometry_around_a_clock(ros, recorder, poses):
    """Publish one odometry before any /clock, then /clock T1, then the others and a NaN one."""
    from nav_msgs.msg import Odometry
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock

    reliable = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
    clock_pub = ros.node.create_publisher(Clock, '/clock', reliable)
    odom_pub = ros.node.create_publisher(Odometry, '/odom', reliable)
    assert ros.spin_until(lambda: clock_pub.get_subscription_count() >= 1
                          and odom_pub.get_subscription_count() >= 1, 20.0)
    assert recorder.wait_for_output('/odom: 1 publisher(s) matched', 20.0), recorder.output()
    odom_pub.publish(_odometry(0, *poses[0]))       # before any clock: held back
    ros.spin_for(0.3)
    clock = Clock()
    clock.clock.sec = T1_NS // 10**9
    for _ in range(3):
        clock_pub.publish(clock)
        ros.spin_for(0.1)
    for index, pose in enumerate(poses[1:], start=1):
        odom_pub.publish(_odometry(index, *pose))
        if index == 2:
            odom_pub.publish(_odometry(index, math.nan, 0.0, 0.0))
        ros.spin_for(0.02)
    ros.spin_for(0.5)


def _check_tf_static(messages, mounts, radius):
    """Check the one /tf_static: at T1, base_link -> range_<name> at the mounts of ``radius``."""
    [(static_time, static)] = messages['/tf_static']
    assert static_time == T1_NS
    assert [(t.header.frame_id, t.child_frame_id) for t in static.transforms] == [
        ('base_link', f'range_{name}') for name in mounts]
    for got, want in zip(static.transforms, mount_transforms(radius, mounts)):
        translation = got.transform.translation
        rotation = got.transform.rotation
        assert (translation.x, translation.y, translation.z) == pytest.approx(
            want.translation, abs=1e-12)
        assert (rotation.x, rotation.y, rotation.z, rotation.w) == pytest.approx(
            want.rotation, abs=1e-12)


def _check_tf(messages):
    """Check one /tf per finite /odom, at its log time, with its frames, stamp and pose."""
    finite = [(t, m) for t, m in messages['/odom'] if math.isfinite(m.pose.pose.position.x)]
    assert [t for t, _ in messages['/tf']] == [t for t, _ in finite]
    assert [t for t, _ in finite][0] == T1_NS
    for (_, tf), (_, odom) in zip(messages['/tf'], finite):
        [transform] = tf.transforms
        assert (transform.header.frame_id, transform.child_frame_id) == ('odom', 'base_link')
        assert (transform.header.stamp.sec, transform.header.stamp.nanosec) == (
            odom.header.stamp.sec, odom.header.stamp.nanosec)
        p, q = odom.pose.pose.position, odom.pose.pose.orientation
        t, r = transform.transform.translation, transform.transform.rotation
        assert (t.x, t.y, t.z, r.x, r.y, r.z, r.w) == (p.x, p.y, p.z, q.x, q.y, q.z, q.w)


def test_recorder_writes_tf_static_from_its_mounts_and_tf_from_odom(tmp_path, domain_id):
    """/tf_static: base_link -> range_<name> at the mount parameters, latched in metadata.

    /tf: one message per /odom message, its frames, pose and stamp, logged at its log time;
    an odometry with a NaN pose gives none (one warning). Messages before the first /clock
    (/tf_static included) are logged at that clock's time. Read back with rosbags and mcap.
    """
    bag_path = tmp_path / 'bag'
    mounts = {'front': 0.0, 'left': 1.0, 'right': -0.5}
    params = {'output': str(bag_path), 'topics': ['/odom'], 'use_sim_time': True,
              'robot.radius': 0.3, **{f'sensors.{name}.mount_angle': angle
                                      for name, angle in mounts.items()}}
    recorder = ManagedProcess(RECORDER, ros_env(tmp_path, domain_id), tmp_path / 'tf.log',
                              params=params)
    poses = [(0.1 * i, -0.2 * i, 0.3 * i) for i in range(5)]
    with recorder, RosTestNode(domain_id, 'tf_test_publisher') as ros:
        _publish_odometry_around_a_clock(ros, recorder, poses)
        recorder.send_signal(signal.SIGINT)
        exit_code = recorder.wait(timeout=20.0)
    log = recorder.output()
    assert exit_code == 0, log
    assert log.count('no /tf for a message') == 1, log
    assert message_counts(bag_path) == {'/odom': 6, '/tf_static': 1, '/tf': 5}
    offered = {entry['topic_metadata']['name']: entry['topic_metadata']['offered_qos_profiles']
               for entry in read_metadata(bag_path)['topics_with_message_count']}
    assert [(p['reliability'], p['durability']) for p in offered['/tf_static']] == [
        ('reliable', 'transient_local')]
    assert [p['durability'] for p in offered['/tf']] == ['volatile']
    for messages in (read_bag_rosbags(bag_path), read_bag_mcap(bag_path)):
        _check_tf_static(messages, mounts, 0.3)
        _check_tf(messages)


def test_tf_mode_choice():
    """The tf mode: auto follows tf2_msgs, record without it is refused, so is a wrong word."""
    assert resolve_tf_mode('auto', False) == 'synthesize'
    assert resolve_tf_mode('auto', True) == 'record'
    assert resolve_tf_mode('synthesize', True) == 'synthesize'
    assert resolve_tf_mode('record', True) == 'record'
    with pytest.raises(RecorderConfigError, match='needs tf2_msgs'):
        resolve_tf_mode('record', False)
    with pytest.raises(RecorderConfigError, match='expected one of'):
        resolve_tf_mode('never', False)


@settings(max_examples=300, deadline=None)
@given(data=st.binary(max_size=600))
def test_odometry_tf_takes_any_bytes(data):
    """Garbage on /odom gives ValueError (one warning in the node), never another error."""
    from rosbags.typesys import get_typestore, Stores

    from fuzzy_apf_nav.nodes.recorder import odometry_tf

    try:
        assert isinstance(odometry_tf(get_typestore(Stores.ROS2_JAZZY), data), bytes)
    except ValueError:
        pass


@pytest.mark.parametrize('publisher_left', [False, True])
def test_the_drain_ends_sooner_once_every_publisher_is_gone(tmp_path, domain_id, publisher_left):
    """A burst, then SIGINT: with the publisher gone first the drain ends on that (as when
    the whole graph stops), with it still there on the quiet time; the burst is whole."""
    from geometry_msgs.msg import Twist
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    count = 200
    bag_path = tmp_path / 'bag'
    recorder = ManagedProcess(RECORDER, ros_env(tmp_path, domain_id), tmp_path / 'drain.log',
                              params={'output': str(bag_path), 'topics': ['/cmd_vel']})
    with recorder, RosTestNode(domain_id, 'drain_test_publisher') as ros:
        twist_pub = ros.node.create_publisher(
            Twist, '/cmd_vel', QoSProfile(depth=count, reliability=ReliabilityPolicy.RELIABLE))
        assert ros.spin_until(lambda: twist_pub.get_subscription_count() >= 1, 20.0)
        assert recorder.wait_for_output('/cmd_vel: 1 publisher(s) matched', 20.0)
        for index in range(count):
            twist = Twist()
            twist.linear.x = float(index)
            twist_pub.publish(twist)
        ros.spin_for(0.3)
        if not publisher_left:
            ros.node.destroy_publisher(twist_pub)
            assert recorder.wait_for_output('/cmd_vel: 0 publisher(s) matched', 20.0)
        recorder.send_signal(signal.SIGINT)
        exit_code = recorder.wait(timeout=20.0)
    log = recorder.output()
    assert exit_code == 0, log
    said = 'no message for 0.25 s' if publisher_left else 'every publisher gone'
    assert f'drained: {said}' in log, log
    twists = read_bag_rosbags(bag_path)['/cmd_vel']
    assert [msg.linear.x for _, msg in twists] == [float(i) for i in range(count)]
