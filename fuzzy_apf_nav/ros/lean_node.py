"""The base class of the package's nodes: an rclpy ``Node`` whose endpoints cost less per spin.

rclpy gives every publisher and every subscription two middleware event handlers unless told
otherwise (incompatible QoS, incompatible type). Each handler is a waitable that the executor
enters, counts and adds to its wait set on every spin, whether or not an event ever comes: on a
node of twenty endpoints most of a spin goes to them (docs/experiments.md, "The nodes'
executor cost").

:class:`LeanNode` creates

- publishers without event handlers;
- subscriptions with one, for an incompatible-QoS publisher, logged as rclpy logs it (the case
  a user meets: a best-effort ``odom`` or a latched-only goal publisher that never reaches the
  node). A publisher of another message type is not matched by the middleware at all; it is not
  logged (``ros2 topic info`` shows both types).

A caller that passes ``event_callbacks`` gets exactly those. Nothing else changes: topics, QoS
and callbacks are rclpy's. A subscriber of another process with rclpy's defaults still logs an
incompatible QoS offered by one of these publishers on its side.
"""

from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import qos_policy_name_from_kind


class LeanNode(Node):
    """An rclpy ``Node`` with the event handlers of the module text."""

    def create_publisher(self, *args, event_callbacks=None, **kwargs):
        """Create a publisher; without ``event_callbacks``, with no event handler."""
        if event_callbacks is None:
            event_callbacks = PublisherEventCallbacks(use_default_callbacks=False)
        return super().create_publisher(*args, event_callbacks=event_callbacks, **kwargs)

    def create_subscription(self, msg_type, topic, *args, event_callbacks=None, **kwargs):
        """Create a subscription; without ``event_callbacks``, with the incompatible-QoS one."""
        if event_callbacks is None:
            event_callbacks = SubscriptionEventCallbacks(
                incompatible_qos=lambda event: self._incompatible_qos(topic, event),
                use_default_callbacks=False)
        return super().create_subscription(msg_type, topic, *args,
                                           event_callbacks=event_callbacks, **kwargs)

    def _incompatible_qos(self, topic, event):
        """Log a publisher on ``topic`` that offers a QoS this subscription cannot take."""
        self.get_logger().warn(
            f"New publisher discovered on topic '{topic}', offering incompatible QoS. No "
            f'messages will be received from it. Last incompatible policy: '
            f'{qos_policy_name_from_kind(event.last_policy_kind)}')
