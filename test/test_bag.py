"""BagWriter and the two readers: bytes in, the same values out, metadata that adds up.

Messages are real ROS 2 messages serialized by rclpy, so the CDR is what the graph sends; the
rosbags reader and the mcap-ros2 reader decode it independently of each other and of rclpy.
"""

import math

import pytest
import yaml
from geometry_msgs.msg import Twist
from mcap.reader import make_reader
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Range

from fuzzy_apf_nav.ros.bag import (BagError, BagWriter, message_counts, normalize_msgtype,
                                   parse_offered_qos, qos_profile_dict, read_bag_mcap,
                                   read_bag_rosbags, read_metadata)

SENSOR_QOS = [qos_profile_dict('best_effort', 'volatile', depth=5)]
RANGE_VALUES = [0.5, math.inf, -math.inf, math.nan, 2.75]
T0_NS = 1_000_000_000


def _range(value: float) -> Range:
    """Make a front range reading of ``value`` metres (REP 117 values allowed)."""
    message = Range()
    message.header.frame_id = 'range_front'
    message.header.stamp.sec = 7
    message.radiation_type = Range.INFRARED
    message.field_of_view = math.pi / 3
    message.min_range, message.max_range = 0.02, 3.0
    message.range = value
    return message


def _odometry(index: int) -> Odometry:
    """Make an odometry sample whose fields encode ``index``."""
    message = Odometry()
    message.header.frame_id = 'odom'
    message.child_frame_id = 'base_link'
    message.pose.pose.position.x = 0.5 * index
    message.pose.pose.position.y = -0.25 * index
    message.pose.pose.orientation.z = math.sin(0.1 * index / 2)
    message.pose.pose.orientation.w = math.cos(0.1 * index / 2)
    message.twist.twist.linear.x = 0.3
    message.twist.twist.angular.z = 0.1 * index
    message.pose.covariance[0] = 1e-3 * (index + 1)
    return message


def _clock(stamp_ns: int) -> Clock:
    """Make a /clock message at ``stamp_ns``."""
    message = Clock()
    message.clock.sec, message.clock.nanosec = divmod(stamp_ns, 10**9)
    return message


def _same_float(a: float, b: float) -> bool:
    """Compare floats, two NaNs counting as equal."""
    return (math.isnan(a) and math.isnan(b)) or a == b


@pytest.fixture
def written_bag(tmp_path):
    """Write ranges, odometry and clock at 50 ms steps; give the bag and what went in."""
    path = tmp_path / 'bag'
    written = {'/range/front': [], '/odom': [], '/clock': []}
    topics = {
        '/range/front': ('sensor_msgs/msg/Range', SENSOR_QOS),
        '/odom': ('nav_msgs/msg/Odometry', None),
    }
    with BagWriter(path, topics) as bag:
        bag.add_topic('/clock', 'rosgraph_msgs/Clock')
        for index, value in enumerate(RANGE_VALUES):
            stamp = T0_NS + index * 50_000_000
            for topic, message in (('/clock', _clock(stamp)), ('/range/front', _range(value)),
                                   ('/odom', _odometry(index))):
                data = serialize_message(message)
                bag.write(topic, stamp, data)
                written[topic].append((stamp, data, message))
        assert bag.counts == {'/range/front': 5, '/odom': 5, '/clock': 5}
    return path, written


def test_both_readers_read_only_the_topics_asked_for(written_bag):
    """``topics``: those topics, with every message, and no other (the run's path reads
    ``/odom`` alone this way)."""
    path, written = written_bag
    for messages in (read_bag_rosbags(path, topics=('/odom',)),
                     read_bag_mcap(path, topics=('/odom',))):
        assert set(messages) == {'/odom'}
        assert [stamp for stamp, _ in messages['/odom']] == [
            stamp for stamp, _, _ in written['/odom']]
        assert [m.pose.pose.position.x for _, m in messages['/odom']] == [
            0.5 * index for index in range(5)]


