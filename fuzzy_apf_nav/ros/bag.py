"""Write and read rosbag2 folders in MCAP storage, without rclpy.

A run's recording (see the design card, "A run") is a rosbag2 folder: ``metadata.yaml`` beside
one ``<folder>.mcap`` file. Messages are stored exactly as they travelled, in CDR, so the writer
takes serialized bytes and never re-encodes them. The MCAP schemas are the ``ros2msg`` text
definitions of the ROS 2 Jazzy message types (from the rosbags typestore), which is what any
MCAP reader or Foxglove needs to decode the channels.

Two independent readers are provided so that a bag can be cross-checked:

- :func:`read_bag_rosbags` decodes with rosbags' own CDR deserializer;
- :func:`read_bag_mcap` decodes with ``mcap`` + ``mcap-ros2-support`` from the schemas embedded
  in the MCAP file alone.

Offered QoS profiles are kept in the rosbag2 (version 9) form: a list of dictionaries with the
keys ``history``, ``depth``, ``reliability``, ``durability``, ``deadline``, ``lifespan``,
``liveliness``, ``liveliness_lease_duration`` and ``avoid_ros_namespace_conventions``;
:func:`qos_profile_dict` builds one.
"""

from __future__ import annotations

from pathlib import Path

import yaml
from rosbags.interfaces import Qos
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
from rosbags.rosbag2.metadata import parse_qos
from rosbags.typesys import get_typestore, Stores

#: The typestore whose message definitions go into the MCAP schemas.
DEFAULT_STORE = Stores.ROS2_JAZZY

#: rosbag2 metadata format written (the one ROS 2 Jazzy writes).
BAG_FORMAT_VERSION = 9

#: rmw's "infinite" duration, in nanoseconds (INT64_MAX).
DURATION_INFINITE_NS = 2**63 - 1

_NS_PER_S = 1_000_000_000


class BagError(ValueError):
    """A bag could not be written or read as asked; the message says why."""


def normalize_msgtype(msgtype: str) -> str:
    """Return the ``pkg/msg/Name`` form of a message type name.

    ``'sensor_msgs/Range'`` and ``'sensor_msgs/msg/Range'`` both give ``'sensor_msgs/msg/Range'``.
    """
    parts = str(msgtype).strip().split('/')
    if len(parts) == 2 and all(parts):
        return f'{parts[0]}/msg/{parts[1]}'
    if len(parts) == 3 and all(parts) and parts[1] == 'msg':
        return '/'.join(parts)
    raise BagError(f"message type {msgtype!r}: expected 'package/msg/Name'")


def ros2msg_definition(msgtype: str, typestore=None) -> str:
    """Return the ``ros2msg`` definition of ``msgtype``, as the bag's MCAP schemas hold it.

    The main type's fields, then each type it uses as a block ``'=' * 80``, ``MSG: pkg/Type``
    and its fields (the concatenated form MCAP readers and Foxglove decode CDR with). The text
    is built by the typestore (ROS 2 Jazzy by default) that :class:`BagWriter` writes with;
    a type it does not know raises :class:`BagError`.
    """
    store = typestore if typestore is not None else get_typestore(DEFAULT_STORE)
    msgtype = normalize_msgtype(msgtype)
    if msgtype not in store.fielddefs:
        raise BagError(f'message type {msgtype}: unknown to the typestore')
    definition, _ = store.generate_msgdef(msgtype, ros_version=2)
    return definition


