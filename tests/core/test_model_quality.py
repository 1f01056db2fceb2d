"""Model quality (issue 11): validation as a distribution, parameter uncertainty, lead-in inputs.

Expectations are independent of the code under test: the closed-form covariance of a linear
regression with known noise, interval coverage on synthetic data from a known LTI model, the
normal-theory agreement rate of independent estimates, and exact predictions of an exact model.
"""

from dataclasses import replace
from math import erf, sqrt

import numpy as np
import pytest

from mfi_control.errors import ControlConfigError, InsufficientDataError
from mfi_control.excitation import ExcitationConfig, RandomExcitation
from mfi_control.experiments import (
    ExperimentRecord,
    PlanConfig,
    fly_batch,
    plan_experiments,
    plan_segments,
)
from mfi_control.fit_report import FitRequest, held_out
from mfi_control.identification import (
    Segment,
    identify,
    predict_open_loop,
    validate_open_loop,
)
from mfi_control.uncertainty import (
    Z_95,
    cluster_covariance,
    fit_uncertainty,
    interval_agreement,
    ols_covariance,
)
from mfi_control.validation import (
    MEDIAN_TARGET,
    P90_TARGET,
    VALIDATION_AMPLITUDE,
    VALIDATION_DISTRIBUTION,
    VALIDATION_EXPERIMENTS,
    validation_distribution,
)

pytestmark = pytest.mark.core

T = 1.0 / 150.0  # wingbeat period [s] (paper: 150 Hz)


def structured_model() -> tuple[np.ndarray, np.ndarray]:
    """The paper's structure, rate rows of the order identified (decaying so records stay put)."""
    A = np.eye(6)
    A[:3, 3:] = T * np.eye(3)
    A[3:, 3:] = np.diag([0.95, 0.97, 0.94])
    A[3:, :3] = np.diag([-0.5, -0.3, -0.2])
    B = np.zeros((6, 3))
    B[3:, :] = [[12.0, 0.0, 0.0], [0.0, 4.0, 4.0], [0.0, 6.0, -6.0]]
    return A, B


def lti_segments(A, B, rng, n_seg=40, K=25, rate_noise=0.02):
    """Records x(k+1) = A x + B u + w, w white on the rate rows (std rate_noise), y = x."""
    segs = []
    for i in range(n_seg):
        x = np.empty((K, 6))
        x[0] = np.concatenate([rng.uniform(-0.1, 0.1, 3), rng.uniform(-0.3, 0.3, 3)])
        u = rng.uniform(-0.05, 0.05, (K, 3))
        for k in range(K - 1):
            w = np.concatenate([np.zeros(3), rate_noise * rng.standard_normal(3)])
            x[k + 1] = A @ x[k] + B @ u[k] + w
        segs.append(Segment(y=x, u=u, name=f'synthetic {i}'))
    return segs


def test_ols_covariance_matches_the_closed_form_and_covers_at_95_percent():
    rng = np.random.default_rng(1)
    m, sigma = 200, 0.3
    X = np.column_stack([np.ones(m), rng.standard_normal(m), rng.uniform(-1, 1, m)])
    beta = np.array([0.5, -1.0, 2.0])
    expected_cov = sigma**2 * np.linalg.inv(X.T @ X)
    hits, s2s = [], []
    for _ in range(600):
        y = X @ beta + sigma * rng.standard_normal(m)
        theta, cov, s2 = ols_covariance(X, y)
        s2s.append(s2[0])
        se = np.sqrt(np.diag(cov[0]))
        hits.append(np.abs(theta[:, 0] - beta) <= Z_95 * se)
        # The estimated covariance is s^2 / sigma^2 times the closed form, exactly.
        np.testing.assert_allclose(cov[0], s2[0] / sigma**2 * expected_cov, rtol=1e-9)
    # Unbiased residual variance: mean of s^2 within 3 standard errors of sigma^2
    # (Var s^2 = 2 sigma^4 / (m - p)).
    assert abs(np.mean(s2s) - sigma**2) < 3 * sigma**2 * sqrt(2 / (m - 3) / 600)
    rate = np.mean(hits)
    n = np.size(hits)
    assert abs(rate - 0.95) < 4 * sqrt(0.95 * 0.05 / n), rate


