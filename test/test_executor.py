"""The nodes' executor (``ros.executor``) and the e-stop's two subscriptions under it.

The e-stop input is checked with real publishers, latched and volatile, on a domain of its
own, the node spinning on the executor the package's nodes spin on.
"""

import time

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Bool

from fuzzy_apf_nav.ros.executor import make_executor, takes_events
from fuzzy_apf_nav.ros.lean_node import LeanNode
from fuzzy_apf_nav.ros.node_tools import EmergencyStop
from ros_helpers import release_domain_id, reserve_domain_id

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
VOLATILE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


@pytest.fixture()
def context():
    """An rclpy context on a domain of its own."""
    domain = reserve_domain_id()
    context = rclpy.Context()
    rclpy.init(args=[], context=context, domain_id=domain,
               signal_handler_options=SignalHandlerOptions.NO)
    try:
        yield context
    finally:
        rclpy.try_shutdown(context=context)
        release_domain_id(domain)


def test_the_nodes_spin_on_the_events_executor_but_where_it_cannot(context):
    """Nodes without guard conditions or message-info callbacks take the events executor."""
    plain = LeanNode('plain', context=context)
    EmergencyStop(plain)
    assert takes_events(plain)
    assert type(make_executor(context)).__name__ != 'SingleThreadedExecutor'
    with_info = LeanNode('with_info', context=context)
    with_info.create_subscription(Bool, 'x', lambda msg, info: None, VOLATILE)
    assert not takes_events(with_info)
    guarded = LeanNode('guarded', context=context)
    guarded.create_guard_condition(lambda: None)
    assert not takes_events(guarded)
    assert isinstance(make_executor(context, events=False), SingleThreadedExecutor)
    for node in (plain, with_info, guarded):
        node.destroy_node()


def spin_until(executor, predicate, seconds):
    """Spin ``executor`` until ``predicate()`` or ``seconds`` pass; return the predicate."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and not predicate():
        executor.spin_once(timeout_sec=0.05)
    return predicate()


def test_emergency_stop_on_the_events_executor_latched_and_volatile(context):
    """A late node learns a latched True; a latched publisher's quick False, True, False
    (each sample taken twice) give exactly those changes, none undone by a late copy; a
    volatile publisher engages and releases it too."""
    source = rclpy.create_node('estop_source', context=context)
    latched = source.create_publisher(Bool, 'emergency_stop', LATCHED)
    latched.publish(Bool(data=True))
    node = LeanNode('estop_reader', context=context)
    changes = []
    estop = EmergencyStop(node, on_change=changes.append)
    executor = make_executor(context)
    executor.add_node(node)
    executor.add_node(source)
    try:
        assert spin_until(executor, lambda: estop.engaged, 20.0), 'latched state not learnt'
        assert spin_until(executor, lambda: latched.get_subscription_count() >= 2, 20.0)
        latched.publish(Bool(data=False))
        latched.publish(Bool(data=True))
        latched.publish(Bool(data=False))
        spin_until(executor, lambda: False, 1.0)
        assert not estop.engaged and changes == [True, False, True, False]
        volatile = source.create_publisher(Bool, 'emergency_stop', VOLATILE)
        assert spin_until(executor, lambda: volatile.get_subscription_count() >= 1, 20.0)
        volatile.publish(Bool(data=True))
        assert spin_until(executor, lambda: estop.engaged, 5.0)
        volatile.publish(Bool(data=False))
        assert spin_until(executor, lambda: not estop.engaged, 5.0)
        assert changes == [True, False, True, False, True, False]
    finally:
        executor.shutdown()
        node.destroy_node()
        source.destroy_node()
