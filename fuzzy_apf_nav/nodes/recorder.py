"""The ``recorder`` node: record the run's topics, unchanged, into a rosbag2/MCAP folder.

Each topic is subscribed with ``raw=True``, so the serialized CDR of every message goes into the
bag as it arrived (writing is :class:`fuzzy_apf_nav.ros.bag.BagWriter`; this node only wires it to
the graph). A message is stamped with the node's clock when it is received; under
``use_sim_time`` (the launcher sets it) that is the simulated time of the latest ``/clock``.
Messages that arrive before any ``/clock`` (ROS time still 0) are held back and written at the
time of the first ``/clock``, so no sample is stamped 0 unless no clock ever came.

QoS: keep-last ``queue_depth`` everywhere; reliable and volatile, except best effort for
``best_effort_topics`` (the sensor-data range and scan topics) and transient local for
``transient_local_topics`` (``/apf/goal`` and ``/markers/static``, sent once, so the goal the
planner pursues and the static part of the view are recorded however late the recorder starts;
``/goal_pose`` is volatile, as the planner reads it, so the goals of
``ros2 topic pub``, RViz and Foxglove meet no incompatible QoS). A steady-clock timer watches
the publishers: a subscription whose reliability or durability no publisher can offer is
re-created with the weaker policy (``ros.node_tools.weakened_qos``), so a topic is never silently
lost to a QoS mismatch. The publishers' offered QoS goes into ``metadata.yaml``. Every change
in the publishers matched on a topic is logged as ``<topic>: <n> publisher(s) matched``: the
recorder's side of discovery is then done, which a launcher or a test can wait for before
sending best-effort samples (a best-effort sample sent before the reader knows the writer is
simply lost).

Topics: the exact names of ``topics`` (types from ``topic_types`` or the graph's defaults), or,
when ``topics_regex`` is set, every topic of the graph whose name the regular expression matches
(``re.search``, as ``ros2 bag record --regex``; ``.*`` records everything), subscribed as they
appear with a QoS every publisher seen can serve. Bag options as ``ros2 bag record`` has them:
``compression`` (``zstd`` MCAP chunks), ``max_bag_size`` (bytes) and ``max_bag_duration``
(seconds) to split into several files, ``custom_data`` (``key=value`` entries kept in
``metadata.yaml``; the launcher records the world file there).

``output`` empty: the bag is ``rosbag2_YYYY_MM_DD-HH_MM_SS`` (local time) in the working
directory, the name ``ros2 bag record`` gives; the info line ``recording to <folder> ...`` says
where.

TF (``tf``: ``auto``, ``synthesize`` or ``record``): every bag holds ``/tf_static`` and ``/tf``
(``tf2_msgs/msg/TFMessage``), so a viewer places ``base_link`` and the range frames with no
setting changed. ``synthesize`` (``auto`` where ``tf2_msgs`` is not importable): the recorder
writes them itself, never subscribing to them: ``/tf_static`` once at start (``base_link`` ->
``range_<name>`` at each cone's mount, from the parameters ``robot.radius`` and
``sensors.<name>.mount_angle``, the simulator's names, and with ``sensors.scan.enabled``
``base_link`` -> ``sensors.scan.frame_id`` at ``sensors.scan.mount_x``, ``.mount_y``,
``.mount_angle``; ``fuzzy_apf_nav.ros.tf_frames``), logged at
the first clock with the held-back messages and kept with a transient-local offered QoS, as
rosbag2 keeps a latched topic; ``/tf`` one message per recorded ``/odom`` message (its header
frame -> its ``child_frame_id`` at its pose, same stamp, same log time; an odometry no
transform can be made of gives none, with one warning). ``record`` (``auto`` where
``tf2_msgs`` is importable): ``/tf`` and ``/tf_static`` are subscribed and recorded as
published (the simulator publishes them live there; ``/tf_static`` transient local).

SIGINT and SIGTERM end the recording the same way: in-flight messages are drained (until none
came for ``DRAIN_QUIET_S``, or for ``DRAIN_GONE_QUIET_S`` once no topic has a publisher left, as
when the launcher stops the whole graph; the log says which), the bag is finalized, counts per
topic are logged, and the process exits 0.

A subscription re-created for its QoS is destroyed at once, but the events executor may already
hold a message or a match event of it; taking that raises ``InvalidHandle``. The spin loop
(``ros.executor.spin_once``) drops such a stale event with a debug line instead of ending the
recording.

Parameters: :data:`PARAMETERS`, the node's own (:class:`RecorderSettings`) and the mounts.
"""

