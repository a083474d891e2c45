"""The launcher's wait for the recorder's own side of its matches (``harness.recorder_ready``).

The log lines are the recorder's own (``nodes/recorder.py``: ``recording to ...`` and
``<topic>: <n> publisher(s) matched``); a real recorder's log is read in the last test.
"""

import pytest

from fuzzy_apf_nav.harness.recorder_ready import BAG_FROM_TICK_0, recorder_lacking, recorder_view

START = ('[INFO] [1.0] [recorder]: recording to /tmp/x/bag (none compression), 3 topics: '
         '/clock, /odom, /markers\n')


def matched(topic, count, stamp=2.0):
    """Return the recorder's log line for ``count`` publishers matched on ``topic``."""
    return f'[INFO] [{stamp}] [recorder]: {topic}: {count} publisher(s) matched\n'


def test_nothing_is_ready_before_the_recorder_says_what_it_records():
    assert recorder_lacking('', lambda topic: 1) == ['the recorder recording (recorder.log)']
    assert recorder_view('') == (None, {})


def test_each_recorded_tick_topic_waits_for_as_many_publishers_as_the_launcher_sees():
    """The last count logged for a topic holds; a topic not recorded or without publishers
    (``/markers`` is not a tick-0 topic, ``/wheel_command`` is not recorded here) is not
    waited for."""
    publishers = {'/clock': 1, '/odom': 1, '/markers': 2, '/wheel_command': 1}
    count = lambda topic: publishers.get(topic, 0)     # noqa: E731
    assert recorder_lacking(START, count) == [
        '/clock (recorder matched 0/1 publishers)', '/odom (recorder matched 0/1 publishers)']
    text = START + matched('/odom', 1) + matched('/clock', 1) + matched('/odom', 0, 3.0)
    assert recorder_lacking(text, count) == ['/odom (recorder matched 0/1 publishers)']
    assert recorder_lacking(text + matched('/odom', 1, 4.0), count) == []
    publishers['/odom'] = 2                            # a second writer the recorder lacks
    assert recorder_lacking(text + matched('/odom', 1, 4.0), count) == [
        '/odom (recorder matched 1/2 publishers)']


def test_a_regex_recorder_is_waited_for_on_the_topics_it_has_subscribed():
    text = ("[INFO] [1.0] [recorder]: recording to /b (zstd compression), topics matching "
            "'.*'\n" + matched('/odom', 0))
    recorded, counts = recorder_view(text)
    assert recorded == {'/odom'} and counts == {'/odom': 0}
    assert recorder_lacking(text, lambda topic: 1) == ['/odom (recorder matched 0/1 publishers)']


@pytest.mark.ros
def test_a_real_recorder_logs_what_the_wait_reads(ros_processes, tmp_path):
    """A recorder process beside a real /odom publisher: its log says it records the tick
    topics and, once matched, that it matched the one publisher."""
    from nav_msgs.msg import Odometry
    from ros_helpers import RosTestNode
    from fuzzy_apf_nav.ros.node_tools import RELIABLE_QOS
    process = ros_processes('fuzzy_apf_nav.nodes.recorder',
                            params={'output': str(tmp_path / 'bag')})
    with RosTestNode(ros_processes.domain_id) as ros:
        ros.node.create_publisher(Odometry, '/odom', RELIABLE_QOS)
        assert ros.spin_until(lambda: recorder_lacking(
            process.output(), {'/odom': 1}.get) == [], 20.0), process.output()
        recorded, counts = recorder_view(process.output())
    assert set(BAG_FROM_TICK_0) - {'/scan'} <= recorded and counts['/odom'] == 1


def test_the_lines_are_read_whatever_the_console_format_puts_before_the_message():
    """``RCUTILS_CONSOLE_OUTPUT_FORMAT='{message}'`` (a user's own format passes to the run)."""
    text = ('recording to /b (none compression), 2 topics: /clock, /odom\n'
            '/odom: 1 publisher(s) matched\n')
    assert recorder_view(text) == ({'/clock', '/odom'}, {'/odom': 1})
    assert recorder_lacking(text, {'/odom': 1, '/clock': 1}.get) == [
        '/clock (recorder matched 0/1 publishers)']
