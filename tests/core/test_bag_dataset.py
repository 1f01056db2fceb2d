"""Identification data from a bag (ROS-free): readings of wingbeat k and the command flown in it,
aligned by wingbeat index whatever the arrival order; and clear errors for a bag without the
needed topics, too few samples or a gap in the wingbeat index."""

from __future__ import annotations

import numpy as np
import pytest
from experiment_bags import TOPICS
from experiment_bags import write_experiment_bag as _write

from mfi_control.bag_dataset import BagDatasetError, load_bag
from mfi_control.errors import IndexGapError, InsufficientDataError

pytestmark = pytest.mark.core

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
