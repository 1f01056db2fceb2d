"""LQR design against closed forms, controller behaviour, model file validation, and the closed
loop on the real batch plant with the sensors (the paper's maneuvers, as scenarios/ fly them)."""

from pathlib import Path

import numpy as np
import pytest
import yaml
from paper import SHIPPED_MODEL

from mfi_common.rotation import wrap_angle
from mfi_common.timing import wingbeat_period_s
from mfi_control.closed_loop import fly_closed_loop
from mfi_control.errors import (
    ControlConfigError,
    ControllerInputError,
    GainError,
    ModelFileError,
    ModelPeriodError,
    SetpointError,
    UncontrollableError,
)
from mfi_control.lqr import (
    DEFAULT_Q_DIAG,
    DEFAULT_R_DIAG,
    ControllerConfig,
    LqrController,
    design_lqr,
    riccati_residual,
)
from mfi_control.metrics import step_metrics, thorax_continuity, thorax_limits
from mfi_control.model_file import IdentifiedModel, load_model, save_model

pytestmark = pytest.mark.core

T = wingbeat_period_s()
ROOT = Path(__file__).resolve().parents[2]
#: Sensor noise seeds flown side by side (one insect each).
SEEDS = (0, 1, 2, 3)
#: The paper's band: a step has settled once within 5% of its size (metrics.step_metrics).
BAND = 0.05


def structured_model():
    A = np.eye(6)
    A[:3, 3:] = T * np.eye(3)
    A[3:, 3:] = np.diag([0.85, 0.91, 0.85])
    B = np.zeros((6, 3))
    B[3:, :] = [[14.7, 0.0, 0.0], [0.0, 4.6, 4.6], [0.0, 7.3, -7.3]]
    return A, B


def test_scalar_discrete_integrator_matches_closed_form():
    # x+ = x + u: DARE S = Q + S - S^2/(R + S)  =>  S^2 - Q S - Q R = 0.
    q, r = 3.0, 2.0
    d = design_lqr(np.array([[1.0]]), np.array([[1.0]]), [q], [r])
    s = (q + np.sqrt(q * q + 4 * q * r)) / 2
    np.testing.assert_allclose(d.S[0, 0], s, rtol=1e-10)
    np.testing.assert_allclose(d.K[0, 0], s / (r + s), rtol=1e-10)
    np.testing.assert_allclose(d.poles[0], 1 - s / (r + s), rtol=1e-10)


def test_paper_weights_riccati_residual_and_stable_poles():
    A, B = structured_model()
    d = design_lqr(A, B)
    np.testing.assert_allclose(np.diag(d.Q), [10, 20, 20, 1, 1, 1])
    np.testing.assert_allclose(np.diag(d.R), [1, 2, 5])
    res = riccati_residual(A, B, d.Q, d.R, d.S)
    assert np.max(np.abs(res)) < 1e-8 * np.max(np.abs(d.S))
    assert np.all(np.abs(d.poles) < 1.0)
    np.testing.assert_allclose(
        np.sort_complex(d.poles), np.sort_complex(np.linalg.eigvals(A - B @ d.K))
    )
    # Decoupled plant -> decoupled gains: roll only from gamma.
    assert np.all(np.abs(d.K[0, [1, 2, 4, 5]]) < 1e-9)


def test_controller_law_saturation_and_yaw_wrap():
    A, B = structured_model()
    d = design_lqr(A, B)
    c = LqrController(d.K)
    y = np.array([0.01, -0.02, 0.03, 0.1, 0.2, -0.1])
    np.testing.assert_allclose(c.step(y), -d.K @ y)
    u = c.step(np.array([10.0, 0, 0, 0, 0, 0]))
    assert np.all(np.abs(u) <= 1.0)
    assert u[0] == -1.0
    # yaw 179 deg against setpoint -179 deg: the error is -2 deg, not 358 deg.
    ref = np.array([0, 0, np.radians(-179), 0, 0, 0])
    e = c.error(np.array([0, 0, np.radians(179), 0, 0, 0]), ref)
    np.testing.assert_allclose(e[2], np.radians(-2.0), atol=1e-12)
    np.testing.assert_allclose(wrap_angle(np.array([np.pi, -np.pi, 3 * np.pi])), np.pi)


