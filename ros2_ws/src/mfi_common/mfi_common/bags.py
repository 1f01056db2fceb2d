"""ROS-free rosbag2 helpers built on rosbags: our types, a crash-tolerant writer, reading, summary.

Nothing here imports rclpy, so the bag tools (scripts/bag.py) and the core tests run without ROS.

Crash tolerance (docs/bags.md): rosbags' mcap writer puts the summary and footer at close and
its reader refuses a file without them; its sqlite3 writer commits only at close. Either way a
SIGKILLed writer leaves nothing readable. `BagWriter` therefore writes the bag as consecutive
*segments* (`<name>_<i>.mcap` or `.db3`, as rosbag2's own file splitting names them), each a
complete file closed by rosbags, and rewrites metadata.yaml atomically after every segment. A
SIGKILL loses only the open segments: the bag still opens and holds every message of the closed
ones.
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import math
import os
import shutil
import struct
import tempfile
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from functools import lru_cache
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import yaml as pyyaml
from rosbags.interfaces import Nodetype, Qos
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.rosbag2.metadata import dump_qos_v9
from rosbags.typesys import Stores, TypesysError, get_types_from_msg, get_typestore
from ruamel.yaml import YAML

from mfi_common import bag_storage, topics
from mfi_common.bag_format import BAG_VERSION, STORAGE_SUFFIX
from mfi_common.bag_storage import FastWriter
from mfi_common.errors import MfiCommonError
from mfi_common.timing import NS_PER_S

#: Our interface package; its .msg files are registered in the typestore.
MSG_PACKAGE = 'mfi_msgs'
#: Storage plugins by their rosbag2 storage id (the ids and suffixes: mfi_common.bag_format).
STORAGES: Mapping[str, StoragePlugin] = {
    'mcap': StoragePlugin.MCAP,
    'sqlite3': StoragePlugin.SQLITE3,
}
#: CDR encapsulation header length [bytes]: 2 bytes representation id + 2 bytes options.
CDR_HEADER_BYTES = 4
#: Bytes a message record adds to its payload in a segment file: the MCAP record's opcode and
#: length (9) and its channel id, sequence, log and publish times (22); sqlite3 rows are close.
MESSAGE_RECORD_BYTES = bag_storage.MESSAGE_RECORD_BYTES
#: Representation ids of little- and big-endian plain CDR (the first two bytes of a payload).
CDR_LE, CDR_BE = b'\x00\x01', b'\x00\x00'

#: Message type of every topic (one table, beside the names: mfi_common.topics).
TOPIC_TYPES = topics.TOPIC_TYPES


#: libyaml's safe dumper when PyYAML has it (it does on our wheels), else the Python one.
_YamlDumper = getattr(pyyaml, 'CSafeDumper', pyyaml.SafeDumper)


class _LibyamlDumper:
    """The two members of ruamel's YAML(typ='safe') that rosbags' Writer uses, on libyaml.

    Writer.close dumps its metadata twice, and Writer.add_connection each topic's offered QoS,
    with ruamel's pure-Python emitter; once per segment that was most of the recorder's CPU
    (docs/performance.md). The YAML is the same document.
    """

    def __init__(self, typ: str = 'safe') -> None:
        self.default_flow_style = False

    def dump(self, data: Any, stream: Any) -> None:
        stream.write(pyyaml.dump(data, Dumper=_YamlDumper,
                                 default_flow_style=self.default_flow_style, sort_keys=False))


class _SegmentCloseDumper(_LibyamlDumper):
    """As _LibyamlDumper, but the whole document of the segment's own metadata.yaml is not
    emitted: Writer.close writes it into the open segment's folder, which _close_segment deletes
    unread right after (the bag's metadata.yaml is ours). It was half of the YAML per segment,
    ~3% of the composed graph's CPU (docs/performance.md). The copy in the .mcap's metadata
    record (the inner rosbag2_bagfile_information) is emitted with each topic's entry (its name,
    type, QoS and hash, which never change) emitted once and its count put in: the same text,
    most of the other 3%."""

    _entries: ClassVar[_TopicEntryTexts | None] = None

    def dump(self, data: Any, stream: Any) -> None:
        if isinstance(data, dict) and list(data) == ['rosbag2_bagfile_information']:
            return
        entries = data.get('topics_with_message_count') if isinstance(data, dict) else None
        if not entries or self.default_flow_style is not False:
            super().dump(data, stream)
            return
        # A block list under a key at indent 0: its items at indent 0 (libyaml's indentless
        # sequence), so each item's text stands as emitted alone.
        text = _yaml_text({**data, 'topics_with_message_count': _TOPICS_SLOT})
        cls = type(self)
        texts = cls._entries = cls._entries or _TopicEntryTexts('')
        items = ''.join(texts.text(repr(e['topic_metadata']), lambda e=e: e['topic_metadata'],
                                   e['message_count']) for e in entries)
        stream.write(text.replace(f'topics_with_message_count: {_TOPICS_SLOT}\n',
                                  f'topics_with_message_count:\n{items}'))


class _TopicEntryTexts:
    """Emitted items of a metadata document's topics_with_message_count list: each topic's
    metadata (name, type, QoS profiles, hash: they never change) emitted once per key, its
    message count put in at every use; `indent`: the list's item indent (libyaml emits a block
    list under a key at the key's own indent). Most of the YAML per closed segment was these
    entries (docs/performance.md)."""

    def __init__(self, indent: str) -> None:
        self._indent = indent
        self._texts: dict[str, str] = {}

    def text(self, key: str, metadata: Any, count: int) -> str:
        """The item of the topic `key`; `metadata()` builds its topic_metadata when first seen."""
        text = self._texts.get(key)
        if text is None:
            text = self._texts[key] = _indent(_yaml_text(
                [{'topic_metadata': metadata(), 'message_count': _COUNT_SLOT}]), self._indent)
        return text.replace(_COUNT_SLOT, str(int(count)))


class _QosDumper(_LibyamlDumper):
    """As _LibyamlDumper, for Writer.add_connection's offered QoS: the same few profiles at every
    segment and topic, so each text is emitted once (keyed by the profiles' repr)."""

    _texts: ClassVar[dict[str, str]] = {}

    def dump(self, data: Any, stream: Any) -> None:
        key = repr(data)
        text = self._texts.get(key)
        if text is None:
            text = self._texts[key] = pyyaml.dump(
                data, Dumper=_YamlDumper, default_flow_style=self.default_flow_style,
                sort_keys=False)
        stream.write(text)


@contextlib.contextmanager
def _fast_rosbags_metadata(dumper: type = _LibyamlDumper):
    """Within the block, rosbags' writer emits its YAML (metadata, offered QoS) with libyaml."""
    import rosbags.rosbag2.writer as writer_module

    saved = writer_module.YAML
    writer_module.YAML = dumper
    try:
        yield
    finally:
        writer_module.YAML = saved

class BagError(MfiCommonError):
    """A bag that cannot be written or read as asked; the message says which and why."""


class BagRecoveryWarning(UserWarning):
    """A bag was read only in part, or without its metadata.yaml (mfi_common.bag_repair); the
    message names each damaged file and what was kept."""


def type_for_topic(topic: str) -> str:
    """Message type of one of our topics, given with or without its leading '/'.

    Raises BagError for a topic topics.py does not define (pass 'name:pkg/msg/Type' to the
    recorder for others).
    """
    key = topic.lstrip('/')
    for name, msgtype in TOPIC_TYPES.items():
        if name.lstrip('/') == key:
            return msgtype
    raise BagError(f"topic '{topic}' has no known type; known: {sorted(TOPIC_TYPES)}")


def free_bytes(path: str | Path) -> int:
    """Free bytes on the file system that holds (or will hold) `path`."""
    where = Path(path).absolute()
    while not where.exists() and where != where.parent:
        where = where.parent
    return shutil.disk_usage(where).free


# --------------------------------------------------------------------------------------- types
def msg_dirs(package: str = MSG_PACKAGE) -> list[Path]:
    """Candidate folders with `package`'s .msg files: the installed share dirs of
    AMENT_PREFIX_PATH first, then (our own package only) the source tree."""
    dirs = []
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix:
            dirs.append(Path(prefix) / 'share' / package / 'msg')
    if package == MSG_PACKAGE:
        # this file: ros2_ws/src/mfi_common/mfi_common/bags.py; ours: ros2_ws/src/mfi_msgs/msg
        dirs.append(Path(__file__).resolve().parents[2] / MSG_PACKAGE / 'msg')
    return dirs


def find_msg_dir() -> Path:
    """The first folder of `msg_dirs()` holding .msg files; BagError if there is none."""
    for folder in msg_dirs():
        if folder.is_dir() and any(folder.glob('*.msg')):
            return folder
    raise BagError(f'no {MSG_PACKAGE} .msg files found in {[str(d) for d in msg_dirs()]}')


@lru_cache(maxsize=1)
def make_typestore() -> Any:
    """A Jazzy typestore with our custom types registered from their .msg text: for reading
    bags, which may hold any standard type (a recorder builds :func:`installed_typestore`)."""
    store = get_typestore(Stores.ROS2_JAZZY)
    for path in sorted(find_msg_dir().glob('*.msg')):
        register_installed(store, f'{MSG_PACKAGE}/msg/{path.stem}')
    return store


def installed_typestore(msgtypes: Iterable[str] = ()) -> Any:
    """A typestore of `msgtypes` and the types they nest, each parsed from its installed
    interface definition (:func:`register_installed`): what a recorder writes (definitions and
    RIHS01 hashes equal make_typestore's, tests/core/test_bags.py), for ~20 ms instead of the
    Jazzy store's ~0.2 s import, paid at every recorder start (issue 12)."""
    store = get_typestore(Stores.EMPTY)
    for msgtype in msgtypes:
        register_installed(store, msgtype)
    return store


def register_installed(store: Any, msgtype: str) -> None:
    """Register 'pkg/msg/Type' and every type it nests in `store`, each from the first
    `msg_dirs(pkg)` folder holding its .msg (ours: :func:`find_msg_dir`'s); BagError naming the
    type and the folders searched if one is not found, or the file if it does not parse."""
    pending = [msgtype]
    while pending:
        name = pending.pop()
        if name in store.fielddefs:
            continue
        package, stem = _split_type(name)
        folders = [find_msg_dir()] if package == MSG_PACKAGE else msg_dirs(package)
        path = next((f / f'{stem}.msg' for f in folders if (f / f'{stem}.msg').is_file()), None)
        if path is None:
            raise BagError(f"type '{name}': no interface definition {stem}.msg in "
                           f"{[str(f) for f in folders]}")
        try:
            types = get_types_from_msg(path.read_text(), name)
            store.register(types)
        except (OSError, TypesysError) as err:  # unreadable, unparsable, a clashing definition
            raise BagError(f"type '{name}': {path}: {err}") from None
        for consts_fields in types.values():
            pending.extend(_nested_types(consts_fields[1]))


def _split_type(msgtype: str) -> tuple[str, str]:
    """'pkg/msg/Name' -> (pkg, Name); BagError for another shape."""
    parts = msgtype.split('/')
    if len(parts) != 3 or parts[1] != 'msg' or not all(parts):
        raise BagError(f"type '{msgtype}': expected 'package/msg/Name'")
    return parts[0], parts[2]


def _nested_types(fields: Sequence[Any]) -> list[str]:
    """The named types of a fielddefs field list (direct, or as array/sequence elements)."""
    out = []
    for _, (node, arg) in fields:
        while node in (Nodetype.ARRAY, Nodetype.SEQUENCE):
            (node, arg), _ = arg
        if node == Nodetype.NAME:
            out.append(arg)
    return out


def stamp_offset(msgtype: str, typestore: Any = None) -> int | None:
    """Byte offset of the leading builtin_interfaces/Time in a CDR payload, or None.

    Messages whose first field is a std_msgs/Header (its stamp comes first) or a
    builtin_interfaces/Time (rosgraph_msgs/Clock) carry their sim-time stamp right after the CDR
    encapsulation header, so the recorder reads it without deserializing.
    """
    store = typestore or make_typestore()
    fields = store.fielddefs[msgtype][1]
    if not fields:
        return None
    first_type = fields[0][1][1] if isinstance(fields[0][1][1], str) else None
    if first_type in ('std_msgs/msg/Header', 'builtin_interfaces/msg/Time'):
        return CDR_HEADER_BYTES
    return None


def read_stamp_ns(data: bytes | memoryview, offset: int) -> int:
    """Stamp [ns] of a CDR payload whose builtin_interfaces/Time starts at `offset` bytes."""
    endian = '<' if bytes(data[:2]) == CDR_LE else '>'
    sec, nanosec = struct.unpack_from(endian + 'iI', data, offset)
    return sec * NS_PER_S + nanosec


def qos_dicts(qos: Sequence[Qos]) -> list[dict[str, Any]]:
    """QoS profiles as rosbag2 metadata (version 9) writes them."""
    return dump_qos_v9(list(qos))


# --------------------------------------------------------------------------------------- writer
@dataclass
class _Topic:
    name: str
    msgtype: str
    qos: list[Qos]
    count: int = 0  # messages in closed segments


@dataclass
class _Segment:
    path: Path  # final file path inside the bag
    start_ns: int
    end_ns: int
    count: int
    size: int = 0  # bytes on disk


@dataclass
class _OpenSegment:
    writer: Writer
    conns: dict[str, Any]
    pending: dict[str, int]
    start_ns: int = 2**63 - 1
    end_ns: int = 0
    bytes: int = 0  # message records written (partly still in the writer's memory)

    @property
    def count(self) -> int:
        return sum(self.pending.values())


class BagWriter:
    """rosbag2 writer that survives SIGKILL up to its last flushed segment.

    Messages go to the segment of their timestamp's period on the grid t // split_period_ns. A
    segment is closed (and listed in metadata.yaml) once a message two periods later arrives, so
    messages of another topic that arrive up to one period late still land in their own
    segment; a message older than every open segment goes to the oldest open one. At most two
    segments are open: a SIGKILL loses at most the messages of the last two periods (plus
    whatever `flush()` had not yet closed).

    Parameters
    ----------
    path
        Bag directory to create; it must not exist.
    storage
        'mcap' or 'sqlite3'.
    split_period_ns
        Sim-time length of a segment period [ns]. None: one segment, closed only by `flush()` or
        `close()`.
    typestore
        Typestore with our types (default `make_typestore()`).
    writer_cls
        rosbags Writer class each segment is written with (default FastWriter: the same files,
        cheaper per message; scripts/bench_bag_writer.py compares the two).
    """

    def __init__(
        self,
        path: str | Path,
        storage: str = 'mcap',
        *,
        split_period_ns: int | None = None,
        typestore: Any = None,
        writer_cls: type[Writer] = FastWriter,
    ) -> None:
        if storage not in STORAGES:
            raise BagError(f"storage '{storage}' is not one of {list(STORAGES)}")
        if split_period_ns is not None and split_period_ns <= 0:
            raise BagError(f'split_period_ns = {split_period_ns} must be > 0 (or None)')
        self.path = Path(path)
        if self.path.exists():
            raise BagError(
                f"output '{self.path}' exists already; rosbag2 bags are never "
                'overwritten: choose a new directory'
            )
        self.storage = storage
        self.split_period_ns = split_period_ns
        self.typestore = typestore or make_typestore()
        self._writer_cls = writer_cls
        self.topics: dict[str, _Topic] = {}
        self.segments: list[_Segment] = []
        self._segment_yaml: list[tuple[str, str]] = []  # emitted list entries, per segment
        self._topic_texts = _TopicEntryTexts('  ')  # emitted topic entries, under the key
        self._open: dict[int, _OpenSegment] = {}  # grid period -> open segment
        self._oldest_open = 0  # min(self._open) while any is open
        self._open_bytes = 0  # sum of the open segments' `bytes`
        self._opened = 0  # segments opened so far (names the temporary folders)
        self._closed = False
        self._definitions: dict[str, tuple[str, str]] = {}
        self._closed_bytes = 0  # closed segment files
        self._metadata_bytes = 0
        self._segment_overhead = 0  # largest file size less message records of a segment
        self.path.mkdir(parents=True)
        self._write_metadata()  # an empty but valid bag from the start

    # -- public API
    def add_topic(self, topic: str, msgtype: str, qos: Sequence[Qos] = ()) -> None:
        """Declare a topic (before or between writes); raises BagError for an unknown type."""
        if msgtype not in self.typestore.fielddefs:
            raise BagError(f"topic '{topic}': type '{msgtype}' is not in the typestore")
        if topic in self.topics:
            raise BagError(f"topic '{topic}' added twice")
        self.topics[topic] = _Topic(topic, msgtype, list(qos))
        for seg in self._open.values():
            self._add_connection(seg, self.topics[topic])

    def write(self, topic: str, timestamp_ns: int, data: bytes | memoryview) -> None:
        """Write one serialized (CDR) message with its bag timestamp [ns]."""
        if self._closed:
            raise BagError(f'bag {self.path} is closed')
        if topic not in self.topics:
            raise BagError(f"topic '{topic}' was not added")
        grid = 0 if self.split_period_ns is None else timestamp_ns // self.split_period_ns
        if self._open:
            oldest = self._oldest_open
            if grid < oldest:
                grid = oldest  # too late for its own segment: the oldest open
            elif grid - 2 >= oldest:
                for old in sorted(g for g in self._open if g <= grid - 2):
                    self._close_segment(old)
        seg = self._open.get(grid)
        if seg is None:
            seg = self._open[grid] = self._open_segment()
            self._oldest_open = min(self._open)
        seg.writer.write(seg.conns[topic], timestamp_ns, data)
        seg.pending[topic] += 1
        size = bag_storage.payload_bytes(data) + MESSAGE_RECORD_BYTES
        seg.bytes += size
        self._open_bytes += size
        if timestamp_ns < seg.start_ns:
            seg.start_ns = timestamp_ns
        if timestamp_ns > seg.end_ns:
            seg.end_ns = timestamp_ns

    @property
    def size_bytes(self) -> int:
        """Bytes of the bag: its closed segment files, metadata.yaml and, for each open segment,
        its message records (on disk or still buffered) plus what closing a segment has added so
        far (definitions, index, summary). O(1): the recorder checks it per message."""
        return (self._closed_bytes + self._metadata_bytes + self._open_bytes
                + len(self._open) * self._segment_overhead)

    @property
    def pending_count(self) -> int:
        """Messages in open segments (lost if the process is killed now)."""
        return sum(seg.count for seg in self._open.values())

    def counts(self) -> dict[str, int]:
        """Messages written per topic (closed and open segments)."""
        return {
            name: t.count + sum(seg.pending.get(name, 0) for seg in self._open.values())
            for name, t in self.topics.items()
        }

    def flush(self) -> None:
        """Close every open segment and list it in metadata.yaml."""
        for grid in sorted(self._open):
            self._close_segment(grid)

    def close(self) -> None:
        """Flush and finish; idempotent. Every written message is in the bag afterwards."""
        if self._closed:
            return
        self.flush()
        self._closed = True
        self._write_metadata()

    # -- internals
    def _open_segment(self) -> _OpenSegment:
        tmp = self.path / f'.open_segment_{self._opened}'
        self._opened += 1
        if tmp.exists():
            shutil.rmtree(tmp)
        writer = self._writer_cls(tmp, version=BAG_VERSION,
                                  storage_plugin=STORAGES[self.storage])
        writer.open()
        seg = _OpenSegment(writer, {}, {})
        for topic in self.topics.values():
            self._add_connection(seg, topic)
        return seg

    def _add_connection(self, seg: _OpenSegment, topic: _Topic) -> None:
        # The definition and hash once per type, not per segment (generating them took ~9 ms per
        # topic and segment, docs/performance.md).
        msgdef, rihs01 = self._definition(topic.msgtype)
        with _fast_rosbags_metadata(_QosDumper):
            seg.conns[topic.name] = seg.writer.add_connection(
                topic.name, topic.msgtype, msgdef=msgdef, rihs01=rihs01,
                offered_qos_profiles=topic.qos)
        seg.pending[topic.name] = 0

    def _close_segment(self, grid: int) -> None:
        seg = self._open.pop(grid)
        self._open_bytes -= seg.bytes
        if self._open:
            self._oldest_open = min(self._open)
        writer = seg.writer
        with _fast_rosbags_metadata(_SegmentCloseDumper):
            writer.close()
        if seg.count:
            index = len(self.segments)
            suffix = STORAGE_SUFFIX[self.storage]
            final = self.path / f'{self.path.name}_{index}{suffix}'
            os.replace(writer.path / f'{writer.path.name}{suffix}', final)
            self.segments.append(_Segment(final, seg.start_ns, seg.end_ns, seg.count,
                                          final.stat().st_size))
            self._closed_bytes += self.segments[-1].size
            self._segment_overhead = max(self._segment_overhead,
                                         self.segments[-1].size - seg.bytes)
            for name, n in seg.pending.items():
                self.topics[name].count += n
        shutil.rmtree(writer.path, ignore_errors=True)
        if seg.count:
            self._write_metadata()

    def _definition(self, msgtype: str) -> tuple[str, str]:
        """(message definition text, RIHS01 hash) of a type, computed once."""
        if msgtype not in self._definitions:
            msgdef, _ = self.typestore.generate_msgdef(msgtype, ros_version=2)
            self._definitions[msgtype] = (msgdef, self.typestore.hash_rihs01(msgtype))
        return self._definitions[msgtype]

    def _type_hash(self, msgtype: str) -> str:
        return self._definition(msgtype)[1]

    def _metadata(self, lists: bool = True) -> dict[str, Any]:
        """The bag's metadata.yaml document (rosbag2 version 9) as it stands; without `lists`,
        the two per-segment lists and the topic list are left empty (for :meth:`_metadata_text`,
        which keeps their emitted entries)."""
        return metadata_document(
            self.storage, list(self.topics.values()), self.segments, self._type_hash,
            {'writer': 'mfi_common.bags.BagWriter', 'closed': 'true' if self._closed else 'false'},
            lists=lists)

    def _metadata_text(self) -> str:
        """metadata.yaml, with each segment's two list entries emitted once and kept.

        It is rewritten at every closed segment, and the lists grow by one entry per segment:
        emitting them whole each time made a long recording quadratic (an hour at real time is
        ~7,000 segments). The rest of the document is small and emitted afresh.
        """
        if not self.segments:
            return _yaml_text(self._metadata())
        doc = self._metadata(lists=False)
        info = doc['rosbag2_bagfile_information']
        for seg in self.segments[len(self._segment_yaml):]:
            # Block lists under a key at indent 2: items at indent 2, their bodies at 4.
            self._segment_yaml.append((
                _indent(_yaml_text([seg.path.name])),
                _indent(_yaml_text([_file_entry(seg)])),
            ))
        info['relative_file_paths'] = _PATHS_SLOT
        info['files'] = _FILES_SLOT
        topic_list = list(self.topics.values())
        if topic_list:  # each topic's entry emitted once, its count put in at every close
            info['topics_with_message_count'] = _TOPICS_SLOT
        text = _yaml_text(doc)
        paths = ''.join(p for p, _ in self._segment_yaml)
        files = ''.join(f for _, f in self._segment_yaml)
        text = (text.replace(f'  relative_file_paths: {_PATHS_SLOT}\n',
                             f'  relative_file_paths:\n{paths}')
                .replace(f'  files: {_FILES_SLOT}\n', f'  files:\n{files}'))
        if not topic_list:
            return text
        entries = ''.join(self._topic_texts.text(
            t.name, lambda t=t: _topic_entry(t, self._type_hash, None)['topic_metadata'], t.count)
            for t in topic_list)
        return text.replace(f'  topics_with_message_count: {_TOPICS_SLOT}\n',
                            f'  topics_with_message_count:\n{entries}')

    def _write_metadata(self) -> None:
        text = self._metadata_text()
        write_metadata(self.path, text)
        self._metadata_bytes = len(text.encode())


def metadata_document(storage: str, topic_list: Sequence[_Topic], segs: Sequence[_Segment],
                      type_hash: Any, custom: dict[str, str],
                      lists: bool = True) -> dict[str, Any]:
    """A metadata.yaml document (rosbag2 version 9) of `topic_list` in segments `segs`;
    `type_hash(msgtype)` gives each type's RIHS01 hash. Without `lists` the three lists that grow
    or repeat (file paths, files, topics) are left empty (the writer emits their entries once)."""
    count = sum(s.count for s in segs)
    start = min((s.start_ns for s in segs), default=0)
    end = max((s.end_ns for s in segs), default=0)
    info = {
        'version': BAG_VERSION,
        'storage_identifier': storage,
        'relative_file_paths': [s.path.name for s in segs] if lists else [],
        'duration': {'nanoseconds': max(0, end - start)},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': count,
        'topics_with_message_count': ([_topic_entry(t, type_hash, t.count) for t in topic_list]
                                      if lists else []),
        'compression_format': '',
        'compression_mode': '',
        'files': [_file_entry(s) for s in segs] if lists else [],
        'custom_data': dict(custom),
        'ros_distro': 'rosbags',
    }
    return {'rosbag2_bagfile_information': info}


def _topic_entry(t: _Topic, type_hash: Any, count: Any) -> dict[str, Any]:
    """One topics_with_message_count entry of the metadata."""
    return {
        'topic_metadata': {
            'name': t.name,
            'type': t.msgtype,
            'serialization_format': 'cdr',
            'offered_qos_profiles': qos_dicts(t.qos),
            'type_description_hash': type_hash(t.msgtype),
        },
        'message_count': count,
    }


def write_metadata(path: Path, text: str) -> None:
    """Write metadata.yaml text into bag folder `path` atomically (a reader never sees half).

    No fsync: what a killed process wrote stays in the page cache, and the bag's guarantee is
    against a stopped or killed recorder, not a lost machine (its segment files are not synced
    either). It took a few ms of wall time per segment, in a composed graph every node's."""
    tmp = path / 'metadata.yaml.tmp'
    tmp.write_text(text, encoding='utf8')
    os.replace(tmp, path / 'metadata.yaml')


#: Placeholders of the two growing lists in the emitted metadata (plain YAML scalars).
_PATHS_SLOT, _FILES_SLOT = 'MFI_RELATIVE_FILE_PATHS', 'MFI_FILES'
#: Placeholders of the topic list and of one topic's message count (plain YAML scalars).
_TOPICS_SLOT, _COUNT_SLOT = 'MFI_TOPICS', 'MFI_MESSAGE_COUNT'


def _yaml_text(data: Any) -> str:
    # libyaml's emitter: this runs once per closed segment, on the recorder's hot path, and
    # ruamel's pure-Python one took most of the recorder's CPU (docs/performance.md).
    return pyyaml.dump(data, Dumper=_YamlDumper, default_flow_style=False, sort_keys=False)


def _indent(text: str, prefix: str = '  ') -> str:
    return ''.join(prefix + line for line in text.splitlines(keepends=True))


def _file_entry(seg: _Segment) -> dict[str, Any]:
    return {
        'path': seg.path.name,
        'starting_time': {'nanoseconds_since_epoch': seg.start_ns},
        'duration': {'nanoseconds': seg.end_ns - seg.start_ns},
        'message_count': seg.count,
    }


# --------------------------------------------------------------------------------------- reading
@dataclass(frozen=True)
class TopicSummary:
    """One topic of a bag."""

    name: str
    msgtype: str
    count: int
    serialization_format: str
    qos: list[dict[str, Any]] = field(default_factory=list)


@dataclass(frozen=True)
class BagSummary:
    """What `ros2 bag info` prints. Times in ns (bag timestamps: sim time for our recordings)."""

    path: Path
    storage_id: str
    files: list[str]
    size_bytes: int
    start_ns: int
    end_ns: int
    message_count: int
    topics: list[TopicSummary]

    @property
    def duration_ns(self) -> int:
        return max(0, self.end_ns - self.start_ns)


def _metadata(path: Path) -> dict[str, Any]:
    meta = path / 'metadata.yaml'
    if not meta.is_file():
        raise BagError(f'{path} is not a rosbag2 directory (no metadata.yaml)')
    return YAML(typ='safe').load(meta.read_text())['rosbag2_bagfile_information']


class _RepairedReader(Reader):
    """A Reader of a repaired copy (mfi_common.bag_repair) that removes the copy on close."""

    def __init__(self, path: Path, scratch: Path, source: Path) -> None:
        super().__init__(path)
        self.scratch, self.source = scratch, source

    def close(self) -> None:
        try:
            super().close()
        finally:
            shutil.rmtree(self.scratch, ignore_errors=True)


def open_reader(path: str | Path) -> Reader:
    """An opened rosbags Reader of bag `path` (close it).

    A bag that does not open as it is (no metadata.yaml, an .mcap segment cut mid-file, a
    listed segment missing) is read as far as it goes from a repaired copy in a temporary folder
    (mfi_common.bag_repair), with a BagRecoveryWarning naming each damaged file and what was
    kept. BagError, naming the bag, if nothing of it can be read.
    """
    path = Path(path)
    if not path.is_dir():
        raise BagError(f'{path}: no such bag directory (a rosbag2 bag is a folder of '
                       'metadata.yaml and segment files)')
    try:
        _metadata(path)
        reader = Reader(path)
        reader.open()
        return reader
    except Exception as err:  # any failure to open: try the repair, else report both
        first = err
    from . import bag_repair

    scratch = Path(tempfile.mkdtemp(prefix='mfi_bag_'))
    try:
        notes = bag_repair.repair(path, scratch / path.name, link=True)
        reader = _RepairedReader(scratch / path.name, scratch, path)
        reader.open()
    except BagError as err:
        shutil.rmtree(scratch, ignore_errors=True)
        if not (path / 'metadata.yaml').is_file():
            raise BagError(f'cannot open bag {err}') from None
        raise BagError(f'cannot open bag {path}: {first}; nothing could be salvaged: {err}'
                       ) from None
    except BaseException:
        shutil.rmtree(scratch, ignore_errors=True)
        raise
    warnings.warn(BagRecoveryWarning(
        f'bag {path} does not open as it is, read from a repaired copy: '
        f'{"; ".join(notes) or first}. To keep one: scripts/bag.py reindex {path} <new folder>'),
        stacklevel=2)
    return reader


def bag_summary(path: str | Path) -> BagSummary:
    """Summary of a bag: storage, files, times, counts per topic, types and offered QoS (of the
    readable part of a damaged bag, see `open_reader`)."""
    path = Path(path)
    reader = open_reader(path)
    try:
        meta = _metadata(Path(reader.path))
        topic_list = [
            TopicSummary(
                c.topic,
                c.msgtype,
                c.msgcount,
                c.ext.serialization_format,
                qos_dicts(c.ext.offered_qos_profiles),
            )
            for c in reader.connections
        ]
        count = reader.message_count
        start = reader.start_time if count else 0
        # rosbags reports end as last timestamp + 1 ns (an exclusive bound); show the last stamp.
        end = reader.end_time - 1 if count else 0
        files = list(meta.get('relative_file_paths', []))
        size = sum((reader.path / f).stat().st_size for f in files
                   if (reader.path / f).exists())
    finally:
        reader.close()
    return BagSummary(path, meta['storage_identifier'], files, size, start, end, count, topic_list)


def _format_time(ns: int) -> str:
    stamp = datetime.fromtimestamp(ns / NS_PER_S, tz=UTC)
    return f'{stamp:%b %d %Y %H:%M:%S}.{ns % NS_PER_S:09d} ({ns // NS_PER_S}.{ns % NS_PER_S:09d})'


def _format_size(size: int) -> str:
    value = float(size)
    for unit in ('B', 'KiB', 'MiB', 'GiB'):
        if value < 1024 or unit == 'GiB':
            return f'{value:.1f} {unit}'
        value /= 1024
    return f'{value:.1f} GiB'  # pragma: no cover


#: More segment files than this are shown as first, count, last.
MAX_FILES_LISTED = 4


def format_summary(summary: BagSummary) -> str:
    """`ros2 bag info`-like text of a BagSummary."""
    label = 19  # width of the label column, as ros2 bag info aligns it
    files = summary.files or ['(none)']
    if len(files) > MAX_FILES_LISTED:
        files = [files[0], f'... ({len(files) - 2} more segments)', files[-1]]
    lines = [
        f'{"Files:":<{label}}' + ('\n' + ' ' * label).join(files),
        f'{"Bag size:":<{label}}{_format_size(summary.size_bytes)}',
        f'{"Storage id:":<{label}}{summary.storage_id}',
        f'{"Duration:":<{label}}{summary.duration_ns / NS_PER_S:.9f}s',
        f'{"Start:":<{label}}{_format_time(summary.start_ns)}',
        f'{"End:":<{label}}{_format_time(summary.end_ns)}',
        f'{"Messages:":<{label}}{summary.message_count}',
    ]
    head = f'{"Topic information:":<{label}}'
    for i, t in enumerate(summary.topics):
        prefix = head if i == 0 else ' ' * label
        lines.append(
            f'{prefix}Topic: {t.name} | Type: {t.msgtype} | Count: {t.count} | '
            f'Serialization Format: {t.serialization_format}'
        )
        for q in t.qos:
            lines.append(
                ' ' * (label + 4)
                + 'QoS: '
                + ', '.join(
                    f'{k}={_qos_value(v)}'
                    for k, v in q.items()
                    if k in ('history', 'depth', 'reliability', 'durability')
                )
            )
    if not summary.topics:
        lines.append(head + '(none)')
    return '\n'.join(lines)


def _qos_value(value: Any) -> str:
    return str(value)


def read_messages(
    path: str | Path,
    topic_names: Iterable[str] | None = None,
) -> dict[str, list[tuple[int, Any]]]:
    """Deserialize a bag into {topic: [(bag timestamp ns, message), ...]} in bag order.

    `topic_names` None reads every topic; a requested topic missing from the bag is a BagError.
    """
    store = make_typestore()
    reader = open_reader(path)
    try:
        by_topic = {c.topic: c for c in reader.connections}
        wanted = list(by_topic) if topic_names is None else list(topic_names)
        missing = [t for t in wanted if t not in by_topic]
        if missing:
            raise BagError(f'topics {missing} not in bag {path}; it has {sorted(by_topic)}')
        conns = [c for c in reader.connections if c.topic in wanted]
        out: dict[str, list[tuple[int, Any]]] = {t: [] for t in wanted}
        for conn, stamp, raw in reader.messages(connections=conns):
            out[conn.topic].append((stamp, store.deserialize_cdr(raw, conn.msgtype)))
    finally:
        reader.close()
    for items in out.values():
        items.sort(key=lambda item: item[0])  # segments are in order; stable within a stamp
    return out


def read_raw(path: str | Path, topic_names: Iterable[str]) -> dict[str, list[tuple[int, bytes]]]:
    """Like `read_messages` but the CDR payloads, not deserialized."""
    reader = open_reader(path)
    try:
        by_topic = {c.topic: c for c in reader.connections}
        wanted = list(topic_names)
        missing = [t for t in wanted if t not in by_topic]
        if missing:
            raise BagError(f'topics {missing} not in bag {path}; it has {sorted(by_topic)}')
        out: dict[str, list[tuple[int, bytes]]] = {t: [] for t in wanted}
        conns = [by_topic[t] for t in wanted]
        for conn, stamp, raw in reader.messages(connections=conns):
            out[conn.topic].append((stamp, bytes(raw)))
    finally:
        reader.close()
    return out


# --------------------------------------------------------------------------------------- export
def flatten(msg: Any, prefix: str = '') -> dict[str, Any]:
    """Flatten a (rosbags) message into {'a.b.c': scalar}; arrays expand to 'name.0', 'name.1'."""
    out: dict[str, Any] = {}
    if dataclasses.is_dataclass(msg):
        for name in (f.name for f in dataclasses.fields(msg) if not f.name.startswith('__')):
            out.update(flatten(getattr(msg, name), f'{prefix}{name}.'))
        return out
    key = prefix[:-1]
    if isinstance(msg, (np.ndarray, list, tuple)):
        for i, item in enumerate(msg):
            out.update(flatten(item, f'{key}.{i}.'))
        return out
    if isinstance(msg, np.generic):
        msg = msg.item()
    out[key] = msg
    return out


def export_columns(path: str | Path, topic: str) -> dict[str, np.ndarray]:
    """One topic as columns: 'timestamp_ns' (bag time) then every flattened field.

    Numeric columns are float64 (int64 where every value is an integer), missing entries of a
    variable-length array are NaN; text columns are str arrays.
    """
    rows = [
        {'timestamp_ns': stamp, **flatten(msg)}
        for stamp, msg in read_messages(path, [topic])[topic]
    ]
    names: dict[str, None] = {}
    for row in rows:
        names.update(dict.fromkeys(row))
    columns: dict[str, np.ndarray] = {}
    for name in names:
        values = [row.get(name) for row in rows]
        present = [v for v in values if v is not None]
        if present and all(isinstance(v, str) for v in present):
            columns[name] = np.array(['' if v is None else v for v in values], dtype=str)
        elif all(v is not None for v in values) and all(
            isinstance(v, (int, bool)) for v in values
        ):
            columns[name] = np.array(values, dtype=np.int64)
        else:
            columns[name] = np.array([math.nan if v is None else float(v) for v in values])
    return columns


def write_csv(columns: Mapping[str, np.ndarray], out: str | Path) -> None:
    """Columns to a CSV file with a header row (floats with repr precision)."""
    names = list(columns)
    n = len(next(iter(columns.values()))) if columns else 0
    with open(out, 'w', newline='', encoding='utf8') as handle:
        writer = csv.writer(handle)
        writer.writerow(names)
        for i in range(n):
            writer.writerow(
                [
                    repr(float(columns[c][i])) if columns[c].dtype.kind == 'f' else columns[c][i]
                    for c in names
                ]
            )


def write_npz(columns: Mapping[str, np.ndarray], out: str | Path) -> None:
    """Columns to a .npz archive, one array per column name."""
    np.savez(out, **dict(columns))
