"""The ``recorder`` node: record the run's topics, unchanged, into a rosbag2/MCAP folder.

Each topic is subscribed with ``raw=True``, so the serialized CDR of every message goes into the
bag as it arrived (writing is :class:`fuzzy_apf_nav.bag.BagWriter`; this node only wires it to
the graph). A message is stamped with the node's clock when it is received; under
``use_sim_time`` (the launcher sets it) that is the simulated time of the latest ``/clock``.
Messages that arrive before any ``/clock`` (ROS time still 0) are held back and written at the
time of the first ``/clock``, so no sample is stamped 0 unless no clock ever came.

QoS: keep-last ``queue_depth`` everywhere; reliable and volatile, except best effort for
``best_effort_topics`` (the sensor-data range topics) and transient local for
``transient_local_topics`` (``/goal_pose``, so a latched goal is recorded). A steady-clock timer
watches the publishers: a subscription whose reliability or durability no publisher can offer
is re-created with the weaker policy, so a topic is never silently lost to a QoS mismatch. The
publishers' offered QoS goes into ``metadata.yaml``. Every change in the publishers matched on a
topic is logged as ``<topic>: <n> publisher(s) matched``: the recorder's side of discovery is
then done, which a launcher or a test can wait for before sending best-effort samples (a
best-effort sample sent before the reader knows the writer is simply lost).

SIGINT and SIGTERM end the recording the same way: in-flight messages are drained, the bag is
finalized, counts per topic are logged, and the process exits 0.
"""

import importlib
import signal
import sys
import time

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.logging import get_logger
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rcl_interfaces.msg import IntegerRange, ParameterDescriptor

from fuzzy_apf_nav.bag import BagError, BagWriter, normalize_msgtype, qos_profile_dict

#: The graph's topics and their types (design card and architecture page).
DEFAULT_TOPIC_TYPES = {
    '/clock': 'rosgraph_msgs/msg/Clock',
    '/odom': 'nav_msgs/msg/Odometry',
    '/range/front': 'sensor_msgs/msg/Range',
    '/range/left': 'sensor_msgs/msg/Range',
    '/range/right': 'sensor_msgs/msg/Range',
    '/goal_pose': 'geometry_msgs/msg/PoseStamped',
    '/apf/desired_velocity': 'geometry_msgs/msg/Vector3Stamped',
    '/cmd_vel': 'geometry_msgs/msg/Twist',
    '/joint_states': 'sensor_msgs/msg/JointState',
    '/wheel_command': 'sensor_msgs/msg/JointState',
    '/markers': 'visualization_msgs/msg/MarkerArray',
    '/sim/status': 'diagnostic_msgs/msg/DiagnosticArray',
}
DEFAULT_BEST_EFFORT_TOPICS = ['/range/front', '/range/left', '/range/right']
DEFAULT_TRANSIENT_LOCAL_TOPICS = ['/goal_pose']
DEFAULT_QUEUE_DEPTH = 1000

#: Wall-clock period of the QoS watch and the flush of held-back messages.
WATCH_PERIOD_S = 0.1
#: At shutdown, drain until no message came for this long (wall clock), at most DRAIN_MAX_S.
DRAIN_QUIET_S = 0.25
DRAIN_MAX_S = 2.0


class RecorderConfigError(ValueError):
    """A recorder parameter was refused; the message gives the reason."""


def import_message_class(msgtype: str):
    """Import the message class named ``pkg/msg/Name`` (module ``pkg.msg``, attribute Name)."""
    package, _, name = normalize_msgtype(msgtype).split('/')
    try:
        module = importlib.import_module(f'{package}.msg')
    except ImportError as exc:
        raise RecorderConfigError(f'type {msgtype}: cannot import {package}.msg ({exc})') from None
    try:
        return getattr(module, name)
    except AttributeError:
        raise RecorderConfigError(f'type {msgtype}: {package}.msg has no {name}') from None


