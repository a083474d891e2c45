"""End to end: ``fuzzy-apf-nav run paper_static`` through the whole graph, bag read back.

The run is conftest's ``paper_static_run`` (once per test session, shared with test_report).

Every node runs as its own process (the launcher starts them). The bag is read with ``rosbags``
and its counts compared with what the simulator says it published, tick by tick.
"""

import json
import math

import pytest

from fuzzy_apf_nav.ros.bag import read_bag_rosbags, read_metadata
from fuzzy_apf_nav.ros.tf_frames import mount_transforms

pytestmark = [pytest.mark.ros, pytest.mark.e2e]

TICK_TOPICS = ['/clock', '/odom', '/range/front', '/range/left', '/range/right',
               '/joint_states']
ANSWER_TOPICS = ['/apf/desired_velocity', '/cmd_vel', '/wheel_command']


def test_run_reaches_goal_without_collision(paper_static_run):
    """Exit 0, outcome reached, no collision, the summary carries every required key."""
    result, run_dir = paper_static_run
    assert result.returncode == 0, result.stdout + result.stderr
    summary = json.loads((run_dir / 'summary.json').read_text())
    for key in ('world', 'controller', 'outcome', 'time_to_goal_s', 'path_length_m',
                'min_clearance_m', 'collisions', 'sim_time_s', 'wall_time_s'):
        assert key in summary
    assert summary['outcome'] == 'reached'
    assert summary['collisions'] == 0
    assert summary['min_clearance_m'] > 0
    assert summary['time_to_goal_s'] == pytest.approx(summary['sim_time_s'])
    # the straight line is 15.2 m; a path through the obstacles cannot be shorter
    assert 15.2 <= summary['path_length_m'] < 25.0
    assert (run_dir / 'trajectory.png').stat().st_size > 10_000
    assert 'reached' in result.stdout


def test_bag_holds_every_topic_with_matching_counts(paper_static_run):
    """Every tick topic holds one message per tick; every node answered every tick.

    A tick the simulator had to publish again (no wheel command within its step timeout: at
    start-up, before every node has joined, or on a loaded machine) is counted in the
    summary's ``ticks`` (publications) and ``ticks_republished``; the bag holds it once or
    twice (once when the first copy went out before the recorder subscribed), and so the
    nodes' answers to it: the counts allow exactly those.
    """
    _, run_dir = paper_static_run
    summary = json.loads((run_dir / 'summary.json').read_text())
    ticks = summary['ticks']                     # publications, the repeated ones included
    again = summary['ticks_republished']
    assert 0 <= again < ticks // 10
    distinct = ticks - again
    bag = read_bag_rosbags(run_dir / 'bag')
    for topic in TICK_TOPICS:
        assert distinct <= len(bag[topic]) <= ticks, topic
    # the final tick (the goal reached) is answered too, unless the graph stopped first
    for topic in ANSWER_TOPICS:
        assert distinct - 1 <= len(bag[topic]) <= ticks, topic
    assert len(bag['/goal_pose']) == 1
    assert len(bag['/sim/status']) >= distinct
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, m in bag['/odom']]
    assert stamps == sorted(stamps) and len(set(stamps)) == distinct
    # the bag's time is simulated time: the last odometry sits at the run's end
    assert stamps[-1] * 1e-9 == pytest.approx(summary['sim_time_s'], abs=1e-6)
    assert distinct <= summary['message_counts']['/odom'] <= ticks


def _frames_named(value, found):
    """Add every ``frame_id`` and ``child_frame_id`` inside a decoded message to ``found``."""
    if isinstance(value, (list, tuple)):
        for item in value:
            _frames_named(item, found)
        return
    for name in getattr(value, '__slots__', ()):
        item = getattr(value, name)
        if name in ('frame_id', 'child_frame_id') and isinstance(item, str):
            found.add(item)
        elif hasattr(item, '__slots__') or isinstance(item, (list, tuple)):
            _frames_named(item, found)


def test_bag_tf_chains_every_frame_to_odom(paper_static_run):
    """/tf_static and /tf chain every frame any message is stamped in up to odom.

    Read with mcap and mcap_ros2's decoder from the schemas in the file alone (not this
    package's bag code). /tf_static holds the cone mounts (the simulator's defaults) and is
    latched in metadata.yaml; /tf holds odom -> base_link once per /odom message, same stamp.
    """
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    _, run_dir = paper_static_run
    bag_dir = run_dir / 'bag'
    info = read_metadata(bag_dir)
    messages = {}
    for name in info['relative_file_paths']:
        with (bag_dir / name).open('rb') as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            for _, channel, record, decoded in reader.iter_decoded_messages():
                messages.setdefault(channel.topic, []).append((record.log_time, decoded))
    frames = set()
    for entries in messages.values():
        for _, msg in entries:
            _frames_named(msg, frames)
    frames.discard('')   # unstamped (e.g. /sim/status)
    assert {'odom', 'base_link', 'range_front', 'range_left', 'range_right'} <= frames

    parents = {}
    for topic in ('/tf_static', '/tf'):
        for _, msg in messages[topic]:
            for transform in msg.transforms:
                parents[transform.child_frame_id] = transform.header.frame_id
    for frame in frames:
        chain = [frame]
        while chain[-1] != 'odom' and chain[-1] in parents and len(chain) < 10:
            chain.append(parents[chain[-1]])
        assert chain[-1] == 'odom', f'{frame} does not reach odom: {" -> ".join(chain)}'

    [(_, static)] = messages['/tf_static']
    expected = mount_transforms(0.2, {'front': 0.0, 'left': math.pi / 3, 'right': -math.pi / 3})
    assert [(t.header.frame_id, t.child_frame_id) for t in static.transforms] == [
        (t.parent, t.child) for t in expected]
    for got, want in zip(static.transforms, expected):
        translation = got.transform.translation
        assert (translation.x, translation.y, translation.z) == pytest.approx(
            want.translation, abs=1e-9)
        assert got.transform.rotation.z == pytest.approx(want.rotation[2], abs=1e-9)
    offered = {entry['topic_metadata']['name']: entry['topic_metadata']['offered_qos_profiles']
               for entry in info['topics_with_message_count']}
    assert {profile['durability'] for profile in offered['/tf_static']} == {'transient_local'}

    odom = sorted((m.header.stamp.sec, m.header.stamp.nanosec) for _, m in messages['/odom'])
    tf = sorted((t.header.stamp.sec, t.header.stamp.nanosec)
                for _, m in messages['/tf'] for t in m.transforms)
    assert tf == odom
