"""LeanNode (ros/lean_node.py): fewer middleware event handlers, the incompatible QoS still told.

Real rclpy in this process on a reserved domain: the test's own node publishes, a LeanNode
subscribes in the same context and executor.
"""

import pytest
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64

from fuzzy_apf_nav.ros.lean_node import LeanNode
from ros_helpers import RosTestNode

pytestmark = pytest.mark.ros

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
BEST_EFFORT = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)


class Warnings:
    """A stand-in logger that keeps the warnings it is given."""

    def __init__(self):
        """Start with none."""
        self.seen = []

    def warn(self, text):
        """Keep ``text``."""
        self.seen.append(text)


def event_handler_count(node):
    """Return how many waitables (event handlers here) ``node`` adds to each wait set."""
    return len(list(node.waitables))


def test_publishers_have_no_event_handler_and_subscriptions_one(ros_domain):
    """Three publishers and two subscriptions: two handlers (rclpy's defaults give twelve)."""
    with RosTestNode(ros_domain) as ros:
        lean = LeanNode('lean', context=ros.context)
        plain = Node('plain', context=ros.context)
        try:
            for node in (lean, plain):
                for index in range(3):
                    node.create_publisher(Float64, f'out{index}', RELIABLE)
                for index in range(2):
                    node.create_subscription(Float64, f'in{index}', lambda msg: None, RELIABLE)
            assert event_handler_count(lean) == 2
            # rclpy: two per endpoint, the /parameter_events publisher's included
            assert event_handler_count(plain) == 2 * (3 + 2 + 1)
        finally:
            lean.destroy_node()
            plain.destroy_node()


def test_a_publisher_of_incompatible_qos_is_logged_and_a_compatible_one_delivers(ros_domain):
    """A best-effort publisher of a reliable subscription's topic: one warning, naming it."""
    with RosTestNode(ros_domain) as ros:
        lean = LeanNode('lean', context=ros.context)
        warnings = Warnings()
        lean.get_logger = lambda: warnings
        ros.executor.add_node(lean)
        received = []
        try:
            lean.create_subscription(Float64, 'level', received.append, RELIABLE)
            ros.node.create_publisher(Float64, 'level', BEST_EFFORT)
            assert ros.spin_until(lambda: warnings.seen, 20.0), 'no warning'
            assert "topic 'level'" in warnings.seen[0]
            assert 'incompatible QoS' in warnings.seen[0] and 'RELIABILITY' in warnings.seen[0]
            assert received == []
            good = ros.node.create_publisher(Float64, 'level', RELIABLE)
            assert ros.spin_until(lambda: good.get_subscription_count() >= 1, 20.0)
            good.publish(Float64(data=2.5))
            assert ros.spin_until(lambda: received, 20.0)
            assert received[0].data == 2.5 and len(warnings.seen) == 1
        finally:
            ros.executor.remove_node(lean)
            lean.destroy_node()
