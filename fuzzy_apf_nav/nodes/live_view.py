"""The ``live_view`` node: the graph's topics over the Foxglove WebSocket protocol, goals back.

A server of the ``foxglove-sdk`` package listens on ``address``:``port`` (``port`` 0 picks a
free one). Once it listens the node logs one line ``live view: ws://HOST:PORT`` with the real
port (an IPv6 host in brackets); Foxglove connects there ("Open connection", "Foxglove
WebSocket"). A server that cannot listen ends the node at start with exit code 2 and the reason.

Served topics: each name of ``topics`` (by default the recorder's graph topics and ``/tf``,
``/tf_static``) that a publisher offers, with the type the graph gives it, is one Foxglove
channel of message encoding ``cdr`` and a schema of encoding ``ros2msg`` holding the full
concatenated definition (:func:`fuzzy_apf_nav.ros.bag.ros2msg_definition`, the text the bags'
schemas hold). A steady-clock timer finds new topics every ``WATCH_PERIOD_S``. Each topic is
subscribed with ``raw=True``: the serialized CDR is passed to the channel unchanged, with the
node's clock as log time (simulated time under ``use_sim_time``). A topic whose message class
cannot be imported (``/tf`` without ``tf2_msgs``) or whose type the typestore does not know is
not served; that is logged once.

QoS of a served topic: keep last ``SUBSCRIPTION_DEPTH``; reliable when every publisher is
reliable, transient local when every publisher is transient local (so the last goal of a
latched ``/goal_pose`` or the ``/tf_static`` of a latched publisher is shown to a view started
later), else best effort and volatile, which match any publisher. The node's own ``/goal_pose``
publisher does not count when others exist. A publisher that appears later and cannot be
matched makes the topic re-subscribe with the weaker policy (logged).

Client publish: the server advertises the ``clientPublish`` capability with the encodings
``cdr`` and ``json`` (``cdr`` first, which Foxglove picks). A client channel on ``/goal_pose``
with schema ``geometry_msgs/msg/PoseStamped`` (or ``geometry_msgs/PoseStamped``), the 3D
panel's "Publish pose", is accepted. Its messages are decoded (``cdr``:
``rclpy.serialization.deserialize_message``; ``json``: an object whose keys set the fields
recursively, :func:`message_from_dict`) and published on ``goal_pose`` as
geometry_msgs/PoseStamped, reliable, volatile, depth 10, as ``foxglove_bridge`` publishes
them. The pose is passed on as it came: an empty ``frame_id`` (a cancel for the planner), a
non-finite or other-frame pose are for the planner to judge. A client channel on any other
topic, with another schema or another encoding is refused.

Client input never ends the node. Per client channel, one warning names the topic and what was
expected, and goes to the clients as a status message too: a refused channel (its messages are
then dropped silently), the first message that cannot be decoded (undecodable CDR, bad JSON, an
unknown field; later good messages are still published), a message on a channel the client
never advertised. Input the SDK itself rejects (frames that are not the protocol, messages on
unknown channel ids) is logged by the SDK's Python logger ``foxglove``; the node forwards those
records to its own log, each distinct text once.

The SDK calls its listener on its own threads; the listener only queues the events and wakes
the executor through a guard condition, so decoding and publishing run on the node's thread.

SIGINT and SIGTERM stop the server and end the node with exit code 0 (``ros.node_tools.run``).
"""

from dataclasses import dataclass
import json
import logging
import queue
import sys

import foxglove
from foxglove.websocket import Capability, ServerListener
from geometry_msgs.msg import PoseStamped
from rclpy.clock import Clock, ClockType
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message

from fuzzy_apf_nav.basics.schema import check_settings, Group, setting
from fuzzy_apf_nav.ros.bag import BagError, normalize_msgtype, ros2msg_definition
from fuzzy_apf_nav.ros.lean_node import LeanNode
from fuzzy_apf_nav.ros.node_tools import ParameterSet, run, weakened_qos
from fuzzy_apf_nav.nodes.recorder import (DEFAULT_TOPIC_TYPES, import_message_class,
                                          RecorderConfigError)