def resolve_topic_types(topics, topic_types) -> dict:
    """Pair each topic with its type: ``{topic: 'pkg/msg/Name'}`` in the order given.

    ``topic_types`` is parallel to ``topics``; when it is empty (or an entry is ``''``) the
    graph's default type of that topic is used.
    """
    topics = list(topics)
    topic_types = list(topic_types or [])
    if not topics:
        raise RecorderConfigError('topics: empty, nothing to record')
    if len(set(topics)) != len(topics):
        raise RecorderConfigError(f'topics: duplicate names in {topics}')
    if topic_types and len(topic_types) != len(topics):
        raise RecorderConfigError(
            f'topic_types: {len(topic_types)} entries for {len(topics)} topics '
            '(must be parallel to topics, or empty for the defaults)')
    resolved = {}
    for index, topic in enumerate(topics):
        if not topic.startswith('/'):
            raise RecorderConfigError(f"topics: {topic!r} is not an absolute name ('/...')")
        msgtype = topic_types[index] if topic_types else ''
        if not msgtype:
            if topic not in DEFAULT_TOPIC_TYPES:
                raise RecorderConfigError(
                    f'topic_types: no type given for {topic} and it is not a graph topic')
            msgtype = DEFAULT_TOPIC_TYPES[topic]
        try:
            resolved[topic] = normalize_msgtype(msgtype)
        except BagError as exc:
            raise RecorderConfigError(f'topic_types: {exc}') from None
    return resolved


def qos_to_bag_dict(profile) -> dict:
    """Convert an rclpy ``QoSProfile`` into rosbag2's metadata dictionary."""
    return qos_profile_dict(
        reliability=profile.reliability.name,
        durability=profile.durability.name,
        depth=profile.depth,
        history=profile.history.name,
        deadline_ns=profile.deadline.nanoseconds,
        lifespan_ns=profile.lifespan.nanoseconds,
        liveliness=profile.liveliness.name,
        liveliness_lease_duration_ns=profile.liveliness_lease_duration.nanoseconds,
        avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions,
    )


