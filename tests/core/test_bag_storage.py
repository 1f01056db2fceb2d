"""mfi_common.bag_storage without ROS: FastWriter writes the same files as rosbags' own Writer
(byte for byte for MCAP, the same rows for sqlite3) for random message streams, and refuses what
rosbags' Writer refuses."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import CompressionFormat, CompressionMode, Reader, StoragePlugin, Writer
from rosbags.rosbag2.writer import WriterError

from mfi_bringup.node_params import DEFAULT_OPTIONAL, DEFAULT_TOPICS
from mfi_common import bags
from mfi_common.bag_storage import CHUNK_BYTES, FastWriter

pytestmark = pytest.mark.core

TOPICS = (('/a', 'std_msgs/msg/String'), ('/b', 'std_msgs/msg/UInt8MultiArray'),
          ('/c', 'std_msgs/msg/String'))


def _stream(seed: int, count: int) -> list[tuple[int, int, bytes]]:
    """(connection index, timestamp [ns], payload): random sizes up to 40 kB, so that several
    chunks close; timestamps out of order by up to a few ms, and a tenth of them repeated."""
    rng = np.random.default_rng(seed)
    out = []
    t = int(rng.integers(10**7, 10**12))
    for _ in range(count):
        if rng.random() >= 0.1:  # else the same timestamp again
            t = max(t + int(rng.integers(-3_000_000, 7_000_000)), 0)
        size = int(rng.integers(0, 40_000)) if rng.random() < 0.2 else int(rng.integers(0, 300))
        out.append((int(rng.integers(len(TOPICS))), t, rng.bytes(size)))
    return out


def _write(cls: type[Writer], path: Path, plugin: StoragePlugin,
           stream: list[tuple[int, int, bytes]], compression: CompressionMode | None = None
           ) -> Path:
    writer = cls(path, version=9, storage_plugin=plugin)
    if compression is not None:
        writer.set_compression(compression, CompressionFormat.ZSTD)
    writer.open()
    conns = [writer.add_connection(t, m, msgdef='string data', rihs01='RIHS01_' + '0' * 64)
             for t, m in TOPICS]
    for i, ts, data in stream:
        writer.write(conns[i], ts, data)
    writer.close()
    return path


def _files(bag: Path) -> dict[str, bytes]:
    return {f.name: f.read_bytes() for f in sorted(bag.iterdir())}


@pytest.mark.parametrize('plugin,compression', [
    (StoragePlugin.MCAP, None),
    (StoragePlugin.MCAP, CompressionMode.FILE),
    (StoragePlugin.MCAP, CompressionMode.MESSAGE),
    (StoragePlugin.MCAP, CompressionMode.STORAGE),
    (StoragePlugin.SQLITE3, None),
])
@pytest.mark.parametrize('seed', range(3))
def test_files_are_byte_identical_to_rosbags(tmp_path: Path, seed: int, plugin: StoragePlugin,
                                             compression: CompressionMode | None) -> None:
    stream = _stream(seed, 900)
    assert sum(len(d) for _, _, d in stream) > 2 * CHUNK_BYTES  # more than two chunks
    # The same bag name: the metadata record inside the file holds it.
    ours = _write(FastWriter, tmp_path / 'fast' / 'bag', plugin, stream, compression)
    theirs = _write(Writer, tmp_path / 'rosbags' / 'bag', plugin, stream, compression)
    assert _files(ours) == _files(theirs)


def test_read_back_as_written(tmp_path: Path) -> None:
    stream = _stream(7, 120)
    path = _write(FastWriter, tmp_path / 'bag', StoragePlugin.MCAP, stream)
    with Reader(path) as reader:
        got = [(TOPICS.index((c.topic, c.msgtype)), ts, bytes(d))
               for c, ts, d in reader.messages()]
        assert reader.message_count == len(stream)
        assert reader.start_time == min(ts for _, ts, _ in stream)
        assert reader.end_time == max(ts for _, ts, _ in stream) + 1
    assert sorted(got, key=lambda m: m[1]) == sorted(stream, key=lambda m: m[1])


def test_a_memoryview_payload_is_written_by_its_bytes(tmp_path: Path) -> None:
    """A payload viewed as 8-byte items: the record holds its 16 bytes, not 2."""
    data = memoryview(np.array([1.5, -2.0]))
    path = _write(FastWriter, tmp_path / 'bag', StoragePlugin.MCAP, [(0, 5, data)])
    with Reader(path) as reader:
        assert [bytes(d) for _, _, d in reader.messages()] == [data.tobytes()]


def test_refuses_a_connection_of_another_writer_and_an_unopened_bag(tmp_path: Path) -> None:
    one = FastWriter(tmp_path / 'one', version=9, storage_plugin=StoragePlugin.MCAP)
    other = FastWriter(tmp_path / 'other', version=9, storage_plugin=StoragePlugin.MCAP)
    one.open()
    other.open()
    conn = other.add_connection('/a', 'std_msgs/msg/String', msgdef='string data',
                                rihs01='RIHS01_' + '0' * 64)
    with pytest.raises(WriterError, match='unknown connection'):
        one.write(conn, 0, b'\x00\x01\x00\x00')
    own = one.add_connection('/a', 'std_msgs/msg/String', msgdef='string data',
                             rihs01='RIHS01_' + '0' * 64)
    for copy in (own._replace(msgcount=3), own._replace(id=9)):
        with pytest.raises(WriterError, match='unknown connection'):
            one.write(copy, 0, b'')  # rosbags' Writer refuses both too
    one.close()
    other.close()
    unopened = FastWriter(tmp_path / 'never', version=9, storage_plugin=StoragePlugin.MCAP)
    with pytest.raises(WriterError, match='not opened'):
        unopened.write(conn, 0, b'')


def test_bench_writes_every_message_with_either_writer(tmp_path: Path) -> None:
    """scripts/bench_bag_writer.py measures complete bags (no timing asserted)."""
    scripts = Path(__file__).resolve().parents[2] / 'scripts'
    sys.path.insert(0, str(scripts))
    try:
        import bench_bag_writer
    finally:
        sys.path.remove(str(scripts))
    wingbeats = 160  # more than two segment periods of the default 0.5 s
    for cls in (Writer, FastWriter):
        assert bench_bag_writer.cpu_per_wingbeat(cls, wingbeats, tmp_path) > 0
        summary = bags.bag_summary(tmp_path / cls.__name__)
        assert {t.name: t.count for t in summary.topics} == dict.fromkeys(
            (t for t in DEFAULT_TOPICS if t not in DEFAULT_OPTIONAL), wingbeats)
        assert len(list((tmp_path / cls.__name__).glob('*.mcap'))) >= 3