def _duration_dict(nanoseconds: int) -> dict:
    """Split a duration in nanoseconds into rosbag2's ``{sec, nsec}``."""
    nanoseconds = int(nanoseconds)
    return {'sec': nanoseconds // _NS_PER_S, 'nsec': nanoseconds % _NS_PER_S}


def qos_profile_dict(
    reliability: str = 'reliable',
    durability: str = 'volatile',
    depth: int = 10,
    history: str = 'keep_last',
    deadline_ns: int = DURATION_INFINITE_NS,
    lifespan_ns: int = DURATION_INFINITE_NS,
    liveliness: str = 'automatic',
    liveliness_lease_duration_ns: int = DURATION_INFINITE_NS,
    avoid_ros_namespace_conventions: bool = False,
) -> dict:
    """Build one offered QoS profile in rosbag2's metadata form (lower-case policy names)."""
    return {
        'history': str(history).lower(),
        'depth': int(depth),
        'reliability': str(reliability).lower(),
        'durability': str(durability).lower(),
        'deadline': _duration_dict(deadline_ns),
        'lifespan': _duration_dict(lifespan_ns),
        'liveliness': str(liveliness).lower(),
        'liveliness_lease_duration': _duration_dict(liveliness_lease_duration_ns),
        'avoid_ros_namespace_conventions': bool(avoid_ros_namespace_conventions),
    }


def parse_offered_qos(offered_qos) -> list[Qos]:
    """Turn offered QoS given as YAML text, dictionaries or rosbags ``Qos`` into ``Qos``.

    ``None`` or an empty value means "not known" and gives an empty list. A single dictionary or
    ``Qos`` is taken as a list of one.
    """
    if offered_qos is None or (isinstance(offered_qos, str) and not offered_qos.strip()):
        return []
    if isinstance(offered_qos, (dict, Qos)):
        offered_qos = [offered_qos]
    if isinstance(offered_qos, str):
        loaded = yaml.safe_load(offered_qos)
        if loaded is None:
            return []
        offered_qos = loaded if isinstance(loaded, list) else [loaded]
    items = list(offered_qos)
    if all(isinstance(item, Qos) for item in items):
        return items
    if not all(isinstance(item, dict) for item in items):
        raise BagError(f'offered QoS {offered_qos!r}: expected YAML, dictionaries or Qos')
    try:
        return parse_qos(items)
    except (KeyError, TypeError) as exc:
        raise BagError(f'offered QoS {items!r}: missing or malformed key {exc}') from None


#: Chunk compression choices of :class:`BagWriter` (``zstd``: MCAP chunks compressed with zstd,
#: what ``ros2 bag record --storage-preset-profile zstd_fast`` gives; readers decompress alone).
COMPRESSIONS = ('none', 'zstd')

#: Bytes of an MCAP message record beside its payload (opcode, length, channel, sequence, times).
_MESSAGE_RECORD_OVERHEAD = 31


class BagWriter:
    """Write a rosbag2 folder with MCAP storage from raw CDR messages.

    ``BagWriter(path, topics)`` creates the folder at once (it must not exist yet) and
    registers the topics given as ``{name: (msgtype, offered_qos_or_None)}``; more topics can be
    added later with :meth:`add_topic`. Use it as a context manager, or call :meth:`close`,
    which writes the MCAP summary and ``metadata.yaml``.

    Options, as ``ros2 bag record`` has them:

    - ``compression``: ``'none'`` or ``'zstd'`` (MCAP chunk compression, see :data:`COMPRESSIONS`);
    - ``max_bag_size``: start a new MCAP file once the current one holds this many bytes of
      messages (uncompressed payload and record headers); 0 never splits by size;
    - ``max_bag_duration_ns``: start a new file when a message is this much later than the
      current file's first one; 0 never splits by time;
    - ``custom_data``: ``{key: text}`` kept in ``metadata.yaml`` (``custom_data``).

    A bag that is never split holds one file, ``<folder>.mcap``. A split bag holds
    ``<folder>_0.mcap``, ``<folder>_1.mcap``, ... (rosbag2's naming), each a complete MCAP file
    with every topic known when it was started, and one ``metadata.yaml`` listing them all with
    per-file start, duration and count. Each file is written in a hidden sub-folder and moved
    into the bag when it is full, so a reader never sees a half-written split.
    """

    def __init__(self, path, topics: dict | None = None, *, typestore=None,
                 compression: str = 'none', max_bag_size: int = 0,
                 max_bag_duration_ns: int = 0, custom_data: dict | None = None):
        """Create the bag folder at ``path`` and register ``topics``."""
        self.path = Path(path)
        self.typestore = typestore if typestore is not None else get_typestore(DEFAULT_STORE)
        if compression not in COMPRESSIONS:
            raise BagError(f'compression {compression!r}: expected one of {COMPRESSIONS}')
        if int(max_bag_size) < 0 or int(max_bag_duration_ns) < 0:
            raise BagError(f'max_bag_size {max_bag_size}, max_bag_duration_ns '
                           f'{max_bag_duration_ns}: expected >= 0 (0 = no split)')
        self.compression = compression
        self.max_bag_size = int(max_bag_size)
        self.max_bag_duration_ns = int(max_bag_duration_ns)
        self.custom_data = {str(k): str(v) for k, v in (custom_data or {}).items()}
        self._splitting = bool(self.max_bag_size or self.max_bag_duration_ns)
        self._topics = {}  # name -> (msgtype, [Qos])
        self._counts = {}
        self._closed = False
        self._files = []  # metadata of each finished file of a split bag
        self._split_index = -1
        if self._splitting:
            try:
                self.path.mkdir(parents=True)
            except FileExistsError:
                raise BagError(f'{self.path} exists already, not overwriting.') from None
        self._open_file()
        for name, (msgtype, offered_qos) in (topics or {}).items():
            self.add_topic(name, msgtype, offered_qos)

    def __enter__(self):
        """Return the open writer."""
        return self

    def __exit__(self, exc_type, exc, traceback):
        """Finalize the bag, also when the block raised (what was written is kept)."""
        self.close()
        return False

    @property
    def closed(self) -> bool:
        """Tell whether :meth:`close` has run."""
        return self._closed

    @property
    def topics(self) -> dict:
        """Return the registered topics: ``{name: msgtype}``."""
        return {name: msgtype for name, (msgtype, _) in self._topics.items()}

    @property
    def counts(self) -> dict:
        """Return the messages written so far per topic: ``{name: count}``."""
        return dict(self._counts)

    @property
    def file_count(self) -> int:
        """Return how many MCAP files the bag has (or will have once closed)."""
        return self._split_index + 1

    def has_topic(self, name: str) -> bool:
        """Tell whether ``name`` is registered."""
        return name in self._topics

    def add_topic(self, name: str, msgtype: str, offered_qos=None) -> None:
        """Register topic ``name`` of type ``msgtype`` with its publishers' offered QoS.

        Adding the same topic again with the same type does nothing; with another type it is
        refused (one topic, one type).
        """
        self._check_open()
        msgtype = normalize_msgtype(msgtype)
        if name in self._topics:
            known = self._topics[name][0]
            if known != msgtype:
                raise BagError(f'topic {name}: already registered as {known}, not {msgtype}')
            return
        if msgtype not in self.typestore.fielddefs:
            raise BagError(f'topic {name}: type {msgtype} is unknown to the typestore')
        self._topics[name] = (msgtype, parse_offered_qos(offered_qos))
        self._counts[name] = 0
        self._connect(name)

    def write(self, topic: str, timestamp_ns: int, cdr_bytes) -> None:
        """Write one serialized message of ``topic`` received at ``timestamp_ns`` (bytes as is)."""
        self._check_open()
        if topic not in self._topics:
            raise BagError(f'topic {topic}: not registered, call add_topic first')
        timestamp_ns = int(timestamp_ns)
        if timestamp_ns < 0:
            raise BagError(f'topic {topic}: negative timestamp {timestamp_ns} ns')
        data = bytes(cdr_bytes)
        if self._file_is_full(timestamp_ns):
            self._finish_file()
            self._open_file()
        self._writer.write(self._connections[topic], timestamp_ns, data)
        self._counts[topic] += 1
        self._file_bytes += len(data) + _MESSAGE_RECORD_OVERHEAD
        if self._file_start_ns is None:
            self._file_start_ns = timestamp_ns

    def close(self) -> None:
        """Finalize the MCAP file(s) and write ``metadata.yaml``; calling it again does nothing."""
        if self._closed:
            return
        self._closed = True
        self._finish_file()
        if self._splitting:
            self._write_split_metadata()

    # --- files ----------------------------------------------------------------------------
    def _file_is_full(self, timestamp_ns: int) -> bool:
        """Tell whether the next message must go into a new file (split limits reached)."""
        if not self._splitting or self._file_start_ns is None:
            return False
        if self.max_bag_size and self._file_bytes >= self.max_bag_size:
            return True
        return bool(self.max_bag_duration_ns
                    and timestamp_ns - self._file_start_ns >= self.max_bag_duration_ns)

    def _staging_path(self) -> Path:
        """Return the hidden folder the current file of a split bag is written in."""
        return self.path / f'.{self.path.name}_{self._split_index}'

    def _open_file(self) -> None:
        """Start the next MCAP file and register every known topic in it."""
        self._split_index += 1
        target = self._staging_path() if self._splitting else self.path
        self._writer = Writer(target, version=BAG_FORMAT_VERSION,
                              storage_plugin=StoragePlugin.MCAP)
        if self.compression == 'zstd':
            self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        for key, value in self.custom_data.items():
            self._writer.set_custom_data(key, value)
        self._writer.open()
        self._connections = {}
        self._file_bytes = 0
        self._file_start_ns = None
        for name in self._topics:
            self._connect(name)

    def _connect(self, name: str) -> None:
        """Register topic ``name`` in the current file."""
        msgtype, offered_qos = self._topics[name]
        self._connections[name] = self._writer.add_connection(
            name, msgtype, typestore=self.typestore, offered_qos_profiles=offered_qos)

    def _finish_file(self) -> None:
        """Close the current file; in a split bag move it into the bag and keep its metadata."""
        if self._file_start_ns is None:
            # An empty file starts at 0 rather than at rosbags' "no message yet" sentinel.
            self._writer.min_timestamp = 0
        self._writer.close()
        if not self._splitting:
            return
        staging = self._staging_path()
        info = read_metadata(staging)
        [staged_name] = info['relative_file_paths']
        final_name = f'{self.path.name}_{self._split_index}.mcap'
        (staging / staged_name).replace(self.path / final_name)
        (staging / 'metadata.yaml').unlink()
        staging.rmdir()
        info['relative_file_paths'] = [final_name]
        info['files'][0]['path'] = final_name
        self._files.append(info)

    def _write_split_metadata(self) -> None:
        """Write the ``metadata.yaml`` of a split bag: every file, counts summed per topic."""
        last = self._files[-1]
        topics = {}
        for info in self._files:
            for entry in info['topics_with_message_count']:
                name = entry['topic_metadata']['name']
                topics.setdefault(name, {'topic_metadata': entry['topic_metadata'],
                                         'message_count': 0})
                topics[name]['message_count'] += int(entry['message_count'])
        with_messages = [info for info in self._files if info['message_count']]
        start = min((info['starting_time']['nanoseconds_since_epoch'] for info in with_messages),
                    default=0)
        end = max((info['starting_time']['nanoseconds_since_epoch']
                   + info['duration']['nanoseconds'] for info in with_messages), default=0)
        document = {'rosbag2_bagfile_information': {
            **last,
            'relative_file_paths': [info['relative_file_paths'][0] for info in self._files],
            'duration': {'nanoseconds': end - start},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': sum(info['message_count'] for info in self._files),
            'topics_with_message_count': list(topics.values()),
            'files': [info['files'][0] for info in self._files],
        }}
        staged = self.path / 'metadata.yaml.tmp'
        staged.write_text(yaml.safe_dump(document, sort_keys=False), encoding='utf-8')
        staged.replace(self.path / 'metadata.yaml')

    def _check_open(self) -> None:
        """Refuse to touch a closed bag."""
        if self._closed:
            raise BagError(f'bag {self.path}: already closed')


def read_metadata(path) -> dict:
    """Return the ``rosbag2_bagfile_information`` mapping of the bag folder ``path``."""
    metadata_path = Path(path) / 'metadata.yaml'
    if not metadata_path.is_file():
        raise BagError(f'bag {path}: no metadata.yaml (not a rosbag2 folder, or not finalized)')
    with metadata_path.open(encoding='utf-8') as stream:
        document = yaml.safe_load(stream)
    try:
        return document['rosbag2_bagfile_information']
    except (KeyError, TypeError):
        raise BagError(f'{metadata_path}: no rosbag2_bagfile_information key') from None


def message_counts(path) -> dict:
    """Return ``{topic: message_count}`` as recorded in the bag's ``metadata.yaml``."""
    info = read_metadata(path)
    return {
        entry['topic_metadata']['name']: int(entry['message_count'])
        for entry in info.get('topics_with_message_count') or []
    }


def read_bag_rosbags(path, typestore=None, topics=None) -> dict:
    """Decode every message with rosbags: ``{topic: [(t_ns, msg), ...]}`` in time order.

    Every registered topic is present, those without messages with an empty list. Types the
    typestore does not know are taken from the definitions stored in the bag. ``topics`` (names)
    reads only those topics, the others' messages left undecoded and out of the result.
    """
    from rosbags.highlevel import AnyReader

    store = typestore if typestore is not None else get_typestore(DEFAULT_STORE)
    with AnyReader([Path(path)], default_typestore=store) as reader:
        connections = [conn for conn in reader.connections
                       if topics is None or conn.topic in topics]
        messages = {conn.topic: [] for conn in connections}
        for conn, timestamp, raw in reader.messages(connections=connections):
            messages[conn.topic].append((timestamp, reader.deserialize(raw, conn.msgtype)))
    return messages


def _mcap_files(path) -> list[Path]:
    """List the bag's MCAP files, as named in its metadata (or found in the folder)."""
    folder = Path(path)
    try:
        names = read_metadata(folder).get('relative_file_paths') or []
    except BagError:
        names = []
    files = [folder / name for name in names] or sorted(folder.glob('*.mcap'))
    if not files:
        raise BagError(f'bag {path}: no MCAP file')
    return files


def read_bag_mcap(path, topics=None) -> dict:
    """Decode every message with ``mcap`` + ``mcap-ros2-support``: ``{topic: [(t_ns, msg)]}``.

    This reader only uses the MCAP files and the schemas inside them (log time order); every
    channel is present, those without messages with an empty list. ``topics`` (names) reads
    only those channels, the others left undecoded and out of the result.
    """
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    messages = {}
    for mcap_path in _mcap_files(path):
        with mcap_path.open('rb') as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            summary = reader.get_summary()
            if summary is not None:
                for channel in summary.channels.values():
                    if topics is None or channel.topic in topics:
                        messages.setdefault(channel.topic, [])
            for _schema, channel, message, decoded in reader.iter_decoded_messages(
                    topics=None if topics is None else list(topics), log_time_order=True):
                messages.setdefault(channel.topic, []).append((message.log_time, decoded))
    return messages
