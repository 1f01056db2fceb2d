"""scripts/bag.py on a bag written by the recorder's writer: `info` reports what was written
(storage, counts, times, QoS) and `export` round-trips the values to CSV and NPZ."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import bag as bag_tool
import numpy as np
import pytest
from rclpy.qos import HistoryPolicy

from mfi_bringup.recorder_node import to_bag_qos
from mfi_common import bags
from mfi_common.ros import qos
from mfi_common.timing import NS_PER_S, WINGBEAT_FREQUENCY_HZ

pytestmark = pytest.mark.node

PERIOD_NS = round(NS_PER_S / WINGBEAT_FREQUENCY_HZ)  # one wingbeat [ns]
N = 20
SCRIPT = Path(__file__).resolve().parents[2] / 'scripts' / 'bag.py'


@pytest.fixture(params=['mcap', 'sqlite3'])
def bag(request, tmp_path):
    store = bags.make_typestore()
    T = store.types
    path = tmp_path / 'bag'
    writer = bags.BagWriter(path, request.param, split_period_ns=5 * PERIOD_NS)
    writer.add_topic('/mfi/sensors/halteres', 'mfi_msgs/msg/HalteresReading',
                     [to_bag_qos(qos.WINGBEAT_QOS)])
    writer.add_topic('/clock', 'rosgraph_msgs/msg/Clock', [to_bag_qos(qos.SETPOINT_QOS)])
    for k in range(-1, N - 1):
        ns = (k + 1) * PERIOD_NS
        stamp = T['builtin_interfaces/msg/Time'](sec=ns // 10**9, nanosec=ns % 10**9)
        msg = T['mfi_msgs/msg/HalteresReading'](
            header=T['std_msgs/msg/Header'](stamp=stamp, frame_id='body'), wingbeat_index=k,
            raw=np.array([k, 2.0 * k, 3.0 * k]),
            angular_velocity=T['geometry_msgs/msg/Vector3'](x=0.1 * k, y=0.0, z=-0.1 * k))
        writer.write('/mfi/sensors/halteres', ns, store.serialize_cdr(msg, msg.__msgtype__))
        writer.write('/clock', ns, store.serialize_cdr(
            T['rosgraph_msgs/msg/Clock'](clock=stamp), 'rosgraph_msgs/msg/Clock'))
    writer.close()
    return path, request.param


def test_info_reports_storage_counts_times_and_qos(bag):
    path, storage = bag
    text = bag_tool.info(path)
    assert f'Storage id:        {storage}' in text
    assert f'Messages:          {2 * N}' in text
    assert f'Duration:          {(N - 1) * PERIOD_NS / 1e9:.9f}s' in text
    assert ('Topic: /mfi/sensors/halteres | Type: mfi_msgs/msg/HalteresReading | '
            f'Count: {N} | Serialization Format: cdr') in text
    assert 'history=keep_last, depth=1, reliability=reliable' in text  # a keep-last profile
    assert qos.WINGBEAT_QOS.history == HistoryPolicy.KEEP_ALL
    assert 'history=keep_all' in text
    # The command line prints the same.
    out = subprocess.run([sys.executable, str(SCRIPT), 'info', str(path)], check=True,
                         capture_output=True, text=True, timeout=60).stdout
    assert out.strip() == text.strip()


def test_export_csv_and_npz_round_trip(bag, tmp_path):
    path, _ = bag
    out_csv, out_npz = tmp_path / 'h.csv', tmp_path / 'h.npz'
    assert bag_tool.main(['export', str(path), '--topic', '/mfi/sensors/halteres',
                          '--csv', str(out_csv)]) == 0
    assert bag_tool.main(['export', str(path), '--topic', '/mfi/sensors/halteres',
                          '--npz', str(out_npz)]) == 0
    with open(out_csv, newline='') as handle:
        rows = list(csv.DictReader(handle))
    ks = np.arange(-1, N - 1)
    assert [int(r['wingbeat_index']) for r in rows] == ks.tolist()
    np.testing.assert_array_equal([float(r['raw.1']) for r in rows], 2.0 * ks)
    np.testing.assert_array_equal([float(r['angular_velocity.x']) for r in rows], 0.1 * ks)
    with np.load(out_npz) as cols:
        np.testing.assert_array_equal(cols['raw.2'], 3.0 * ks)
        np.testing.assert_array_equal(cols['timestamp_ns'], (ks + 1) * PERIOD_NS)


def test_errors_exit_with_status_2(tmp_path, capsys):
    assert bag_tool.main(['info', str(tmp_path / 'missing')]) == bag_tool.EXIT_ERROR
    assert 'metadata.yaml' in capsys.readouterr().err