from dataclasses import dataclass
import importlib
from pathlib import Path
import re
import signal
import sys
import time

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.logging import get_logger
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from fuzzy_apf_nav.basics.schema import check_settings, Group, setting
from fuzzy_apf_nav.ros.bag import (BagError, BagWriter, COMPRESSIONS, normalize_msgtype,
                                   qos_profile_dict)
from fuzzy_apf_nav.ros.executor import make_executor, spin_once
from fuzzy_apf_nav.ros.lean_node import LeanNode
from fuzzy_apf_nav.ros.node_tools import (import_tf_message, ParameterSet, undeclared_overrides,
                                          weakened_qos)
from fuzzy_apf_nav.robot.sensors import ScanParams
from fuzzy_apf_nav.ros.robot_parameters import cone_groups, robot_group
from fuzzy_apf_nav.ros.tf_frames import mount_transforms, pose_transform, scan_transform

#: The graph's topics and their types (design card and architecture page).
DEFAULT_TOPIC_TYPES = {
    '/clock': 'rosgraph_msgs/msg/Clock',
    '/odom': 'nav_msgs/msg/Odometry',
    '/range/front': 'sensor_msgs/msg/Range',
    '/range/left': 'sensor_msgs/msg/Range',
    '/range/right': 'sensor_msgs/msg/Range',
    '/scan': 'sensor_msgs/msg/LaserScan',
    '/goal_pose': 'geometry_msgs/msg/PoseStamped',
    '/apf/goal': 'geometry_msgs/msg/PoseStamped',
    '/apf/desired_velocity': 'geometry_msgs/msg/Vector3Stamped',
    '/cmd_vel': 'geometry_msgs/msg/Twist',
    '/joint_states': 'sensor_msgs/msg/JointState',
    '/wheel_command': 'sensor_msgs/msg/JointState',
    '/markers': 'visualization_msgs/msg/MarkerArray',
    '/markers/static': 'visualization_msgs/msg/MarkerArray',
    '/sim/status': 'diagnostic_msgs/msg/DiagnosticArray',
    '/ground_truth/pose': 'geometry_msgs/msg/PoseStamped',
    '/emergency_stop': 'std_msgs/msg/Bool',
}
DEFAULT_BEST_EFFORT_TOPICS = ['/range/front', '/range/left', '/range/right', '/scan']
DEFAULT_TRANSIENT_LOCAL_TOPICS = ['/apf/goal', '/emergency_stop', '/markers/static']
DEFAULT_QUEUE_DEPTH = 1000
#: The TF topics every bag holds (recorded live or written by the recorder, see ``tf``).
TF_TOPIC_TYPES = {'/tf': 'tf2_msgs/msg/TFMessage', '/tf_static': 'tf2_msgs/msg/TFMessage'}
TF_MODES = ('auto', 'synthesize', 'record')
#: The topic whose messages give the synthesized ``/tf``.
ODOM_TOPIC = '/odom'
#: Offered QoS written into metadata.yaml for the synthesized TF topics (tf2's own profiles:
#: dynamic reliable depth 100, static reliable transient local depth 1).
TF_OFFERED_QOS = {
    '/tf': qos_profile_dict(reliability='reliable', durability='volatile', depth=100),
    '/tf_static': qos_profile_dict(reliability='reliable', durability='transient_local',
                                   depth=1),
}

#: Wall-clock period of the QoS watch and the flush of held-back messages.
WATCH_PERIOD_S = 0.1
#: At shutdown, drain until no message came for this long (wall clock), at most DRAIN_MAX_S;
#: once no publisher is matched on any topic (the graph stopped with it), DRAIN_GONE_QUIET_S.
DRAIN_QUIET_S = 0.25
DRAIN_GONE_QUIET_S = 0.05
DRAIN_MAX_S = 2.0


class RecorderConfigError(ValueError):
    """A recorder parameter was refused; the message gives the reason."""