#: The topics served by default: the recorder's graph topics and TF.
DEFAULT_TOPICS = list(dict.fromkeys([*DEFAULT_TOPIC_TYPES, '/tf', '/tf_static']))
#: The one topic clients may publish on, and its type.
GOAL_TOPIC = '/goal_pose'
GOAL_TYPE = 'geometry_msgs/msg/PoseStamped'
#: Message encodings a client may publish in (the order Foxglove chooses from).
CLIENT_ENCODINGS = ('cdr', 'json')
#: The goals' publisher: what foxglove_bridge publishes client messages with.
GOAL_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)
#: Keep-last depth of every served topic's subscription.
SUBSCRIPTION_DEPTH = 10
#: Wall seconds between looks at the graph (new topics, new publishers).
WATCH_PERIOD_S = 0.25
#: Distinct SDK log texts forwarded at most (then only at debug level).
SDK_LOG_LIMIT = 1000
#: JSON keys Foxglove sends that ROS 2 messages spell otherwise or lack: the 3D panel's
#: "Publish pose" gives ``header.seq`` (ROS 1's header, ignored) and times as ``{sec, nsec}``.
FOXGLOVE_RENAMES = {'builtin_interfaces/Time': {'nsec': 'nanosec'},
                    'builtin_interfaces/Duration': {'nsec': 'nanosec'}}
FOXGLOVE_IGNORED = {'std_msgs/Header': {'seq'}}

_FLOAT_TYPES = {'float', 'double'}
_INT_TYPES = {'int8', 'uint8', 'int16', 'uint16', 'int32', 'uint32', 'int64', 'uint64',
              'octet', 'byte'}


@dataclass(frozen=True)
class LiveViewSettings:
    """The live view's parameters: where the server listens and which topics it serves."""

    address: str = setting('127.0.0.1', 'address the WebSocket server listens on '
                           "(e.g. '0.0.0.0' for every interface)", read_only=True)
    port: int = setting(8765, 'TCP port of the WebSocket server; 0 picks a free port (the log '
                        "line 'live view: ws://HOST:PORT' gives it)", low=0, high=65535,
                        read_only=True)
    topics: tuple = setting(tuple(DEFAULT_TOPICS), 'topics served when a publisher offers them '
                            '(types from the graph)', read_only=True)

    def __post_init__(self):
        """Refuse a value outside its schema."""
        check_settings(self)


#: The live view's parameters.
PARAMETERS = (Group(LiveViewSettings),)


def format_url(host: str, port: int) -> str:
    """Return the WebSocket URL of ``host``:``port`` (an IPv6 address in brackets)."""
    shown = f'[{host}]' if ':' in host and not host.startswith('[') else host
    return f'ws://{shown}:{int(port)}'


def _message_type_name(msg) -> str:
    """Return ``pkg/Name`` of a message instance (``std_msgs/Header``)."""
    module = type(msg).__module__.split('.')[0]
    return f'{module}/{type(msg).__name__}'


def _coerce(field_type: str, value, path: str):
    """Check a JSON value against a primitive field type; return it as the field takes it."""
    base = field_type.split('<')[0]
    if isinstance(value, list) or base in ('sequence', 'array') or field_type.endswith(']'):
        if not isinstance(value, list):
            raise ValueError(f'{path}: expected a list for {field_type}, got {value!r}')
        return value
    if field_type in _FLOAT_TYPES:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f'{path}: expected a number ({field_type}), got {value!r}')
        return float(value)
    if field_type in _INT_TYPES:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f'{path}: expected an integer ({field_type}), got {value!r}')
        return value
    if field_type == 'boolean':
        if not isinstance(value, bool):
            raise ValueError(f'{path}: expected true or false, got {value!r}')
        return value
    if field_type.startswith('string') or field_type.startswith('wstring'):
        if not isinstance(value, str):
            raise ValueError(f'{path}: expected a string, got {value!r}')
        return value
    return value


