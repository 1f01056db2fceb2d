"""rosbags' rosbag2 writer with a cheaper per-message write; the files are byte for byte the same.

Why (issue 12 items 4 and 6): the recorder writes about 11 messages a wingbeat, and rosbags'
MCAP storage writer builds each message record from a fresh BytesIO and six small writes, while
its `Writer.write` looks the connection up in a list by dataclass equality (every field compared,
once per connection before it). Together ~20 us per message on this machine, about a tenth of a
composed graph's CPU. `FastWriter.write` keeps the bookkeeping `Writer.close` needs (counts,
first and last timestamps) and `FastMcapWriter.write` packs the record's header with one struct:
the same bytes in the same order (tests/core/test_bag_storage.py compares whole files).

The same for each segment the recorder opens and closes (every `flush_period_s` of sim time):
McapWriter's constructor looks rosbags' version up in the installed distributions (~1.4 ms; cached
here while a writer opens), and its `close_chunk` writes the chunk's message index with two calls
per message (~1.3 ms per segment; here one pack per channel). Connections, schemas, the summary
and the footer are rosbags' own code.
"""

from __future__ import annotations

import contextlib
import functools
import importlib.metadata
import itertools
import struct
from collections import defaultdict
from collections.abc import Iterator, Mapping
from io import BytesIO
from typing import TYPE_CHECKING, ClassVar

from rosbags.interfaces import Connection
from rosbags.rosbag2 import CompressionMode, StoragePlugin, Writer, storage_mcap
from rosbags.rosbag2.storage_mcap import McapWriter, PendingChunk
from rosbags.rosbag2.writer import WriterError

if TYPE_CHECKING:
    from rosbags.rosbag2.writer import StorageWriter

#: MCAP opcode of a Message record (MCAP specification, "Message").
MCAP_MESSAGE_OPCODE = 0x05
#: An MCAP Message record before its payload: opcode (uint8), record length (uint64), then the
#: record: channel id (uint16), sequence (uint32), log time and publish time (uint64 ns each);
#: little endian, no padding.
_MESSAGE_HEAD = struct.Struct('<BQHIQQ')
#: MCAP record header: opcode (uint8), record length (uint64).
_RECORD_HEAD = struct.Struct('<BQ')
#: Bytes a Message record adds to its payload (opcode, length, then the fields below: 31).
MESSAGE_RECORD_BYTES = _MESSAGE_HEAD.size
#: Record length less the payload [bytes]: channel id, sequence, log and publish times.
_MESSAGE_FIELDS_BYTES = _MESSAGE_HEAD.size - _RECORD_HEAD.size
#: MCAP opcodes of the Chunk and Message Index records.
MCAP_CHUNK_OPCODE, MCAP_MESSAGE_INDEX_OPCODE = 0x06, 0x07
#: Chunk record before its compression name: start and end times, uncompressed size (uint64),
#: CRC (uint32, 0: none, as rosbags writes).
_CHUNK_HEAD = struct.Struct('<QQQI')
#: Message Index record before its entries: channel id (uint16), entries' length (uint32).
_INDEX_HEAD = struct.Struct('<HI')
#: One Message Index entry: log time, offset in the chunk (uint64 each).
_INDEX_ENTRY_BYTES = struct.calcsize('<QQ')
#: Chunk Index record, fixed part: start, end, chunk start offset, chunk length (uint64 each).
_CHUNK_INDEX_HEAD = struct.Struct('<QQQQ')
#: One Chunk Index entry: channel id (uint16), offset of its Message Index record (uint64).
_CHUNK_INDEX_ENTRY = struct.Struct('<HQ')
#: Chunk Index record's tail: compressed and uncompressed sizes (uint64 each).
_CHUNK_SIZES = struct.Struct('<QQ')
#: A chunk is closed once it holds more than this [bytes] (rosbags' McapWriter: 2**20).
CHUNK_BYTES = 2**20


def payload_bytes(data: bytes | memoryview) -> int:
    """A payload's length in bytes (a memoryview's len counts its items, which may be wider)."""
    return data.nbytes if isinstance(data, memoryview) else len(data)