class Recorder(Node):
    """Subscribe to the configured topics and write every message into a rosbag2/MCAP bag."""

    def __init__(self, **kwargs):
        """Declare and check the parameters, open the bag and subscribe."""
        super().__init__('recorder', **kwargs)
        self.declare_parameter('output', '', ParameterDescriptor(
            description='bag folder to create (rosbag2, MCAP storage); must not exist yet',
            read_only=True))
        self.declare_parameter('topics', list(DEFAULT_TOPIC_TYPES), ParameterDescriptor(
            description='exact topic names to record', read_only=True))
        self.declare_parameter('topic_types', Parameter.Type.STRING_ARRAY, ParameterDescriptor(
            description="message types parallel to 'topics', e.g. 'sensor_msgs/msg/Range'; "
                        'unset or empty entries take the graph default of that topic',
            read_only=True))
        self.declare_parameter('best_effort_topics', DEFAULT_BEST_EFFORT_TOPICS,
                               ParameterDescriptor(
                                   description='topics subscribed best effort (sensor-data '
                                               'publishers); the others are reliable',
                                   read_only=True))
        self.declare_parameter('transient_local_topics', DEFAULT_TRANSIENT_LOCAL_TOPICS,
                               ParameterDescriptor(
                                   description='topics subscribed transient local (latched '
                                               'publishers); the others are volatile',
                                   read_only=True))
        self.declare_parameter('queue_depth', DEFAULT_QUEUE_DEPTH, ParameterDescriptor(
            description='keep-last depth of every subscription (messages)',
            integer_range=[IntegerRange(from_value=1, to_value=100000, step=1)],
            read_only=True))

        output = self.get_parameter('output').value
        if not output:
            raise RecorderConfigError('output: empty, give the bag folder to create')
        self.topic_types = resolve_topic_types(
            self.get_parameter('topics').value, self.get_parameter_or('topic_types').value)
        self.message_classes = {
            topic: import_message_class(msgtype) for topic, msgtype in self.topic_types.items()}
        depth = self.get_parameter('queue_depth').value
        best_effort = set(self.get_parameter('best_effort_topics').value)
        transient_local = set(self.get_parameter('transient_local_topics').value)
        self.subscription_qos = {
            topic: QoSProfile(
                history=HistoryPolicy.KEEP_LAST, depth=depth,
                reliability=(ReliabilityPolicy.BEST_EFFORT if topic in best_effort
                             else ReliabilityPolicy.RELIABLE),
                durability=(DurabilityPolicy.TRANSIENT_LOCAL if topic in transient_local
                            else DurabilityPolicy.VOLATILE))
            for topic in self.topic_types}

        try:
            self.bag = BagWriter(output)
        except Exception as exc:  # rosbags' WriterError or an OSError: refuse with the reason
            raise RecorderConfigError(f'output: cannot create bag {output!r}: {exc}') from None
        self.received = {topic: 0 for topic in self.topic_types}
        self.held_back = []
        self.last_message_wall = time.monotonic()
        self.subscriptions_by_topic = {}
        self.matched_publishers = {topic: 0 for topic in self.topic_types}
        for topic in self.topic_types:
            self._subscribe(topic)
        self.watch_timer = self.create_timer(
            WATCH_PERIOD_S, self._watch, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(
            f'recording {len(self.topic_types)} topics to {output}: '
            + ', '.join(self.topic_types))

    # --- subscriptions -------------------------------------------------------------------
    def _subscribe(self, topic: str) -> None:
        """(Re)create the raw subscription of ``topic`` with its current QoS."""
        old = self.subscriptions_by_topic.pop(topic, None)
        if old is not None:
            self.destroy_subscription(old)
        self.subscriptions_by_topic[topic] = self.create_subscription(
            self.message_classes[topic], topic,
            lambda data, topic=topic: self._on_message(topic, data),
            self.subscription_qos[topic], raw=True,
            event_callbacks=SubscriptionEventCallbacks(
                matched=lambda status, topic=topic: self._on_matched(topic, status)))

    def _on_matched(self, topic: str, status) -> None:
        """Log each change in the publishers matched on ``topic`` (a readiness signal)."""
        self.matched_publishers[topic] = status.current_count
        self.get_logger().info(f'{topic}: {status.current_count} publisher(s) matched')

    def _adapt_qos(self, topic: str) -> None:
        """Weaken the subscription's QoS where a publisher cannot offer it."""
        current = self.subscription_qos[topic]
        weakest = (ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.VOLATILE)
        if (current.reliability, current.durability) == weakest:
            return  # already matches any publisher
        publishers = self.get_publishers_info_by_topic(topic)
        reliability, durability = current.reliability, current.durability
        if any(info.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
               for info in publishers):
            reliability = ReliabilityPolicy.BEST_EFFORT
        if any(info.qos_profile.durability == DurabilityPolicy.VOLATILE for info in publishers):
            durability = DurabilityPolicy.VOLATILE
        if (reliability, durability) == (current.reliability, current.durability):
            return
        self.get_logger().warning(
            f'{topic}: a publisher offers {reliability.name} / {durability.name}; '
            f'subscribing with that instead of {current.reliability.name} / '
            f'{current.durability.name}')
        self.subscription_qos[topic] = QoSProfile(
            history=current.history, depth=current.depth,
            reliability=reliability, durability=durability)
        self._subscribe(topic)

    def _watch(self) -> None:
        """Periodic (steady clock): adapt QoS to the publishers, flush held-back messages."""
        for topic in self.topic_types:
            self._adapt_qos(topic)
        now = self.get_clock().now().nanoseconds
        if self.held_back and now > 0:
            self._flush_held_back(now)

    # --- writing -------------------------------------------------------------------------
    def _offered_qos(self, topic: str) -> list:
        """Return the publishers' offered QoS of ``topic`` (the subscription's if none is seen)."""
        publishers = self.get_publishers_info_by_topic(topic)
        profiles = [info.qos_profile for info in publishers] or [self.subscription_qos[topic]]
        return [qos_to_bag_dict(profile) for profile in profiles]

    def _write(self, topic: str, stamp_ns: int, data: bytes) -> None:
        """Write one message, registering its topic on first use."""
        if not self.bag.has_topic(topic):
            self.bag.add_topic(topic, self.topic_types[topic], self._offered_qos(topic))
        self.bag.write(topic, stamp_ns, data)

    def _flush_held_back(self, stamp_ns: int) -> None:
        """Write the messages that arrived before any clock, at ``stamp_ns``."""
        held, self.held_back = self.held_back, []
        for topic, data in held:
            self._write(topic, stamp_ns, data)

    def _on_message(self, topic: str, data: bytes) -> None:
        """Stamp a received message with the node clock and write it (or hold it back)."""
        self.received[topic] += 1
        self.last_message_wall = time.monotonic()
        now = self.get_clock().now().nanoseconds
        if now == 0:
            self.held_back.append((topic, data))
            return
        if self.held_back:
            self._flush_held_back(now)
        self._write(topic, now, data)

    def finalize(self) -> dict:
        """Write what is held back, register silent topics, close the bag; return the counts."""
        if self.bag.closed:
            return self.bag.counts
        if self.held_back:
            now = self.get_clock().now().nanoseconds
            if now == 0:
                self.get_logger().warning(
                    f'{len(self.held_back)} messages arrived but no clock ever did; '
                    'writing them at time 0')
            self._flush_held_back(now)
        for topic, msgtype in self.topic_types.items():
            if not self.bag.has_topic(topic):
                self.bag.add_topic(topic, msgtype, self._offered_qos(topic))
        self.bag.close()
        counts = self.bag.counts
        self.get_logger().info(
            f'bag {self.bag.path} finalized, {sum(counts.values())} messages: '
            + ', '.join(f'{topic} {count}' for topic, count in counts.items()))
        return counts


def make_executor():
    """Return rclpy's events executor, or the single-threaded one where it is missing.

    The events executor takes each message without rebuilding a wait set, which lets the
    recorder keep up with more than 10000 messages per second, where the single-threaded
    executor loses messages from about 2000 per second on.
    """
    try:
        from rclpy.experimental import EventsExecutor
    except ImportError:
        return SingleThreadedExecutor()
    return EventsExecutor()


def _drain(executor, recorder: Recorder) -> None:
    """Take the messages still in flight: spin until quiet for DRAIN_QUIET_S (wall clock)."""
    start = time.monotonic()
    recorder.last_message_wall = start
    while time.monotonic() - start < DRAIN_MAX_S:
        if time.monotonic() - recorder.last_message_wall > DRAIN_QUIET_S:
            break
        executor.spin_once(timeout_sec=0.02)


def main(args=None) -> int:
    """Run the recorder until SIGINT or SIGTERM, then finalize the bag; return the exit code."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop_requested = []

    def request_stop(signum, _frame):
        stop_requested.append(signum)

    previous_handlers = {
        signum: signal.signal(signum, request_stop) for signum in (signal.SIGINT, signal.SIGTERM)}
    recorder = None
    try:
        try:
            recorder = Recorder()
        except RecorderConfigError as exc:
            get_logger('recorder').error(f'refused: {exc}')
            return 2
        executor = make_executor()
        executor.add_node(recorder)
        try:
            while not stop_requested and rclpy.ok():
                executor.spin_once(timeout_sec=0.1)
            if rclpy.ok():
                _drain(executor, recorder)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        recorder.finalize()
    finally:
        if recorder is not None:
            if not recorder.bag.closed:
                recorder.bag.close()
            recorder.destroy_node()
        rclpy.try_shutdown()
        for signum, handler in previous_handlers.items():
            signal.signal(signum, handler)
    return 0


if __name__ == '__main__':
    sys.exit(main())
