"""Integral action of the attitude LQR (issue 11, hover robustness): the augmented design against
closed forms (the steady state under a constant torque disturbance, the augmented closed loop's
poles), the anti-windup rules, the option off by default, and on the real batch plant a centre-of-
mass offset's steady pitch removed."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from paper import SHIPPED_MODEL

from mfi_control.closed_loop import fly_insects
from mfi_control.errors import ControlConfigError, GainError
from mfi_control.lqr import (
    INTEGRAL_ON_Q_DIAG,
    ControllerConfig,
    LqrController,
    design_integral_lqr,
    design_lqr,
)
from mfi_control.model_file import load_model
from mfi_control.robustness import (
    Maneuver,
    PerturbationRanges,
    draw_perturbation,
    plant_config,
    sensor_config,
)

pytestmark = pytest.mark.core

ROOT = Path(__file__).resolve().parents[2]
HOVER = ROOT / 'scenarios' / 'hover_noise.yaml'
#: Every angle integrated (the documented setting integrates roll and pitch only).
EVERY_ANGLE = (500.0, 1000.0, 1000.0)


@pytest.fixture(scope='module')
def model():
    return load_model(SHIPPED_MODEL)


def integral_controller(model, q=INTEGRAL_ON_Q_DIAG, **kw) -> LqrController:
    return LqrController.from_model(model, config=ControllerConfig(integral_q_diag=q, **kw))[0]


def fly_linear(model, controller, d, n):
    """x(k+1) = A x + B u + d on the identified model from rest; returns (x, u) histories."""
    x, xs, us = np.zeros(6), [], []
    for _ in range(n):
        u = controller.step(x)
        x = model.A @ x + model.B @ u + d
        xs.append(x.copy())
        us.append(u)
    return np.array(xs), np.array(us)


def test_off_by_default_is_the_papers_lqr(model):
    assert not ControllerConfig().integral
    c, d = LqrController.from_model(model)
    np.testing.assert_array_equal(c.K, design_lqr(model.A, model.B).K)
    assert np.all(c.K_i == 0)
    y = np.array([0.1, -0.05, 0.2, 0.3, -0.1, 0.05])
    for _ in range(5):  # no state: the same reading gives the same command
        np.testing.assert_allclose(c.step(y), np.clip(-d.K @ y, -1, 1), rtol=1e-12, atol=0)


def test_augmented_closed_loop_poles_and_zero_steady_error_under_a_constant_torque(model):
    A, B, T = model.A, model.B, model.wingbeat_period_s
    design = design_integral_lqr(A, B, T, EVERY_ANGLE)
    # The poles of the loop as built from K and K_i (not the design's own report).
    C = np.hstack([np.eye(3), np.zeros((3, 3))])
    closed = np.block([[A - B @ design.K, -B @ design.K_i], [T * C, np.eye(3)]])
    poles = np.linalg.eigvals(closed)
    assert np.max(np.abs(poles)) < 1.0
    np.testing.assert_allclose(np.sort(np.abs(poles)), np.sort(np.abs(design.poles)), atol=1e-9)
    # A constant torque: d in the rate rows, 10% of a full pitch input's rate change.
    d = np.zeros(6)
    d[3:] = B[3:] @ np.array([0.02, 0.1, 0.1])
    x, u = fly_linear(model, integral_controller(model, q=EVERY_ANGLE), d, 1500)
    # Closed form of the rest point with integral action: zero angle and rate error, and the
    # input cancels the torque, B22 u = -d (B22 invertible).
    np.testing.assert_allclose(x[-1], 0.0, atol=1e-9)
    np.testing.assert_allclose(u[-1], -np.linalg.solve(B[3:], d[3:]), rtol=1e-6)
    # The plain LQR rests at the closed form x = (I - (A - B K))^-1 d, a nonzero angle error.
    K = design_lqr(A, B).K
    x_plain, _ = fly_linear(model, LqrController(K), d, 1500)
    rest = np.linalg.solve(np.eye(6) - (A - B @ K), d)
    np.testing.assert_allclose(x_plain[-1], rest, rtol=1e-6, atol=1e-12)
    assert np.max(np.abs(rest[:3])) > np.radians(1.0)


def test_only_weighted_angles_are_integrated(model):
    design = design_integral_lqr(model.A, model.B, model.wingbeat_period_s, (0.0, 1000.0, 0.0))
    assert np.all(design.K_i[:, [0, 2]] == 0) and np.any(design.K_i[:, 1] != 0)
    c = integral_controller(model, q=(0.0, 1000.0, 0.0))
    c.step([0.01, 0.01, 0.01, 0, 0, 0])
    np.testing.assert_allclose(c.integral, [0.0, 0.01 * model.wingbeat_period_s, 0.0])


def test_anti_windup_saturation_and_zone(model):
    T = model.wingbeat_period_s
    c = integral_controller(model, q=EVERY_ANGLE, integral_zone_rad=0.2)
    c.step([0.1, -0.1, 0.05, 0, 0, 0])  # in the zone, not saturated: z += T e
    np.testing.assert_allclose(c.integral, T * np.array([0.1, -0.1, 0.05]))
    before = c.integral.copy()
    c.step([0.3, 0.0, 0.05, 0, 0, 0])  # roll outside the zone: only yaw is added
    assert np.all(np.abs(c.last_u) < 1.0)
    np.testing.assert_allclose(c.integral, before + T * np.array([0.0, 0.0, 0.05]))
    c2 = integral_controller(model, q=EVERY_ANGLE)
    c2.step([0.1, 0.0, 0.0, 50.0, 0, 0])  # inside the zone, but the command saturates
    assert np.max(np.abs(c2.last_u)) == 1.0 and np.all(c2.integral == 0)


def test_integral_options_are_validated():
    with pytest.raises(ControlConfigError, match='integral_q_diag'):
        ControllerConfig(integral_q_diag=(1.0, -1.0, 0.0))
    with pytest.raises(ControlConfigError, match='integral_q_diag'):
        ControllerConfig(integral_q_diag=(1.0, 2.0))
    with pytest.raises(ControlConfigError, match='integral_zone_rad'):
        ControllerConfig(integral_zone_rad=0.0)
    with pytest.raises(GainError, match='integral weights'):
        design_integral_lqr(np.eye(6), np.ones((6, 3)), 1 / 150, (np.nan, 0, 0))


def test_scenario_integral_parameters_reach_the_batch_controller(tmp_path):
    m = Maneuver.from_scenario(HOVER)
    assert not m.controller_config().integral
    on = m.with_integral(INTEGRAL_ON_Q_DIAG)
    assert on.controller_config().integral_q_diag == INTEGRAL_ON_Q_DIAG
    params = on.config['nodes']['controller']['parameters']
    assert params['integral_q_diag'] == list(INTEGRAL_ON_Q_DIAG)
    bad = tmp_path / 'bad.yaml'
    bad.write_text(HOVER.read_text().replace('{large_angle: none}', '{q_diag: [1, 1, 1, 1, 1]}'))
    with pytest.raises(ControlConfigError, match='integral_q_diag'):
        Maneuver.from_scenario(bad)


def test_integral_action_removes_a_com_offsets_steady_pitch_on_the_plant(model):
    # One insect with only a 50 um forward CoM offset (no other perturbation, noise-free model
    # draw off), flown with and without integral action for 300 wingbeats from level hover.
    zero = PerturbationRanges(mass=0, inertia=0, wing_size=0, thorax=0, com_offset_m=0,
                              sensor_gain=0, noise_factor=1.0, model=False)
    p = replace(draw_perturbation(0, zero), com_offset_m=(5e-5, 0.0, 0.0))
    plain = LqrController.from_model(model)[0]
    integ = integral_controller(model)
    res = fly_insects([plain, integ], np.zeros(3), 300, [sensor_config(p)] * 2,
                      plant_configs=[plant_config(p)] * 2, keep_thorax=False)
    pitch = np.degrees(res.truth[:, -50:, 1].mean(axis=1))
    # The plain loop holds a steady pitch (docs/control.md: ~0.23 deg per um of x offset), the
    # integral loop brings it to the sensor-noise level.
    assert abs(pitch[0]) > 5.0, pitch
    assert abs(pitch[1]) < 0.5, pitch
    assert np.max(res.peak_thorax_uNm) <= 10.0 + 1e-6
