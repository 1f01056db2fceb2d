"""Position control core (issue 10, item 4): trajectory closed forms, the translational least
squares on a known synthetic model, the cascade's stability and signs, the mocap filter, the
position metrics' closed forms, the model file's translational section."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from paper import SHIPPED_MODEL

from mfi_control.errors import (
    InsufficientDataError,
    ModelFileError,
    RankDeficientError,
)
from mfi_control.lqr import ControllerConfig, LqrController
from mfi_control.model_file import load_model, model_from_dict, save_model
from mfi_control.position import Dither, OuterLoopConfig, PositionController, PositionFilter
from mfi_control.position_metrics import disturbance_metrics, step_metrics_3d, tracking_metrics
from mfi_control.position_model import (
    GRAVITY_M_S2,
    REGRESSOR_NAMES,
    TranslationRecord,
    fit_translational,
    heading_frame,
    nominal_model,
)
from mfi_control.trajectory import Trajectory

ROOT = Path(__file__).resolve().parents[2]
HOVER_MODEL = ROOT / 'ros2_ws/src/mfi_control/config/hover_model.yaml'


# --- trajectories ---------------------------------------------------------------------------

def test_circle_lies_on_its_circle_at_its_speed_and_centripetal_acceleration():
    r, s, p0 = 0.1, 0.25, np.array([0.2, -0.1, 0.3])
    tr = Trajectory('circle', tuple(p0), radius_m=r, speed_m_s=s, start_s=0.5, ramp_s=0.4)
    centre = p0 - [r, 0, 0]
    for t in np.linspace(1.0, 4.0, 13):  # after the ramp
        ref = tr.at(t)
        assert np.linalg.norm(ref.position_m - centre) == pytest.approx(r, rel=1e-12)
        assert np.linalg.norm(ref.velocity_m_s) == pytest.approx(s, rel=1e-12)
        assert np.linalg.norm(ref.acceleration_m_s2) == pytest.approx(s * s / r, rel=1e-12)
        assert ref.position_m[2] == p0[2]
    np.testing.assert_allclose(tr.at(0.2).position_m, p0)  # holds before the start


def test_circle_velocity_and_acceleration_are_the_derivatives_ramp_included():
    tr = Trajectory('circle', (0, 0, 0), radius_m=0.1, speed_m_s=0.25, start_s=0.1, ramp_s=0.5)
    h = 1e-6
    for t in (0.2, 0.45, 0.7, 1.3):
        d = (tr.at(t + h).position_m - tr.at(t - h).position_m) / (2 * h)
        dd = (tr.at(t + h).velocity_m_s - tr.at(t - h).velocity_m_s) / (2 * h)
        np.testing.assert_allclose(tr.at(t).velocity_m_s, d, atol=1e-7)
        np.testing.assert_allclose(tr.at(t).acceleration_m_s2, dd, atol=1e-5)


def test_step_jumps_by_its_offset_at_its_time():
    tr = Trajectory('step', (0, 0, 0.3), step_m=(0, 0.1, 0), start_s=0.5)
    np.testing.assert_allclose(tr.at(0.49).position_m, [0, 0, 0.3])
    np.testing.assert_allclose(tr.at(0.5).position_m, [0, 0.1, 0.3])


# --- model and identification ---------------------------------------------------------------

def _synthetic_records(C, n_records=6, K=400, seed=0, noise=0.0):
    """Records whose velocity obeys a_h = C phi exactly (plus optional acceleration noise)."""
    rng = np.random.default_rng(seed)
    recs = []
    for i in range(n_records):
        f = 122.0 + rng.uniform(-4, 4, K)
        att = np.column_stack([rng.uniform(-0.05, 0.05, (K, 2)), rng.uniform(-0.5, 0.5, K)])
        u = rng.uniform(-0.1, 0.1, (K, 3))
        v_end = np.zeros((K, 3))
        v_mean = np.zeros((K, 3))
        v = rng.uniform(-0.1, 0.1, 3)
        v_end[0] = v
        for k in range(1, K):
            vm = v + rng.uniform(-0.01, 0.01, 3)  # the mean velocity is a regressor of its own
            phi = np.array([1.0, f[k], att[k, 0], att[k, 1], *heading_frame(vm, att[k, 2]),
                            *u[k]])
            a_h = C @ phi + noise * rng.standard_normal(3)
            v = v + heading_frame(a_h, -att[k, 2]) / f[k]
            v_end[k], v_mean[k] = v, vm
        recs.append(TranslationRecord(f'synthetic {i}', f, att, v_end, v_mean, u))
    return recs


def _known_coefficients():
    C = nominal_model().coefficients.copy()
    C[:, 4:7] = np.diag([-3.0, -2.0, -1.5])
    C[0, 8:10] = -0.9
    C[2, 7] = 0.05
    return C


def test_least_squares_recovers_a_known_linear_model():
    C = _known_coefficients()
    model = fit_translational(_synthetic_records(C))
    np.testing.assert_allclose(model.coefficients, C, rtol=1e-7, atol=1e-7)
    assert min(model.fit_statistics['r_squared'].values()) > 1 - 1e-9


def test_least_squares_with_noise_is_unbiased_within_its_scatter():
    C = _known_coefficients()
    model = fit_translational(_synthetic_records(C, noise=0.05, seed=4))
    assert abs(model.lift_slope_m_s2_per_hz - C[2, 1]) < 0.01 * C[2, 1]
    np.testing.assert_allclose(model.tilt_gain, C[:2, 2:4], atol=0.3)


def test_fit_refuses_a_regressor_never_excited_and_too_little_data():
    recs = _synthetic_records(_known_coefficients(), n_records=2, K=200)
    held = [replace(r, frequency_hz=np.full_like(r.frequency_hz, 122.0)) for r in recs]
    with pytest.raises(RankDeficientError, match='frequency_hz'):
        fit_translational(held)
    with pytest.raises(InsufficientDataError, match='too few'):
        fit_translational([replace(r, frequency_hz=r.frequency_hz[:20],
                                   attitude_rad=r.attitude_rad[:20],
                                   velocity_end_m_s=r.velocity_end_m_s[:20],
                                   mean_velocity_m_s=r.mean_velocity_m_s[:20],
                                   inputs=r.inputs[:20]) for r in recs[:1]])


def test_nominal_model_small_angle_signs_and_hover():
    m = nominal_model()
    # R = Rz Ry Rx, lift on body +z: body z in the fixed frame = (sin p cos r, -sin r, ...).
    np.testing.assert_allclose(m.tilt_gain, [[0.0, GRAVITY_M_S2], [-GRAVITY_M_S2, 0.0]])
    f0 = m.hover_frequency_hz
    assert 120.0 < f0 < 130.0  # physics_notes: "hover near 124 Hz"
    phi = np.zeros(len(REGRESSOR_NAMES))
    phi[0], phi[1] = 1.0, f0
    np.testing.assert_allclose(m.predict(phi[None]), 0.0, atol=1e-12)


def test_model_file_carries_the_translational_model_and_old_files_still_load(tmp_path):
    model = load_model(HOVER_MODEL)
    assert model.translational is not None
    out = save_model(tmp_path / 'm.yaml', model)
    again = load_model(out)
    np.testing.assert_array_equal(again.translational.coefficients,
                                  model.translational.coefficients)
    assert again.translational.trim_inputs == model.translational.trim_inputs
    old = load_model(SHIPPED_MODEL)
    assert old.translational is None
    d = model.to_dict()
    d['translational']['coefficients'][2][1] = -0.1  # lift falling with frequency
    with pytest.raises(ModelFileError, match='lift slope'):
        model_from_dict(d)


# --- the cascade ----------------------------------------------------------------------------

def _controller(traj=None, **cfg):
    model = load_model(HOVER_MODEL)
    att, _ = LqrController.from_model(
        model, config=ControllerConfig(frequency_hz=1 / model.wingbeat_period_s))
    return PositionController(model.translational, model, att, traj or Trajectory(),
                              OuterLoopConfig(**cfg))


def test_cascade_is_stable_on_the_identified_models():
    c = _controller()
    assert np.max(np.abs(c.design.poles)) < 1.0
    # and on the nominal first-principles map (the prior of the first campaign)
    model = load_model(HOVER_MODEL)
    att, _ = LqrController.from_model(
        model, config=ControllerConfig(frequency_hz=1 / model.wingbeat_period_s))
    prior = PositionController(nominal_model(), model, att, config=OuterLoopConfig(
        attitude_frequency_rtol=0.05))
    assert np.max(np.abs(prior.design.poles)) < 1.0


@pytest.mark.parametrize('offset, index, sign', [((0.01, 0, 0), 1, -1), ((0, 0.01, 0), 0, 1)])
def test_tilt_setpoint_steers_back_towards_the_reference(offset, index, sign):
    """x ahead of the reference: pitch down (a_x = +g pitch); y ahead: roll right (a_y =
    -g roll, roll > 0)."""
    c = _controller()
    cmd = c.step(0.0, np.zeros(6), np.asarray(offset), np.zeros(3), 1 / c.model.hover_frequency_hz)
    assert np.sign(cmd.attitude_setpoint_rad[index]) == sign
    assert abs(cmd.attitude_setpoint_rad[1 - index]) < abs(cmd.attitude_setpoint_rad[index])


def test_below_the_reference_flies_faster_and_saturates_in_range():
    c = _controller()
    f0 = c.model.hover_frequency_hz
    assert c.step(0.0, np.zeros(6), [0, 0, -0.01], np.zeros(3), 1 / f0).frequency_hz > f0
    # far below: the frequency climbs by the slew limit per wingbeat up to the usable range
    c = _controller()
    step = c.config.max_frequency_step_hz
    freqs = [c.step(0.0, np.zeros(6), [0, 0, -10.0], np.zeros(3), 1 / f0).frequency_hz
             for _ in range(60)]
    assert np.all(np.diff([f0, *freqs]) <= step + 1e-12)
    assert freqs[-1] == c.config.frequency_range_hz[1]
    tilt = c.step(0.0, np.zeros(6), [5.0, 5.0, 0], np.zeros(3), 1 / f0).attitude_setpoint_rad
    assert np.hypot(*tilt[:2]) == pytest.approx(c.config.max_tilt_rad)


def test_attitude_model_far_from_hover_is_refused():
    model = load_model(SHIPPED_MODEL)  # 150 Hz
    att, _ = LqrController.from_model(model)
    with pytest.raises(ValueError, match=r'150\.00 Hz'):
        PositionController(load_model(HOVER_MODEL).translational, model, att)


def test_dither_is_seeded_bounded_and_held():
    d = Dither(frequency_hz=3.0, tilt_rad=0.05, hold_wingbeats=10, seed=7)
    a, b = d.offsets(95), d.offsets(95)
    np.testing.assert_array_equal(a, b)
    assert np.all(np.abs(a[:, 0]) <= 3.0) and np.all(np.abs(a[:, 1:]) <= 0.05)
    np.testing.assert_array_equal(a[10:20], np.broadcast_to(a[10], (10, 3)))
    assert not np.array_equal(a[0], a[10])


# --- the mocap filter -----------------------------------------------------------------------

def test_filter_tracks_constant_acceleration_exactly_without_noise():
    acc, v0, p0 = np.array([0.2, -0.1, 0.05]), np.array([0.1, 0.0, -0.2]), np.array([1, 2, 3.])
    f = PositionFilter(position_noise_m=1e-4, accel_noise_m_s2=0.3)
    f.reset(p0, v0, 0.0)
    f.set_acceleration(acc)
    t = np.arange(1, 500) / 500.0
    f.add(t, p0 + np.outer(t, v0) + 0.5 * np.outer(t * t, acc))
    p, v = f.predict(1.01)
    np.testing.assert_allclose(p, p0 + v0 * 1.01 + 0.5 * acc * 1.01 ** 2, atol=1e-12)
    np.testing.assert_allclose(v, v0 + acc * 1.01, atol=1e-10)


def test_filter_rejects_non_finite_and_out_of_order_samples():
    f = PositionFilter()
    f.add([0.01, 0.02], [[0, 0, 0], [np.nan, 0, 0]])
    f.add([0.005], [[0, 0, 0]])
    assert f.rejected == 2 and f.fused == 1


# --- metrics --------------------------------------------------------------------------------

def test_tracking_metrics_of_a_known_error():
    t = np.arange(200) / 100.0
    e = np.column_stack([0.003 * np.ones(200), 0.004 * np.sin(2 * np.pi * t), np.zeros(200)])
    m = tracking_metrics(t, e, np.zeros(3), skip_s=1.0)
    # After 1 s: |e|^2 = 9e-6 + 16e-6 sin^2 over whole periods: mean 9e-6 + 8e-6.
    assert m['rms_error_m'] == pytest.approx(np.sqrt(17e-6), rel=1e-2)
    assert m['max_error_m'] == pytest.approx(0.005, rel=1e-3)
    assert m['n_wingbeats_scored'] == 100


def test_step_metrics_of_a_first_order_and_an_overshooting_response():
    tau, dt = 0.2, 1e-3
    t = np.arange(3000) * dt
    delta = np.array([0.0, 0.1, 0.0])
    y = np.outer(1 - np.exp(-np.maximum(t - 0.5, 0) / tau), delta)
    m = step_metrics_3d(t, y, (0, 0, 0), delta, 0.5)
    assert m['settling_time_s'] == pytest.approx(tau * np.log(20), abs=2 * dt)
    assert m['overshoot'] == 0.0
    zeta, wn = 0.5, 10.0  # second order: overshoot exp(-pi zeta / sqrt(1 - zeta^2)) = 16.3%
    wd, s = wn * np.sqrt(1 - zeta ** 2), np.maximum(t - 0.5, 0)
    resp = 1 - np.exp(-zeta * wn * s) * (np.cos(wd * s) + zeta / np.sqrt(1 - zeta ** 2)
                                         * np.sin(wd * s))
    m2 = step_metrics_3d(t, np.outer(resp, delta), (0, 0, 0), delta, 0.5)
    assert m2['overshoot'] == pytest.approx(np.exp(-np.pi * zeta / np.sqrt(1 - zeta ** 2)),
                                            abs=1e-4)


def test_disturbance_metrics_peak_and_recovery():
    t = np.arange(1000) / 100.0
    dev = np.where(t >= 2.0, 0.02 * np.exp(-(t - 2.0) / 0.5), 0.0)
    p = np.column_stack([dev, np.zeros_like(t), np.zeros_like(t)])
    m = disturbance_metrics(t, p, np.zeros(3), 2.0, band_m=0.005)
    assert m['peak_deviation_m'] == pytest.approx(0.02)
    assert m['recovery_time_s'] == pytest.approx(0.5 * np.log(4), abs=0.011)
