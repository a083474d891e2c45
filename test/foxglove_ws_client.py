"""A small synchronous client of the Foxglove WebSocket protocol v1, for tests.

It speaks the protocol as its specification (foxglove/ws-protocol, ``docs/spec.md``) frames
it, with the ``websockets`` package's synchronous client:

- text frames are JSON objects with an ``op``: from the server ``serverInfo``, ``advertise``,
  ``unadvertise``, ``status``; from the client ``subscribe`` (``subscriptions``: ``[{id,
  channelId}]``), ``unsubscribe`` (``subscriptionIds``), ``advertise`` (client channels:
  ``[{id, topic, encoding, schemaName}]``) and ``unadvertise`` (``channelIds``);
- binary frames start with a one-byte opcode, integers little-endian: from the server
  Message Data ``0x01`` = opcode, uint32 subscription id, uint64 log time (ns), payload;
  from the client Client Message Data ``0x01`` = opcode, uint32 client channel id, payload.

The handshake offers the subprotocols of :data:`SUBPROTOCOLS`: ``foxglove.sdk.v1``, the name
the ``foxglove-sdk`` server accepts (it answers HTTP 400 to ``foxglove.websocket.v1`` alone),
and ``foxglove.websocket.v1``, the specification's; the framing is the same.

CDR payloads are decoded with ``mcap_ros2`` from the ``ros2msg`` schema the server advertised
(so the schema is checked too), and goals are encoded with the rosbags typestore: neither is
rclpy's serializer.

Use::

    with FoxgloveClient('ws://127.0.0.1:8765') as client:
        for log_time, odom in client.messages('/odom', timeout=10.0):
            ...
        goal = client.advertise('/goal_pose', 'geometry_msgs/msg/PoseStamped', 'cdr')
        client.publish(goal, pose_stamped_cdr(2.0, 1.0, 'odom'))
"""

from collections import deque
from contextlib import ExitStack
import json
import struct
import time

from websockets.sync.client import connect

#: Subprotocols offered, the SDK's name first.
SUBPROTOCOLS = ('foxglove.sdk.v1', 'foxglove.websocket.v1')
#: Binary opcodes (server: message data; client: client message data).
OP_MESSAGE_DATA = 0x01
OP_CLIENT_MESSAGE_DATA = 0x01
_MESSAGE_DATA_HEADER = struct.Struct('<BIQ')
_CLIENT_DATA_HEADER = struct.Struct('<BI')


class ProtocolTimeout(AssertionError):
    """What the test waited for did not come in time."""


def pose_stamped_cdr(x: float, y: float, frame_id: str = 'odom', stamp_ns: int = 0,
                     qz: float = 0.0, qw: float = 1.0) -> bytes:
    """Return a geometry_msgs/PoseStamped in CDR (little endian), encoded by rosbags."""
    from rosbags.typesys import get_typestore, Stores

    store = get_typestore(Stores.ROS2_JAZZY)
    types = store.types
    sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
    msg = types['geometry_msgs/msg/PoseStamped'](
        header=types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec),
            frame_id=frame_id),
        pose=types['geometry_msgs/msg/Pose'](
            position=types['geometry_msgs/msg/Point'](x=float(x), y=float(y), z=0.0),
            orientation=types['geometry_msgs/msg/Quaternion'](
                x=0.0, y=0.0, z=float(qz), w=float(qw))))
    return bytes(store.serialize_cdr(msg, 'geometry_msgs/msg/PoseStamped'))


def cdr_decoder(channel: dict):
    """Return ``decode(payload) -> message`` for an advertised channel (mcap_ros2)."""
    from mcap.records import Schema
    from mcap_ros2.decoder import DecoderFactory

    encoding = channel.get('schemaEncoding') or 'ros2msg'
    schema = Schema(id=1, name=channel['schemaName'], encoding=encoding,
                    data=channel['schema'].encode('utf-8'))
    decoder = DecoderFactory().decoder_for(channel['encoding'], schema)
    if decoder is None:
        raise ValueError(f"no decoder for {channel['encoding']} / {encoding}")
    return decoder


