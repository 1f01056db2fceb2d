"""Identification data from a bag (ROS-free): readings of wingbeat k and the command flown in it,
aligned by wingbeat index whatever the arrival order; and clear errors for a bag without the
needed topics, too few samples or a gap in the wingbeat index."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mfi_common import bags
from mfi_common.timing import NS_PER_S, WINGBEAT_FREQUENCY_HZ
from mfi_control.bag_dataset import BagDatasetError, load_bag
from mfi_control.errors import IndexGapError, InsufficientDataError

pytestmark = pytest.mark.core

PERIOD_NS = round(NS_PER_S / WINGBEAT_FREQUENCY_HZ)
TOPICS = ('/mfi/sensors/ocelli', '/mfi/sensors/compass', '/mfi/sensors/halteres',
          '/mfi/command')


def _write(path: Path, y: np.ndarray, u: np.ndarray, *, skip: tuple[str, int] | None = None,
           topics: tuple[str, ...] = TOPICS) -> Path:
    """A bag like the graph's: readings of wingbeats -1 .. K-1, commands 0 .. K (last unflown).

    The command topic is written first for each wingbeat and the sensors in reverse order, so
    the reader cannot rely on arrival order."""
    store = bags.make_typestore()
    T = store.types
    Header, Time = T['std_msgs/msg/Header'], T['builtin_interfaces/msg/Time']
    Vector3 = T['geometry_msgs/msg/Vector3']

    def header(k: int):
        ns = (k + 1) * PERIOD_NS
        return Header(stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id='base_link')

    writer = bags.BagWriter(path, 'mcap')
    for t in topics:
        writer.add_topic(t, bags.type_for_topic(t))
    K = y.shape[0]
    for k in range(-1, K):
        msgs = {}
        yk = y[k] if k >= 0 else np.zeros(6)
        msgs['/mfi/command'] = T['mfi_msgs/msg/KinematicCommand'](
            header=header(k), wingbeat_index=k + 1, gamma=float(u[k + 1, 0]),
            alpha_l=float(u[k + 1, 1]), alpha_r=float(u[k + 1, 2]),
            frequency_hz=WINGBEAT_FREQUENCY_HZ)
        msgs['/mfi/sensors/halteres'] = T['mfi_msgs/msg/HalteresReading'](
            header=header(k), wingbeat_index=k, raw=np.zeros(3),
            angular_velocity=Vector3(x=yk[3], y=yk[4], z=yk[5]))
        msgs['/mfi/sensors/compass'] = T['mfi_msgs/msg/CompassReading'](
            header=header(k), wingbeat_index=k, strain_signal=0.0, yaw=yk[2])
        msgs['/mfi/sensors/ocelli'] = T['mfi_msgs/msg/OcelliReading'](
            header=header(k), wingbeat_index=k, intensity=np.ones(4), y1=0.0, y2=0.0,
            roll=yk[0], pitch=yk[1])
        for topic, msg in msgs.items():
            if topic not in topics or skip == (topic, k):
                continue
            writer.write(topic, (k + 1) * PERIOD_NS, store.serialize_cdr(msg, msg.__msgtype__))
    writer.close()
    return path


@pytest.fixture
def data():
    rng = np.random.default_rng(4)
    K = 12
    return rng.normal(size=(K, 6)), rng.uniform(-1, 1, size=(K + 1, 3))


def test_readings_and_flown_commands_are_aligned(tmp_path, data) -> None:
    y, u = data
    rec = load_bag(_write(tmp_path / 'bag', y, u))
    np.testing.assert_array_equal(rec.y, y)
    # Readings of wingbeat k are paired with the command flown in wingbeat k (command k, sent
    # after the readings of k-1); command K (never flown) is kept apart.
    np.testing.assert_array_equal(rec.flown, u[:-1])
    np.testing.assert_array_equal(rec.next_command, u[-1])
    np.testing.assert_array_equal(rec.index, np.arange(y.shape[0]))


def test_missing_topic_is_named(tmp_path, data) -> None:
    y, u = data
    bag = _write(tmp_path / 'bag', y, u, topics=TOPICS[:2] + TOPICS[3:])
    with pytest.raises(BagDatasetError, match='mfi/sensors/halteres'):
        load_bag(bag)


def test_gap_in_wingbeat_index_names_the_missing_wingbeat(tmp_path, data) -> None:
    y, u = data
    bag = _write(tmp_path / 'bag', y, u, skip=('/mfi/sensors/compass', 5))
    with pytest.raises(IndexGapError, match=r'missing \[5\]'):
        load_bag(bag)


def test_too_few_samples(tmp_path, data) -> None:
    y, u = data
    with pytest.raises(InsufficientDataError, match='too few samples'):
        load_bag(_write(tmp_path / 'bag', y[:1], u[:2]))


def test_not_a_bag(tmp_path) -> None:
    (tmp_path / 'empty').mkdir()
    with pytest.raises(BagDatasetError, match='not a rosbag2'):
        load_bag(tmp_path / 'empty')