def test_bad_setpoints_and_measurements_keep_last_valid():
    A, B = structured_model()
    c = LqrController(design_lqr(A, B).K, setpoint=[0, 0, 1.0, 0, 0, 0])
    with pytest.raises(SetpointError, match='non-finite'):
        c.set_setpoint([0, 0, np.nan, 0, 0, 0])
    with pytest.raises(SetpointError, match='expected 6'):
        c.set_setpoint([0, 0, 1])
    assert c.setpoint[2] == 1.0
    with pytest.raises(ControllerInputError, match='w_x'):
        c.step([0, 0, 0, np.inf, 0, 0])
    with pytest.raises(GainError, match='non-finite'):
        LqrController(np.full((3, 6), np.nan))
    with pytest.raises(GainError, match='R: must be positive definite'):
        design_lqr(A, B, R=[1.0, 0.0, 1.0])


def test_model_file_rejects_wrong_shape_nonfinite_uncontrollable(tmp_path):
    A, B = structured_model()
    with pytest.raises(ModelFileError, match=r'B: wrong shape, expected \(6, 3\)'):
        IdentifiedModel(A=A, B=B[:, :2], wingbeat_period_s=T)
    A_nan = A.copy()
    A_nan[2, 4] = np.nan
    with pytest.raises(ModelFileError, match=r'A: non-finite entry at \(2, 4\)'):
        IdentifiedModel(A=A_nan, B=B, wingbeat_period_s=T)
    B_yaw_dead = B.copy()
    B_yaw_dead[5] = 0.0  # no input reaches yaw
    with pytest.raises(UncontrollableError, match=r'yaw|w_z'):
        IdentifiedModel(A=A, B=B_yaw_dead, wingbeat_period_s=T)
    path = save_model(tmp_path / 'm.yaml', IdentifiedModel(A=A, B=B, wingbeat_period_s=T))
    text = path.read_text().replace('alpha_l, alpha_r', 'alpha_r, alpha_l')
    bad = tmp_path / 'names.yaml'
    bad.write_text(text)
    with pytest.raises(ModelFileError, match='input_names'):
        load_model(bad)


def test_default_weights_are_the_papers():
    # Paper Sec. VII: Q = diag(10, 20, 20, 1, 1, 1), R = diag(1, 2, 5).
    assert DEFAULT_Q_DIAG == (10.0, 20.0, 20.0, 1.0, 1.0, 1.0)
    assert DEFAULT_R_DIAG == (1.0, 2.0, 5.0)


def test_controller_refuses_a_model_identified_at_another_wingbeat_period():
    A, B = structured_model()
    at_100_hz = IdentifiedModel(A=A, B=B, wingbeat_period_s=1.0 / 100.0)
    with pytest.raises(ModelPeriodError, match=r'0\.01 s, expected 0\.00666.* 150 Hz'):
        LqrController.from_model(at_100_hz)  # the default config runs at the nominal 150 Hz
    at_150_hz = IdentifiedModel(A=A, B=B, wingbeat_period_s=1.0 / 150.0)
    controller, _ = LqrController.from_model(at_150_hz)
    np.testing.assert_allclose(controller.K, design_lqr(A, B).K)
    # A controller configured for 100 Hz takes the 100 Hz model and refuses the 150 Hz one.
    LqrController.from_model(at_100_hz, config=ControllerConfig(frequency_hz=100.0))
    with pytest.raises(ModelPeriodError, match='1 / 100 Hz'):
        LqrController.from_model(at_150_hz, config=ControllerConfig(frequency_hz=100.0))
    # A period from integer-nanosecond stamps (6666667 ns) is the same period.
    LqrController.from_model(IdentifiedModel(A=A, B=B, wingbeat_period_s=6_666_667e-9))
    with pytest.raises(ControlConfigError, match='frequency_hz'):
        ControllerConfig(frequency_hz=0.0)


def test_error_saturation_is_plain_lqr_for_small_errors():
    A, B = structured_model()
    K = design_lqr(A, B).K
    plain = LqrController(K)
    sat = LqrController(K, ControllerConfig(large_angle='error_saturation'))
    y = np.array([0.02, 0.01, -0.02, 0.5, -0.3, 0.2])
    np.testing.assert_allclose(sat.step(y), plain.step(y))