class FoxgloveClient:
    """A connection to a Foxglove WebSocket server; every wait has a timeout (seconds).

    Attributes kept up to date as frames arrive: ``server_info`` (the serverInfo object),
    ``channels`` (``{channel id: advertised channel}``), ``statuses`` (status objects).
    """

    def __init__(self, url: str, timeout: float = 10.0):
        """Connect to ``url`` and wait for the serverInfo message."""
        self.url = url
        self._stack = ExitStack()
        self.socket = self._stack.enter_context(connect(
            url, subprotocols=list(SUBPROTOCOLS), open_timeout=timeout, max_size=None))
        self.subprotocol = self.socket.subprotocol
        self.server_info = None
        self.channels = {}
        self.statuses = []
        self._subscriptions = {}    # subscription id -> channel id
        self._by_channel = {}       # channel id -> subscription id
        self._received = {}         # subscription id -> deque of (log time, payload)
        self._next_subscription = 0
        self._next_client_channel = 1
        self._wait(lambda: self.server_info is not None, timeout, 'serverInfo')

    # --- receiving -----------------------------------------------------------------------
    def pump(self, timeout: float) -> bool:
        """Read and dispatch one frame within ``timeout``; return whether one came."""
        try:
            frame = self.socket.recv(timeout=max(0.0, timeout))
        except TimeoutError:
            return False
        if isinstance(frame, str):
            self._on_text(json.loads(frame))
        else:
            self._on_binary(frame)
        return True

    def _on_text(self, message: dict) -> None:
        op = message.get('op')
        if op == 'serverInfo':
            self.server_info = message
        elif op == 'advertise':
            for channel in message['channels']:
                self.channels[channel['id']] = channel
        elif op == 'unadvertise':
            for channel_id in message['channelIds']:
                self.channels.pop(channel_id, None)
        elif op == 'status':
            self.statuses.append(message)

    def _on_binary(self, frame: bytes) -> None:
        if frame and frame[0] == OP_MESSAGE_DATA:
            _, subscription, log_time = _MESSAGE_DATA_HEADER.unpack_from(frame)
            payload = bytes(frame[_MESSAGE_DATA_HEADER.size:])
            self._received.setdefault(subscription, deque()).append((log_time, payload))

    def _wait(self, predicate, timeout: float, what: str):
        """Pump frames until ``predicate()`` is truthy; return its value."""
        deadline = time.monotonic() + timeout
        while True:
            value = predicate()
            if value:
                return value
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise ProtocolTimeout(f'{self.url}: no {what} within {timeout} s')
            self.pump(min(remaining, 0.1))

    def channel(self, topic: str, timeout: float = 10.0) -> dict:
        """Return the server's channel of ``topic``, waiting for its advertise."""
        def find():
            return next((c for c in self.channels.values() if c['topic'] == topic), None)
        return self._wait(find, timeout, f'advertise of {topic}')

    # --- subscribing ---------------------------------------------------------------------
    def subscribe(self, topic: str, timeout: float = 10.0) -> int:
        """Subscribe to ``topic`` (waiting for its channel); return the subscription id."""
        channel = self.channel(topic, timeout)
        if channel['id'] in self._by_channel:
            return self._by_channel[channel['id']]
        subscription = self._next_subscription
        self._next_subscription += 1
        self._subscriptions[subscription] = channel['id']
        self._by_channel[channel['id']] = subscription
        self._received[subscription] = deque()
        self.send_json({'op': 'subscribe',
                        'subscriptions': [{'id': subscription, 'channelId': channel['id']}]})
        return subscription

    def unsubscribe(self, topic: str) -> None:
        """End the subscription of ``topic``."""
        channel = self.channel(topic, 0.0)
        subscription = self._by_channel.pop(channel['id'])
        del self._subscriptions[subscription]
        self.send_json({'op': 'unsubscribe', 'subscriptionIds': [subscription]})

    def raw_message(self, topic: str, timeout: float = 10.0):
        """Return the next ``(log time ns, payload bytes)`` of ``topic`` (subscribing)."""
        subscription = self.subscribe(topic, timeout)
        queue = self._received[subscription]
        self._wait(lambda: bool(queue), timeout, f'message on {topic}')
        return queue.popleft()

    def messages(self, topic: str, timeout: float = 10.0):
        """Yield ``(log time ns, decoded message)`` of ``topic``, each within ``timeout``.

        Subscribes first; messages are decoded with :func:`cdr_decoder` from the channel's
        schema. The generator raises :class:`ProtocolTimeout` when one does not come in time.
        """
        subscription = self.subscribe(topic, timeout)
        decode = cdr_decoder(self.channels[self._subscriptions[subscription]])
        while True:
            log_time, payload = self.raw_message(topic, timeout)
            yield log_time, decode(payload)

    # --- publishing ----------------------------------------------------------------------
    def advertise(self, topic: str, schema_name: str, encoding: str = 'cdr',
                  schema: str | None = None) -> int:
        """Advertise a client channel; return its id (for :meth:`publish`)."""
        channel_id = self._next_client_channel
        self._next_client_channel += 1
        channel = {'id': channel_id, 'topic': topic, 'encoding': encoding,
                   'schemaName': schema_name}
        if schema is not None:
            channel['schema'] = schema
        self.send_json({'op': 'advertise', 'channels': [channel]})
        return channel_id

    def unadvertise(self, channel_id: int) -> None:
        """Unadvertise a client channel."""
        self.send_json({'op': 'unadvertise', 'channelIds': [channel_id]})

    def publish(self, channel_id: int, payload) -> None:
        """Send one Client Message Data frame (``payload`` bytes, or a dict sent as JSON)."""
        if isinstance(payload, dict):
            payload = json.dumps(payload).encode('utf-8')
        self.send_binary(_CLIENT_DATA_HEADER.pack(OP_CLIENT_MESSAGE_DATA, channel_id)
                         + bytes(payload))

    def send_json(self, message: dict) -> None:
        """Send a JSON text frame."""
        self.socket.send(json.dumps(message))

    def send_text(self, text: str) -> None:
        """Send a text frame as is (for garbage)."""
        self.socket.send(text)

    def send_binary(self, data: bytes) -> None:
        """Send a binary frame as is."""
        self.socket.send(bytes(data))

    def drain(self, duration: float) -> None:
        """Read frames for ``duration`` seconds (statuses, advertises, messages)."""
        deadline = time.monotonic() + duration
        while time.monotonic() < deadline:
            self.pump(deadline - time.monotonic())

    # --- life ----------------------------------------------------------------------------
    def close(self) -> None:
        """Close the connection."""
        self._stack.close()

    def __enter__(self):
        """Return the connected client."""
        return self

    def __exit__(self, exc_type, exc, traceback):
        """Close the connection."""
        self.close()
        return False
