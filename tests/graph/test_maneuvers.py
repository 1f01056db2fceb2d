"""A short 90 deg yaw maneuver through the full graph (plant, sensors, LQR controller, recorder),
scored from the bag with mfi_control.maneuver_report (issue 7, item 3).

The model is built from the plant's emergent torque map (docs/plant.md, Figs. 6/7 table) and the
body inertia, B22 = T J^-1 C, so this test does not depend on an identification run. Angle weights
10x the paper's make the turn settle well inside the 80 wingbeats flown (with the paper's weights
the poles at |z| ~ 0.97 need ~110 wingbeats; docs/control.md).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from mfi_bringup.maneuver_flight import fly
from mfi_common.timing import wingbeat_period_s

pytestmark = pytest.mark.graph

ROOT = Path(__file__).resolve().parents[2]
PERIOD_S = wingbeat_period_s()
#: Body inertia [kg m^2] (physics notes, docs/plant.md).
J_DIAG = np.array([4.2e-10, 6.9e-10, 4.2e-10])
#: Wingbeat-mean torque per unit input [uNm] (docs/plant.md emergent maps: rows roll, pitch, yaw;
#: columns gamma, alpha_l, alpha_r).
TORQUE_MAP_UNM = np.array([[-2.080, -0.516, 0.506], [0.002, -0.324, -0.322],
                           [0.161, 1.399, -1.418]])
UNM = 1e-6
#: Wingbeats flown: settling (<= 60 with the weights below) plus a margin to hold the band.
N_WINGBEATS = 80
SETTLING_BOUND_WINGBEATS = 60


def physics_model(path: Path) -> Path:
    A = np.eye(6)
    A[:3, 3:] = PERIOD_S * np.eye(3)
    B = np.zeros((6, 3))
    B[3:] = PERIOD_S * (TORQUE_MAP_UNM * UNM) / J_DIAG[:, None]
    path.write_text(yaml.safe_dump({
        'format': 'mfi_lti_model', 'format_version': 1, 'wingbeat_period_s': PERIOD_S,
        'state_names': ['roll', 'pitch', 'yaw', 'w_x', 'w_y', 'w_z'],
        'state_units': ['rad', 'rad', 'rad', 'rad/s', 'rad/s', 'rad/s'],
        'input_names': ['gamma', 'alpha_l', 'alpha_r'], 'A': A.tolist(), 'B': B.tolist(),
        'provenance': {'source': 'docs/plant.md torque map'}, 'fit_statistics': {}}))
    return path


def test_yaw_90_through_the_graph_settles_within_limits(tmp_path):
    metrics = fly(
        ROOT / 'scenarios' / 'yaw_90.yaml',
        tmp_path / 'run',
        physics_model(tmp_path / 'model.yaml'),
        [f'run.num_wingbeats={N_WINGBEATS}',
         'nodes.controller.parameters.q_diag=[100.0, 200.0, 200.0, 1.0, 1.0, 1.0]'],
        log=lambda *a: None,
    )
    on_disk = json.loads((tmp_path / 'run' / 'metrics.json').read_text())
    assert on_disk['step'] == metrics['step']
    assert on_disk['pacing'] is None  # lockstep: the plant waits for every command
    assert (tmp_path / 'run' / 'yaw_90.png').stat().st_size > 0
    assert metrics['n_wingbeats'] >= N_WINGBEATS - 1
    step = metrics['step']
    assert step['settled'] and step['settling_time_wingbeats'] <= SETTLING_BOUND_WINGBEATS
    assert abs(step['step_rad'] + np.pi / 2) < 0.05  # from ~90 deg to 0
    assert step['overshoot_percent'] < 5.0
    assert metrics['thorax_limits']['within_limit']
    assert metrics['thorax_limits']['peak_thorax_input_uNm'] <= 10.0
    assert metrics['thorax_continuity']['continuous']
    # The compass underestimates the start (sin 90 deg = 1 rad) and tracks once the angle is small.
    assert metrics['sensor_error']['peak']['yaw'] > 0.4


def test_yaw_90_with_a_command_every_4_wingbeats_through_the_graph(tmp_path):
    """command_period_wingbeats = 4 (issue 15): the controller still answers every wingbeat
    (lockstep), its commands change only at wingbeats 0, 4, 8, ..., and the turn settles."""
    from mfi_control.maneuver_report import load_record

    N = 4
    metrics = fly(
        ROOT / 'scenarios' / 'yaw_90.yaml',
        tmp_path / 'run',
        physics_model(tmp_path / 'model.yaml'),
        [f'run.num_wingbeats={N_WINGBEATS}',
         'nodes.controller.parameters.q_diag=[100.0, 200.0, 200.0, 1.0, 1.0, 1.0]',
         f'nodes.controller.parameters.command_period_wingbeats={N}'],
        log=lambda *a: None,
    )
    record = load_record(metrics['bag'])
    assert np.all(np.isfinite(record.command))  # a command recorded for every wingbeat
    changed = record.index[1:][np.any(np.diff(record.command, axis=0) != 0.0, axis=1)]
    assert changed.size >= 5 and np.all(changed % N == 0), changed.tolist()
    step = metrics['step']
    assert step['settled'] and step['settling_time_wingbeats'] <= SETTLING_BOUND_WINGBEATS
    assert np.max(np.abs(record.truth[-10:, :3])) < np.radians(5.0)
    assert metrics['thorax_limits']['within_limit']