def test_fit_uncertainty_intervals_cover_a_known_lti_model():
    A, B = structured_model()
    rng = np.random.default_rng(7)
    fitted = np.zeros((6, 6), bool)
    fitted[3:, :] = True
    closed, boot, ratios = [], [], []
    for r in range(30):
        segs = lti_segments(A, B, rng)
        unc = fit_uncertainty(segs, T, input_lag=False, n_bootstrap=60, seed=r)
        # Fixed rows (the structure) carry no uncertainty.
        assert np.all(unc.A_se[:3] == 0) and np.all(unc.B_se[:3] == 0)
        lo, hi = unc.A_ci()
        closed.append(((lo <= A) & (hi >= A))[fitted])
        lo, hi = unc.B_ci()
        closed.append(((lo <= B) & (hi >= B))[3:].ravel())
        lo, hi = unc.A_ci_boot
        boot.append(((lo <= A) & (hi >= A))[fitted])
        lo, hi = unc.B_ci_boot
        boot.append(((lo <= B) & (hi >= B))[3:].ravel())
        ratios.append(unc.B_se_boot[3:] / unc.B_se[3:])
    # Bootstrap and closed-form standard errors agree for white residuals (each bootstrap se is
    # good to ~15% with 40 segments and 60 refits; their median to a few %).
    assert 0.9 < np.median(ratios) < 1.1, np.median(ratios)
    closed_rate = np.mean(np.concatenate(closed))
    boot_rate = np.mean(np.concatenate(boot))
    n = np.concatenate(closed).size
    assert abs(closed_rate - 0.95) < 4 * sqrt(0.95 * 0.05 / n), closed_rate
    # Percentile bootstrap intervals of 60 refits run a little narrow; 0.88 .. 0.99.
    assert 0.88 < boot_rate < 0.99, boot_rate


def test_interval_agreement_rates_of_independent_normal_estimates():
    rng = np.random.default_rng(3)
    truth = rng.standard_normal((3, 3))
    se = np.full((3, 3), 0.1)
    est = [truth + se * rng.standard_normal(se.shape) for _ in range(40)]
    out = interval_agreement(est, [se] * 40)
    assert out['expected_inside_other_interval'] == pytest.approx(erf(Z_95 / 2), abs=1e-12)
    assert out['inside_other_interval'] == pytest.approx(0.834, abs=0.03)
    assert out['pooled_within_95'] == pytest.approx(0.95, abs=0.02)
    with pytest.raises(ControlConfigError):
        interval_agreement(est[:1], [se])


def _Record(name: str, y: np.ndarray, truth: np.ndarray | None,  # noqa: N802 (a record)
            u: np.ndarray) -> ExperimentRecord:
    """A record whose u_next() is u: command k + 1 drives wingbeat k -> k + 1."""
    flown = np.vstack([np.zeros((1, 3)), u[:-1]])
    return ExperimentRecord(name=name, index=np.arange(len(y)), y=y, flown=flown,
                            next_command=u[-1], truth=truth)


def test_validation_distribution_exact_model_zero_error_and_statistics():
    A, B = structured_model()
    rng = np.random.default_rng(5)
    recs = []
    for i in range(21):
        u = rng.uniform(-0.05, 0.05, (50, 3))
        x = predict_open_loop(A, B, rng.uniform(-0.1, 0.1, 6), u)
        recs.append(_Record(f'v{i}', x + 0.01 * rng.standard_normal(x.shape), x, u))
    exact = validation_distribution(A, B, recs)
    assert np.max(exact.truth.nrmse) < 1e-9  # the model is the system: no prediction error
    assert np.all(exact.sensors.nrmse > 0)
    wrong_B = B * 1.2
    d = validation_distribution(A, wrong_B, recs)
    manual = np.stack([
        validate_open_loop(A, wrong_B, Segment(y=r.truth, u=r.u_next())).nrmse for r in recs])
    np.testing.assert_allclose(d.truth.median, np.median(manual, axis=0))
    np.testing.assert_allclose(d.truth.p90, np.percentile(manual, 90, axis=0))
    np.testing.assert_allclose(d.truth.worst, manual.max(axis=0))
    worst_angle = manual[:, :3].max(axis=1)
    assert worst_angle[d.truth.median_experiment] == np.median(worst_angle)  # 21: odd count
    summary = d.as_dict()
    assert summary['truth']['n_experiments'] == 21
    assert set(summary['truth']['median']) == {'roll', 'pitch', 'yaw', 'w_x', 'w_y', 'w_z'}
    no_truth = validation_distribution(A, B, [_Record('s', r.y, None, r.u_next()) for r in recs])
    assert no_truth.truth is None and 'truth' not in no_truth.as_dict()
    with pytest.raises(InsufficientDataError):
        validation_distribution(A, B, [])
    with pytest.raises(ControlConfigError):
        validation_distribution(A, B, [recs[0], _Record('s', recs[1].y, None, recs[1].u_next())])


