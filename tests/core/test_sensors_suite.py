"""Sensor suite: y = x + v near hover, ordering, batch = single, repeatable noise, bad input."""

import numpy as np
import pytest

from mfi_common.rotation import euler_from_matrix, matrix_from_euler, mean_euler_angles
from mfi_common.timing import WINGBEAT_FREQUENCY_HZ
from mfi_sensors.errors import SensorConfigError, SensorInputError
from mfi_sensors.suite import MEASUREMENT_NAMES, SensorSuite, SensorSuiteConfig
from mfi_sensors.synthetic import flapping_maneuver, integrate_rates

pytestmark = pytest.mark.core

N_STEPS = 100
F_HZ = WINGBEAT_FREQUENCY_HZ
DT = 1.0 / (F_HZ * N_STEPS)


def _hover_wingbeats(n_insects, eps, seed):
    """Small random attitudes and rates with flapping pitch harmonics, shape (N, n, ...)."""
    rng = np.random.default_rng(seed)
    R = np.empty((n_insects, N_STEPS, 3, 3))
    om = np.empty((n_insects, N_STEPS, 3))
    phase = 2.0 * np.pi * np.arange(N_STEPS) / N_STEPS
    for j in range(n_insects):
        R0 = matrix_from_euler(*rng.uniform(-0.8 * eps, 0.8 * eps, 3))
        w = np.tile(rng.uniform(-1.0, 1.0, 3), (N_STEPS, 1))
        w[:, 1] += 30.0 * np.sin(phase + rng.uniform(0, 6.3))  # +-1.8 deg pitch wobble per beat
        om[j] = w
        R[j] = integrate_rates(R0, w, DT)
    return R, om


def _truth(R, om):
    return np.concatenate([mean_euler_angles(R), om.mean(axis=-2)], axis=-1)


def test_y_matches_wingbeat_mean_state_near_hover():
    suite = SensorSuite(SensorSuiteConfig().noiseless())
    eps = np.deg2rad(4.0)
    R, om = _hover_wingbeats(200, eps, seed=1)
    x = _truth(R, om)
    y = suite.measure_batch(R, om).y
    e = np.abs(euler_from_matrix(R)).max()  # largest angle seen in any sample
    err = np.abs(y - x)
    # Small-angle bound: yaw reads -r12 = yaw - pitch roll + O(e^3); roll and pitch invert the
    # ocelli to third order; averaging a nonlinear read-out over the wobble adds O(e^2).
    assert err[:, :3].max() <= 1.5 * e**2
    assert err[:, 3:].max() <= 1e-12  # halteres: Eq. 7 is the wingbeat mean


def test_measurement_ordering_and_signs():
    suite = SensorSuite(SensorSuiteConfig().noiseless())
    om = np.tile([0.1, -0.2, 0.3], (N_STEPS, 1))
    for i, angles in enumerate(([0.05, 0, 0], [0, 0.05, 0], [0, 0, 0.05])):
        R = np.broadcast_to(matrix_from_euler(*angles), (N_STEPS, 3, 3))
        y = suite.measure(R, om).y
        assert y[i] == pytest.approx(0.05, abs=0.05**3)  # third-order read-out error
        assert np.all(np.abs(np.delete(y[:3], i)) < 1e-12)
        np.testing.assert_allclose(y[3:], [0.1, -0.2, 0.3], rtol=1e-12)
    assert MEASUREMENT_NAMES == ('roll', 'pitch', 'yaw', 'w_x', 'w_y', 'w_z')


def test_batch_equals_single_insect_calls():
    suite = SensorSuite(SensorSuiteConfig().noiseless())
    R, om = _hover_wingbeats(5, np.deg2rad(10.0), seed=2)
    batch = suite.measure_batch(R, om)
    for j in range(5):
        single = suite.measure(R[j], om[j])
        for a, b in zip(single, batch, strict=True):
            np.testing.assert_allclose(a, np.asarray(b)[j], rtol=1e-12, atol=1e-30)


def test_noise_is_repeatable_from_the_seed_and_has_the_default_levels():
    R, om, _ = flapping_maneuver(n_wingbeats=3, steps_per_wingbeat=N_STEPS)
    runs = []
    for _ in range(2):
        suite = SensorSuite(SensorSuiteConfig(seed=11))
        runs.append(np.stack([suite.measure(R[k], om[k]).y for k in range(3)]))
    np.testing.assert_array_equal(runs[0], runs[1])
    other = SensorSuite(SensorSuiteConfig(seed=12)).measure(R[0], om[0]).y
    assert not np.allclose(other, runs[0][0])
    # Default levels on a batch near hover: halteres 2 deg/s, compass 1 deg rms.
    Rb = np.broadcast_to(np.eye(3), (4000, 10, 3, 3))
    omb = np.zeros((4000, 10, 3))
    y = SensorSuite(SensorSuiteConfig(seed=3)).measure_batch(Rb, omb).y
    np.testing.assert_allclose(y[:, 3:].std(axis=0), np.deg2rad(2.0), rtol=0.05)
    assert y[:, 2].std() == pytest.approx(np.deg2rad(1.0), rel=0.05)
    suite = SensorSuite()
    fs_rad = 0.01 * suite.ocelli.full_scale / suite.ocelli.constants.k_o
    assert y[:, 0].std() == pytest.approx(fs_rad, rel=0.05)


def test_reset_restarts_the_noise_stream():
    suite = SensorSuite(SensorSuiteConfig(seed=5))
    R = np.broadcast_to(np.eye(3), (N_STEPS, 3, 3))
    om = np.zeros((N_STEPS, 3))
    first = suite.measure(R, om).y
    suite.measure(R, om)
    suite.reset()
    np.testing.assert_array_equal(suite.measure(R, om).y, first)


def test_malformed_samples_raise_input_errors():
    suite = SensorSuite()
    R = np.broadcast_to(np.eye(3), (N_STEPS, 3, 3)).copy()
    om = np.zeros((N_STEPS, 3))
    with pytest.raises(SensorInputError, match='shape'):
        suite.measure(R[:, :2], om)
    with pytest.raises(SensorInputError, match='same N and n'):
        suite.measure_batch(R[None], om[None, :-1])
    R[3, 0, 0] = np.inf
    with pytest.raises(SensorInputError, match='finite'):
        suite.measure(R, om)
    with pytest.raises(SensorConfigError, match='seed'):
        SensorSuiteConfig(seed=-1)


def test_sensor_generator_gives_each_sensor_the_suite_stream():
    from mfi_sensors.suite import sensor_generator

    suite = SensorSuite(SensorSuiteConfig(seed=21))
    for name in ('ocelli', 'compass', 'halteres'):
        np.testing.assert_array_equal(
            suite._rng[name].standard_normal(5), sensor_generator(21, name).standard_normal(5)
        )
    with pytest.raises(SensorConfigError, match='sensor_name'):
        sensor_generator(0, 'eyes')