def test_both_readers_return_the_written_values(written_bag):
    """Stamps, values (inf, -inf and NaN included) and order agree in both readers."""
    path, written = written_bag
    for messages in (read_bag_rosbags(path), read_bag_mcap(path)):
        assert set(messages) == {'/range/front', '/odom', '/clock'}
        ranges = messages['/range/front']
        assert [stamp for stamp, _ in ranges] == [stamp for stamp, _, _ in written['/range/front']]
        for (_, got), value in zip(ranges, RANGE_VALUES):
            assert _same_float(got.range, value)
            assert got.header.frame_id == 'range_front' and got.header.stamp.sec == 7
            assert got.radiation_type == Range.INFRARED
            assert got.min_range == pytest.approx(0.02) and got.max_range == 3.0
            assert got.field_of_view == pytest.approx(math.pi / 3, rel=1e-7)  # float32
        odometry = messages['/odom']
        assert len(odometry) == 5
        for index, (_, got) in enumerate(odometry):
            assert got.child_frame_id == 'base_link'
            assert got.pose.pose.position.x == 0.5 * index
            assert got.pose.pose.position.y == -0.25 * index
            assert got.pose.pose.orientation.w == math.cos(0.1 * index / 2)
            assert got.twist.twist.angular.z == 0.1 * index
            assert got.pose.covariance[0] == 1e-3 * (index + 1)
        for stamp, got in messages['/clock']:
            assert got.clock.sec * 10**9 + got.clock.nanosec == stamp


def test_cdr_is_stored_unchanged(written_bag):
    """The MCAP holds exactly rclpy's bytes, under ros2msg schemas and cdr channels."""
    path, written = written_bag
    with (path / 'bag.mcap').open('rb') as stream:
        reader = make_reader(stream)
        stored = {}
        for schema, channel, message in reader.iter_messages(log_time_order=True):
            assert schema.encoding == 'ros2msg'
            assert channel.message_encoding == 'cdr'
            assert message.log_time == message.publish_time
            stored.setdefault(channel.topic, []).append((message.log_time, message.data))
            stored.setdefault(('schema', channel.topic), schema.name)
    for topic, entries in written.items():
        assert stored[topic] == [(stamp, bytes(data)) for stamp, data, _ in entries]
    assert stored[('schema', '/odom')] == 'nav_msgs/msg/Odometry'
    assert stored[('schema', '/range/front')] == 'sensor_msgs/msg/Range'
    round_trip = deserialize_message(stored['/odom'][3][1], Odometry)
    assert round_trip == written['/odom'][3][2]


def test_metadata_topics_counts_duration_and_start(written_bag):
    """metadata.yaml: version 9, MCAP, the types, the counts, start and duration of the run."""
    path, _ = written_bag
    info = read_metadata(path)
    assert info['version'] == 9
    assert info['storage_identifier'] == 'mcap'
    assert info['relative_file_paths'] == ['bag.mcap']
    assert info['message_count'] == 15
    assert info['starting_time']['nanoseconds_since_epoch'] == T0_NS
    assert info['duration']['nanoseconds'] == 4 * 50_000_000
    topics = {entry['topic_metadata']['name']: entry
              for entry in info['topics_with_message_count']}
    assert {name: entry['topic_metadata']['type'] for name, entry in topics.items()} == {
        '/range/front': 'sensor_msgs/msg/Range', '/odom': 'nav_msgs/msg/Odometry',
        '/clock': 'rosgraph_msgs/msg/Clock'}
    assert all(entry['topic_metadata']['serialization_format'] == 'cdr'
               for entry in topics.values())
    assert topics['/range/front']['topic_metadata']['offered_qos_profiles'] == SENSOR_QOS
    assert topics['/odom']['topic_metadata']['offered_qos_profiles'] == []
    assert message_counts(path) == {'/range/front': 5, '/odom': 5, '/clock': 5}


def test_readers_sort_by_time_and_list_silent_topics(tmp_path):
    """Out-of-order writes come back in time order; a topic without messages is listed empty."""
    path = tmp_path / 'unordered'
    with BagWriter(path, {'/cmd_vel': ('geometry_msgs/msg/Twist', None),
                          '/markers': ('visualization_msgs/msg/MarkerArray', None)}) as bag:
        for stamp in (30, 10, 20):
            twist = Twist()
            twist.linear.x = float(stamp)
            bag.write('/cmd_vel', stamp, serialize_message(twist))
    for messages in (read_bag_rosbags(path), read_bag_mcap(path)):
        assert [(stamp, msg.linear.x) for stamp, msg in messages['/cmd_vel']] == [
            (10, 10.0), (20, 20.0), (30, 30.0)]
        assert messages['/markers'] == []
    assert message_counts(path) == {'/cmd_vel': 3, '/markers': 0}
    info = read_metadata(path)
    assert info['starting_time']['nanoseconds_since_epoch'] == 10
    assert info['duration']['nanoseconds'] == 20