def test_lead_in_flies_trim_then_the_unshifted_blocks():
    base = ExcitationConfig(amplitude=(0.2, 0.3, 0.1), hold_wingbeats=3, seed=4,
                            offset=(0.1, 0.0, -0.1))
    lead = ExcitationConfig(amplitude=(0.2, 0.3, 0.1), hold_wingbeats=3, seed=4,
                            offset=(0.1, 0.0, -0.1), lead_in_wingbeats=2)
    u0 = RandomExcitation(base).commands(20)
    u2 = RandomExcitation(lead).commands(22)
    np.testing.assert_array_equal(u2[:2], np.tile([0.1, 0.0, -0.1], (2, 1)))
    np.testing.assert_array_equal(u2[2:], u0)
    ex = RandomExcitation(lead)
    for k in (0, 1, 2, 7, 21):
        assert ex.command_for(k) == tuple(u2[k])
    np.testing.assert_array_equal(ex.commands(5, start=3), u2[3:8])
    with pytest.raises(ControlConfigError, match='lead_in_wingbeats'):
        ExcitationConfig(lead_in_wingbeats=-1)


def ar1_cluster_regression(rng, n_groups=60, per_group=20, rho=0.8, sigma=0.3):
    """y = X beta + e with errors AR(1) (coefficient rho) within a group and a slowly varying
    regressor (also AR(1) within the group): the serial correlation white-noise OLS ignores."""
    X, e, g = [], [], []
    for i in range(n_groups):
        x = np.empty(per_group)
        v = np.empty(per_group)
        x[0], v[0] = rng.standard_normal(), sigma * rng.standard_normal()
        for k in range(1, per_group):
            x[k] = rho * x[k - 1] + sqrt(1 - rho**2) * rng.standard_normal()
            v[k] = rho * v[k - 1] + sqrt(1 - rho**2) * sigma * rng.standard_normal()
        X.append(np.column_stack([np.ones(per_group), x]))
        e.append(v)
        g.append(np.full(per_group, i))
    return np.vstack(X), np.concatenate(e), np.concatenate(g)


def test_cluster_covariance_covers_at_95_percent_where_white_noise_ols_does_not():
    rng = np.random.default_rng(11)
    beta = np.array([0.5, -1.0])
    hits_cluster, hits_ols = [], []
    for _ in range(400):
        X, e, g = ar1_cluster_regression(rng)
        y = X @ beta + e
        theta, cov = cluster_covariance(X, y, g)
        theta_o, cov_o, _ = ols_covariance(X, y)
        np.testing.assert_allclose(theta, theta_o, rtol=1e-12)  # same estimate
        hits_cluster.append(np.abs(theta[:, 0] - beta) <= Z_95 * np.sqrt(np.diag(cov[0])))
        hits_ols.append(np.abs(theta[:, 0] - beta) <= Z_95 * np.sqrt(np.diag(cov_o[0])))
    n = np.size(hits_cluster)
    # Positively correlated errors and regressors: the white-noise se is too small by about
    # sqrt((1 + rho^2) / (1 - rho^2)) ~ 2.1 for the slope, so its intervals cover ~65%.
    assert np.mean(hits_ols) < 0.85, np.mean(hits_ols)
    assert abs(np.mean(hits_cluster) - 0.95) < 4 * sqrt(0.95 * 0.05 / n), np.mean(hits_cluster)


