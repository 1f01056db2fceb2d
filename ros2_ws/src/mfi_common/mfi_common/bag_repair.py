"""Damaged bags read as far as they go, as rosbag2 users expect from `ros2 bag reindex` (a bag
without metadata.yaml) and `mcap recover` (an .mcap cut mid-file). ROS-free.

`repair(bag, out)` writes a readable copy of a bag into a new folder: every segment file that
opens as it is is linked (or copied), an .mcap segment that does not (no footer: the writer was
killed, the disk filled, the copy was cut) is rewritten from its complete chunks, a segment that
cannot be read at all is left out, and metadata.yaml is rebuilt from the segments. It returns one
note per problem, each naming its file. mfi_common.bags.open_reader does this in a temporary
folder when a bag does not open, and warns (bags.BagRecoveryWarning) with those notes;
scripts/bag.py `reindex` does it into a folder of the user's choice.

MCAP layout read here (mcap.dev/spec): magic, then records of (opcode u8, length u64, body);
a Chunk (0x06) holds Schema (0x03), Channel (0x04) and Message (0x05) records, possibly
compressed. Only whole records count: the first record cut short ends the salvage.
"""

from __future__ import annotations

import mmap
import re
import shutil
import struct
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
from typing import Any

from rosbags.interfaces import Qos
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.rosbag2.errors import ReaderError
from rosbags.rosbag2.storage_mcap import decompress, get_qos, read_bytes, read_string
from ruamel.yaml import YAML

from .bags import (
    BAG_VERSION,
    STORAGE_SUFFIX,
    STORAGES,
    BagError,
    _fast_rosbags_metadata,
    _Segment,
    _Topic,
    _yaml_text,
    make_typestore,
    metadata_document,
    write_metadata,
)

MCAP_MAGIC = b'\x89MCAP0\r\n'
OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK = 0x03, 0x04, 0x05, 0x06
#: Records that end the data section (Data End, Footer): nothing after them holds messages.
OPS_DATA_END = (0x0F, 0x02)
#: Bytes of a record's opcode and length fields.
RECORD_HEAD = struct.Struct('<BQ')
#: A chunk's fixed fields: message start and end time, uncompressed size, CRC32.
CHUNK_HEAD = struct.Struct('<QQQI')
#: A message's fixed fields: channel id, sequence, log time, publish time.
MESSAGE_HEAD = struct.Struct('<HIQQ')
#: Segment files name their index last, as rosbag2 splits them: <bag>_<i>.mcap.
SEGMENT_INDEX = re.compile(r'_(\d+)$')
#: How the repaired copy's metadata names its writer.
REPAIRED_BY = 'mfi_common.bag_repair'


@dataclass
class Salvage:
    """What could be read of one .mcap file."""

    schemas: dict[int, tuple[str, str]] = field(default_factory=dict)  # id: (msgtype, msgdef)
    channels: dict[int, tuple[int, str, list[Qos]]] = field(default_factory=dict)
    messages: list[tuple[int, int, bytes]] = field(default_factory=list)  # (channel, ns, data)
    chunks: int = 0  # complete chunks read
    cut_at: int | None = None  # byte offset of the first incomplete record, if any


def _records(data: Any, pos: int, end: int):
    """(opcode, body) of every whole record in data[pos:end]; stops at the first cut one,
    returning its offset (None if all were whole)."""
    while pos < end:
        if pos + RECORD_HEAD.size > end:
            return pos
        op, length = RECORD_HEAD.unpack_from(data, pos)
        body = pos + RECORD_HEAD.size
        if body + length > end:
            return pos
        yield op, data[body:body + length]
        pos = body + length
    return None