def fill_message(msg, values, path: str = '') -> None:
    """Set the fields of ``msg`` from the JSON object ``values``, recursively.

    Every key must be a field of the message (else ``ValueError`` naming it and the fields
    there are); nested messages take objects, numbers are checked against the field type (an
    integer is taken for a float field). Foxglove's spellings are taken too:
    :data:`FOXGLOVE_RENAMES` and :data:`FOXGLOVE_IGNORED`. Fields not given keep their
    defaults.
    """
    type_name = _message_type_name(msg)
    if not isinstance(values, dict):
        raise ValueError(f'{path or "message"}: expected an object for {type_name}, '
                         f'got {values!r}')
    fields = msg.get_fields_and_field_types()
    renames = FOXGLOVE_RENAMES.get(type_name, {})
    ignored = FOXGLOVE_IGNORED.get(type_name, set())
    for key, value in values.items():
        if key in ignored:
            continue
        name = renames.get(key, key)
        where = f'{path}.{name}' if path else name
        if name not in fields:
            raise ValueError(f'{where}: no such field in {type_name} '
                             f'(fields: {", ".join(fields)})')
        current = getattr(msg, name)
        if hasattr(current, 'get_fields_and_field_types'):
            fill_message(current, value, where)
            continue
        try:
            setattr(msg, name, _coerce(fields[name], value, where))
        except (AssertionError, TypeError, ValueError) as error:
            text = str(error) or f'value {value!r} does not fit {fields[name]}'
            raise ValueError(text if text.startswith(where) else f'{where}: {text}') from None


def message_from_dict(msg_class, values):
    """Return a ``msg_class`` whose fields are set from the JSON object ``values``."""
    msg = msg_class()
    fill_message(msg, values)
    return msg


def decode_goal(encoding: str, data: bytes) -> PoseStamped:
    """Decode a client's goal payload in ``encoding`` (``cdr`` or ``json``); raise ValueError."""
    if encoding == 'cdr':
        if len(data) < 4 or data[0] != 0 or data[1] not in (0, 1):
            raise ValueError(f'{len(data)} bytes without a CDR encapsulation header')
        try:
            return deserialize_message(bytes(data), PoseStamped)
        except Exception as error:  # rclpy raises several types for bad buffers
            raise ValueError(f'undecodable CDR ({type(error).__name__}: {error})') from None
    if encoding == 'json':
        try:
            values = json.loads(bytes(data).decode('utf-8'))
        except (UnicodeDecodeError, ValueError) as error:
            raise ValueError(f'bad JSON ({error})') from None
        return message_from_dict(PoseStamped, values)
    raise ValueError(f'encoding {encoding!r}, expected one of {", ".join(CLIENT_ENCODINGS)}')


def client_channel_refusal(topic: str, encoding: str, schema_name: str) -> str:
    """Return why a client channel is refused ('' when its messages are taken as goals)."""
    expected = (f'expected topic {GOAL_TOPIC}, schema {GOAL_TYPE}, encoding '
                + ' or '.join(CLIENT_ENCODINGS))
    if topic != GOAL_TOPIC:
        return f'topic {topic!r} not accepted, {expected}'
    try:
        named = normalize_msgtype(schema_name)
    except BagError:
        named = None
    if named != GOAL_TYPE:
        return f'schema {schema_name!r}, {expected}'
    if encoding not in CLIENT_ENCODINGS:
        return f'encoding {encoding!r}, {expected}'
    return ''


class _ClientChannel:
    """A channel a client advertised: where it publishes, how, and whether it was warned of."""

    def __init__(self, topic, encoding, refusal):
        self.topic = topic
        self.encoding = encoding
        self.refusal = refusal
        self.warned = bool(refusal)


class _Listener(ServerListener):
    """The server's listener: queues client events for the node's thread (never raises)."""

    def __init__(self, events, wake):
        self._events = events
        self._wake = wake

    def _put(self, event):
        try:
            self._events.put_nowait(event)
            self._wake()
        except Exception:  # the node is shutting down
            pass

    def on_client_advertise(self, client, channel):
        self._put(('advertise', client.id, channel.id, channel.topic, channel.encoding,
                   channel.schema_name))

    def on_client_unadvertise(self, client, client_channel_id):
        self._put(('unadvertise', client.id, client_channel_id))

    def on_message_data(self, client, client_channel_id, data):
        self._put(('data', client.id, client_channel_id, bytes(data)))


class _SdkLogForwarder(logging.Handler):
    """Forward the SDK's Python log records to the node's logger, each distinct text once."""

    def __init__(self, logger):
        super().__init__(level=logging.INFO)
        self._logger = logger
        self._seen = set()

    def emit(self, record):
        try:
            text = f'foxglove sdk: {record.getMessage()}'
            if text in self._seen or len(self._seen) >= SDK_LOG_LIMIT:
                self._logger.debug(text)
                return
            self._seen.add(text)
            if record.levelno >= logging.WARNING:
                self._logger.warning(text)
            else:
                self._logger.info(text)
        except Exception:
            pass