def test_cluster_covariance_of_single_row_groups_is_the_hc1_sandwich():
    rng = np.random.default_rng(2)
    m = 50
    X = np.column_stack([np.ones(m), rng.standard_normal(m)])
    y = X @ [1.0, 2.0] + rng.standard_normal(m) * (1 + np.abs(X[:, 1]))
    theta, cov = cluster_covariance(X, y, np.arange(m))
    e = y - X @ theta[:, 0]
    inv = np.linalg.inv(X.T @ X)
    hc1 = inv @ (X.T * e**2) @ X @ inv * m / (m - 1) * (m - 1) / (m - 2)
    np.testing.assert_allclose(cov[0], hc1, rtol=1e-10)
    with pytest.raises(InsufficientDataError):
        cluster_covariance(X, y, np.zeros(m))
    with pytest.raises(ControlConfigError):
        cluster_covariance(X, y, np.arange(m - 1))


def test_fit_uncertainty_cluster_intervals_cover_a_known_lti_model_and_are_in_the_file():
    A, B = structured_model()
    rng = np.random.default_rng(5)
    hits = []
    for r in range(30):
        unc = fit_uncertainty(lti_segments(A, B, rng), T, input_lag=False, n_bootstrap=10,
                              seed=r)
        assert np.all(unc.A_se_cluster[:3] == 0) and np.all(unc.B_se_cluster[3:] > 0)
        lo, hi = unc.A_ci_cluster()
        hits.append(((lo <= A) & (hi >= A))[3:].ravel())
        lo, hi = unc.B_ci_cluster()
        hits.append(((lo <= B) & (hi >= B))[3:].ravel())
    rate = np.mean(np.concatenate(hits))
    n = np.concatenate(hits).size
    assert abs(rate - 0.95) < 4 * sqrt(0.95 * 0.05 / n), rate
    d = unc.as_dict()
    assert d['primary'] == 'cluster'
    # The first format's keys keep their meaning (least squares), the cluster ones are added.
    np.testing.assert_allclose(d['A_se'], unc.A_se)
    np.testing.assert_allclose(d['A_ci95_cluster'], unc.A_ci_cluster())
    np.testing.assert_allclose(d['B_se_cluster'], unc.B_se_cluster)


def test_default_validation_moves_every_angle_comparably_and_stays_near_hover():
    # Issue 11: with random-walk inputs one angle could barely move while the others left the
    # near-hover range, and that angle's range-normalised error set the 90th percentile. The
    # default 'square' design must move the least-moved angle of every experiment by at least a
    # fifth of the most-moved one, and keep every angle inside the fit's near-hover gate.
    plan = PlanConfig()

    def ranges(amplitude, distribution):
        exps = [replace(e, excitation=replace(e.excitation, distribution=distribution))
                for e in held_out(plan, FitRequest(out='unused.yaml', validation_experiments=30,
                                                   validation_amplitude=amplitude))]
        recs = fly_batch(exps, True, plan.frequency_hz)
        angles = np.array([r.truth[:, :3] for r in recs])
        return np.ptp(angles, axis=1), np.max(np.abs(angles))
    span, peak = ranges(VALIDATION_AMPLITUDE, VALIDATION_DISTRIBUTION)
    assert np.min(span.min(axis=1) / span.max(axis=1)) > 0.2
    assert peak < plan.max_angle_rad
    former, former_peak = ranges((0.0045, 0.018, 0.0022), 'uniform')  # the design before
    assert np.min(former.min(axis=1) / former.max(axis=1)) < 0.2
    assert former_peak > plan.max_angle_rad


def test_a_default_campaign_of_a_fresh_seed_meets_the_targets():
    # Issue 11 item 1 for one campaign seed used nowhere else (20 more in docs/identification.md,
    # `scripts/identify.py seeds`): default plan and fit, sensor noise on, the default held-out
    # set; the library calls of fit_report.campaign_batch without its figures and bootstrap.
    plan = PlanConfig(seed=31000, excitation=replace(PlanConfig().excitation, seed=31000))
    request = FitRequest(out='unused.yaml')
    records = fly_batch(plan_experiments(plan), False, plan.frequency_hz)
    model = identify(plan_segments(records, plan), plan.period_s, request.identification,
                     request.input_lag).structured
    held = fly_batch(held_out(plan, request), False, plan.frequency_hz)
    truth = validation_distribution(model.A, model.B, held).truth
    assert truth.nrmse.shape[0] == VALIDATION_EXPERIMENTS
    assert np.all(truth.median[:3] < MEDIAN_TARGET) and np.all(truth.p90[:3] < P90_TARGET)
