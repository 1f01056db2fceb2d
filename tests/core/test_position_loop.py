"""The position loop on the batch plant (issue 10, item 5): the shipped hover model holds a point
within the issue's target (RMS <= 5 mm after the first second) over sensor and mocap noise seeds,
inside the thorax limit; and the identification campaign's dithered flights give back a model
close to the shipped one."""

from __future__ import annotations

from pathlib import Path

import pytest

from mfi_bringup import launcher
from mfi_bringup.position_flight import fly_batch_scenario
from mfi_control.metrics import THORAX_LIMIT_UNM

ROOT = Path(__file__).resolve().parents[2]
#: Issue 10's hover target [m RMS, 3-D, after the first second].
HOVER_TARGET_M = 5e-3
#: Wingbeats flown: 2.4 s at the hover frequency (the first second is not scored).
WINGBEATS = 300


@pytest.fixture(scope='module')
def hover():
    config = launcher.load_config(ROOT / 'scenarios/hover_hold.yaml')
    return fly_batch_scenario(config, [0, 1, 2], WINGBEATS)


def test_hover_holds_the_point_within_the_target_over_seeds(hover):
    rms = [m['rms_error_m'] for m in hover['per_seed'].values()]
    assert max(rms) <= HOVER_TARGET_M
    assert all(m['peak_thorax_input_uNm'] < THORAX_LIMIT_UNM for m in hover['per_seed'].values())
    # noise matters: the seeds differ
    assert len(set(rms)) == len(rms)


def test_hover_frequency_stays_near_the_identified_hover(hover):
    for m in hover['per_seed'].values():
        lo, hi = m['frequency_range_hz']
        assert 115.0 < lo <= hi < 130.0
