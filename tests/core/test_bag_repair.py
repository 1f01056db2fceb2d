"""Damaged bags written by our BagWriter, read as far as they go (mfi_common.bag_repair): an .mcap
segment cut mid-file is read up to its last complete chunk, a bag without metadata.yaml is rebuilt
from its segment files, each with one warning naming the file; `bag.py reindex` keeps a repaired
copy; what cannot be read at all is an error naming the bag. ROS-free."""

from __future__ import annotations

import os
import tempfile
import warnings

import bag as bag_tool
import numpy as np
import pytest

from mfi_common import bags

pytestmark = pytest.mark.core

TOPIC, MSGTYPE = '/blob', 'std_msgs/msg/UInt8MultiArray'
#: Payload per message [bytes]: about a hundred messages fill one of rosbags' 1 MiB chunks.
PAYLOAD = 10_000
#: rosbags' mcap writer closes a chunk once it holds more than this [bytes].
CHUNK_BYTES = 2**20
#: Messages per segment: three chunks' worth.
PER_SEGMENT = 300
PERIOD_NS = 10**9


def _payloads(n: int, seed: int = 0) -> list[bytes]:
    store = bags.make_typestore()
    rng = np.random.default_rng(seed)
    make = store.types[MSGTYPE]
    layout = store.types['std_msgs/msg/MultiArrayLayout'](dim=[], data_offset=0)
    return [bytes(store.serialize_cdr(make(layout=layout, data=rng.integers(
        0, 256, PAYLOAD, dtype=np.uint8)), MSGTYPE)) for _ in range(n)]


