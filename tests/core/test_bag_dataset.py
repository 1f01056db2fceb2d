"""Identification data from a bag (ROS-free): readings of wingbeat k and the command flown in it,
aligned by wingbeat index whatever the arrival order; and clear errors for a bag without the
needed topics, too few samples or a gap in the wingbeat index."""

from __future__ import annotations

import numpy as np
import pytest
from experiment_bags import TOPICS, write_flights_bag
from experiment_bags import write_experiment_bag as _write

from mfi_control.bag_dataset import BagDatasetError, load_bag, load_bags, load_flights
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


def test_flights_of_one_graph_are_cut_where_the_index_goes_back(tmp_path) -> None:
    rng = np.random.default_rng(5)
    flights = [(rng.normal(size=(K, 6)), rng.uniform(-1, 1, size=(K + 1, 3))) for K in (7, 4, 9)]
    bag = write_flights_bag(tmp_path / 'bag', flights)
    records = load_flights(bag)
    assert [r.name for r in records] == [f'{bag} flight {i}' for i in range(3)]
    for rec, (y, u) in zip(records, flights, strict=True):  # nothing of one flight in another
        np.testing.assert_array_equal(rec.y, y)
        np.testing.assert_array_equal(rec.flown, u[:-1])
        np.testing.assert_array_equal(rec.next_command, u[-1])
    assert len(load_bags([bag])) == 3
    with pytest.raises(BagDatasetError, match='3 flights'):
        load_bag(bag)


def test_a_lost_flight_start_on_one_topic_is_refused(tmp_path) -> None:
    rng = np.random.default_rng(6)
    flights = [(rng.normal(size=(5, 6)), rng.uniform(-1, 1, size=(6, 3))) for _ in range(2)]
    # Without its hold and wingbeat 0 the compass's second flight still starts (index goes
    # back), but wingbeat 0 is missing: a gap named for that flight.
    bag = write_flights_bag(tmp_path / 'bag', flights, skip=(1, '/mfi/sensors/compass', 0))
    with pytest.raises(IndexGapError, match=r'flight 1.*compass starts at wingbeat 1'):
        load_flights(bag)