@dataclass(frozen=True)
class RecorderSettings:
    """The recorder's own parameters: bag, topics, QoS and TF (see the module docstring)."""

    output: str = setting('', 'bag folder to create (rosbag2, MCAP storage); must not exist '
                          'yet; empty: rosbag2_YYYY_MM_DD-HH_MM_SS in the working directory',
                          read_only=True)
    topics: tuple = setting(tuple(DEFAULT_TOPIC_TYPES), 'exact topic names to record',
                            read_only=True)
    topics_regex: str = setting('', "record every graph topic whose name matches this regular "
                                "expression (re.search; '.*' records all) instead of the "
                                "'topics' list; empty: use 'topics'", read_only=True)
    compression: str = setting('none', 'MCAP chunk compression, one of: '
                               + ', '.join(COMPRESSIONS), choices=COMPRESSIONS, read_only=True)
    max_bag_size: int = setting(0, 'start a new MCAP file after this many bytes of messages; '
                                '0: never', low=0, read_only=True)
    max_bag_duration: float = setting(0.0, 'start a new MCAP file after this many seconds of '
                                      'recording; 0: never', low=0.0, high=1e9, read_only=True)
    # ('',) stands for "none": an uninitialised parameter would break the parameter services
    # (get_parameters raises on it), and () would be typed as a byte array.
    custom_data: tuple = setting(('',), "'key=value' entries kept in metadata.yaml custom_data",
                                 read_only=True)
    topic_types: tuple = setting(('',), "message types parallel to 'topics', e.g. "
                                 "'sensor_msgs/msg/Range'; unset or empty entries take the "
                                 'graph default of that topic', read_only=True)
    best_effort_topics: tuple = setting(tuple(DEFAULT_BEST_EFFORT_TOPICS), 'topics subscribed '
                                        'best effort (sensor-data publishers); the others are '
                                        'reliable', read_only=True)
    transient_local_topics: tuple = setting(tuple(DEFAULT_TRANSIENT_LOCAL_TOPICS), 'topics '
                                            'subscribed transient local (latched publishers); '
                                            'the others are volatile', read_only=True)
    queue_depth: int = setting(DEFAULT_QUEUE_DEPTH, 'keep-last depth of every subscription',
                               'messages', low=1, high=100000, read_only=True)
    tf: str = setting('auto', "who makes /tf and /tf_static in the bag: 'synthesize' (the "
                      "recorder writes them, from /odom and the mounts), 'record' (recorded as "
                      "published), 'auto' (record where tf2_msgs is importable, else "
                      "synthesize)", choices=TF_MODES, read_only=True)

    def __post_init__(self):
        """Refuse a value outside its schema."""
        check_settings(self)


#: The recorder's parameters: its own and the mounts of the synthesized ``/tf_static``
#: (``robot.radius``, ``sensors.<name>.mount_angle``, the scan's ``sensors.scan.*`` mount, the
#: simulator's names).
SCAN_MOUNT = tuple(f'sensors.scan.{key}' for key in
                   ('enabled', 'mount_x', 'mount_y', 'mount_angle', 'frame_id'))
PARAMETERS = (Group(RecorderSettings), robot_group(('robot.radius',)),
              *cone_groups(('mount_angle',)), Group(ScanParams, 'sensors.scan.', only=SCAN_MOUNT))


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


def default_output(now=None) -> str:
    """Return ``rosbag2_YYYY_MM_DD-HH_MM_SS`` of local time ``now`` (seconds; default now)."""
    return time.strftime('rosbag2_%Y_%m_%d-%H_%M_%S', time.localtime(now))


def resolve_tf_mode(choice: str, importable: bool) -> str:
    """Return ``'synthesize'`` or ``'record'`` for the ``tf`` parameter ``choice``."""
    if choice not in TF_MODES:
        raise RecorderConfigError(f"tf: {choice!r}, expected one of: {', '.join(TF_MODES)}")
    if choice == 'auto':
        return 'record' if importable else 'synthesize'
    if choice == 'record' and not importable:
        raise RecorderConfigError("tf: 'record' needs tf2_msgs, which is not importable here "
                                  "(use 'synthesize' or 'auto')")
    return choice


