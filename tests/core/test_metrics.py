"""Maneuver metrics against analytic step responses and synthetic thorax inputs."""

import json

import numpy as np
import pytest

from mfi_common.timing import WINGBEAT_FREQUENCY_HZ, wingbeat_period_s
from mfi_control.metrics import (
    maneuver_report,
    step_metrics,
    thorax_continuity,
    thorax_limits,
)

pytestmark = pytest.mark.core


def test_first_order_step_settling_time_closed_form():
    # a(k) = target (1 - p^k): |a - target| <= 5% |target| from k >= ln(0.05)/ln(p).
    p, target = 0.9, np.pi / 2
    k = np.arange(200)
    m = step_metrics(target * (1 - p**k), target)
    assert m['settling_time_wingbeats'] == int(np.ceil(np.log(0.05) / np.log(p)))
    assert m['overshoot_fraction'] == 0.0


def test_second_order_overshoot_closed_form():
    # Underdamped discrete response: peak overshoot exp(-zeta pi / sqrt(1 - zeta^2)) (sampled).
    zeta, wn, dt = 0.3, 0.2, 0.05
    t = np.arange(0, 400, dt)
    wd = wn * np.sqrt(1 - zeta**2)
    y = 1 - np.exp(-zeta * wn * t) * (
        np.cos(wd * t) + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * t)
    )
    m = step_metrics(y, 1.0)
    np.testing.assert_allclose(
        m['overshoot_fraction'], np.exp(-zeta * np.pi / np.sqrt(1 - zeta**2)), rtol=1e-3
    )


def test_unsettled_and_roll_recovery_through_pi():
    assert step_metrics(np.linspace(0, 0.5, 50), 1.0)['settling_time_wingbeats'] is None
    # Upside-down start reported as -pi then +pi (wrap): unwrap keeps the step at pi.
    roll = np.concatenate([[-np.pi + 1e-3, np.pi - 1e-3], np.pi * 0.9 ** np.arange(1, 80)])
    m = step_metrics(roll, 0.0)
    np.testing.assert_allclose(abs(m['step_rad']), np.pi, atol=1e-2)
    assert m['settled']


def synthetic_thorax(n_wb=5, n=100, amp=9.0, jump_at=None):
    f = WINGBEAT_FREQUENCY_HZ
    dt = 1 / f / n
    t = (np.arange(n_wb * n) + 1) * dt
    u1 = amp * np.sin(2 * np.pi * f * t - 2.67)
    if jump_at is not None:
        u1[jump_at * n :] += 2.0  # a 2 uNm step, > 1.5 x the 0.57 uNm fine-step change
    u = np.zeros((n_wb, n, 2, 2))
    u[..., 0, 0] = u1.reshape(n_wb, n)
    u[..., 1, 1] = (0.7 * u1).reshape(n_wb, n)
    return u


def test_thorax_limits_and_continuity():
    u = synthetic_thorax()
    lim = thorax_limits(u)
    assert lim['within_limit']
    np.testing.assert_allclose(lim['peak_thorax_input_uNm'], 9.0, rtol=1e-3)
    assert not thorax_limits(synthetic_thorax(amp=10.5))['within_limit']
    cont = thorax_continuity(u)
    assert cont['continuous']
    # the largest one-step change of 9 sin(wt) is 9 w dt = 9 * 2 pi / 100 uNm
    np.testing.assert_allclose(cont['max_interior_step_uNm'][0], 9 * 2 * np.pi / 100, rtol=1e-3)
    bad = thorax_continuity(synthetic_thorax(jump_at=3))
    assert not bad['continuous']
    assert bad['first_discontinuity_after_wingbeat'] == 2


def test_maneuver_report_is_json_able():
    k = np.arange(100)
    ang = np.zeros((100, 3))
    ang[:, 2] = np.pi / 2 * (1 - 0.9**k)
    rep = maneuver_report(
        ang, [0, 0, np.pi / 2], 2, synthetic_thorax(100), wingbeat_period_s=wingbeat_period_s()
    )
    json.dumps(rep)
    assert rep['thorax_limits']['within_limit']
    assert rep['step']['settling_time_wingbeats'] == 29
