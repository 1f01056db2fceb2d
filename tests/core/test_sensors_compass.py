"""Compass: Eq. 6 with the field along fixed x, heading read-out behaviour at large angles."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mfi_common.rotation import matrix_from_euler
from mfi_sensors.compass import Compass, CompassConfig
from mfi_sensors.errors import SensorConfigError
from mfi_sensors.noise import NoiseModel

pytestmark = pytest.mark.core

QUIET = CompassConfig(noise=NoiseModel.zero())


def test_signal_is_k_c_r12_for_any_attitude():
    c = Compass(QUIET)
    R = Rotation.random(2000, random_state=np.random.default_rng(1)).as_matrix()
    cfg = QUIET
    k_c = cfg.length_m * cfg.current_A * cfg.field_T
    np.testing.assert_allclose(c.signal(R), k_c * R[:, 0, 1], rtol=1e-12, atol=1e-30)


def test_heading_is_exact_near_zero():
    c = Compass(QUIET)
    for yaw in np.deg2rad([-1.0, 0.1, 0.5, 1.0]):
        est = c.estimate(c.signal(matrix_from_euler(0.0, 0.0, yaw)))
        # -r12 = sin(yaw): error yaw^3 / 6 at most.
        assert abs(est - yaw) <= abs(yaw) ** 3 / 6.0 + 1e-15


def test_heading_underestimates_large_errors_but_keeps_the_sign():
    c = Compass(QUIET)
    yaw = np.deg2rad(np.linspace(-179.0, 179.0, 359))
    R = np.stack([matrix_from_euler(0.0, 0.0, a) for a in yaw])
    est = c.estimate(c.signal(R))
    assert np.all(np.sign(est) == np.sign(yaw))
    assert np.all(np.abs(est) <= np.abs(yaw) + 1e-15)
    # The paper's 90 deg steering case: the estimate is 1 rad (57.3 deg).
    est90 = c.estimate(c.signal(matrix_from_euler(0.0, 0.0, 0.5 * np.pi)))
    assert est90 == pytest.approx(1.0, rel=1e-12)
    for deg in (30.0, 60.0, 90.0):
        a = np.deg2rad(deg)
        err = c.estimate(c.signal(matrix_from_euler(0.0, 0.0, a))) - a
        assert err == pytest.approx(np.sin(a) - a, abs=1e-12)


def test_measure_averages_over_samples_and_adds_heading_noise_in_rad():
    R = np.stack([matrix_from_euler(0.0, 0.0, a) for a in np.linspace(-0.1, 0.1, 21)])
    quiet = Compass(QUIET).measure(R)
    np.testing.assert_allclose(quiet.raw, Compass(QUIET).signal(R).mean(), rtol=1e-12)
    noisy = Compass(CompassConfig(noise=NoiseModel(std=np.deg2rad(1.0))))
    rng = np.random.default_rng(2)
    Rb = np.broadcast_to(R, (4000, *R.shape))
    err = noisy.measure(Rb, rng).yaw_rad - quiet.yaw_rad
    assert np.std(err) == pytest.approx(np.deg2rad(1.0), rel=0.05)


@pytest.mark.parametrize(
    ('kwargs', 'field'),
    [
        ({'field_T': 0.0}, 'compass.field_T'),
        ({'current_A': -1.0}, 'compass.current_A'),
        ({'length_m': 1.0}, 'compass.length_m'),
    ],
)
def test_invalid_config_names_field(kwargs, field):
    with pytest.raises(SensorConfigError, match=field.replace('.', r'\.')):
        CompassConfig(**kwargs)