def encode_tf(typestore, transforms, sec: int = 0, nanosec: int = 0) -> bytes:
    """Serialize ``transforms`` (``tf_frames.Transform``) as one tf2_msgs/TFMessage in CDR.

    Every transform is stamped ``sec``, ``nanosec``; the message types are those of
    ``typestore`` (rosbags), so no ``tf2_msgs`` package is needed.
    """
    types = typestore.types
    time_type = types['builtin_interfaces/msg/Time']
    stamped = []
    for transform in transforms:
        tx, ty, tz = transform.translation
        qx, qy, qz, qw = transform.rotation
        stamped.append(types['geometry_msgs/msg/TransformStamped'](
            header=types['std_msgs/msg/Header'](stamp=time_type(sec=int(sec),
                                                                nanosec=int(nanosec)),
                                                frame_id=transform.parent),
            child_frame_id=transform.child,
            transform=types['geometry_msgs/msg/Transform'](
                translation=types['geometry_msgs/msg/Vector3'](x=tx, y=ty, z=tz),
                rotation=types['geometry_msgs/msg/Quaternion'](x=qx, y=qy, z=qz, w=qw))))
    message = types['tf2_msgs/msg/TFMessage'](transforms=stamped)
    return bytes(typestore.serialize_cdr(message, 'tf2_msgs/msg/TFMessage'))


def odometry_tf(typestore, data: bytes) -> bytes:
    """Return the /tf CDR of one nav_msgs/Odometry CDR: its frame -> child at its pose.

    Raises ``ValueError`` when the message cannot be decoded or gives no transform (empty
    frame, non-finite pose).
    """
    try:
        odom = typestore.deserialize_cdr(bytes(data), 'nav_msgs/msg/Odometry')
    except Exception as exc:  # rosbags raises several kinds on truncated or foreign bytes
        raise ValueError(f'not a nav_msgs/Odometry ({type(exc).__name__}: {exc})') from None
    p, q = odom.pose.pose.position, odom.pose.pose.orientation
    transform = pose_transform(odom.header.frame_id, odom.child_frame_id,
                               (p.x, p.y, p.z), (q.x, q.y, q.z, q.w))
    return encode_tf(typestore, [transform], odom.header.stamp.sec, odom.header.stamp.nanosec)


def parse_custom_data(entries) -> dict:
    """Turn ``['key=value', ...]`` into ``{key: value}`` (empty entries are skipped)."""
    custom = {}
    for entry in entries or []:
        if not entry:
            continue
        key, sep, value = entry.partition('=')
        if not sep or not key.strip():
            raise RecorderConfigError(f"custom_data: {entry!r} is not 'key=value'")
        custom[key.strip()] = value
    return custom


def compile_topics_regex(pattern: str):
    """Compile ``topics_regex``; an empty pattern gives None (record the ``topics`` list)."""
    if not pattern:
        return None
    try:
        return re.compile(pattern)
    except re.error as exc:
        raise RecorderConfigError(f'topics_regex: {pattern!r} is not a regular expression '
                                  f'({exc})') from None


def resolve_topic_types(topics, topic_types) -> dict:
    """Pair each topic with its type: ``{topic: 'pkg/msg/Name'}`` in the order given.

    ``topic_types`` is parallel to ``topics``; when it is empty (or an entry is ``''``) the
    graph's default type of that topic is used.
    """
    topics = list(topics)
    topic_types = list(topic_types or [])
    if not any(topic_types):        # [''] is the parameter's "unset"
        topic_types = []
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
            known = {**DEFAULT_TOPIC_TYPES, **TF_TOPIC_TYPES}
            if topic not in known:
                raise RecorderConfigError(
                    f'topic_types: no type given for {topic} and it is not a graph topic')
            msgtype = known[topic]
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


