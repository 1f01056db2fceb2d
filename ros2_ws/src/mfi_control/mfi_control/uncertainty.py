"""Parameter uncertainty of the structured least-squares fit of Eq. 12 (issue 11, item 3).

The paper's first item of future work is the "quantification of the parameter uncertainties in
our nominal model". Two estimates for every entry of A and B:

* **Least-squares covariance** (closed form): each fitted rate row r solves y_r = Phi theta_r + e_r
  with the regression Phi of :func:`mfi_control.identification.stack_segments`; with white
  residuals of variance s_r^2 = RSS_r / (M - p), Cov(theta_r) = s_r^2 (Phi^T Phi)^-1. With the
  delayed-input term B = B_now + B_prev, so Var(B_ij) = c^T Cov c with c selecting both.
  This assumes white residuals; they are not (wingbeat-to-wingbeat periodic undermodelling and
  noisy states as regressors leave residuals correlated within an experiment), and over 10
  independent campaigns these intervals of A held the other campaigns' estimates 85% of the time
  against the 95% expected (docs/identification.md): kept, labelled 'least squares'.
* **Cluster-robust (sandwich) covariance by experiment**, the **primary** interval:
  Cov(theta_r) = c (Phi^T Phi)^-1 [sum_g Phi_g^T e_rg e_rg^T Phi_g] (Phi^T Phi)^-1 with the sum
  over experiments g (rows of one experiment share their errors in any pattern; experiments are
  independent: their seeds and initial states are), c = G / (G - 1) (M - 1) / (M - p) the usual
  small-sample factor (CR1). Intervals estimate -+ 1.96 se.
* **Bootstrap over experiments**: the segments are resampled with replacement and refitted
  ``n_bootstrap`` times; the standard deviation and the 2.5/97.5 percentiles of the refits (the
  resampling counterpart of the cluster-robust covariance; the robustness Monte Carlo draws
  models with its standard errors).

The angle rows of the structured model (A11 = I, A12 = T I, B11 = 0) are fixed by the structure:
their standard error is 0 by construction.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .errors import ControlConfigError, InsufficientDataError, RankDeficientError
from .identification import IdentificationConfig, Segment, fit_structured, stack_segments
from .model_file import INPUT_NAMES, N_INPUTS, N_STATES, STATE_NAMES

__all__ = [
    'CI_LEVEL',
    'DEFAULT_BOOTSTRAP',
    'PRIMARY_INTERVAL',
    'Z_95',
    'ModelUncertainty',
    'cluster_covariance',
    'fit_uncertainty',
    'interval_agreement',
    'ols_covariance',
]

# Two-sided 95% interval of a normal estimate: +-1.95996 standard errors.
Z_95 = 1.959963984540054
CI_LEVEL = 0.95
# Bootstrap refits: 200 put the 2.5/97.5 percentiles on 5 draws each, enough for a standard
# error good to about 5% (1 / sqrt(2 * 200)); each refit of a 128-experiment campaign is ~10 ms.
DEFAULT_BOOTSTRAP = 200
#: The interval the model file and the report quote first (``fit_statistics.uncertainty.primary``):
#: the cluster-robust one, whose containment over independent campaigns is the expected rate
#: (docs/identification.md, the table of `scripts/identify.py seeds`).
PRIMARY_INTERVAL = 'cluster'
_N_ANGLES = 3


def ols_covariance(phi: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least squares y ~ phi @ theta with the closed-form covariance of each column's estimate.

    Parameters
    ----------
    phi : (M, p) regression
    y : (M, r) targets (one column per fitted row)

    Returns
    -------
    theta : (p, r)
    cov : (r, p, p) Cov(theta[:, j]) = s_j^2 (phi^T phi)^-1, s_j^2 = RSS_j / (M - p)
    s2 : (r,) residual variances
    """
    phi = np.asarray(phi, dtype=float)
    y = np.asarray(y, dtype=float)
    if y.ndim == 1:
        y = y[:, None]
    m, p = phi.shape
    if m <= p:
        raise InsufficientDataError(f'covariance: {m} rows for {p} parameters (need more rows)')
    theta, *_ = np.linalg.lstsq(phi, y, rcond=None)
    resid = y - phi @ theta
    s2 = np.sum(resid**2, axis=0) / (m - p)
    inv = np.linalg.inv(phi.T @ phi)
    return theta, s2[:, None, None] * inv[None], s2


