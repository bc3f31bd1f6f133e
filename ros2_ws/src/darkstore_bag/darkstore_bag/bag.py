# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""rosbag2-layout MCAP bags: write raw CDR, read back, survive a crash, repair. ROS-free.

A bag is a folder with ``metadata.yaml`` and ``<name>.mcap`` (rosbag2 version 9,
MCAP storage, ``ros2msg`` schemas of every type embedded), so ``ros2 bag info``,
the ``mcap`` tools, Foxglove and ``rosbags`` read it without our packages.

Durability: :meth:`BagWriter.flush` closes the pending chunk and flushes the
file; the recorder calls it every ``flush_period`` seconds, so a crash loses at
most the messages since the last flush. A bag cut short has no summary and no
``metadata.yaml``: :func:`iter_raw` still reads it up to the last complete chunk
(the non-seeking MCAP reader), and :func:`repair_bag` rewrites it whole.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
import shutil
import struct
from typing import Any, Iterator, Sequence

from rosbags.highlevel import AnyReader
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import StoragePlugin, Writer, WriterError
from rosbags.rosbag2.metadata import parse_qos
from rosbags.typesys import get_types_from_msg, get_typestore, Stores

BAG_VERSION = 9
"""rosbag2 metadata version written (Jazzy's rosbag2 writes 9)."""

MSG_PACKAGE = 'darkstore_msgs'


def _msg_dir() -> Path:
    try:
        from ament_index_python.packages import get_package_share_directory

        return Path(get_package_share_directory(MSG_PACKAGE)) / 'msg'
    except (ImportError, LookupError, OSError):  # OSError: AMENT_PREFIX_PATH unset
        return Path(__file__).resolve().parents[2] / MSG_PACKAGE / 'msg'


@lru_cache(maxsize=1)
def typestore() -> Any:
    """Return the ROS 2 Jazzy typestore plus the ``darkstore_msgs`` types (from .msg files)."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types: dict[str, Any] = {}
    folder = _msg_dir()
    for path in sorted(folder.glob('*.msg')):
        types.update(get_types_from_msg(path.read_text(), f'{MSG_PACKAGE}/msg/{path.stem}'))
    if not types:
        raise FileNotFoundError(f'no {MSG_PACKAGE} .msg files in {folder}')
    store.register(types)
    return store


def offered_qos(reliable: bool, transient_local: bool, depth: int) -> Qos:
    """Return the rosbag2 QoS record of a publisher (``offered_qos_profiles`` in metadata).

    ``ros2 bag play`` republishes each topic with the profile recorded here, so a
    latched topic (reliable, transient local, depth 1) stays latched on replay.
    """
    zero = QosTime(0, 0)  # rosbag2's "default" for deadline, lifespan and lease
    return Qos(history=QosHistory.KEEP_LAST, depth=int(depth),
               reliability=QosReliability.RELIABLE if reliable else QosReliability.BEST_EFFORT,
               durability=(QosDurability.TRANSIENT_LOCAL if transient_local
                           else QosDurability.VOLATILE),
               deadline=zero, lifespan=zero, liveliness=QosLiveliness.AUTOMATIC,
               liveliness_lease_duration=zero, avoid_ros_namespace_conventions=False)


@dataclass
class BagWriter:
    """Write raw CDR messages to a new bag folder; counts what it wrote per topic."""

    path: Path
    connections: dict[str, Any] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.path = Path(self.path)
        if self.path.exists():
            raise FileExistsError(f'bag {self.path} exists already; choose a new path')
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._writer = Writer(self.path, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
        try:
            self._writer.open()   # creates the folder, atomically: one writer per path
        except WriterError:
            if self.path.exists():   # another writer created it since the check above
                raise FileExistsError(f'bag {self.path} exists already; choose a new path'
                                      ) from None
            raise

    def add_topic(self, topic: str, msgtype: str,
                  qos: Qos | Sequence[Qos] | None = None) -> None:
        """Declare a topic (type like ``darkstore_msgs/msg/PickList``) before writing to it.

        ``qos`` is the publishers' profile (or one per publisher), written to
        ``metadata.yaml`` and the MCAP channel for replay.
        """
        if topic not in self.connections:
            profiles = [] if qos is None else [qos] if isinstance(qos, Qos) else list(qos)
            self.connections[topic] = self._writer.add_connection(
                topic, msgtype, typestore=typestore(), offered_qos_profiles=profiles)
            self.counts[topic] = 0

    def write(self, topic: str, stamp_ns: int, data: bytes) -> None:
        """Append one serialized message."""
        self._writer.write(self.connections[topic], int(stamp_ns), data)
        self.counts[topic] += 1

    def flush(self) -> None:
        """End the pending chunk and flush it to disk (bounded loss on a crash)."""
        storage = self._writer.storage
        if storage is not None and storage.chunk.msgs:
            storage.close_chunk()
        if storage is not None:
            storage.bio.flush()

    def close(self) -> None:
        """Write the summary and ``metadata.yaml``."""
        self._writer.close()


def serialize(msg: Any, msgtype: str) -> bytes:
    """Return the CDR bytes of a rosbags message object (for tests and replay tools)."""
    return bytes(typestore().serialize_cdr(msg, msgtype))


def _mcap_file(path: Path) -> Path:
    path = Path(path)
    if path.is_file():
        return path
    files = sorted(path.glob('*.mcap'))
    if not files:
        raise FileNotFoundError(f'no .mcap file in bag {path}')
    return files[0]


def iter_raw(path: str | Path) -> Iterator[tuple[str, str, int, bytes]]:
    """Yield ``(topic, msgtype, log_time_ns, cdr)`` in file order, crash-cut bags included.

    Reads with the non-seeking MCAP reader, which needs no summary; a torn
    last chunk ends the iteration instead of raising.
    """
    for topic, msgtype, stamp, data, _ in _iter_records(path):
        yield topic, msgtype, stamp, data


def _channel_qos(metadata: dict[str, str]) -> list[Qos]:
    """Return a channel's recorded QoS profiles; none for a missing or unreadable record."""
    from rosbags.rosbag2.errors import ReaderError

    try:
        return parse_qos(metadata.get('offered_qos_profiles', ''))
    except (ReaderError, ValueError, TypeError, KeyError):
        return []


