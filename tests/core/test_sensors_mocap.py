"""Motion capture core against closed forms: the sample grid and release times for a latency, exact
interpolation of linear motion, noise statistics (chi-square bounds over several seeds), the
orientation error's chi(3) angle, the dropout fraction p L / (1 - p + p L), and the velocity
estimator's exactness on constant velocity and its closed-form lag on constant acceleration."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from mfi_common.rotation import expm_so3, log_so3, matrix_from_euler
from mfi_common.timing import NS_PER_S, WINGBEAT_FREQUENCY_HZ, wingbeat_end_ns
from mfi_sensors.errors import SensorConfigError, SensorInputError
from mfi_sensors.mocap import Mocap, MocapConfig, VelocityEstimator
from mfi_sensors.suite import sensor_generator

pytestmark = pytest.mark.core

STEPS = 100  # fine steps per wingbeat, as the plant's default
SEEDS = (1, 2, 3, 4, 5)
#: Two-sided tail of every statistical bound (per seed): a false failure once in 10^5 runs.
TAIL = 1e-5
QUIET = dict(position_noise_m=0.0, orientation_noise_rad=0.0)


def _span(k: int) -> tuple[int, int]:
    """(start, end) [ns] of wingbeat k at 150 Hz; k = -1 is the pre-flight hold ending at 0."""
    if k < 0:
        return -wingbeat_end_ns(0), 0
    return (wingbeat_end_ns(k - 1) if k else 0), wingbeat_end_ns(k)


def _samples(start_ns: int, end_ns: int, n: int = STEPS) -> np.ndarray:
    return start_ns / NS_PER_S + (end_ns - start_ns) / NS_PER_S * np.arange(1, n + 1) / n


def fly(mocap: Mocap, wingbeats: int, pose, first: int = -1):
    """Feed the hold and `wingbeats` wingbeats of the path pose(t) -> (p (n, 3), R (n, 3, 3));
    the releases, one per wingbeat."""
    out = []
    for k in range(first, wingbeats):
        start, end = _span(k)
        t = _samples(start, end)
        p, R = pose(np.maximum(t, 0.0))
        out.append(mocap.step(start, end, t, p, R))
    return out


def still(t):
    return np.zeros((t.size, 3)), np.broadcast_to(np.eye(3), (t.size, 3, 3))


def long_step(mocap: Mocap, seconds: float, pose=still, dt_s: float = 1e-3):
    """One long 'wingbeat' of `seconds` (many grid points in one call), latency 0 assumed."""
    t = np.arange(1, round(seconds / dt_s) + 1) * dt_s
    p, R = pose(t)
    return mocap.step(0, round(seconds * NS_PER_S), t, p, R)


@pytest.mark.parametrize('latency_s', [0.0, 0.004, 0.0025, 0.010, 0.0213])
@pytest.mark.parametrize('rate_hz', [500.0, 240.0])
def test_grid_and_release_windows(latency_s, rate_hz) -> None:
    """Wingbeat k releases exactly the grid points j / rate with j / rate + latency in
    (end of k-1, end of k]; every grid point once, in order."""
    mocap = Mocap(MocapConfig(rate_hz=rate_hz, latency_s=latency_s, **QUIET))
    releases = fly(mocap, 40, still)
    period_ns = NS_PER_S / rate_hz
    lat_ns = round(latency_s * NS_PER_S)
    previous = -math.inf
    seen = []
    for k, r in zip(range(-1, 40), releases, strict=True):
        end = _span(k)[1]
        expected = [round(j * period_ns) for j in range(0, 10_000)
                    if previous < round(j * period_ns) + lat_ns <= end]
        assert r.t_ns.tolist() == expected, k
        assert r.dropped == 0
        previous = end
        seen += expected
    assert seen == [round(j * period_ns) for j in range(len(seen))]
    assert len(seen) == math.floor((_span(39)[1] - lat_ns) / period_ns) + 1


def test_latency_longer_than_a_wingbeat_buffers_across_wingbeats() -> None:
    latency = 0.0213  # 3.2 wingbeats
    releases = fly(Mocap(MocapConfig(latency_s=latency, **QUIET)), 10, still)
    counts = [len(r.t_ns) for r in releases]
    # Nothing is released until the first grid point (t = 0) has waited out the latency.
    first = next(k for k, c in zip(range(-1, 10), counts, strict=True) if c)
    assert _span(first - 1)[1] < latency * NS_PER_S <= _span(first)[1]
    assert all(c == 0 for c in counts[:first + 1])


def _linear(p0, v, R0, w):
    def pose(t):
        return p0 + np.outer(t, v), R0 @ expm_so3(np.outer(t, w))
    return pose


def test_interpolation_is_exact_on_linear_motion() -> None:
    """Constant velocity and constant body rate: the measured pose equals the path at t_j."""
    p0, v = np.array([0.1, -0.2, 0.3]), np.array([0.4, 0.25, -0.1])
    R0, w = matrix_from_euler(0.3, -0.2, 1.0), np.array([3.0, -5.0, 8.0])
    path = _linear(p0, v, R0, w)
    mocap = Mocap(MocapConfig(rate_hz=437.0, latency_s=0.003, **QUIET))
    releases = fly(mocap, 30, path)
    t = np.concatenate([r.t_ns for r in releases]) / NS_PER_S
    pos = np.concatenate([r.position for r in releases])
    rot = np.concatenate([r.R for r in releases])
    assert t.size > 80
    p_true, R_true = path(t)
    np.testing.assert_allclose(pos, p_true, atol=1e-13)
    np.testing.assert_allclose(rot, R_true, atol=1e-12)


def test_nonlinear_motion_error_is_within_the_documented_bound() -> None:
    """p = A sin(2 pi f t): linear interpolation errs by at most |a|max h^2 / 8."""
    amp, freq = 0.01, 150.0
    acc_max = amp * (2 * math.pi * freq) ** 2
    h = 1.0 / (WINGBEAT_FREQUENCY_HZ * STEPS)

    def pose(t):
        return np.stack([amp * np.sin(2 * math.pi * freq * t)] * 3, axis=-1), \
            np.broadcast_to(np.eye(3), (t.size, 3, 3))
    releases = fly(Mocap(MocapConfig(rate_hz=437.0, **QUIET)), 30, pose)
    t = np.concatenate([r.t_ns for r in releases]) / NS_PER_S
    err = np.abs(np.concatenate([r.position for r in releases]) - pose(t)[0]).max()
    assert 0.0 < err <= acc_max * h**2 / 8 * (1 + 1e-6)


def test_position_noise_std_within_chi_square_bounds_over_seeds() -> None:
    sigma = 2e-4
    ratios = []
    for seed in SEEDS:
        mocap = Mocap(MocapConfig(position_noise_m=sigma, latency_s=0.0),
                      np.random.default_rng(seed))
        r = long_step(mocap, 20.0)
        e = r.position  # truth is the origin
        dof = e.size
        ratio = float(np.sum(e**2) / sigma**2)
        assert stats.chi2.ppf(TAIL / 2, dof) < ratio < stats.chi2.ppf(1 - TAIL / 2, dof), seed
        assert np.abs(e.mean(axis=0)).max() < stats.norm.ppf(1 - TAIL / 2) * sigma / math.sqrt(
            e.shape[0])
        ratios.append(ratio / dof)
    assert abs(np.median(ratios) - 1.0) < 0.02


def test_orientation_noise_is_a_small_rotation_with_chi3_angle() -> None:
    """log(R^T R_meas) / sigma is standard normal in 3-D: its squared norm sums to chi2(3N) and
    the angle / sigma follows chi(3) (Kolmogorov-Smirnov), for each seed."""
    sigma = 0.02
    R0 = matrix_from_euler(0.5, 0.2, -2.0)

    def pose(t):
        return np.zeros((t.size, 3)), np.broadcast_to(R0, (t.size, 3, 3))
    for seed in SEEDS:
        mocap = Mocap(MocapConfig(orientation_noise_rad=sigma, position_noise_m=0.0,
                                  latency_s=0.0), np.random.default_rng(seed))
        r = long_step(mocap, 10.0, pose)
        w = log_so3(R0.T @ r.R)
        dof = w.size
        total = float(np.sum(w**2) / sigma**2)
        assert stats.chi2.ppf(TAIL / 2, dof) < total < stats.chi2.ppf(1 - TAIL / 2, dof), seed
        assert stats.kstest(np.linalg.norm(w, axis=1) / sigma, stats.chi(3).cdf).pvalue > TAIL
        np.testing.assert_allclose(np.swapaxes(r.R, -1, -2) @ r.R, np.broadcast_to(
            np.eye(3), r.R.shape), atol=1e-12)


@pytest.mark.parametrize('p,burst', [(0.1, 1), (0.05, 4), (0.3, 2)])
def test_dropout_fraction_matches_the_renewal_closed_form(p, burst) -> None:
    config = MocapConfig(dropout_probability=p, dropout_burst=burst, latency_s=0.0, **QUIET)
    expected = p * burst / (1 - p + p * burst)
    assert config.lost_fraction == pytest.approx(expected)
    fractions = []
    for seed in SEEDS:
        r = long_step(Mocap(config, np.random.default_rng(seed)), 40.0)
        n = len(r.t_ns) + r.dropped
        assert n == 40 * 500
        fractions.append(r.dropped / n)
        # Bursts correlate samples: bound with the binomial spread of the burst starts.
        cycles = n / (burst + (1 - p) / p)
        sd = burst * math.sqrt(cycles) / n
        assert abs(r.dropped / n - expected) < 5 * sd, (seed, r.dropped / n)
    assert abs(np.median(fractions) - expected) < 2.5 * sd


def test_bursts_lose_consecutive_samples() -> None:
    config = MocapConfig(dropout_probability=0.02, dropout_burst=5, latency_s=0.0, **QUIET)
    r = long_step(Mocap(config, np.random.default_rng(7)), 20.0)
    gaps = np.diff(r.t_ns) // 2_000_000 - 1  # samples lost between two released ones
    assert set(np.unique(gaps[gaps > 0]) % 5) == {0}


def test_velocity_exact_on_constant_velocity_even_with_dropouts() -> None:
    v = np.array([0.25, -0.1, 0.05])
    config = MocapConfig(dropout_probability=0.2, dropout_burst=2, **QUIET)
    releases = fly(Mocap(config, np.random.default_rng(3)), 60,
                   _linear(np.zeros(3), v, np.eye(3), np.zeros(3)))
    vel = np.concatenate([r.velocity for r in releases])
    valid = np.concatenate([r.velocity_valid for r in releases])
    assert not valid[0] and valid[1:].all()
    np.testing.assert_allclose(vel[1:], np.broadcast_to(v, vel[1:].shape), atol=1e-11)
    assert sum(r.dropped for r in releases) > 0


@pytest.mark.parametrize('cutoff_hz', [5.0, 20.0, 100.0])
def test_velocity_lag_on_constant_acceleration_is_the_closed_form(cutoff_hz) -> None:
    """v_hat_j = v(t_j) - acc (dt / 2 + d (1 - (1 - a)^(j - 1))), d = dt (1 - a) / a: the
    difference is exact at the interval's midpoint, the filter's ramp error grows geometrically
    to its steady value."""
    acc = np.array([2.0, -1.0, 0.5])
    dt = 1.0 / 500.0
    config = MocapConfig(velocity_cutoff_hz=cutoff_hz, **QUIET)
    releases = fly(Mocap(config), 150, lambda t: (0.5 * np.outer(t**2, acc),
                                                  np.broadcast_to(np.eye(3), (t.size, 3, 3))))
    t = np.concatenate([r.t_ns for r in releases]) / NS_PER_S
    vel = np.concatenate([r.velocity for r in releases])
    a = 1.0 - math.exp(-2 * math.pi * cutoff_hz * dt)
    j = np.arange(t.size)[1:]  # estimates from the second sample on
    lag = dt / 2 + dt * (1 - a) / a * (1 - (1 - a) ** (j - 1))
    np.testing.assert_allclose(vel[1:], np.outer(t[1:], acc) - np.outer(lag, acc), atol=1e-9)
    assert lag[-1] == pytest.approx(config.ramp_lag_s(), rel=1e-9)


def test_default_velocity_lag_and_noise() -> None:
    """The documented defaults: 8.0 ms of lag; velocity noise (a sigma_p / dt) sqrt(2 / (2 - a))
    = 0.0118 m/s (the filtered difference of white noise), each seed within 4%."""
    config = MocapConfig()
    assert config.ramp_lag_s() == pytest.approx(8.0e-3, abs=0.05e-3)
    expected = config.velocity_noise_std()
    assert expected == pytest.approx(0.0118, abs=0.00005)
    stds = []
    for seed in SEEDS:
        r = long_step(Mocap(MocapConfig(latency_s=0.0), np.random.default_rng(seed)), 20.0)
        stds.append(float(r.velocity[100:].std()))
    assert all(abs(s / expected - 1) < 0.04 for s in stds), stds
    assert abs(np.median(stds) / expected - 1) < 0.02


def test_estimator_alone_starts_invalid_and_ignores_a_repeated_time() -> None:
    est = VelocityEstimator(20.0)
    est.update(0.0, [0.0, 0.0, 0.0])
    assert not est.valid
    est.update(0.0, [1.0, 0.0, 0.0])  # no time elapsed: no difference taken
    assert not est.valid
    np.testing.assert_allclose(est.update(0.01, [1.01, 0.0, 0.0]), [1.0, 0.0, 0.0])


def test_empty_wingbeat_carries_the_last_estimate() -> None:
    config = MocapConfig(rate_hz=100.0, latency_s=0.0, **QUIET)  # < 1 sample per wingbeat
    releases = fly(Mocap(config), 20, _linear(np.zeros(3), np.array([0.1, 0, 0]), np.eye(3),
                                              np.zeros(3)))
    empty = [r for r in releases[3:] if not len(r.t_ns)]
    assert empty and all(r.last_valid for r in empty)
    np.testing.assert_allclose(empty[-1].last_velocity, [0.1, 0, 0], atol=1e-12)


def test_reset_restarts_the_grid_and_time_cannot_go_back_without_it() -> None:
    mocap = Mocap(MocapConfig(**QUIET))
    first = fly(mocap, 5, still)
    with pytest.raises(SensorInputError, match='before the previous end'):
        fly(mocap, 5, still)
    mocap.reset()
    again = fly(mocap, 5, still)
    assert [r.t_ns.tolist() for r in again] == [r.t_ns.tolist() for r in first]


def test_same_seed_same_measurements_and_an_independent_stream() -> None:
    def run(rng):
        return np.concatenate([r.position for r in fly(Mocap(MocapConfig(), rng), 10, still)])
    a = run(sensor_generator(4, 'mocap'))
    np.testing.assert_array_equal(a, run(sensor_generator(4, 'mocap')))
    assert not np.allclose(a, run(sensor_generator(5, 'mocap')))
    # The sensors' streams are those of a three-stream spawn still (the mocap's is appended).
    for i, name in enumerate(('ocelli', 'compass', 'halteres')):
        np.testing.assert_array_equal(
            sensor_generator(4, name).random(3),
            np.random.default_rng(np.random.SeedSequence(4).spawn(3)[i]).random(3))
        assert not np.allclose(sensor_generator(4, name).random(3),
                               sensor_generator(4, 'mocap').random(3))


@pytest.mark.parametrize('bad', ['nan_position', 'short_position', 'nan_rotation', 'empty',
                                 'unsorted'])
def test_malformed_samples_raise_input_errors(bad) -> None:
    t = _samples(0, wingbeat_end_ns(0))
    p, R = still(t)
    p, R = p.copy(), R.copy()
    if bad == 'nan_position':
        p[3, 1] = math.nan
    elif bad == 'short_position':
        p = p[:-1]
    elif bad == 'nan_rotation':
        R[2, 0, 0] = math.inf
    elif bad == 'empty':
        t, p, R = t[:0], p[:0], R[:0]
    else:
        t = t[::-1]
    with pytest.raises(SensorInputError):
        Mocap(MocapConfig()).step(0, wingbeat_end_ns(0), t, p, R)


@pytest.mark.parametrize('field,value', [
    ('rate_hz', 0.0), ('rate_hz', 2e4), ('latency_s', -1e-3), ('position_noise_m', -1.0),
    ('orientation_noise_rad', math.nan), ('dropout_probability', 1.0), ('rate_hz', 0.5),
    ('dropout_burst', 0), ('dropout_burst', 1.5), ('velocity_cutoff_hz', 0.0),
])
def test_config_ranges(field, value) -> None:
    with pytest.raises(SensorConfigError, match=f'mocap.{field}'):
        MocapConfig(**{field: value})


def test_log_so3_inverts_expm_up_to_pi() -> None:
    rng = np.random.default_rng(0)
    axes = rng.normal(size=(500, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    for angles in (rng.uniform(0, math.pi - 1e-3, 500), math.pi - rng.uniform(0, 1e-3, 500),
                   rng.uniform(0, 1e-7, 500)):
        w = axes * angles[:, None]
        np.testing.assert_allclose(log_so3(expm_so3(w)), w, atol=1e-9)