def fly_scenario(name: str, large_angle: str | None = None):
    """Fly scenarios/<name>.yaml's initial state, setpoint and length on the batch plant with the
    shipped model and the paper's Q, R, once per noise seed; returns (record, design, axis)."""
    cfg = yaml.safe_load((ROOT / 'scenarios' / f'{name}.yaml').read_text())
    init, sp = cfg['initial'], cfg['setpoint']
    mode = large_angle or cfg['nodes']['controller']['parameters']['large_angle']
    model = load_model(SHIPPED_MODEL)
    controllers = []
    for _ in SEEDS:
        c, design = LqrController.from_model(model, config=ControllerConfig(large_angle=mode))
        c.set_setpoint([sp['roll'], sp['pitch'], sp['yaw'], 0.0, 0.0, 0.0])
        controllers.append(c)
    res = fly_closed_loop(controllers, (init['roll'], init['pitch'], init['yaw']),
                          cfg['run']['num_wingbeats'], SEEDS, init['angular_velocity'])
    return res, design, ('roll', 'pitch', 'yaw').index(cfg['maneuver']['axis'])


def assert_within_limits(res) -> None:
    assert np.all(np.abs(res.u) <= 1.0)
    for th in res.thorax_input_uNm:
        assert thorax_limits(th)['within_limit']
        assert thorax_continuity(th)['continuous']


def test_yaw_90_settles_on_the_plant_as_fast_as_the_designed_poles_say():
    res, design, axis = fly_scenario('yaw_90')
    # The slowest designed mode decays as |z|^k: inside the band after ln(BAND) / ln|z| wingbeats;
    # the nonlinear plant with the sensors in the loop must do no worse.
    bound = np.log(BAND) / np.log(np.max(np.abs(design.poles)))
    for truth in res.truth:
        m = step_metrics(truth[:, axis], 0.0, settling_fraction=BAND)
        assert m['settled'] and m['settling_time_wingbeats'] <= bound
        assert abs(m['step_rad'] + np.pi / 2) < 0.05 and m['overshoot_percent'] < 100 * BAND
        assert np.all(np.abs(truth[-1, :2]) < np.radians(2.0))  # roll and pitch held level
    assert_within_limits(res)


def test_upside_down_recovers_with_tilt_recovery_and_not_with_the_plain_loop():
    # Near 180 deg the ocelli roll collapses (docs/control.md): the plain saturated LQR pushes with
    # ~1% of its authority and is still tens of degrees off after the scenario's 200 wingbeats.
    res, _, axis = fly_scenario('upside_down')
    plain, _, _ = fly_scenario('upside_down', large_angle='none')
    for truth in res.truth:
        m = step_metrics(truth[:, axis], 0.0, settling_fraction=BAND)
        assert m['settled'] and abs(m['step_rad']) > np.radians(170.0)
    for truth in plain.truth:
        assert not step_metrics(truth[:, axis], 0.0, settling_fraction=BAND)['settled']
    assert_within_limits(res)


def _ocelli_reading(roll_rad: float, yaw_rad: float = 0.3):
    """(y, receptor intensities) the real sensor models give at a pure roll (noise-free)."""
    from mfi_common.rotation import matrix_from_euler
    from mfi_sensors.suite import SensorSuite, SensorSuiteConfig

    suite = SensorSuite(SensorSuiteConfig().noiseless())
    R = matrix_from_euler(roll_rad, 0.0, yaw_rad)
    reading = suite.measure(R[None], np.zeros((1, 3)))
    return reading.y, reading.ocelli_receptors


def test_tilt_recovery_is_plain_lqr_near_upright_and_restores_the_error_upside_down() -> None:
    from mfi_control.lqr import ControllerConfig, LqrController

    K = np.random.default_rng(2).normal(size=(3, 6))
    plain = LqrController(K, ControllerConfig(input_limit=1.0))
    tilt = LqrController(K, ControllerConfig(input_limit=1.0, large_angle='tilt_recovery'))
    # Near upright the option changes nothing.
    y, i4 = _ocelli_reading(np.deg2rad(20.0))
    np.testing.assert_array_equal(tilt.step(y, ocelli_intensity=i4), plain.step(y))
    # Near upside down the ocelli roll collapses (a few degrees) but keeps its sign; the tilt
    # estimate restores the error's size and the compass yaw (sign-flipped there) is ignored.
    y, i4 = _ocelli_reading(np.deg2rad(170.0))
    assert 0.0 < y[0] < np.deg2rad(15.0)
    tilt.step(y, ocelli_intensity=i4)
    e = tilt.last_error
    assert tilt.engaged and e[2] == 0.0
    assert np.deg2rad(150.0) < e[0] <= np.pi and e[1] == pytest.approx(0.0, abs=1e-9)