def _iter_records(path: str | Path) -> Iterator[tuple[str, str, int, bytes, list[Qos]]]:
    """:func:`iter_raw` plus each message's channel QoS profiles (what rosbag2 recorded)."""
    from mcap.exceptions import McapError
    from mcap.reader import NonSeekingReader

    qos_of: dict[int, list[Qos]] = {}
    with open(_mcap_file(Path(path)), 'rb') as f:
        reader = NonSeekingReader(f)
        it = reader.iter_messages(log_time_order=False)
        while True:
            try:
                schema, channel, message = next(it)
            except StopIteration:
                return
            except (McapError, EOFError, ValueError, OSError, AssertionError, struct.error):
                return  # the rest of the file is an incomplete chunk
            if channel.id not in qos_of:    # parsed once per channel, not per message
                qos_of[channel.id] = _channel_qos(channel.metadata)
            yield (channel.topic, schema.name, message.log_time, bytes(message.data),
                   qos_of[channel.id])


def read_messages(path: str | Path, topics: set[str] | None = None
                  ) -> Iterator[tuple[str, str, int, Any]]:
    """Yield ``(topic, msgtype, log_time_ns, message)`` decoded with :func:`typestore`."""
    store = typestore()
    for topic, msgtype, stamp, data in iter_raw(path):
        if topics is None or topic in topics:
            yield topic, msgtype, stamp, store.deserialize_cdr(data, msgtype)


def bag_info(path: str | Path) -> dict[str, Any]:
    """Topics, types, counts and duration of a bag (from its messages, summary or not)."""
    topics: dict[str, dict[str, Any]] = {}
    first = last = None
    for topic, msgtype, stamp, _ in iter_raw(path):
        entry = topics.setdefault(topic, {'type': msgtype, 'count': 0})
        entry['count'] += 1
        first = stamp if first is None else min(first, stamp)
        last = stamp if last is None else max(last, stamp)
    path = Path(path)
    return {'path': str(path), 'has_metadata': (path / 'metadata.yaml').is_file(),
            'messages': sum(t['count'] for t in topics.values()),
            'duration_s': 0.0 if first is None else (last - first) / 1e9,
            'start_ns': first, 'topics': dict(sorted(topics.items()))}


def read_with_rosbags(path: str | Path) -> list[tuple[str, int, Any]]:
    """Read a *closed* bag with rosbags' AnyReader (the reader other tools use)."""
    out = []
    with AnyReader([Path(path)], default_typestore=typestore()) as reader:
        for conn, stamp, data in reader.messages():
            out.append((conn.topic, stamp, reader.deserialize(data, conn.msgtype)))
    return out


def repair_bag(path: str | Path) -> dict[str, int]:
    """Rewrite a bag cut short (no summary, no metadata.yaml) into a complete one.

    Every message up to the last complete chunk is kept, and so are the
    publishers' QoS profiles of each topic (from the MCAP channels), so
    ``ros2 bag play`` replays a latched topic latched; the original MCAP file
    is kept beside it as ``<name>.mcap.broken``. Returns the messages per topic.
    """
    path = Path(path)
    src = _mcap_file(path)
    broken = src.with_suffix('.mcap.broken')
    shutil.move(src, broken)
    tmp = path.with_name(path.name + '.repair')
    if tmp.exists():
        shutil.rmtree(tmp)
    writer = BagWriter(tmp)
    for topic, msgtype, stamp, data, qos in _iter_records(broken):
        writer.add_topic(topic, msgtype, qos)
        writer.write(topic, stamp, data)
    writer.close()
    for item in tmp.iterdir():
        target = path / (f'{path.name}.mcap' if item.suffix == '.mcap' else item.name)
        shutil.move(item, target)
    tmp.rmdir()
    if (path / 'metadata.yaml').is_file():
        text = (path / 'metadata.yaml').read_text().replace(f'{tmp.name}.mcap',
                                                            f'{path.name}.mcap')
        (path / 'metadata.yaml').write_text(text)
    return dict(writer.counts)
