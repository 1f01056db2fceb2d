"""The mocap node in the graph through the launcher: it joins the start-up barrier (its streams may
have no reader but the recorder) and the plant's liveness watch, and the run completes. The plant
of today publishes no position (attitude only): every wingbeat is then rejected and counted, and
nothing is published; a plant that fills position gets one bundle per wingbeat (hold included)
and one pose per released sample."""

from __future__ import annotations

import pytest
from graph_runs import TEST_WINGBEATS, fly, small_graph

from mfi_common import bags

pytestmark = pytest.mark.graph


def test_mocap_in_the_open_loop_graph(tmp_path) -> None:
    config = small_graph()
    config['nodes']['mocap'] = {'package': 'mfi_sensors', 'executable': 'mocap_node'}
    run_dir = tmp_path / 'run'
    result = fly(config, run_dir)
    assert result.ok, result.reason
    assert result.exit_codes['mocap'] == 0
    data = bags.read_messages(result.bag)
    plant = data['/mfi/plant/wingbeat']  # the hold may repeat (the hello): so may its bundle
    assert sorted({m.wingbeat_index for _, m in plant}) == list(range(-1, TEST_WINGBEATS))
    bundles = data.get('/mfi/mocap/wingbeat', [])
    poses = data.get('/mfi/mocap/pose', [])
    log = (run_dir / 'logs' / 'mocap.log').read_text()
    if not len(plant[0][1].position):  # the attitude-only plant (before the 6-DOF plant lands)
        assert not bundles and not poses
        assert 'without position' in log and 'no pose to track' in log
    else:
        first = {m.wingbeat_index: m for _, m in reversed(bundles)}  # repeats are equal
        assert sorted(first) == list(range(-1, TEST_WINGBEATS))
        assert len(poses) == sum(m.num_samples for m in first.values()) > 0