class LiveView(LeanNode):
    """Serve the graph's topics to Foxglove and pass the goals clients publish to the graph."""

    def __init__(self, **kwargs):
        """Declare the parameters, start the server and look for the topics."""
        super().__init__('live_view', **kwargs)
        params = ParameterSet(self)
        settings = params.declare_group(PARAMETERS[0])
        address, port, topics = settings.address, settings.port, settings.topics
        bad = [topic for topic in topics if not topic.startswith('/')]
        if bad:
            raise ValueError(f"parameter topics: expected absolute names ('/...'), got {bad}")
        self.topics = list(dict.fromkeys(topics))
        self.channels = {}
        self.subscriptions_by_topic = {}
        self.subscription_qos = {}
        self.unservable = set()
        self.client_channels = {}
        self.events = queue.SimpleQueue()
        self.server = None

        self.goal_publisher = self.create_publisher(PoseStamped, 'goal_pose', GOAL_QOS)
        self.wake = self.create_guard_condition(self._drain_client_events)
        self.sdk_log = _SdkLogForwarder(self.get_logger())
        sdk_logger = logging.getLogger('foxglove')
        sdk_logger.addHandler(self.sdk_log)
        sdk_logger.propagate = False

        self.foxglove_context = foxglove.Context()
        try:
            self.server = foxglove.start_server(
                name='fuzzy_apf_nav live_view', host=address, port=port,
                capabilities=[Capability.ClientPublish],
                supported_encodings=list(CLIENT_ENCODINGS),
                server_listener=_Listener(self.events, self.wake.trigger),
                context=self.foxglove_context)
        except Exception as error:  # the SDK's error for an address in use or a bad host
            raise ValueError(f'parameters address, port: cannot listen on '
                             f'{format_url(address, port)}: {error}') from None
        self.url = format_url(address, self.server.port)
        self.get_logger().info(f'live view: {self.url}')
        self.watch_timer = self.create_timer(
            WATCH_PERIOD_S, self._watch, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._watch()

    # --- served topics -------------------------------------------------------------------
    def _is_own(self, info) -> bool:
        return (info.node_name == self.get_name()
                and info.node_namespace == self.get_namespace())

    def _publisher_profiles(self, topic: str) -> list:
        """Return the QoS of the publishers of ``topic``, the node's own only if alone."""
        publishers = self.get_publishers_info_by_topic(topic)
        others = [info.qos_profile for info in publishers if not self._is_own(info)]
        return others or [info.qos_profile for info in publishers]

    @staticmethod
    def _qos_for(profiles) -> QoSProfile:
        """Return the strongest subscription QoS that every profile in ``profiles`` serves."""
        reliable = bool(profiles) and all(
            p.reliability == ReliabilityPolicy.RELIABLE for p in profiles)
        latched = bool(profiles) and all(
            p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in profiles)
        return QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=SUBSCRIPTION_DEPTH,
            reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
            durability=(DurabilityPolicy.TRANSIENT_LOCAL if latched
                        else DurabilityPolicy.VOLATILE))

    def _watch(self) -> None:
        """Serve the wanted topics that appeared; weaken QoS where a new publisher needs it."""
        graph = dict(self.get_topic_names_and_types())
        for topic in self.topics:
            if topic in self.unservable or topic not in graph:
                continue
            if topic not in self.channels:
                self._serve(topic, graph[topic])
            else:
                self._adapt_qos(topic)

    def _not_served(self, topic: str, reason: str) -> None:
        self.unservable.add(topic)
        self.get_logger().warning(f'not serving {topic}: {reason}')

    def _serve(self, topic: str, types) -> None:
        """Open the channel of ``topic`` and subscribe it, when a publisher offers it."""
        profiles = self._publisher_profiles(topic)
        if not profiles:
            return
        if len(types) != 1:
            self._not_served(topic, f'several types {list(types)}')
            return
        try:
            msgtype = normalize_msgtype(types[0])
            message_class = import_message_class(msgtype)
            definition = ros2msg_definition(msgtype)
        except (BagError, RecorderConfigError) as error:
            self._not_served(topic, str(error))
            return
        schema = foxglove.Schema(name=msgtype, encoding='ros2msg',
                                 data=definition.encode('utf-8'))
        self.channels[topic] = foxglove.Channel(
            topic, schema=schema, message_encoding='cdr', context=self.foxglove_context)
        self.subscription_qos[topic] = self._qos_for(profiles)
        self._subscribe(topic, message_class)
        qos = self.subscription_qos[topic]
        self.get_logger().info(
            f'serving {topic} ({msgtype}, {qos.reliability.name} / {qos.durability.name})')

    def _subscribe(self, topic: str, message_class) -> None:
        old = self.subscriptions_by_topic.pop(topic, None)
        if old is not None:
            self.destroy_subscription(old)
        self.subscriptions_by_topic[topic] = self.create_subscription(
            message_class, topic, lambda data, topic=topic: self._on_message(topic, data),
            self.subscription_qos[topic], raw=True)

    def _adapt_qos(self, topic: str) -> None:
        """Re-subscribe ``topic`` with a weaker policy when a publisher cannot serve it."""
        weaker = weakened_qos(self.subscription_qos[topic], self._publisher_profiles(topic))
        if weaker is None:
            return
        self.get_logger().info(
            f'{topic}: a publisher offers {weaker.reliability.name} / {weaker.durability.name}; '
            're-subscribing with that')
        self.subscription_qos[topic] = weaker
        self._subscribe(topic, self.subscriptions_by_topic[topic].msg_type)

    def _on_message(self, topic: str, data: bytes) -> None:
        """Pass one serialized message to its channel, logged at the node's clock."""
        self.channels[topic].log(bytes(data), log_time=self.get_clock().now().nanoseconds)

    # --- client publish ------------------------------------------------------------------
    def _warn_clients(self, text: str) -> None:
        """Log ``text`` as a warning and send it to the clients as a status message."""
        self.get_logger().warning(text)
        try:
            self.server.publish_status(text, foxglove.StatusLevel.Warning)
        except Exception:  # a stopped server
            pass

    def _drain_client_events(self) -> None:
        """Handle the queued client events (the guard condition's callback)."""
        while True:
            try:
                event = self.events.get_nowait()
            except queue.Empty:
                return
            try:
                getattr(self, f'_on_client_{event[0]}')(*event[1:])
            except Exception as error:  # whatever a client sends, the node goes on
                self.get_logger().error(f'client event {event[0]} failed: '
                                        f'{type(error).__name__}: {error}')

    def _on_client_advertise(self, client_id, channel_id, topic, encoding, schema_name):
        refusal = client_channel_refusal(topic, encoding, schema_name)
        self.client_channels[(client_id, channel_id)] = _ClientChannel(topic, encoding, refusal)
        if refusal:
            self._warn_clients(f'client {client_id} channel {channel_id} on {topic}: refused, '
                               f'{refusal}')
        else:
            self.get_logger().info(f'client {client_id} publishes goals on {topic} '
                                   f'({encoding}, its channel {channel_id})')

    def _on_client_unadvertise(self, client_id, channel_id):
        self.client_channels.pop((client_id, channel_id), None)

    def _on_client_data(self, client_id, channel_id, data):
        key = (client_id, channel_id)
        channel = self.client_channels.get(key)
        if channel is None:
            channel = _ClientChannel('(not advertised)', '', 'not advertised')
            self.client_channels[key] = channel
            self._warn_clients(
                f'client {client_id} channel {channel_id}: message on a channel the client '
                f'did not advertise, expected a client advertise of {GOAL_TOPIC} first')
            return
        if channel.refusal:
            return
        try:
            goal = decode_goal(channel.encoding, data)
        except ValueError as error:
            if not channel.warned:
                channel.warned = True
                self._warn_clients(
                    f'client {client_id} channel {channel_id} on {channel.topic}: message '
                    f'dropped, {error}; expected {GOAL_TYPE} in {channel.encoding} '
                    '(further bad messages on this channel are dropped silently)')
            return
        position = goal.pose.position
        self.get_logger().info(
            f'goal from client {client_id}: ({position.x:.3f}, {position.y:.3f}) in '
            f"'{goal.header.frame_id}'")
        self.goal_publisher.publish(goal)

    # --- shutdown ------------------------------------------------------------------------
    def close(self) -> None:
        """Stop the server and detach the SDK log forwarding (called once by ``run``)."""
        if self.server is not None:
            self.server.stop()
            self.server = None
            self.get_logger().info('live view: server stopped')
        logging.getLogger('foxglove').removeHandler(self.sdk_log)


def main(args=None):
    """Run the live view node."""
    return run(LiveView, args)


if __name__ == '__main__':
    sys.exit(main())
