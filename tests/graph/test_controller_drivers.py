"""The LQR controller works the same whatever drives it: flown in lockstep through the plant and
sensors, replayed from that run's bag by the bag-replay driver (it must send the very same
commands), and in paced mode (every wingbeat flown, limits held)."""

from __future__ import annotations

import copy
import re

import pytest
from graph_runs import ROOT, fly

from mfi_bringup.launcher import load_config
from mfi_common import bags, latency
from mfi_control.maneuver_report import report_run

pytestmark = pytest.mark.graph

#: Wingbeats of these runs: enough for the turn to be well under way (paper: ~50 to settle).
WINGBEATS = 30


def _yaw_graph(**run) -> dict:
    config = copy.deepcopy(load_config(ROOT / 'scenarios' / 'yaw_90.yaml'))
    config['run'].update({'num_wingbeats': WINGBEATS, 'wall_timeout_s': 240.0}, **run)
    return config


@pytest.fixture(scope='module')
def lockstep_run(tmp_path_factory):
    result = fly(_yaw_graph(), tmp_path_factory.mktemp('yaw') / 'run')
    assert result.ok, result.reason
    return result


def _replay_graph(bag, name: str, **parameters) -> dict:
    """The bag-replay driver and the yaw maneuver's controller, nothing else."""
    return {
        'run': {'name': name, 'wall_timeout_s': 240.0},
        'record': False,
        'nodes': {
            'replay': {'package': 'mfi_bringup', 'executable': 'bag_replay_node',
                       'parameters': {'bag': str(bag), **parameters}},
            'controller': copy.deepcopy(_yaw_graph()['nodes']['controller']),
        },
        'setpoint': _yaw_graph()['setpoint'],
    }


def test_bag_replay_driver_gets_the_same_commands(lockstep_run, tmp_path) -> None:
    result = fly(_replay_graph(lockstep_run.bag, 'replay'), tmp_path / 'run')
    assert result.ok, result.reason
    log = (tmp_path / 'run' / 'logs' / 'replay.log').read_text()
    m = re.search(r'(\d+) commands received.*max \|command - bag command\| = (\S+)', log)
    assert m, log[-2000:]
    assert int(m.group(1)) >= WINGBEATS
    assert float(m.group(2)) == 0.0  # the same readings give the same commands, bit for bit


def test_bag_replay_driver_paced_reports_the_round_trip(lockstep_run, tmp_path) -> None:
    """Paced, the driver (the hardware loop's stand-in) keeps each wingbeat's round trip, from
    its readings out to the command they asked for, and logs it as the plant does."""
    result = fly(_replay_graph(lockstep_run.bag, 'replay_paced', mode='paced'), tmp_path / 'run')
    assert result.ok, result.reason
    log = (tmp_path / 'run' / 'logs' / 'replay.log').read_text()
    m = re.search(r'end of bag: (\d+) wingbeats published, (\d+) commands received', log)
    lat = latency.parse(log)
    assert m and lat, log[-2000:]
    published, received = int(m.group(1)), int(m.group(2))
    assert published == WINGBEATS + 1  # the hold and every flown wingbeat of the bag
    # One latency per paced wingbeat whose command came (the hold, before pacing, is not one):
    # never more than were paced or received.
    assert 1 <= lat['count'] <= min(published - 1, received)
    assert 0 < lat['p50_ms'] <= lat['p99_ms'] <= lat['max_ms']


def test_controller_reads_no_truth(lockstep_run) -> None:
    """The controller's subscriptions, as recorded in its run: sensors and setpoint only."""
    topics = {t.name for t in bags.bag_summary(lockstep_run.bag).topics}
    assert '/mfi/truth/state' in topics  # the truth is there, for the recorder
    log = (lockstep_run.run_dir / 'logs' / 'controller.log').read_text()
    assert 'truth' not in log


def test_paced_mode_flies_the_maneuver_within_limits(tmp_path) -> None:
    result = fly(_yaw_graph(mode='paced', real_time_factor=1.0), tmp_path / 'run')
    assert result.ok, result.reason
    metrics = report_run(result.bag, tmp_path / 'report', target_rad=[0.0, 0.0, 0.0],
                         axis='yaw', name='yaw_90_paced')
    assert metrics['n_wingbeats'] == WINGBEATS
    assert metrics['thorax_limits']['within_limit']
    assert metrics['thorax_continuity']['continuous']
    # The turn is under way towards the setpoint (yaw 90 deg -> 0): a fifth of the step done.
    assert abs(metrics['step']['final_error_rad']) < 0.8 * abs(metrics['step']['step_rad'])