class FastMcapWriter(McapWriter):
    """McapWriter whose `write` emits each Message record with one packed header."""

    def write(self, connection: Connection, timestamp: int, data: bytes | memoryview) -> None:
        """Write one message (as McapWriter.write: sequence 0, log time = publish time)."""
        size = payload_bytes(data)
        if timestamp < self.message_start_time:
            self.message_start_time = timestamp
        if timestamp > self.message_end_time:
            self.message_end_time = timestamp
        cid = connection.id
        self.channel_stats[cid] += 1
        chunk = self.chunk
        if timestamp < chunk.message_start_time:
            chunk.message_start_time = timestamp
        if timestamp > chunk.message_end_time:
            chunk.message_end_time = timestamp
        bio = chunk.bio
        chunk.msgs[cid].append((timestamp, bio.tell()))
        bio.write(_MESSAGE_HEAD.pack(MCAP_MESSAGE_OPCODE, _MESSAGE_FIELDS_BYTES + size, cid,
                                     0, timestamp, timestamp))
        bio.write(data)
        if bio.tell() > CHUNK_BYTES:
            self.close_chunk()

    def close_chunk(self) -> None:
        """Close the pending chunk (as McapWriter.close_chunk: Chunk record, one Message Index
        record per channel, the Chunk Index kept for the summary)."""
        chunk = self.chunk
        body = chunk.bio.getvalue()
        compressed = self.compressor(body)
        name = self.compression.encode()
        head = _CHUNK_HEAD.pack(chunk.message_start_time, chunk.message_end_time, len(body), 0)
        rec = b''.join((head, len(name).to_bytes(4, 'little'), name,
                        len(compressed).to_bytes(8, 'little')))
        out = self.bio
        chunk_start = out.tell()
        out.write(_RECORD_HEAD.pack(MCAP_CHUNK_OPCODE, len(rec) + len(compressed)))
        out.write(rec)
        out.write(compressed)
        chunk_end = out.tell()

        offsets: list[tuple[int, int]] = []
        for cid, msgs in chunk.msgs.items():
            offsets.append((cid, out.tell()))
            entries = struct.pack(f'<{2 * len(msgs)}Q', *itertools.chain.from_iterable(msgs))
            index = _INDEX_HEAD.pack(cid, len(msgs) * _INDEX_ENTRY_BYTES) + entries
            out.write(_RECORD_HEAD.pack(MCAP_MESSAGE_INDEX_OPCODE, len(index)))
            out.write(index)

        summary = BytesIO()
        summary.write(_CHUNK_INDEX_HEAD.pack(chunk.message_start_time, chunk.message_end_time,
                                             chunk_start, chunk_end - chunk_start))
        summary.write((len(offsets) * _CHUNK_INDEX_ENTRY.size).to_bytes(4, 'little'))
        for cid, offset in offsets:
            summary.write(_CHUNK_INDEX_ENTRY.pack(cid, offset))
        summary.write((out.tell() - chunk_end).to_bytes(8, 'little'))
        summary.write(len(name).to_bytes(4, 'little'))
        summary.write(name)
        summary.write(_CHUNK_SIZES.pack(len(compressed), len(body)))
        self.chunks.append(summary)

        self.chunk = PendingChunk(storage_mcap.MAXSIZE, 0, BytesIO(), defaultdict(list))


@contextlib.contextmanager
def _cached_version() -> Iterator[None]:
    """rosbags' storage_mcap with a cached importlib.metadata.version (McapWriter's constructor
    writes rosbags' version into each file's header)."""
    looked_up = storage_mcap.version
    storage_mcap.version = _version
    try:
        yield
    finally:
        storage_mcap.version = looked_up


#: importlib.metadata.version, cached (a distribution's version does not change while we run).
_version = functools.cache(importlib.metadata.version)


class FastWriter(Writer):
    """rosbags' Writer with FastMcapWriter as its MCAP storage and a per-message `write` that
    checks the connection by identity (one this writer's `add_connection` returned)."""

    STORAGE_PLUGINS: ClassVar[Mapping[StoragePlugin, type[StorageWriter]]] = {
        **Writer.STORAGE_PLUGINS, StoragePlugin.MCAP: FastMcapWriter}

    def open(self) -> None:
        """As Writer.open, with rosbags' version looked up once per process."""
        with _cached_version():
            super().open()

    def write(self, connection: Connection, timestamp: int, data: bytes | memoryview) -> None:
        """Write one serialized message (as Writer.write)."""
        storage = self.storage
        if not storage:
            raise WriterError('Bag was not opened.')
        known = self.connections
        if not (0 < connection.id <= len(known) and known[connection.id - 1] is connection):
            raise WriterError(f'Tried to write to unknown connection {connection!r}.')
        if self.compression_mode == CompressionMode.MESSAGE:
            super().write(connection, timestamp, data)  # compresses each message first
            return
        storage.write(connection, timestamp, data)
        self.counts[connection.id] += 1
        if timestamp < self.min_timestamp:
            self.min_timestamp = timestamp
        if timestamp > self.max_timestamp:
            self.max_timestamp = timestamp