def _read_records(records, out: Salvage, inner: bool) -> int | None:
    """Fill `out` from a record stream; the offset where it was cut (None if whole)."""
    try:
        while True:
            op, body = next(records)
            if op in OPS_DATA_END and not inner:
                return None
            if op == OP_SCHEMA:
                rec = BytesIO(body)
                (sid,) = struct.unpack('<H', rec.read(2))
                name, _encoding, text = read_string(rec), read_string(rec), read_string(rec)
                out.schemas[sid] = (name, text)
            elif op == OP_CHANNEL:
                rec = BytesIO(body)
                cid, sid = struct.unpack('<HH', rec.read(4))
                topic, _encoding = read_string(rec), read_string(rec)
                out.channels[cid] = (sid, topic, get_qos(read_bytes(rec)))
            elif op == OP_MESSAGE:
                cid, _seq, log_time, _pub = MESSAGE_HEAD.unpack_from(body, 0)
                out.messages.append((cid, log_time, bytes(body[MESSAGE_HEAD.size:])))
            elif op == OP_CHUNK and not inner:
                _start, _end, size, crc = CHUNK_HEAD.unpack_from(body, 0)
                rec = BytesIO(body[CHUNK_HEAD.size:])
                compression = read_string(rec)
                (compressed,) = struct.unpack('<Q', rec.read(8))
                raw = decompress(rec.read(compressed), compression, size, crc)
                _read_records(_records(raw, 0, len(raw)), out, inner=True)
                out.chunks += 1
    except StopIteration as stop:
        return stop.value


def salvage_mcap(path: Path) -> Salvage:
    """Every schema, channel and message of the complete records of an .mcap file."""
    out = Salvage()
    with open(path, 'rb') as f:
        size = f.seek(0, 2)
        if size < len(MCAP_MAGIC):
            out.cut_at = 0
            return out
        with mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as data:
            if data[:len(MCAP_MAGIC)] != MCAP_MAGIC:
                raise BagError(f'{path}: not an MCAP file (its magic bytes are wrong)')
            out.cut_at = _read_records(_records(data, len(MCAP_MAGIC), size), out, inner=False)
    return out


