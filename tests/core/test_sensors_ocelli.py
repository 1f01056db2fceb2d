"""Ocelli: Proposition 1 over random attitudes, closed forms, signs, calibration, way home."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mfi_common.rotation import euler_from_matrix, expm_so3, matrix_from_euler
from mfi_sensors.errors import SensorConfigError
from mfi_sensors.noise import NoiseModel
from mfi_sensors.ocelli import Ocelli, OcelliConfig, proposition1_constants

pytestmark = pytest.mark.core

QUIET = OcelliConfig(noise=NoiseModel.zero())


def _random_rotations(n: int, seed: int) -> np.ndarray:
    return Rotation.random(n, random_state=np.random.default_rng(seed)).as_matrix()


def test_proposition1_bounds_hold_over_random_attitudes():
    oc = Ocelli(QUIET)
    k = oc.constants
    assert 0.0 < k.k_min < k.k_o < k.k_max
    R = _random_rotations(20000, seed=1)
    y = oc.signals(R)
    tol = 1e-9 * oc.full_scale
    for col, r in ((0, R[:, 2, 1]), (1, R[:, 2, 0])):
        s = np.sign(r)
        # k_min r <= y <= k_max r for r >= 0, mirrored for r < 0.
        assert np.all(s * (y[:, col] - k.k_min * r) >= -tol)
        assert np.all(s * (k.k_max * r - y[:, col]) >= -tol)
    # The bounds are tight: the random attitudes come close to both ends.
    ratio = y[:, 0] / R[:, 2, 1]
    assert ratio.min() < k.k_min + 0.01 * (k.k_max - k.k_min)
    assert ratio.max() > k.k_max - 0.01 * (k.k_max - k.k_min)


def test_gain_tends_to_k_o_as_r33_tends_to_one():
    oc = Ocelli(QUIET)
    k_o = oc.constants.k_o
    rng = np.random.default_rng(2)
    for eps in (1e-2, 1e-3):
        angles = rng.uniform(-eps, eps, size=(200, 3))
        R = np.stack([matrix_from_euler(*a) for a in angles])
        y = oc.signals(R)
        # Relative deviation from k_o shrinks like eps^2 (even in r: symmetric receptor pairs).
        for col, r in ((0, R[:, 2, 1]), (1, R[:, 2, 0])):
            big = np.abs(r) > 0.2 * eps
            dev = np.abs(y[big, col] / r[big] / k_o - 1.0)
            assert dev.max() < 2.0 * eps


def test_cosine_sky_is_exactly_linear_with_closed_form_gain():
    cfg = OcelliConfig(sky_model='cosine', noise=NoiseModel.zero())
    oc = Ocelli(cfg)
    a = cfg.acceptance_half_angle_rad
    # Lambertian cone mean of cos(off-axis angle): int cos^2 sin / int cos sin over [0, a].
    m = (2.0 / 3.0) * (1.0 - np.cos(a) ** 3) / (1.0 - np.cos(a) ** 2)
    k_closed = 2.0 * np.cos(cfg.elevation_rad) * 0.5 * (cfg.sky_radiance - cfg.ground_radiance) * m
    k = oc.constants
    np.testing.assert_allclose([k.k_min, k.k_o, k.k_max], k_closed, rtol=1e-9)
    R = _random_rotations(500, seed=3)
    for method in ('table', 'quadrature'):
        y = Ocelli(OcelliConfig(sky_model='cosine', method=method)).signals(R)
        np.testing.assert_allclose(y[:, 0], k_closed * R[:, 2, 1], atol=1e-9)
        np.testing.assert_allclose(y[:, 1], k_closed * R[:, 2, 0], atol=1e-9)


def test_response_decreases_monotonically_with_angle_from_source():
    oc = Ocelli(QUIET)
    beta = np.linspace(0.0, np.pi, 721)
    g = oc.response(np.cos(beta))
    assert np.all(np.diff(g) < 0.0)
    assert oc.full_scale == pytest.approx(g[0] - g[-1], rel=1e-12)


def test_table_and_direct_quadrature_agree_and_rule_is_converged():
    R = _random_rotations(2000, seed=4)
    table = Ocelli(QUIET).signals(R)
    direct = Ocelli(OcelliConfig(method='quadrature')).signals(R)
    fine = Ocelli(OcelliConfig(method='quadrature', n_polar=40, n_azimuth=80)).signals(R)
    fs = Ocelli(QUIET).full_scale
    assert np.abs(table - direct).max() < 2e-5 * fs
    assert np.abs(direct - fine).max() < 2e-5 * fs


def test_sign_conventions_follow_r32_and_r31():
    oc = Ocelli(QUIET)
    roll = oc.signals(matrix_from_euler(0.2, 0.0, 0.0))
    pitch = oc.signals(matrix_from_euler(0.0, 0.2, 0.0))
    # Positive roll lifts the left receptor (y1 > 0); positive pitch (nose down) lowers the front.
    assert roll[0] > 0.0 and abs(roll[1]) < 1e-12
    assert pitch[1] < 0.0 and abs(pitch[0]) < 1e-12
    # Yaw does not change what the ocelli see (the sky is symmetric about the source axis).
    np.testing.assert_allclose(
        oc.signals(matrix_from_euler(0.1, -0.2, 1.3)),
        oc.signals(matrix_from_euler(0.1, -0.2, 0.0)),
        atol=1e-12,
    )


def test_calibrated_roll_pitch_are_third_order_accurate_near_hover():
    oc = Ocelli(QUIET)
    rng = np.random.default_rng(5)
    for eps in (0.02, 0.05, 0.1):
        angles = rng.uniform(-eps, eps, size=(500, 3))
        R = np.stack([matrix_from_euler(*a) for a in angles])
        est = oc.estimate(oc.signals(R))
        # Linear response and exact asin inversion would give zero; the curvature of the
        # response costs a third-order term (about 0.7 eps^3 for the default sky).
        assert np.abs(est - angles[:, :2]).max() < eps**3


def test_large_angles_underestimate_but_point_the_way_home():
    oc = Ocelli(QUIET)
    rng = np.random.default_rng(6)
    roll = rng.uniform(-np.pi, np.pi, 4000)
    pitch = rng.uniform(-0.5 * np.pi, 0.5 * np.pi, 4000)
    R = np.stack([matrix_from_euler(a, b, 0.3) for a, b in zip(roll, pitch, strict=True)])
    est = oc.estimate(oc.signals(R))
    clear = (np.abs(np.sin(roll)) > 1e-3) & (np.abs(pitch) > 1e-3) & (np.cos(pitch) > 1e-3)
    assert np.all(np.sign(est[clear, 0]) == np.sign(roll[clear]))
    assert np.all(np.sign(est[clear, 1]) == np.sign(pitch[clear]))
    # Near upside down the size is wrong (far too small) ...
    upside = oc.estimate(oc.signals(matrix_from_euler(np.deg2rad(170.0), 0.0, 0.0)))
    assert 0.0 < upside[0] < np.deg2rad(30.0)


def test_proportional_law_on_estimates_recovers_from_upside_down():
    """Body rates -g * (roll_hat, pitch_hat, 0) turn an insect at roll 179 deg upright."""
    oc = Ocelli(QUIET)
    R = matrix_from_euler(np.deg2rad(179.0), np.deg2rad(5.0), 0.0)
    gain, dt = 20.0, 1e-3  # [1/s], [s]: a first-order loop with a 50 ms time constant
    for _ in range(2000):
        roll_hat, pitch_hat = oc.estimate(oc.signals(R))
        R = R @ expm_so3(-gain * dt * np.array([roll_hat, pitch_hat, 0.0]))
    assert R[2, 2] > 0.9999
    assert np.abs(euler_from_matrix(R)[:2]).max() < 1e-3


def test_measure_averages_signals_over_the_wingbeat():
    oc = Ocelli(QUIET)
    R = _random_rotations(50, seed=7)
    reading = oc.measure(R)
    np.testing.assert_allclose(reading.raw, oc.signals(R).mean(axis=0), atol=1e-12)
    np.testing.assert_allclose(reading.receptors, oc.receptor_intensities(R).mean(axis=0))


def test_constants_function_matches_property():
    assert proposition1_constants(QUIET) == Ocelli(QUIET).constants


@pytest.mark.parametrize(
    ('kwargs', 'field'),
    [
        ({'elevation_rad': 0.0}, 'ocelli.elevation_rad'),
        ({'acceptance_half_angle_rad': 0.3}, 'ocelli.acceptance_half_angle_rad'),
        ({'sky_model': 'sun'}, 'ocelli.sky_model'),
        ({'ground_radiance': 2.0}, 'ocelli.ground_radiance'),
        ({'n_polar': 1}, 'ocelli.n_polar'),
        ({'method': 'fast'}, 'ocelli.method'),
        ({'noise': NoiseModel(std=(0.1, 0.1, 0.1))}, 'ocelli.noise.std'),
    ],
)
def test_invalid_config_names_field_and_range(kwargs, field):
    with pytest.raises(SensorConfigError, match=field.replace('.', r'\.')):
        OcelliConfig(**kwargs)
