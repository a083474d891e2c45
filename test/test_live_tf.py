"""The simulator's live TF (sim_world/live_tf.py) on a stand-in node and TFMessage class.

tf2_msgs is not importable here, so the TFMessage class is a stand-in holding ``transforms``
and the node records what is published; the messages inside are the real geometry_msgs.
"""

import math

from nav_msgs.msg import Odometry

from fuzzy_apf_nav.ros.tf_frames import mount_transforms
from sim_world import live_tf
from sim_world.live_tf import LiveTF
from fuzzy_apf_nav.robot.sensors import default_sensors


class FakeTFMessage:
    """Stands in for tf2_msgs/msg/TFMessage."""

    def __init__(self, transforms=()):
        """Keep the transforms."""
        self.transforms = list(transforms)


class FakeLogger:
    """Keeps every line logged."""

    def __init__(self):
        """Start empty."""
        self.lines = []

    def info(self, text):
        """Keep an info line."""
        self.lines.append(('info', text))

    def warning(self, text):
        """Keep a warning line."""
        self.lines.append(('warning', text))


class FakeNode:
    """Records publishers (topic -> QoS) and what each published."""

    def __init__(self):
        """Start with no publishers."""
        self.logger = FakeLogger()
        self.qos = {}
        self.sent = {}

    def get_logger(self):
        """Return the recording logger."""
        return self.logger

    def create_publisher(self, msg_type, topic, qos):
        """Return a publisher that appends to ``sent[topic]``."""
        self.qos[topic] = qos
        sent = self.sent.setdefault(topic, [])

        class Publisher:
            def publish(self, msg):
                sent.append(msg)

        return Publisher()


def odometry(x, y, yaw, sec=3, nanosec=50):
    """Return an Odometry odom -> base_link at (x, y, yaw)."""
    msg = Odometry()
    msg.header.frame_id, msg.child_frame_id = 'odom', 'base_link'
    msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return msg


def test_static_once_latched_and_one_tf_per_odometry():
    """/tf_static at construction (transient local), /tf per odometry; a NaN one is skipped."""
    from rclpy.qos import DurabilityPolicy

    node = FakeNode()
    tf = LiveTF(node, 0.25, default_sensors(), tf_message=FakeTFMessage)
    assert node.qos['/tf_static'].durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert node.qos['/tf'].durability == DurabilityPolicy.VOLATILE
    [static] = node.sent['/tf_static']
    expected = mount_transforms(0.25, {s.name: s.mount_angle for s in default_sensors()})
    for got, want in zip(static.transforms, expected, strict=True):
        assert (got.header.frame_id, got.child_frame_id) == (want.parent, want.child)
        t, r = got.transform.translation, got.transform.rotation
        assert (t.x, t.y, t.z, r.x, r.y, r.z, r.w) == want.translation + want.rotation
    tf.publish(odometry(1.0, 2.0, 0.5))
    tf.publish(odometry(math.nan, 2.0, 0.5))
    tf.publish(odometry(1.5, 2.5, -0.5, sec=4))
    assert [level for level, _ in node.logger.lines] == ['warning']
    assert len(node.sent['/tf']) == 2
    first = node.sent['/tf'][0].transforms[0]
    assert (first.header.frame_id, first.child_frame_id) == ('odom', 'base_link')
    assert (first.header.stamp.sec, first.header.stamp.nanosec) == (3, 50)
    assert (first.transform.translation.x, first.transform.translation.y) == (1.0, 2.0)
    assert first.transform.rotation.z == math.sin(0.25)
    assert node.sent['/tf'][1].transforms[0].header.stamp.sec == 4


def test_without_tf2_msgs_it_says_so_once_and_publishes_nothing(monkeypatch):
    """No tf2_msgs: one info line naming the recorder, no publisher, publish does nothing."""
    monkeypatch.setattr(live_tf, 'import_tf_message', lambda: None)
    node = FakeNode()
    tf = LiveTF(node, 0.2, default_sensors())
    tf.publish(odometry(1.0, 2.0, 0.5))
    assert node.sent == {} and node.qos == {}
    [(level, text)] = node.logger.lines
    assert level == 'info' and 'tf2_msgs' in text and 'recorder' in text