def _write_salvage(salvage: Salvage, dest: Path, hashes: dict[str, str]) -> int:
    """Write the salvaged messages as a complete .mcap file `dest`; return their count."""
    tmp = dest.parent / f'.repair_{dest.stem}'
    shutil.rmtree(tmp, ignore_errors=True)
    writer = Writer(tmp, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    conns = {}
    with _fast_rosbags_metadata():
        for cid, (sid, topic, qos) in sorted(salvage.channels.items()):
            if sid not in salvage.schemas:
                continue  # schemaless: no type to read it as
            msgtype, msgdef = salvage.schemas[sid]
            conns[cid] = writer.add_connection(topic, msgtype, msgdef=msgdef,
                                               rihs01=_type_hash(msgtype, hashes, dest),
                                               offered_qos_profiles=qos)
        kept = 0
        for cid, stamp, data in salvage.messages:
            if cid in conns:
                writer.write(conns[cid], stamp, data)
                kept += 1
        writer.close()
    shutil.move(tmp / f'{tmp.name}.mcap', dest)
    shutil.rmtree(tmp, ignore_errors=True)
    return kept


def _type_hash(msgtype: str, hashes: dict[str, str], where: Path) -> str:
    if msgtype in hashes:
        return hashes[msgtype]
    store = make_typestore()
    if msgtype not in store.fielddefs:
        raise BagError(f'{where}: type {msgtype!r} is neither in the bag metadata nor in the '
                       'typestore; repair the file with `mcap recover` instead')
    return store.hash_rihs01(msgtype)


def _segment_files(bag: Path, meta: dict[str, Any] | None) -> tuple[str, list[Path]]:
    """The storage id and the segment files of a bag: listed in its metadata, else found."""
    if meta is not None:
        return meta['storage_identifier'], [bag / Path(p).name
                                            for p in meta.get('relative_file_paths', [])]
    for storage, suffix in STORAGE_SUFFIX.items():
        files = [p for p in bag.glob(f'*{suffix}') if p.is_file()]
        if files:
            def order(p: Path) -> tuple[int, str]:
                m = SEGMENT_INDEX.search(p.stem)
                return (int(m.group(1)) if m else -1, p.name)
            return storage, sorted(files, key=order)
    raise BagError(f'{bag}: no metadata.yaml and no .mcap or .db3 segment files: not a '
                   'rosbag2 bag')


def read_metadata(bag: Path) -> dict[str, Any] | None:
    """The rosbag2_bagfile_information of a bag's metadata.yaml, or None if it is missing or
    unreadable."""
    try:
        return YAML(typ='safe').load((bag / 'metadata.yaml').read_text())[
            'rosbag2_bagfile_information']
    except Exception:  # missing, or not YAML (cut mid-write), or not a bag's: rebuild it
        return None


def repair(bag: str | Path, out: str | Path, *, link: bool = False) -> list[str]:
    """Write a readable copy of `bag` into the new folder `out` (see the module docstring);
    return the notes, one per problem, each naming its file. BagError if nothing is readable."""
    bag, out = Path(bag), Path(out)
    if not bag.is_dir():
        raise BagError(f'{bag} is not a rosbag2 bag directory')
    meta = read_metadata(bag)
    notes = [] if meta is not None else [
        f'{bag / "metadata.yaml"} is missing or unreadable: rebuilt from the segment files']
    storage, files = _segment_files(bag, meta)
    if storage not in STORAGES:
        raise BagError(f'{bag}: storage {storage!r} is not one of {list(STORAGES)}')
    hashes = {t['topic_metadata']['type']: t['topic_metadata'].get('type_description_hash', '')
              for t in (meta or {}).get('topics_with_message_count', [])}
    hashes = {k: v for k, v in hashes.items() if v}
    out.mkdir(parents=True)
    topics: dict[tuple, _Topic] = {}
    segments: list[_Segment] = []
    for src in files:
        dest = out / src.name
        if not src.is_file():
            notes.append(f'{src} is listed in metadata.yaml but missing: left out')
            continue
        try:
            reader = Reader(src)
            reader.open()
            reader.close()
            if link:
                dest.symlink_to(src.resolve())
            else:
                shutil.copy2(src, dest)
        except (ReaderError, OSError, ValueError, struct.error) as err:
            if storage != 'mcap':
                notes.append(f'{src} cannot be read ({err}): left out')
                continue
            salvage = salvage_mcap(src)
            kept = _write_salvage(salvage, dest, hashes) if salvage.messages else 0
            where = (f'cut at byte {salvage.cut_at}' if salvage.cut_at is not None
                     else 'no index (footer)')
            if not kept:
                notes.append(f'{src} is damaged ({where}) and holds no complete chunk: left out')
                continue
            notes.append(f'{src} is damaged ({where}): read up to its last complete chunk '
                         f'({kept} messages in {salvage.chunks} chunks kept)')
        _add_segment(dest, topics, segments)
    if not segments:
        shutil.rmtree(out, ignore_errors=True)
        raise BagError(f'{bag}: no segment could be read ({"; ".join(notes) or "none listed"})')
    doc = metadata_document(storage, list(topics.values()), segments,
                            lambda t: _type_hash(t, hashes, bag),
                            {'writer': REPAIRED_BY, 'repaired_from': str(bag)})
    write_metadata(out, _yaml_text(doc))
    return notes


def _add_segment(path: Path, topics: dict[tuple, _Topic], segments: list[_Segment]) -> None:
    """Count one readable segment file into the topic and segment lists of the metadata."""
    reader = Reader(path)
    reader.open()
    try:
        for c in reader.connections:
            key = (c.topic, c.msgtype, tuple(c.ext.offered_qos_profiles))
            topic = topics.setdefault(key, _Topic(c.topic, c.msgtype,
                                                  list(c.ext.offered_qos_profiles)))
            topic.count += c.msgcount
        count = reader.message_count
        start = reader.start_time if count else 0
        end = reader.end_time - 1 if count else 0  # rosbags: last stamp + 1
    finally:
        reader.close()
    segments.append(_Segment(path, start, end, count, path.stat().st_size))
