"""Fixtures of the graph tier: shared-memory zombies removed before each test, and one reference
run of the small graph, shared."""

from __future__ import annotations

import pytest
from graph_runs import fly, recorded, small_graph

from mfi_bringup import fastdds_shm


@pytest.fixture(autouse=True)
def _no_zombie_shm_ports():
    """Tests here kill nodes on purpose: before each one, drop what dead processes left in shared
    memory (mfi_bringup.fastdds_shm), also for tests that start processes without the launcher."""
    fastdds_shm.clean_zombies()


@pytest.fixture(scope='session')
def reference(tmp_path_factory) -> dict:
    """The small open-loop graph, separate processes on one host."""
    result = fly(small_graph(), tmp_path_factory.mktemp('ref') / 'run')
    assert result.ok, result.reason
    return recorded(result.bag)
