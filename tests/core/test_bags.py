"""mfi_common.bags without ROS: segmented writing (late topics, SIGKILL-like abandonment), reading,
summary and export, checked against the values written."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from mfi_common import bags
from mfi_common.timing import NS_PER_S, WINGBEAT_FREQUENCY_HZ

pytestmark = pytest.mark.core

PERIOD_NS = round(NS_PER_S / WINGBEAT_FREQUENCY_HZ)  # one wingbeat at the nominal 150 Hz [ns]
SPLIT_NS = 10 * PERIOD_NS  # ten wingbeats per segment period (test choice)


def ocelli_cdr(store, k: int) -> tuple[int, bytes]:
    T = store.types
    ns = (k + 1) * PERIOD_NS
    header = T['std_msgs/msg/Header'](
        stamp=T['builtin_interfaces/msg/Time'](sec=ns // 10**9, nanosec=ns % 10**9),
        frame_id='body')
    msg = T['mfi_msgs/msg/OcelliReading'](header=header, wingbeat_index=k,
                                          intensity=np.arange(4.0) + k, y1=0.5, y2=-0.5,
                                          roll=0.01 * k, pitch=-0.01 * k)
    return ns, store.serialize_cdr(msg, msg.__msgtype__)


def test_header_stamp_is_read_from_the_cdr_bytes():
    store = bags.make_typestore()
    for k in (-1, 0, 7, 149):
        ns, data = ocelli_cdr(store, k)
        offset = bags.stamp_offset('mfi_msgs/msg/OcelliReading')
        assert bags.read_stamp_ns(data, offset) == ns
    assert bags.stamp_offset('rosgraph_msgs/msg/Clock') == bags.CDR_HEADER_BYTES
    assert bags.stamp_offset('std_msgs/msg/String') is None


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_late_topic_within_one_period_lands_in_its_segment(tmp_path, storage):
    store = bags.make_typestore()
    writer = bags.BagWriter(tmp_path / 'bag', storage, split_period_ns=SPLIT_NS)
    writer.add_topic('/a', 'mfi_msgs/msg/OcelliReading')
    writer.add_topic('/b', 'mfi_msgs/msg/OcelliReading')
    n = 45
    # Topic /b lags /a by 8 wingbeats (< one period of 10): nothing may be misfiled or lost.
    for k in range(-1, n - 1):
        writer.write('/a', *ocelli_cdr(store, k))
        if k - 8 >= -1:
            writer.write('/b', *ocelli_cdr(store, k - 8))
    # Abandon the writer as a SIGKILL would: only closed segments count.
    closed = bags.read_messages(tmp_path / 'bag')
    newest = ((n - 1) * PERIOD_NS) // SPLIT_NS
    for name in ('/a', '/b'):
        ks = [m.wingbeat_index for _, m in closed[name]]
        assert ks == [k for k in range(-1, n - 1) if ((k + 1) * PERIOD_NS) // SPLIT_NS
                      <= newest - 2]
    for k in range(n - 9, n - 1):
        writer.write('/b', *ocelli_cdr(store, k))
    writer.close()
    data = bags.read_messages(tmp_path / 'bag')
    for name in ('/a', '/b'):
        assert [m.wingbeat_index for _, m in data[name]] == list(range(-1, n - 1))
    # Each segment holds one period of stamps (the files are complete storage files).
    summary = bags.bag_summary(tmp_path / 'bag')
    assert summary.message_count == 2 * n
    assert len(summary.files) == newest + 1


def test_abandoned_bag_before_first_flush_opens_empty(tmp_path):
    store = bags.make_typestore()
    writer = bags.BagWriter(tmp_path / 'bag', 'mcap', split_period_ns=SPLIT_NS)
    writer.add_topic('/a', 'mfi_msgs/msg/OcelliReading')
    writer.write('/a', *ocelli_cdr(store, 0))
    assert bags.bag_summary(tmp_path / 'bag').message_count == 0
    del writer


def test_existing_output_and_bad_storage_are_refused(tmp_path):
    with pytest.raises(bags.BagError, match='exists'):
        bags.BagWriter(tmp_path, 'mcap')
    with pytest.raises(bags.BagError, match='storage'):
        bags.BagWriter(tmp_path / 'x', 'rosbag1')


def test_export_flattens_arrays_and_nested_fields(tmp_path):
    store = bags.make_typestore()
    writer = bags.BagWriter(tmp_path / 'bag', 'mcap')
    writer.add_topic('/mfi/sensors/ocelli', 'mfi_msgs/msg/OcelliReading')
    for k in range(-1, 5):
        writer.write('/mfi/sensors/ocelli', *ocelli_cdr(store, k))
    writer.close()
    cols = bags.export_columns(tmp_path / 'bag', '/mfi/sensors/ocelli')
    assert list(cols)[:4] == ['timestamp_ns', 'header.stamp.sec', 'header.stamp.nanosec',
                              'header.frame_id']
    np.testing.assert_array_equal(cols['wingbeat_index'], np.arange(-1, 5))
    np.testing.assert_array_equal(cols['intensity.3'], np.arange(-1, 5) + 3.0)
    np.testing.assert_array_equal(cols['timestamp_ns'], (np.arange(-1, 5) + 1) * PERIOD_NS)
    assert cols['header.frame_id'][0] == 'body'
    assert cols['wingbeat_index'].dtype == np.int64
    out = tmp_path / 'x.npz'
    bags.write_npz(cols, out)
    with np.load(out) as loaded:
        np.testing.assert_array_equal(loaded['roll'], 0.01 * np.arange(-1, 5))
    shutil.rmtree(tmp_path / 'bag')


def test_every_segment_carries_the_offered_qos_in_its_channels(tmp_path):
    """The offered QoS each MCAP channel carries (what rosbag2's mcap plugin reads), written with
    libyaml instead of ruamel, parses back to the profiles given, in every segment."""
    from rosbags.interfaces import (
        QosDurability,
        QosHistory,
        QosLiveliness,
        QosReliability,
        QosTime,
    )
    from rosbags.rosbag2.storage_mcap import McapReader, get_qos

    profile = bags.Qos(QosHistory.KEEP_LAST, 7, QosReliability.RELIABLE,
                       QosDurability.TRANSIENT_LOCAL, QosTime(1, 5), QosTime(0, 0),
                       QosLiveliness.AUTOMATIC, QosTime(2, 0), False)
    store = bags.make_typestore()
    writer = bags.BagWriter(tmp_path / 'bag', 'mcap', split_period_ns=SPLIT_NS)
    writer.add_topic('/a', 'mfi_msgs/msg/OcelliReading', [profile])
    for k in range(-1, 25):
        writer.write('/a', *ocelli_cdr(store, k))
    writer.close()
    files = bags.bag_summary(tmp_path / 'bag').files
    assert len(files) >= 2
    for f in files:
        reader = McapReader(tmp_path / 'bag' / f)
        reader.open()
        try:
            (channel,) = reader.channels.values()
            assert get_qos(channel.metadata) == [profile]
        finally:
            reader.close()


def test_metadata_with_kept_segment_entries_equals_the_whole_document(tmp_path):
    """metadata.yaml, assembled from per-segment entries emitted once, parses to exactly the
    document emitted whole, after every segment (and rosbags reads the bag)."""
    import yaml

    store = bags.make_typestore()
    writer = bags.BagWriter(tmp_path / 'bag', 'mcap', split_period_ns=SPLIT_NS)
    writer.add_topic('/a', 'mfi_msgs/msg/OcelliReading')
    writer.add_topic('/b', 'mfi_msgs/msg/OcelliReading')  # its own count in each entry
    assert yaml.safe_load(writer._metadata_text()) == writer._metadata()
    seen = 0
    for k in range(-1, 60):
        writer.write('/a', *ocelli_cdr(store, k))
        if k % 3 == 0:
            writer.write('/b', *ocelli_cdr(store, k))
        if len(writer.segments) != seen:
            seen = len(writer.segments)
            text = (tmp_path / 'bag' / 'metadata.yaml').read_text()
            assert yaml.safe_load(text) == writer._metadata()
    writer.close()
    assert seen >= 4
    text = (tmp_path / 'bag' / 'metadata.yaml').read_text()
    assert yaml.safe_load(text) == writer._metadata()
    assert [m.wingbeat_index for _, m in bags.read_messages(tmp_path / 'bag')['/a']] == list(
        range(-1, 60))
    info = yaml.safe_load(text)['rosbag2_bagfile_information']
    assert [t['message_count'] for t in info['topics_with_message_count']] == [61, 20]


def _inner_metadata(mcap_file) -> str:
    """The rosbag2 metadata text of a segment's MCAP metadata record (a length-prefixed string
    after its key, as rosbags writes it)."""
    data = mcap_file.read_bytes()
    key = b'serialized_metadata'
    at = data.index(key) + len(key)
    size = int.from_bytes(data[at:at + 4], 'little')
    return data[at + 4:at + 4 + size].decode()


def test_each_segments_own_metadata_is_the_plain_emission_of_its_counts(tmp_path, monkeypatch):
    """The .mcap's metadata record, with each topic's entry emitted once and its count put in
    (bags._SegmentCloseDumper), is byte for byte what emitting rosbags' document whole gives,
    and its counts add up to what was written to each topic."""
    import io

    import yaml

    emitted = []
    fast = bags._SegmentCloseDumper.dump

    def compare(self, data, stream):  # every document rosbags hands over, emitted both ways
        mine, plain = io.StringIO(), io.StringIO()
        fast(self, data, mine)
        bags._LibyamlDumper.dump(self, data, plain)
        emitted.append((mine.getvalue(), plain.getvalue(), list(data)))
        stream.write(mine.getvalue())

    monkeypatch.setattr(bags._SegmentCloseDumper, 'dump', compare)
    store = bags.make_typestore()
    writer = bags.BagWriter(tmp_path / 'bag', 'mcap', split_period_ns=SPLIT_NS)
    written = {'/a': 0, '/b': 0, '/c': 0}
    for name in written:
        writer.add_topic(name, 'mfi_msgs/msg/OcelliReading', [])
    rng = np.random.default_rng(5)
    for k in range(-1, 45):
        for name in written:
            if rng.random() < {'/a': 1.0, '/b': 0.5, '/c': 0.2}[name]:
                writer.write(name, *ocelli_cdr(store, k))
                written[name] += 1
    writer.close()
    files = bags.bag_summary(tmp_path / 'bag').files
    assert len(files) >= 4
    counted = dict.fromkeys(written, 0)
    for f in files:
        text = _inner_metadata(tmp_path / 'bag' / f)
        doc = yaml.safe_load(text)
        plain = yaml.dump(doc, Dumper=bags._YamlDumper, default_flow_style=False,
                          sort_keys=False).strip()
        assert text == plain
        for entry in doc['topics_with_message_count']:
            counted[entry['topic_metadata']['name']] += entry['message_count']
        assert doc['message_count'] == sum(e['message_count']
                                           for e in doc['topics_with_message_count'])
    assert counted == written
    inner = [(m, p) for m, p, keys in emitted if keys != ['rosbag2_bagfile_information']]
    assert len(inner) == len(files) and all(m == p for m, p in inner)


# Standard types beyond the recorded ones (nested messages, arrays of messages, constants).
OTHER_STANDARD_TYPES = ('geometry_msgs/msg/PoseStamped', 'sensor_msgs/msg/Imu',
                        'geometry_msgs/msg/PolygonStamped', 'sensor_msgs/msg/NavSatStatus')


@pytest.mark.parametrize('msgtype', sorted(set(bags.TOPIC_TYPES.values())) + list(
    OTHER_STANDARD_TYPES))
def test_installed_typestore_equals_the_jazzy_store(msgtype):
    # The recorder's store (each type parsed from its installed .msg) writes the definition and
    # the RIHS01 hash that rosbags' generated Jazzy store gives, nested types included.
    store, full = bags.installed_typestore([msgtype]), bags.make_typestore()
    assert store.generate_msgdef(msgtype, ros_version=2) == full.generate_msgdef(
        msgtype, ros_version=2)
    assert store.hash_rihs01(msgtype) == full.hash_rihs01(msgtype)
    for name in store.fielddefs:  # each nested definition as the Jazzy store has it
        assert store.fielddefs[name] == full.fielddefs[name]


def test_installed_typestore_names_what_it_cannot_find_or_parse(tmp_path, monkeypatch):
    bad = tmp_path / 'share' / 'bad_msgs' / 'msg'
    bad.mkdir(parents=True)
    (bad / 'Broken.msg').write_text('float64[ x\n')
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(tmp_path))
    with pytest.raises(bags.BagError, match=r"'bad_msgs/msg/Broken': .*Broken\.msg: "):
        bags.installed_typestore(['bad_msgs/msg/Broken'])
    with pytest.raises(bags.BagError, match=r"'no_such_pkg/msg/Foo': no interface definition "
                                            r"Foo\.msg in \["):
        bags.installed_typestore(['no_such_pkg/msg/Foo'])
    with pytest.raises(bags.BagError, match="expected 'package/msg/Name'"):
        bags.installed_typestore(['std_msgs/String'])


def test_every_storage_has_its_file_suffix():
    from mfi_common import bag_format

    assert set(bags.STORAGES) == set(bag_format.STORAGE_SUFFIX) == {'mcap', 'sqlite3'}