def test_empty_bag_starts_at_zero(tmp_path):
    """Closing without messages still leaves a readable bag, starting at 0 with duration 0."""
    path = tmp_path / 'empty'
    BagWriter(path, {'/odom': ('nav_msgs/msg/Odometry', None)}).close()
    info = read_metadata(path)
    assert info['starting_time']['nanoseconds_since_epoch'] == 0
    assert info['duration']['nanoseconds'] == 0
    assert message_counts(path) == {'/odom': 0}
    assert read_bag_rosbags(path) == {'/odom': []}
    assert read_bag_mcap(path) == {'/odom': []}


def test_writer_refusals_and_idempotent_close(tmp_path):
    """Misuse is refused with a reason; close twice is harmless; nothing is overwritten."""
    path = tmp_path / 'bag'
    bag = BagWriter(path)
    bag.add_topic('/odom', 'nav_msgs/msg/Odometry')
    bag.add_topic('/odom', 'nav_msgs/Odometry')  # same topic, same type: nothing to do
    assert bag.topics == {'/odom': 'nav_msgs/msg/Odometry'}
    with pytest.raises(BagError, match='already registered'):
        bag.add_topic('/odom', 'geometry_msgs/msg/Twist')
    with pytest.raises(BagError, match='unknown to the typestore'):
        bag.add_topic('/x', 'no_such_msgs/msg/Thing')
    with pytest.raises(BagError, match='not registered'):
        bag.write('/cmd_vel', 1, b'')
    with pytest.raises(BagError, match='negative'):
        bag.write('/odom', -1, serialize_message(Odometry()))
    bag.write('/odom', 5, serialize_message(Odometry()))
    bag.close()
    bag.close()
    assert bag.closed
    with pytest.raises(BagError, match='closed'):
        bag.write('/odom', 6, serialize_message(Odometry()))
    assert message_counts(path) == {'/odom': 1}
    with pytest.raises(Exception, match='exists'):
        BagWriter(path)
    assert message_counts(path) == {'/odom': 1}


def test_msgtype_names_and_offered_qos_forms():
    """Type names normalize to pkg/msg/Name; QoS may come as YAML, dicts, or nothing."""
    assert normalize_msgtype('sensor_msgs/Range') == 'sensor_msgs/msg/Range'
    assert normalize_msgtype('sensor_msgs/msg/Range') == 'sensor_msgs/msg/Range'
    for wrong in ('Range', 'sensor_msgs/srv/Range', 'a//b'):
        with pytest.raises(BagError):
            normalize_msgtype(wrong)
    assert parse_offered_qos(None) == [] and parse_offered_qos('') == []
    reliable = qos_profile_dict('reliable', 'transient_local', depth=1)
    from_yaml = parse_offered_qos(yaml.safe_dump([reliable]))
    from_dict = parse_offered_qos(reliable)
    assert from_yaml == from_dict and len(from_dict) == 1
    assert from_dict[0].depth == 1
    assert from_dict[0].durability.name == 'TRANSIENT_LOCAL'
    assert from_dict[0].deadline.sec * 10**9 + from_dict[0].deadline.nsec == 2**63 - 1
    with pytest.raises(BagError, match='missing or malformed'):
        parse_offered_qos([{'history': 'keep_last'}])


def test_reading_a_folder_that_is_not_a_bag(tmp_path):
    """A folder without metadata.yaml is refused with the reason."""
    with pytest.raises(BagError, match='no metadata.yaml'):
        message_counts(tmp_path)


def _write_twists(path, count, step_ns, **options):
    """Write ``count`` Twists (linear.x = index) ``step_ns`` apart; return the writer."""
    with BagWriter(path, {'/cmd_vel': ('geometry_msgs/msg/Twist', SENSOR_QOS)},
                   **options) as bag:
        for index in range(count):
            twist = Twist()
            twist.linear.x = float(index)
            bag.write('/cmd_vel', T0_NS + index * step_ns, serialize_message(twist))
            if index == count // 2:
                bag.add_topic('/late', 'std_msgs/msg/String')
    return bag