class Recorder(LeanNode):
    """Subscribe to the configured topics and write every message into a rosbag2/MCAP bag."""

    def __init__(self, **kwargs):
        """Declare and check the parameters, open the bag and subscribe."""
        super().__init__('recorder', **kwargs)
        settings, self.mounts = self._declare()
        unknown = undeclared_overrides(self)
        if unknown:
            raise RecorderConfigError(f"unknown parameter(s) {', '.join(unknown)} "
                                      '(misspelt key in a params file or -p?)')
        output = settings.output or default_output()
        self.tf_mode = resolve_tf_mode(settings.tf, import_tf_message() is not None)
        self.topics_regex = compile_topics_regex(settings.topics_regex)
        if self.topics_regex is None:
            self.topic_types = resolve_topic_types(settings.topics, settings.topic_types)
        else:
            self.topic_types = {}
        for topic, msgtype in TF_TOPIC_TYPES.items():
            if self.tf_mode == 'synthesize':
                self.topic_types.pop(topic, None)   # written by the recorder, never subscribed
            else:
                self.topic_types.setdefault(topic, msgtype)
        self.message_classes = {
            topic: import_message_class(msgtype) for topic, msgtype in self.topic_types.items()}
        self.depth = settings.queue_depth
        self.best_effort = set(settings.best_effort_topics)
        self.transient_local = set(settings.transient_local_topics)
        if self.tf_mode == 'record':
            self.transient_local.add('/tf_static')
        self.subscription_qos = {topic: self._configured_qos(topic) for topic in self.topic_types}
        custom_data = parse_custom_data(settings.custom_data)
        try:
            self.bag = BagWriter(
                output, compression=settings.compression, max_bag_size=settings.max_bag_size,
                max_bag_duration_ns=int(round(settings.max_bag_duration * 1e9)),
                custom_data=custom_data)
        except Exception as exc:  # rosbags' WriterError or an OSError: refuse with the reason
            raise RecorderConfigError(f'output: cannot create bag {output!r}: {exc}') from None
        self.received = {topic: 0 for topic in self.topic_types}
        self.held_back = []
        self.tf_warned = False
        if self.tf_mode == 'synthesize':
            self._start_tf()
        self.last_message_wall = time.monotonic()
        self.subscriptions_by_topic = {}
        self.matched_publishers = {topic: 0 for topic in self.topic_types}
        self.unrecordable = set()
        for topic in self.topic_types:
            self._subscribe(topic)
        self.watch_timer = self.create_timer(
            WATCH_PERIOD_S, self._watch, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._log_start(output, settings.compression)

    def _declare(self):
        """Declare :data:`PARAMETERS`; return the settings and the mounts' static transforms.

        The transforms are ``base_link`` -> ``range_<name>`` (and ``base_link`` -> the scan's
        frame when it is enabled); a refused value raises RecorderConfigError naming its
        parameter.
        """
        params = ParameterSet(self)
        try:
            settings, robot, *cones, scan = [params.declare_group(group)
                                             for group in PARAMETERS]
        except ParameterException as exc:
            raise RecorderConfigError(str(exc)) from None
        mounts = mount_transforms(robot.radius, {cone.name: cone.mount_angle for cone in cones})
        if scan.enabled:
            mounts.append(scan_transform(scan))
        return settings, mounts

    def _log_start(self, output, compression) -> None:
        """Log where the bag goes, what is recorded and who makes its TF."""
        what = (f'topics matching {self.topics_regex.pattern!r}' if self.topics_regex
                else f'{len(self.topic_types)} topics: ' + ', '.join(self.topic_types))
        self.get_logger().info(f'recording to {Path(output).absolute()} ({compression} '
                               f'compression), {what}')
        if self.tf_mode == 'synthesize':
            frames = ', '.join(t.child for t in self.mounts)
            source = ('' if self.topics_regex or ODOM_TOPIC in self.topic_types
                      else f'; {ODOM_TOPIC} is not recorded, so /tf stays empty')
            self.get_logger().info(
                f'tf: writing /tf_static (base_link -> {frames}) and /tf (one per '
                f'{ODOM_TOPIC} message) into the bag{source}')
        else:
            self.get_logger().info('tf: recording /tf and /tf_static as published')

    # --- TF ------------------------------------------------------------------------------
    def _start_tf(self) -> None:
        """Register the synthesized TF topics and write /tf_static (held back until a clock)."""
        for topic, msgtype in TF_TOPIC_TYPES.items():
            self.bag.add_topic(topic, msgtype, [TF_OFFERED_QOS[topic]])
        self._record('/tf_static', encode_tf(self.bag.typestore, self.mounts))

    def _synthesize_tf(self, data: bytes) -> None:
        """Record the /tf of one /odom message (after it, so at the same log time)."""
        try:
            tf_data = odometry_tf(self.bag.typestore, data)
        except ValueError as exc:
            if not self.tf_warned:
                self.tf_warned = True
                self.get_logger().warning(f'{ODOM_TOPIC}: no /tf for a message ({exc}); '
                                          'later ones are skipped silently')
            return
        self._record('/tf', tf_data)

    def _configured_qos(self, topic: str) -> QoSProfile:
        """Return the QoS of an explicitly listed topic (from the QoS parameters)."""
        return QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=self.depth,
            reliability=(ReliabilityPolicy.BEST_EFFORT if topic in self.best_effort
                         else ReliabilityPolicy.RELIABLE),
            durability=(DurabilityPolicy.TRANSIENT_LOCAL if topic in self.transient_local
                        else DurabilityPolicy.VOLATILE))

    def _discover(self) -> None:
        """Subscribe to graph topics that match ``topics_regex`` and are not recorded yet.

        The QoS is the strongest every publisher seen can serve (reliable only if all are,
        transient local only if all are), so nothing is lost to a mismatch.
        """
        for topic, types in self.get_topic_names_and_types():
            if (topic in self.topic_types or topic in self.unrecordable
                    or (self.tf_mode == 'synthesize' and topic in TF_TOPIC_TYPES)
                    or not self.topics_regex.search(topic)):
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            try:
                if len(types) != 1:
                    raise RecorderConfigError(f'{topic}: several types {types}')
                msgtype = normalize_msgtype(types[0])
                if msgtype not in self.bag.typestore.fielddefs:
                    raise RecorderConfigError(f'{topic}: type {msgtype} unknown to the bag')
                self.message_classes[topic] = import_message_class(msgtype)
            except (RecorderConfigError, BagError) as exc:
                self.unrecordable.add(topic)
                self.get_logger().warning(f'not recording {exc}')
                continue
            profiles = [info.qos_profile for info in publishers]
            self.topic_types[topic] = msgtype
            self.received[topic] = 0
            self.matched_publishers[topic] = 0
            self.subscription_qos[topic] = QoSProfile(
                history=HistoryPolicy.KEEP_LAST, depth=self.depth,
                reliability=(ReliabilityPolicy.RELIABLE if all(
                    p.reliability == ReliabilityPolicy.RELIABLE for p in profiles)
                    else ReliabilityPolicy.BEST_EFFORT),
                durability=(DurabilityPolicy.TRANSIENT_LOCAL if all(
                    p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in profiles)
                    else DurabilityPolicy.VOLATILE))
            self.get_logger().info(f'subscribing to {topic} ({msgtype})')
            self._subscribe(topic)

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
        weaker = weakened_qos(current, [info.qos_profile for info in
                                        self.get_publishers_info_by_topic(topic)])
        if weaker is None:
            return
        self.get_logger().warning(
            f'{topic}: a publisher offers {weaker.reliability.name} / {weaker.durability.name}; '
            f'subscribing with that instead of {current.reliability.name} / '
            f'{current.durability.name}')
        self.subscription_qos[topic] = weaker
        self._subscribe(topic)

    def _watch(self) -> None:
        """Periodic (steady clock): discover, adapt QoS to the publishers, flush held-back."""
        if self.topics_regex is not None:
            self._discover()
        for topic in list(self.topic_types):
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
        self._record(topic, data)
        if topic == ODOM_TOPIC and self.tf_mode == 'synthesize':
            self._synthesize_tf(data)

    def _record(self, topic: str, data: bytes) -> None:
        """Write ``data`` at the node clock's time, or hold it back while that is still 0."""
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


def _drain(executor, recorder: Recorder) -> str:
    """Take the messages still in flight; return why the drain ended.

    Spin until no message came for DRAIN_QUIET_S (wall clock), or for DRAIN_GONE_QUIET_S
    once no topic has a publisher matched (every writer is gone, so what is still to come is
    only what was already on its way), at most DRAIN_MAX_S.
    """
    start = time.monotonic()
    recorder.last_message_wall = start
    while time.monotonic() - start < DRAIN_MAX_S:
        quiet = time.monotonic() - recorder.last_message_wall
        if quiet > DRAIN_QUIET_S:
            return f'no message for {DRAIN_QUIET_S} s'
        if quiet > DRAIN_GONE_QUIET_S and not any(recorder.matched_publishers.values()):
            return f'every publisher gone, no message for {DRAIN_GONE_QUIET_S} s'
        spin_once(executor, 0.02, 'recorder')
    return f'{DRAIN_MAX_S} s passed'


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
                spin_once(executor, 0.1, 'recorder')
            if rclpy.ok():
                recorder.get_logger().info(f'drained: {_drain(executor, recorder)}')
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