def _write(path, storage: str = 'mcap', segments: int = 2) -> list[tuple[int, bytes]]:
    """A bag of `segments` segments of PER_SEGMENT messages each; return (stamp, data) written."""
    writer = bags.BagWriter(path, storage, split_period_ns=PERIOD_NS)
    writer.add_topic(TOPIC, MSGTYPE)
    written = []
    for i, data in enumerate(_payloads(segments * PER_SEGMENT)):
        stamp = (i // PER_SEGMENT) * PERIOD_NS + i % PER_SEGMENT
        writer.write(TOPIC, stamp, data)
        written.append((stamp, data))
    writer.close()
    return written


def _read(path) -> tuple[list[tuple[int, bytes]], list[str]]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter('always')
        got = bags.read_raw(path, [TOPIC])[TOPIC]
    notes = [str(w.message) for w in caught if issubclass(w.category, bags.BagRecoveryWarning)]
    return got, notes


def _record_bytes(data: bytes) -> int:
    return len(data) + bags.MESSAGE_RECORD_BYTES


def test_intact_bag_reads_without_warning(tmp_path) -> None:
    written = _write(tmp_path / 'bag')
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        assert bags.read_raw(tmp_path / 'bag', [TOPIC])[TOPIC] == written


def test_size_bytes_is_what_the_files_hold(tmp_path) -> None:
    writer = bags.BagWriter(tmp_path / 'bag', 'mcap', split_period_ns=PERIOD_NS)
    writer.add_topic(TOPIC, MSGTYPE)
    payloads = _payloads(50)
    for i, data in enumerate(payloads):
        writer.write(TOPIC, i * PERIOD_NS // 10, data)
    # Open segments count their message records (part of them still in the writer's memory).
    assert writer.size_bytes >= sum(_record_bytes(d) for d in payloads)
    writer.close()
    on_disk = sum(p.stat().st_size for p in (tmp_path / 'bag').iterdir())
    assert writer.size_bytes == on_disk


def test_mcap_cut_mid_file_is_read_up_to_its_last_complete_chunk(tmp_path) -> None:
    written = _write(tmp_path / 'bag')
    second = tmp_path / 'bag' / 'bag_1.mcap'
    size = second.stat().st_size
    os.truncate(second, size // 2)  # inside the second of its three chunks
    got, notes = _read(tmp_path / 'bag')
    assert len(notes) == 1 and str(second) in notes[0] and 'last complete chunk' in notes[0]
    assert 'reindex' in notes[0]
    first, rest = got[:PER_SEGMENT], got[PER_SEGMENT:]
    assert first == written[:PER_SEGMENT]  # the intact segment, whole
    kept = len(rest)
    assert rest == written[PER_SEGMENT:PER_SEGMENT + kept]  # a prefix, byte for byte
    # Exactly one chunk survives: the messages that fill rosbags' first 1 MiB chunk (its schema
    # and channel records take less than one message).
    per_chunk = CHUNK_BYTES / _record_bytes(written[0][1])
    assert per_chunk - 1 <= kept <= per_chunk + 1, kept
    assert f'({kept} messages in 1 chunks kept)' in notes[0]
    # The bag on disk is left as it was.
    assert second.stat().st_size == size // 2


def test_bag_without_metadata_is_rebuilt_from_its_segments(tmp_path) -> None:
    written = _write(tmp_path / 'bag')
    (tmp_path / 'bag' / 'metadata.yaml').unlink()
    got, notes = _read(tmp_path / 'bag')
    assert got == written
    assert len(notes) == 1 and 'metadata.yaml is missing' in notes[0]
    with pytest.warns(bags.BagRecoveryWarning, match='metadata.yaml is missing'):
        summary = bags.bag_summary(tmp_path / 'bag')
    assert summary.files == ['bag_0.mcap', 'bag_1.mcap'] and summary.message_count == len(written)


def test_missing_metadata_and_a_cut_segment_together(tmp_path) -> None:
    written = _write(tmp_path / 'bag', segments=3)
    (tmp_path / 'bag' / 'metadata.yaml').unlink()
    cut = tmp_path / 'bag' / 'bag_2.mcap'
    os.truncate(cut, cut.stat().st_size // 2)
    got, notes = _read(tmp_path / 'bag')
    assert got[:2 * PER_SEGMENT] == written[:2 * PER_SEGMENT]
    assert 0 < len(got) - 2 * PER_SEGMENT < PER_SEGMENT
    assert 'metadata.yaml is missing' in notes[0] and str(cut) in notes[0]


def test_segment_without_a_complete_chunk_is_left_out_and_named(tmp_path) -> None:
    written = _write(tmp_path / 'bag')
    cut = tmp_path / 'bag' / 'bag_1.mcap'
    os.truncate(cut, CHUNK_BYTES // 4)  # inside its first chunk
    got, notes = _read(tmp_path / 'bag')
    assert got == written[:PER_SEGMENT]
    assert str(cut) in notes[0] and 'no complete chunk: left out' in notes[0]


def test_listed_segment_missing_is_named(tmp_path) -> None:
    written = _write(tmp_path / 'bag')
    (tmp_path / 'bag' / 'bag_0.mcap').unlink()
    got, notes = _read(tmp_path / 'bag')
    assert got == written[PER_SEGMENT:]
    assert 'bag_0.mcap is listed in metadata.yaml but missing' in notes[0]


def test_sqlite3_bag_without_metadata_is_rebuilt(tmp_path) -> None:
    written = _write(tmp_path / 'bag', 'sqlite3')
    (tmp_path / 'bag' / 'metadata.yaml').unlink()
    got, notes = _read(tmp_path / 'bag')
    assert got == written and 'metadata.yaml is missing' in notes[0]


def test_nothing_readable_is_an_error_naming_the_bag(tmp_path) -> None:
    (tmp_path / 'empty').mkdir()
    with pytest.raises(bags.BagError, match=r'empty.*no \.mcap or \.db3 segment files'):
        bags.read_raw(tmp_path / 'empty', [TOPIC])
    with pytest.raises(bags.BagError, match='no such bag directory'):
        bags.bag_summary(tmp_path / 'nowhere')
    _write(tmp_path / 'bag', segments=1)
    os.truncate(tmp_path / 'bag' / 'bag_0.mcap', 100)
    with pytest.raises(bags.BagError, match=r'nothing could be salvaged.*bag_0\.mcap'):
        bags.bag_summary(tmp_path / 'bag')


def test_reindex_keeps_a_repaired_copy_that_opens_as_it_is(tmp_path, capsys) -> None:
    _write(tmp_path / 'bag')
    (tmp_path / 'bag' / 'metadata.yaml').unlink()
    cut = tmp_path / 'bag' / 'bag_1.mcap'
    os.truncate(cut, cut.stat().st_size // 2)
    salvaged, _ = _read(tmp_path / 'bag')
    assert bag_tool.main(['reindex', str(tmp_path / 'bag'), str(tmp_path / 'fixed')]) == 0
    out = capsys.readouterr().out
    assert 'metadata.yaml is missing' in out and 'bag_1.mcap is damaged' in out
    with warnings.catch_warnings():
        warnings.simplefilter('error')  # the copy needs no repair
        assert bags.read_raw(tmp_path / 'fixed', [TOPIC])[TOPIC] == salvaged
    assert not (tmp_path / 'bag' / 'metadata.yaml').exists()  # the original is untouched
    assert bag_tool.main(['reindex', str(tmp_path / 'bag'), str(tmp_path / 'fixed')]) == 2
    assert 'exists already' in capsys.readouterr().err


def test_bag_tool_warns_in_one_line_per_bag_and_exits_0(tmp_path, capsys) -> None:
    _write(tmp_path / 'bag')
    cut = tmp_path / 'bag' / 'bag_1.mcap'
    os.truncate(cut, cut.stat().st_size // 2)
    assert bag_tool.main(['info', str(tmp_path / 'bag')]) == 0
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('bag.py: warning: ') and str(cut) in lines[0]
    assert 'Messages:' in captured.out
    out_csv = tmp_path / 'blob.csv'
    assert bag_tool.main(['export', str(tmp_path / 'bag'), '--topic', TOPIC,
                          '--csv', str(out_csv)]) == 0
    assert str(cut) in capsys.readouterr().err and out_csv.is_file()


def test_repair_leaves_no_scratch_behind(tmp_path, monkeypatch) -> None:
    """open_reader's temporary copy goes with its reader."""
    scratch = tmp_path / 'tmp'
    scratch.mkdir()
    monkeypatch.setenv('TMPDIR', str(scratch))
    monkeypatch.setattr(tempfile, 'tempdir', None)
    _write(tmp_path / 'bag')
    (tmp_path / 'bag' / 'metadata.yaml').unlink()
    _read(tmp_path / 'bag')
    assert list(scratch.iterdir()) == []
