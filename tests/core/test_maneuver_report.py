"""maneuver_report: metrics of synthetic records against closed forms, and the figure (issue 7)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mfi_common.timing import wingbeat_period_s
from mfi_control.errors import ControlConfigError, ShapeError
from mfi_control.maneuver_report import (
    ManeuverRecord,
    maneuver_metrics,
    plot_maneuver,
)

pytestmark = pytest.mark.core

T = wingbeat_period_s()
N_SAMPLES = 100


def record(angles: np.ndarray, thorax: np.ndarray | None = None, y_offset: float = 0.0):
    K = angles.shape[0]
    truth = np.zeros((K, 6))
    truth[:, :3] = angles
    t = (np.arange(K)[:, None] + (np.arange(N_SAMPLES)[None] + 1) / N_SAMPLES) * T
    if thorax is None:  # Eq. 10-like steady inputs: continuous sines at the wingbeat frequency
        ph = 2 * np.pi * t / T
        thorax = np.stack([np.stack([5.64 * np.sin(ph - 2.67), 6.48 * np.sin(ph - 2.47)], -1)] * 2,
                          axis=-2)
    return ManeuverRecord(
        index=np.arange(K), truth=truth, y=truth + y_offset, t_s=t,
        omega_samples=np.zeros((K, N_SAMPLES, 3)), thorax_uNm=thorax,
        command=np.zeros((K, 3)), period_s=T)


def test_first_order_yaw_step_settles_at_the_closed_form_wingbeat():
    # yaw(k) = 90 deg a^k towards 0: inside 5% from k = ceil(ln 0.05 / ln a).
    a = 0.95
    k = np.arange(150)
    ang = np.zeros((150, 3))
    ang[:, 2] = (np.pi / 2) * a**k
    m = maneuver_metrics(record(ang), (0.0, 0.0, 0.0), 'yaw', 'yaw_90')
    assert m['step']['settling_time_wingbeats'] == math.ceil(math.log(0.05) / math.log(a))
    assert m['step']['overshoot_percent'] == 0.0
    assert m['paper']['settling_time_wingbeats'] == 50
    assert m['thorax_limits']['within_limit'] and m['thorax_continuity']['continuous']
    assert m['thorax_limits']['peak_thorax_input_uNm'] == pytest.approx(6.48, abs=0.01)
    json.dumps(m)  # JSON-able


def test_roll_recovery_from_near_pi_is_unwrapped_and_overshoot_measured():
    # roll from 179 deg to 0 with a 10% undershoot past zero, then back: overshoot 10%.
    K = 120
    k = np.arange(K)
    start = np.radians(179.0)
    roll = start * (1 - k / 40)
    roll = np.where(k < 44, roll, -0.1 * start * np.exp(-(k - 44) / 5.0))
    ang = np.zeros((K, 3))
    ang[:, 0] = np.angle(np.exp(1j * roll))
    m = maneuver_metrics(record(ang), (0.0, 0.0, 0.0), 'roll', 'upside_down')
    assert m['step']['overshoot_percent'] == pytest.approx(100 * 0.1 * start / start, rel=0.02)
    last_out = 44 + math.ceil(5.0 * math.log(0.1 / 0.05))
    assert m['step']['settling_time_wingbeats'] == last_out


def test_limit_breach_and_boundary_jump_are_flagged():
    K = 20
    ang = np.zeros((K, 3))
    ang[:, 2] = np.linspace(0.5, 0.0, K)
    base = record(ang)
    thorax = base.thorax_uNm.copy()
    thorax[7, 30, 1, 0] = 10.5  # one sample over the 10 uNm limit
    thorax[12:, :, 0, 1] += 2.0  # a 2 uNm step at the 11/12 boundary
    m = maneuver_metrics(record(ang, thorax), (0.0, 0.0, 0.0), 'yaw')
    assert not m['thorax_limits']['within_limit']
    assert m['thorax_limits']['first_wingbeat_over_limit'] == 7
    assert not m['thorax_continuity']['continuous']
    assert m['thorax_continuity']['first_discontinuity_after_wingbeat'] in (6, 7, 11)


def test_hover_hold_reports_rms_and_peak_deviation_and_sensor_error():
    rng = np.random.default_rng(0)
    ang = rng.normal(0.0, 0.01, (400, 3))
    m = maneuver_metrics(record(ang, y_offset=0.02), (0.0, 0.0, 0.0), None, 'hover_noise')
    for axis in ('roll', 'pitch', 'yaw'):
        assert m['hover']['rms_angle_deviation_rad'][axis] == pytest.approx(0.01, rel=0.15)
        assert m['hover']['peak_angle_deviation_rad'][axis] == pytest.approx(
            np.max(np.abs(ang[:, ('roll', 'pitch', 'yaw').index(axis)])))
    assert m['sensor_error']['rms']['w_x'] == pytest.approx(0.02)
    assert 'step' not in m


def test_bad_arguments_raise():
    ang = np.zeros((10, 3))
    with pytest.raises(ControlConfigError, match='axis'):
        maneuver_metrics(record(ang), (0, 0, 0), 'heading')
    with pytest.raises(ControlConfigError, match='target_rad'):
        maneuver_metrics(record(ang), (0, float('nan'), 0), 'yaw')
    r = record(ang)
    bad = ManeuverRecord(r.index, r.truth, r.y, r.t_s[:, :50], r.omega_samples, r.thorax_uNm,
                         r.command, r.period_s)
    with pytest.raises(ShapeError, match='samples'):
        maneuver_metrics(bad, (0, 0, 0), None)


def test_figure_is_written(tmp_path):
    ang = np.zeros((15, 3))
    ang[:, 2] = np.linspace(1.0, 0.0, 15)
    out = plot_maneuver(record(ang), tmp_path / 'fig.png', title='t')
    assert out.stat().st_size > 10_000