def _values_in_both_readers(path):
    """Return the Twist values read by rosbags and by mcap (they must agree)."""
    got = [[msg.linear.x for _, msg in reader(path)['/cmd_vel']]
           for reader in (read_bag_rosbags, read_bag_mcap)]
    assert got[0] == got[1]
    return got[0]


def test_split_by_size_keeps_every_message_and_lists_every_file(tmp_path):
    """A bag split by size: files named rosbag2's way, counts that add up, one metadata.yaml."""
    path = tmp_path / 'bag'
    twist_record = len(serialize_message(Twist())) + 31
    bag = _write_twists(path, 100, 1_000_000, max_bag_size=10 * twist_record)
    assert bag.file_count == 10
    info = read_metadata(path)
    names = [f'bag_{index}.mcap' for index in range(10)]
    assert info['relative_file_paths'] == names
    assert sorted(p.name for p in path.iterdir()) == sorted(names + ['metadata.yaml'])
    assert [entry['message_count'] for entry in info['files']] == [10] * 10
    assert [entry['starting_time']['nanoseconds_since_epoch'] for entry in info['files']] == [
        T0_NS + 10 * index * 1_000_000 for index in range(10)]
    assert info['message_count'] == 100
    assert info['starting_time']['nanoseconds_since_epoch'] == T0_NS
    assert info['duration']['nanoseconds'] == 99 * 1_000_000
    assert message_counts(path) == {'/cmd_vel': 100, '/late': 0}
    topics = {entry['topic_metadata']['name']: entry['topic_metadata']
              for entry in info['topics_with_message_count']}
    assert topics['/cmd_vel']['offered_qos_profiles'] == SENSOR_QOS
    assert topics['/cmd_vel']['type_description_hash'].startswith('RIHS01_')
    assert _values_in_both_readers(path) == [float(i) for i in range(100)]
    # every file is a complete MCAP on its own; the late topic is in the files after it came
    with (path / 'bag_9.mcap').open('rb') as stream:
        summary = make_reader(stream).get_summary()
    assert {channel.topic for channel in summary.channels.values()} == {'/cmd_vel', '/late'}
    assert summary.statistics.message_count == 10


def test_split_by_duration(tmp_path):
    """A new file starts when a message is max_bag_duration later than the file's first."""
    path = tmp_path / 'bag'
    bag = _write_twists(path, 25, 100_000_000, max_bag_duration_ns=1_000_000_000)
    assert bag.file_count == 3
    info = read_metadata(path)
    assert [entry['message_count'] for entry in info['files']] == [10, 10, 5]
    assert [entry['duration']['nanoseconds'] for entry in info['files']] == [
        900_000_000, 900_000_000, 400_000_000]
    assert _values_in_both_readers(path) == [float(i) for i in range(25)]


def test_zstd_chunk_compression_and_custom_data(tmp_path):
    """zstd compresses the MCAP chunks (both readers decode them); custom data is kept."""
    plain, packed = tmp_path / 'plain', tmp_path / 'packed'
    _write_twists(plain, 2000, 1000)
    _write_twists(packed, 2000, 1000, compression='zstd', custom_data={'world': 'paper_static'})
    with (packed / 'packed.mcap').open('rb') as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    assert chunks and {chunk.compression for chunk in chunks} == {'zstd'}
    assert (packed / 'packed.mcap').stat().st_size < (plain / 'plain.mcap').stat().st_size / 3
    assert _values_in_both_readers(packed) == [float(i) for i in range(2000)]
    assert read_metadata(packed)['custom_data'] == {'world': 'paper_static'}
    assert read_metadata(plain)['custom_data'] is None
    with pytest.raises(BagError, match='compression'):
        BagWriter(tmp_path / 'x', compression='lz5')
    with pytest.raises(BagError, match='>= 0'):
        BagWriter(tmp_path / 'y', max_bag_size=-1)
    assert not (tmp_path / 'x').exists() and not (tmp_path / 'y').exists()