def cluster_covariance(phi: np.ndarray, y: np.ndarray, groups: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Least squares y ~ phi @ theta with the cluster-robust (CR1 sandwich) covariance.

    Parameters
    ----------
    phi : (M, p) regression
    y : (M, r) targets (one column per fitted row)
    groups : (M,) cluster label of every row (the experiment it comes from); >= 2 clusters

    Returns
    -------
    theta : (p, r)
    cov : (r, p, p) (Phi^T Phi)^-1 [sum_g Phi_g^T e_g e_g^T Phi_g] (Phi^T Phi)^-1 times
        G / (G - 1) (M - 1) / (M - p)
    """
    phi = np.asarray(phi, dtype=float)
    y = np.asarray(y, dtype=float)
    if y.ndim == 1:
        y = y[:, None]
    groups = np.asarray(groups).reshape(-1)
    m, p = phi.shape
    if groups.shape != (m,):
        raise ControlConfigError(f'groups: expected {m} labels, found {groups.shape}')
    labels, which = np.unique(groups, return_inverse=True)
    g = labels.size
    if g < 2 or m <= p:
        raise InsufficientDataError(
            f'cluster covariance: {g} clusters and {m} rows for {p} parameters (need >= 2 '
            'clusters and more rows than parameters)')
    theta, *_ = np.linalg.lstsq(phi, y, rcond=None)
    resid = y - phi @ theta
    inv = np.linalg.inv(phi.T @ phi)
    # Score sums per cluster: s[g, :, r] = Phi_g^T e_rg.
    scores = np.zeros((g, p, y.shape[1]))
    np.add.at(scores, which, phi[:, :, None] * resid[:, None, :])
    meat = np.einsum('gpr,gqr->rpq', scores, scores)
    factor = g / (g - 1) * (m - 1) / (m - p)
    return theta, factor * np.einsum('pq,rqs,st->rpt', inv, meat, inv)


@dataclass(frozen=True)
class ModelUncertainty:
    """Standard errors and 95% intervals of every entry of A (6, 6) and B (6, 3).

    Attributes
    ----------
    A, B : the estimates (the structured fit)
    A_se, B_se : closed-form least-squares standard errors (white residuals assumed)
    A_se_cluster, B_se_cluster : cluster-robust standard errors by experiment (primary)
    A_se_boot, B_se_boot : bootstrap standard errors (over experiments)
    A_ci_boot, B_ci_boot : (2, 6, 6) and (2, 6, 3) bootstrap 2.5 and 97.5 percentiles
    n_bootstrap : int
        Successful refits.
    input_lag : bool
    """

    A: np.ndarray
    B: np.ndarray
    A_se: np.ndarray
    B_se: np.ndarray
    A_se_boot: np.ndarray
    B_se_boot: np.ndarray
    A_ci_boot: np.ndarray
    B_ci_boot: np.ndarray
    n_bootstrap: int
    input_lag: bool
    A_se_cluster: np.ndarray
    B_se_cluster: np.ndarray

    def A_ci(self) -> np.ndarray:  # noqa: N802 (matrix name)
        """(2, 6, 6) least-squares 95% interval, estimate -+ 1.96 se."""
        return np.stack([self.A - Z_95 * self.A_se, self.A + Z_95 * self.A_se])

    def B_ci(self) -> np.ndarray:  # noqa: N802 (matrix name)
        """(2, 6, 3) least-squares 95% interval, estimate -+ 1.96 se."""
        return np.stack([self.B - Z_95 * self.B_se, self.B + Z_95 * self.B_se])

    def A_ci_cluster(self) -> np.ndarray:  # noqa: N802 (matrix name)
        """(2, 6, 6) cluster-robust 95% interval (primary), estimate -+ 1.96 se."""
        return np.stack([self.A - Z_95 * self.A_se_cluster, self.A + Z_95 * self.A_se_cluster])

    def B_ci_cluster(self) -> np.ndarray:  # noqa: N802 (matrix name)
        """(2, 6, 3) cluster-robust 95% interval (primary), estimate -+ 1.96 se."""
        return np.stack([self.B - Z_95 * self.B_se_cluster, self.B + Z_95 * self.B_se_cluster])

    def sample(self, rng: np.random.Generator, n: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """n models drawn from independent normals per fitted entry with the bootstrap standard
        errors: (n, 6, 6) and (n, 6, 3) (fixed entries stay as they are)."""
        A = self.A[None] + self.A_se_boot[None] * rng.standard_normal((n, *self.A.shape))
        B = self.B[None] + self.B_se_boot[None] * rng.standard_normal((n, *self.B.shape))
        return A, B

    def as_dict(self) -> dict:
        """YAML-safe mapping (the model file's ``fit_statistics.uncertainty``). The keys of the
        first format (A_se, A_ci95: least squares; *_bootstrap) keep their meaning; the
        cluster-robust ones are added and named by ``primary``."""
        lo_a, hi_a = self.A_ci()
        lo_b, hi_b = self.B_ci()
        lo_ac, hi_ac = self.A_ci_cluster()
        lo_bc, hi_bc = self.B_ci_cluster()
        return {
            'method': 'cluster-robust (CR1 sandwich by experiment, primary), least-squares '
            'covariance s^2 (Phi^T Phi)^-1 (A_se, A_ci95: assumes white residuals) and '
            'bootstrap over experiments (mfi_control.uncertainty)',
            'primary': PRIMARY_INTERVAL,
            'level': CI_LEVEL,
            'n_bootstrap': int(self.n_bootstrap),
            'input_lag': bool(self.input_lag),
            'state_names': list(STATE_NAMES),
            'input_names': list(INPUT_NAMES),
            'A_se': self.A_se.tolist(),
            'B_se': self.B_se.tolist(),
            'A_ci95': [lo_a.tolist(), hi_a.tolist()],
            'B_ci95': [lo_b.tolist(), hi_b.tolist()],
            'A_se_bootstrap': self.A_se_boot.tolist(),
            'B_se_bootstrap': self.B_se_boot.tolist(),
            'A_ci95_bootstrap': self.A_ci_boot.tolist(),
            'B_ci95_bootstrap': self.B_ci_boot.tolist(),
            'A_se_cluster': self.A_se_cluster.tolist(),
            'B_se_cluster': self.B_se_cluster.tolist(),
            'A_ci95_cluster': [lo_ac.tolist(), hi_ac.tolist()],
            'B_ci95_cluster': [lo_bc.tolist(), hi_bc.tolist()],
        }


def _row_groups(segs: list[Segment], input_lag: bool) -> np.ndarray:
    """The segment number of every row of :func:`stack_segments` (same order)."""
    lost = 2 if input_lag else 1  # rows per segment: its length minus the lost leading triples
    return np.concatenate([np.full(s.y.shape[0] - lost, i) for i, s in enumerate(segs)])


def _closed_form_se(
    segs: list[Segment], input_lag: bool, cluster: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Standard errors of the structured fit's A (6, 6) and B (6, 3): least squares, or
    cluster-robust by segment."""
    phi, y_next = stack_segments(segs, input_lag)
    if cluster:
        _, cov = cluster_covariance(phi, y_next[:, _N_ANGLES:], _row_groups(segs, input_lag))
    else:
        _, cov, _ = ols_covariance(phi, y_next[:, _N_ANGLES:])
    A_se = np.zeros((N_STATES, N_STATES))
    B_se = np.zeros((N_STATES, N_INPUTS))
    for r in range(N_STATES - _N_ANGLES):
        c = cov[r]
        A_se[_N_ANGLES + r] = np.sqrt(np.diag(c)[:N_STATES])
        for j in range(N_INPUTS):
            sel = np.zeros(phi.shape[1])
            sel[N_STATES + j] = 1.0
            if input_lag:
                sel[N_STATES + N_INPUTS + j] = 1.0  # B = B_now + B_prev
            B_se[_N_ANGLES + r, j] = np.sqrt(sel @ c @ sel)
    return A_se, B_se


def fit_uncertainty(
    segments: Sequence[Segment],
    period_s: float,
    input_lag: bool = True,
    n_bootstrap: int = DEFAULT_BOOTSTRAP,
    seed: int = 0,
    config: IdentificationConfig | None = None,
) -> ModelUncertainty:
    """Uncertainty of :func:`mfi_control.identification.fit_structured` on ``segments``.

    Parameters
    ----------
    segments : the fit's segments (one per experiment; the bootstrap resamples them)
    period_s : wingbeat period T [s]
    input_lag : the fit's delayed-input option
    n_bootstrap : refits (>= 2)
    seed : seed of the resampling
    config : IdentificationConfig of the refits
    """
    segs = list(segments)
    if int(n_bootstrap) != n_bootstrap or n_bootstrap < 2:
        raise ControlConfigError(f'n_bootstrap: must be an integer >= 2, found {n_bootstrap!r}')
    if len(segs) < 2:
        raise InsufficientDataError('bootstrap over experiments needs at least 2 segments')
    fit = fit_structured(segs, period_s, config, input_lag)
    A_se, B_se = _closed_form_se(segs, input_lag)
    A_se_c, B_se_c = _closed_form_se(segs, input_lag, cluster=True)
    rng = np.random.default_rng(seed)
    As, Bs = [], []
    for _ in range(n_bootstrap):
        pick = rng.integers(0, len(segs), len(segs))
        try:
            f = fit_structured([segs[i] for i in pick], period_s, config, input_lag)
        except (InsufficientDataError, RankDeficientError):
            continue  # a draw repeating too few experiments; counted in n_bootstrap
        As.append(f.A)
        Bs.append(f.B)
    if len(As) < 2:
        raise InsufficientDataError(
            f'bootstrap: {len(As)} of {n_bootstrap} refits succeeded (need >= 2 experiments '
            'whose resamples are each identifiable)')
    As, Bs = np.stack(As), np.stack(Bs)
    q = (100 * (1 - CI_LEVEL) / 2, 100 * (1 + CI_LEVEL) / 2)
    return ModelUncertainty(
        A=fit.A,
        B=fit.B,
        A_se=A_se,
        B_se=B_se,
        A_se_boot=As.std(axis=0, ddof=1),
        B_se_boot=Bs.std(axis=0, ddof=1),
        A_ci_boot=np.percentile(As, q, axis=0),
        B_ci_boot=np.percentile(Bs, q, axis=0),
        n_bootstrap=int(As.shape[0]),
        input_lag=bool(input_lag),
        A_se_cluster=A_se_c,
        B_se_cluster=B_se_c,
    )


def interval_agreement(
    estimates: Sequence[np.ndarray], ses: Sequence[np.ndarray], mask: np.ndarray | None = None
) -> dict:
    """Do independent campaigns' estimates fall in each other's 95% intervals at the expected rate?

    For every ordered pair (i, j) of campaigns and every fitted entry: is theta_j within theta_i
    -+ 1.96 se_i? Two independent estimates of one value with the same se differ by
    sqrt(2) se, so the expected rate is P(|Z| < 1.96 / sqrt 2) = 83.4%. Also the pooled check
    |theta_i - theta_j| / sqrt(se_i^2 + se_j^2) < 1.96, expected 95%.

    Parameters
    ----------
    estimates, ses : sequences of equally shaped arrays (one per campaign)
    mask : boolean array of that shape, the fitted entries (default: se > 0 in every campaign)
    """
    from math import erf, sqrt

    th = np.stack([np.asarray(e, dtype=float) for e in estimates])
    se = np.stack([np.asarray(s, dtype=float) for s in ses])
    if th.shape != se.shape or th.shape[0] < 2:
        raise ControlConfigError('interval_agreement: need >= 2 campaigns of equal shapes')
    if mask is None:
        mask = np.all(se > 0, axis=0)
    inside, pooled = [], []
    n = th.shape[0]
    for i in range(n):
        for j in range(n):
            if i == j:
                continue
            d = np.abs(th[j] - th[i])[mask]
            inside.append(d <= Z_95 * se[i][mask])
            pooled.append(d <= Z_95 * np.sqrt(se[i] ** 2 + se[j] ** 2)[mask])
    return {
        'n_campaigns': int(n),
        'n_entries': int(mask.sum()),
        'inside_other_interval': float(np.mean(inside)),
        'expected_inside_other_interval': float(erf(Z_95 / sqrt(2) / sqrt(2))),
        'pooled_within_95': float(np.mean(pooled)),
        'expected_pooled': CI_LEVEL,
    }
