"""Position scenarios through the full graph (issue 10, items 4-6): plant in 6-DOF, three
sensors, the motion capture, the position controller and the recorder, flown with fly.py's
semantics (mfi_bringup.maneuver_flight.fly) and scored from the bag's truth; the same scenario on
the batch path (mfi_bringup.position_flight) flies the same wingbeats."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from mfi_bringup import launcher
from mfi_bringup.maneuver_flight import fly
from mfi_bringup.position_flight import fly_batch_scenario
from mfi_control.position_report import load_position_record

pytestmark = pytest.mark.graph

ROOT = Path(__file__).resolve().parents[2]
#: Issue 10's hover target [m RMS, 3-D, after the first second].
HOVER_TARGET_M = 5e-3
#: Hover: 2.4 s at the hover frequency (the first second is not scored).
HOVER_WINGBEATS = 300
#: Altitude step at 0.5 s; it settles in ~150 wingbeats (batch, docs/control.md): 3.3 s flown.
STEP_WINGBEATS = 400


def test_hover_hold_through_the_graph_meets_the_target_and_matches_the_batch_path(tmp_path):
    metrics = fly(ROOT / 'scenarios/hover_hold.yaml', tmp_path / 'run', None,
                  [f'run.num_wingbeats={HOVER_WINGBEATS}'], log=lambda *a: None)
    pos = metrics['position']
    assert pos['rms_error_m'] <= HOVER_TARGET_M
    assert metrics['thorax_limits']['within_limit'] and metrics['thorax_continuity']['continuous']
    assert Path(metrics['figure']).is_file()
    assert json.loads((tmp_path / 'run/metrics.json').read_text())['position'] == pos
    # The batch loop with the graph's seed: the same sensor and mocap draws, the same flight.
    config = launcher.apply_overrides(launcher.load_config(ROOT / 'scenarios/hover_hold.yaml'),
                                      [f'run.num_wingbeats={HOVER_WINGBEATS}'])
    seed = int(config['run']['seed'])
    batch = fly_batch_scenario(config, [seed], HOVER_WINGBEATS)['per_seed'][seed]
    assert batch['rms_error_m'] == pytest.approx(pos['rms_error_m'], rel=1e-6)
    record = load_position_record(metrics['bag'])
    assert record.index.size == HOVER_WINGBEATS
    assert np.all(np.isfinite(record.attitude_setpoint_rad[1:]))


def test_altitude_step_through_the_graph_settles(tmp_path):
    metrics = fly(ROOT / 'scenarios/altitude_step.yaml', tmp_path / 'run', None,
                  [f'run.num_wingbeats={STEP_WINGBEATS}'], log=lambda *a: None)
    step = metrics['position']['step']
    assert step['settled'] and step['settling_time_wingbeats'] < STEP_WINGBEATS - 100
    assert step['overshoot_percent'] < 20.0
    assert metrics['thorax_limits']['within_limit']
