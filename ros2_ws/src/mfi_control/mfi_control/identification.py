"""Least-squares identification of the wingbeat-averaged LTI model (paper Sec. VI, Eq. 12).

Data contract
-------------
An experiment is a :class:`Segment` of K consecutive wingbeats:

* ``y[k]`` (K, 6): the calibrated measurement of wingbeat k, order
  [roll, pitch, yaw, w_x, w_y, w_z] (rad, rad/s), y = x + v;
* ``u[k]`` (K, 3): the kinematic command (gamma, alpha_l, alpha_r) that drives the transition from
  wingbeat k to wingbeat k + 1, i.e. the command a controller issues after reading y[k] and the
  plant flies during the next wingbeat. This is the pairing of the control loop (Sec. VII), so the
  model is the one the LQR design needs. ``u[K-1]`` is unused.
* ``index[k]`` (K,), optional: the wingbeat index; it must increase by exactly 1.

Triples (y(k), u(k), y(k+1)) are stacked within each segment only, never across a boundary.

Fits
----
(a) unconstrained: [A B] = argmin sum ||y(k+1) - A y(k) - B u(k)||^2 (9 regressors per row);
(b) structure-constrained, the paper's A = [[I, T I], [A21, A22]], B = [[0], [B22]]: the angle rows
    are fixed and only the rate rows are fitted, y_rate(k+1) on [y(k), u(k)].

Both report residual RMS per state and the regression's condition number (after scaling each
regressor column to unit RMS, so it measures collinearity, not units; the raw one is reported too).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import (
    ControlConfigError,
    IndexGapError,
    InsufficientDataError,
    NonFiniteDataError,
    RankDeficientError,
    ShapeError,
)
from .model_file import INPUT_NAMES, N_INPUTS, N_STATES, STATE_NAMES

__all__ = [
    'ANGLE_NRMSE_TARGET',
    'B22_PATTERN',
    'MAX_CONDITION_NUMBER',
    'MIN_TRIPLES_PER_PARAMETER',
    'FitResult',
    'IdentificationConfig',
    'IdentificationReport',
    'Segment',
    'StructureCloseness',
    'ValidationResult',
    'fit_structured',
    'fit_unconstrained',
    'identify',
    'plot_validation',
    'predict_open_loop',
    'stack_segments',
    'structure_closeness',
    'validate_open_loop',
]

_REGRESSOR_NAMES = (
    tuple(f'y.{n}' for n in STATE_NAMES)
    + tuple(f'u.{n}' for n in INPUT_NAMES)
    + tuple(f'u_prev.{n}' for n in INPUT_NAMES)
)
_N_ANGLES = 3

# Above this condition number of the column-scaled regression the fit is refused as rank deficient.
# With unit-RMS columns a well-excited experiment gives 1e1..1e3; 1e6 means a column combination is
# excited a million times less than the rest (e.g. an input held constant, a state copied into
# another), so its coefficients would be set by noise. Double precision keeps ~10 digits at 1e6.
MAX_CONDITION_NUMBER = 1e6

# Rule-of-thumb ten samples per fitted parameter of a row (9 in the unconstrained fit) before a
# least-squares estimate is statistically meaningful.
MIN_TRIPLES_PER_PARAMETER = 10

# Fig. 8 target (issue 6): normalised RMS open-loop prediction error below 10% for each angle
# over a fresh 50-wingbeat experiment.
ANGLE_NRMSE_TARGET = 0.10

# Decoupling pattern of B22 (paper Sec. V, Figs. 6-7): roll torque depends on gamma only, pitch and
# yaw torques on alpha_l and alpha_r only. Rows (w_x, w_y, w_z), columns (gamma, alpha_l, alpha_r).
B22_PATTERN = np.array(
    [
        [True, False, False],
        [False, True, True],
        [False, True, True],
    ]
)


@dataclass(frozen=True)
class IdentificationConfig:
    """Checks of the regression.

    Parameters
    ----------
    max_condition_number : float
        Limit on the column-scaled condition number (> 1), default :data:`MAX_CONDITION_NUMBER`.
    min_triples_per_parameter : int
        Minimum triples per fitted parameter of a row (>= 1), default
        :data:`MIN_TRIPLES_PER_PARAMETER`.
    """

    max_condition_number: float = MAX_CONDITION_NUMBER
    min_triples_per_parameter: int = MIN_TRIPLES_PER_PARAMETER

    def __post_init__(self) -> None:
        if not (np.isfinite(self.max_condition_number) and self.max_condition_number > 1.0):
            raise ControlConfigError(
                'max_condition_number: must be finite and > 1, '
                f'found {self.max_condition_number!r}'
            )
        if int(self.min_triples_per_parameter) != self.min_triples_per_parameter or (
            self.min_triples_per_parameter < 1
        ):
            raise ControlConfigError(
                'min_triples_per_parameter: must be an integer >= 1, '
                f'found {self.min_triples_per_parameter!r}'
            )


@dataclass(frozen=True)
class Segment:
    """One experiment: consecutive wingbeats (see the module's data contract).

    Parameters
    ----------
    y : array_like, shape (K, 6)
        Measurements [rad, rad/s].
    u : array_like, shape (K, 3)
        Commands (dimensionless); u[k] drives y[k] -> y[k+1].
    index : array_like of int, shape (K,), optional
        Wingbeat indices; must increase by exactly 1.
    name : str
        Label used in error messages (e.g. the bag path).
    """

    y: np.ndarray
    u: np.ndarray
    index: np.ndarray | None = None
    name: str = 'segment'

    def __post_init__(self) -> None:
        y = np.asarray(self.y, dtype=float)
        u = np.asarray(self.u, dtype=float)
        if y.ndim != 2 or y.shape[1] != N_STATES:
            raise ShapeError(f'{self.name}: y must have shape (K, {N_STATES}), found {y.shape}')
        if u.ndim != 2 or u.shape[1] != N_INPUTS:
            raise ShapeError(f'{self.name}: u must have shape (K, {N_INPUTS}), found {u.shape}')
        if u.shape[0] != y.shape[0]:
            raise ShapeError(
                f'{self.name}: y and u must have the same length, found {y.shape[0]} and '
                f'{u.shape[0]}'
            )
        for label, arr in (('y', y), ('u', u)):
            bad = ~np.isfinite(arr)
            if bad.any():
                k, j = np.argwhere(bad)[0]
                col = (STATE_NAMES if label == 'y' else INPUT_NAMES)[j]
                raise NonFiniteDataError(
                    f'{self.name}: non-finite {label}.{col} at row {k} '
                    f'({int(bad.any(axis=1).sum())} rows affected)'
                )
        index = None
        if self.index is not None:
            index = np.asarray(self.index)
            if index.shape != (y.shape[0],):
                raise ShapeError(
                    f'{self.name}: index must have shape ({y.shape[0]},), found {index.shape}'
                )
            if not np.issubdtype(index.dtype, np.integer):
                if not np.all(np.isfinite(index)) or np.any(index != np.round(index)):
                    raise IndexGapError(f'{self.name}: wingbeat index must hold integers')
                index = index.astype(np.int64)
            steps = np.diff(index)
            bad = np.flatnonzero(steps != 1)
            if bad.size:
                i = int(bad[0])
                raise IndexGapError(
                    f'{self.name}: gap in the wingbeat index at row {i + 1}: '
                    f'{int(index[i])} -> {int(index[i + 1])} (expected {int(index[i]) + 1}); '
                    f'{bad.size} discontinuities; split the data into segments at gaps'
                )
        object.__setattr__(self, 'y', y)
        object.__setattr__(self, 'u', u)
        object.__setattr__(self, 'index', index)

    @property
    def n_triples(self) -> int:
        """Number of (y(k), u(k), y(k+1)) triples of this segment."""
        return max(self.y.shape[0] - 1, 0)


def _as_segments(segments: Segment | Sequence[Segment]) -> list[Segment]:
    if isinstance(segments, Segment):
        return [segments]
    out = list(segments)
    if not out:
        raise InsufficientDataError('no segments given')
    for i, s in enumerate(out):
        if not isinstance(s, Segment):
            raise ShapeError(f'segments[{i}]: expected a Segment, found {type(s).__name__}')
    return out


def stack_segments(
    segments: Segment | Sequence[Segment], input_lag: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Stack the regression within each segment.

    Parameters
    ----------
    segments : Segment or sequence of Segment
    input_lag : bool
        Add u(k-1) as regressors (the delayed-input fit, see :func:`fit_unconstrained`); the first
        triple of each segment is then dropped.

    Returns
    -------
    phi : ndarray, shape (M, 9) or (M, 12)
        Rows [y(k), u(k)] or [y(k), u(k), u(k-1)].
    y_next : ndarray, shape (M, 6)
        Rows y(k + 1).
    """
    segs = _as_segments(segments)
    if input_lag:
        phi = np.concatenate([np.hstack([s.y[1:-1], s.u[1:-1], s.u[:-2]]) for s in segs], axis=0)
        y_next = np.concatenate([s.y[2:] for s in segs], axis=0)
    else:
        phi = np.concatenate([np.hstack([s.y[:-1], s.u[:-1]]) for s in segs], axis=0)
        y_next = np.concatenate([s.y[1:] for s in segs], axis=0)
    return phi, y_next


def _check_regression(
    phi: np.ndarray, n_params: int, config: IdentificationConfig
) -> tuple[float, float]:
    """Raise on too few rows or (near) rank deficiency; return (scaled, raw) condition numbers."""
    m = phi.shape[0]
    needed = config.min_triples_per_parameter * n_params
    if m < needed:
        raise InsufficientDataError(
            f'too few samples: {m} (y(k), u(k), y(k+1)) triples, need at least {needed} '
            f'({config.min_triples_per_parameter} per parameter x {n_params} parameters per row)'
        )
    col_rms = np.sqrt(np.mean(phi**2, axis=0))
    dead = np.flatnonzero(col_rms == 0.0)
    if dead.size:
        names = [_REGRESSOR_NAMES[j] for j in dead]
        raise RankDeficientError(
            f'rank-deficient regression: regressor column(s) {names} are identically zero '
            '(that signal is never excited)'
        )
    scaled = phi / col_rms
    _, s, vt = np.linalg.svd(scaled, full_matrices=False)
    cond = float(s[0] / s[-1]) if s[-1] > 0 else float('inf')
    s_raw = np.linalg.svd(phi, compute_uv=False)
    cond_raw = float(s_raw[0] / s_raw[-1]) if s_raw[-1] > 0 else float('inf')
    if not cond <= config.max_condition_number:
        weights = np.abs(vt[-1])
        involved = [_REGRESSOR_NAMES[j] for j in np.argsort(weights)[::-1][:3] if weights[j] > 0.1]
        raise RankDeficientError(
            f'rank-deficient regression: condition number {cond:.3g} (columns scaled to unit '
            f'RMS) exceeds the limit max_condition_number={config.max_condition_number:g}; '
            f'nearly collinear regressors: {involved} (excite them independently)'
        )
    return cond, cond_raw


@dataclass(frozen=True)
class FitResult:
    """One least-squares fit of Eq. 12.

    Attributes
    ----------
    kind : str
        'unconstrained' or 'structured'.
    A : ndarray, shape (6, 6)
    B : ndarray, shape (6, 3)
    residual_rms : ndarray, shape (6,)
        RMS of y(k+1) - A y(k) - B u(k) per state [rad, rad/s].
    condition_number : float
        Of the regression with unit-RMS columns.
    condition_number_raw : float
        Of the regression in its physical units.
    n_triples : int
    n_segments : int
    B_now, B_prev : ndarray, shape (6, 3), or None
        Delayed-input fit only: the coefficients of u(k) and u(k-1); B = B_now + B_prev.
    """

    kind: str
    A: np.ndarray
    B: np.ndarray
    residual_rms: np.ndarray
    condition_number: float
    condition_number_raw: float
    n_triples: int
    n_segments: int
    B_now: np.ndarray | None = None
    B_prev: np.ndarray | None = None

    def statistics(self) -> dict:
        """JSON/YAML-safe summary."""
        out = {
            'kind': self.kind,
            'input_lag': self.B_prev is not None,
            'n_triples': int(self.n_triples),
            'n_segments': int(self.n_segments),
            'condition_number': float(self.condition_number),
            'condition_number_raw': float(self.condition_number_raw),
            'residual_rms': {
                n: float(v) for n, v in zip(STATE_NAMES, self.residual_rms, strict=True)
            },
        }
        if self.B_prev is not None:
            out['B_now'] = self.B_now.tolist()
            out['B_prev'] = self.B_prev.tolist()
        return out


def _solve(
    segs: list[Segment], rows: slice, input_lag: bool, config: IdentificationConfig
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float]:
    """Least squares of y_next[:, rows] on phi; returns (theta, phi, y_next, cond, cond_raw)."""
    phi, y_next = stack_segments(segs, input_lag)
    cond, cond_raw = _check_regression(phi, phi.shape[1], config)
    theta, *_ = np.linalg.lstsq(phi, y_next[:, rows], rcond=None)  # y_next ~ phi @ theta
    return theta, phi, y_next, cond, cond_raw


def _split_inputs(theta: np.ndarray, input_lag: bool):
    """(B, B_now, B_prev) rows from theta (columns = fitted output rows)."""
    b_now = theta[N_STATES : N_STATES + N_INPUTS].T
    if not input_lag:
        return b_now, None, None
    b_prev = theta[N_STATES + N_INPUTS :].T
    return b_now + b_prev, b_now, b_prev


def _fit_result(kind: str, A: np.ndarray, B: np.ndarray, b_now, b_prev, resid: np.ndarray,
                cond: float, cond_raw: float, n_segments: int) -> FitResult:
    """A FitResult from a solved regression and its residuals (K, 6)."""
    return FitResult(kind=kind, A=A, B=B, residual_rms=np.sqrt(np.mean(resid**2, axis=0)),
                     condition_number=cond, condition_number_raw=cond_raw,
                     n_triples=resid.shape[0], n_segments=n_segments, B_now=b_now,
                     B_prev=b_prev)


def fit_unconstrained(
    segments: Segment | Sequence[Segment],
    config: IdentificationConfig | None = None,
    input_lag: bool = False,
) -> FitResult:
    """Unconstrained one-step least-squares fit of [A B] (fit (a) of the module docstring).

    Parameters
    ----------
    segments : Segment or sequence of Segment
    config : IdentificationConfig, optional
    input_lag : bool
        Delayed-input fit: regress y(k+1) on [y(k), u(k), u(k-1)] and fold B = B_now + B_prev.
        Wingbeat means overlap the inputs of two wingbeats (the mean rate of wingbeat k+1 depends
        on the torque of wingbeat k through the rate at their boundary, and on its own), so the
        plain one-step fit attributes part of u(k-1)'s effect to y(k) and biases A (spurious A21,
        A22 too close to 1). The extra regressor removes that bias; the folded B is the gain of a
        steady input, exact when u holds for more than a wingbeat.
    """
    config = config if config is not None else IdentificationConfig()
    segs = _as_segments(segments)
    theta, phi, y_next, cond, cond_raw = _solve(segs, slice(None), input_lag, config)
    A = theta[:N_STATES].T
    B, b_now, b_prev = _split_inputs(theta, input_lag)
    return _fit_result('unconstrained', A, B, b_now, b_prev, y_next - phi @ theta, cond,
                       cond_raw, len(segs))


def _check_period(period_s: float) -> float:
    if not (np.isfinite(period_s) and period_s > 0.0):
        raise ControlConfigError(
            f'period_s: wingbeat period must be finite and > 0 s, found {period_s!r}'
        )
    return float(period_s)


def fit_structured(
    segments: Segment | Sequence[Segment],
    period_s: float,
    config: IdentificationConfig | None = None,
    input_lag: bool = False,
) -> FitResult:
    """Structure-constrained fit: A = [[I, T I], [A21, A22]], B = [[0], [B22]] (fit (b)).

    Only the rate rows are fitted: y_rate(k+1) on [y(k), u(k)] (and u(k-1) with ``input_lag``,
    see :func:`fit_unconstrained`).

    Parameters
    ----------
    segments : Segment or sequence of Segment
    period_s : float
        Wingbeat period T [s].
    config : IdentificationConfig, optional
    input_lag : bool
    """
    config = config if config is not None else IdentificationConfig()
    T = _check_period(period_s)
    segs = _as_segments(segments)
    theta, phi, y_next, cond, cond_raw = _solve(segs, slice(_N_ANGLES, None), input_lag, config)
    A = np.zeros((N_STATES, N_STATES))
    A[:_N_ANGLES, :_N_ANGLES] = np.eye(_N_ANGLES)
    A[:_N_ANGLES, _N_ANGLES:] = T * np.eye(_N_ANGLES)
    A[_N_ANGLES:, :] = theta[:N_STATES].T
    b_rates, b_now_r, b_prev_r = _split_inputs(theta, input_lag)
    B = np.zeros((N_STATES, N_INPUTS))
    B[_N_ANGLES:, :] = b_rates
    b_now = b_prev = None
    if input_lag:
        b_now = np.zeros_like(B)
        b_prev = np.zeros_like(B)
        b_now[_N_ANGLES:] = b_now_r
        b_prev[_N_ANGLES:] = b_prev_r
        pred = phi @ np.vstack([A.T, b_now.T, b_prev.T])
    else:
        pred = phi @ np.vstack([A.T, B.T])
    return _fit_result('structured', A, B, b_now, b_prev, y_next - pred, cond, cond_raw,
                       len(segs))


@dataclass(frozen=True)
class StructureCloseness:
    """How close a fit is to the paper's structure (all relative Frobenius norms, dimensionless).

    Attributes
    ----------
    a11_vs_identity : float
        ||A11 - I|| / ||I||.
    a12_vs_t_identity : float
        ||A12 - T I|| / ||T I||.
    a22_vs_identity : float
        ||A22 - I|| / ||I||.
    b_upper_vs_zero : float
        ||B11|| / ||B|| (upper block against 0, relative to the whole B).
    b22_off_pattern : float
        ||B22 outside :data:`B22_PATTERN`|| / ||B22|| (0: perfectly decoupled).
    """

    a11_vs_identity: float
    a12_vs_t_identity: float
    a22_vs_identity: float
    b_upper_vs_zero: float
    b22_off_pattern: float

    def as_dict(self) -> dict:
        """JSON-safe mapping."""
        return {k: float(v) for k, v in self.__dict__.items()}


def structure_closeness(A: np.ndarray, B: np.ndarray, period_s: float) -> StructureCloseness:
    """Compare (A, B) with the paper's structure (Sec. VI), see :class:`StructureCloseness`."""
    T = _check_period(period_s)
    n = _N_ANGLES
    eye = np.eye(n)
    fro = np.linalg.norm
    b22 = B[n:, :]
    b_norm = fro(B)
    b22_norm = fro(b22)
    return StructureCloseness(
        a11_vs_identity=float(fro(A[:n, :n] - eye) / fro(eye)),
        a12_vs_t_identity=float(fro(A[:n, n:] - T * eye) / fro(T * eye)),
        a22_vs_identity=float(fro(A[n:, n:] - eye) / fro(eye)),
        b_upper_vs_zero=float(fro(B[:n, :]) / b_norm) if b_norm > 0 else float('inf'),
        b22_off_pattern=float(fro(np.where(B22_PATTERN, 0.0, b22)) / b22_norm)
        if b22_norm > 0
        else float('inf'),
    )


@dataclass(frozen=True)
class IdentificationReport:
    """Both fits and their structure closeness."""

    unconstrained: FitResult
    structured: FitResult
    closeness_unconstrained: StructureCloseness
    period_s: float

    def statistics(self) -> dict:
        """JSON/YAML-safe summary of both fits."""
        return {
            'period_s': float(self.period_s),
            'unconstrained': {
                **self.unconstrained.statistics(),
                'structure_closeness': self.closeness_unconstrained.as_dict(),
                'A': self.unconstrained.A.tolist(),
                'B': self.unconstrained.B.tolist(),
            },
            'structured': self.structured.statistics(),
        }


def identify(
    segments: Segment | Sequence[Segment],
    period_s: float,
    config: IdentificationConfig | None = None,
    input_lag: bool = False,
) -> IdentificationReport:
    """Run both fits and compare the unconstrained one with the paper's structure."""
    segs = _as_segments(segments)
    unc = fit_unconstrained(segs, config, input_lag)
    struct = fit_structured(segs, period_s, config, input_lag)
    return IdentificationReport(
        unconstrained=unc,
        structured=struct,
        closeness_unconstrained=structure_closeness(unc.A, unc.B, period_s),
        period_s=float(period_s),
    )


def predict_open_loop(
    A: np.ndarray,
    B: np.ndarray,
    x0: np.ndarray,
    u: np.ndarray,
    B_prev: np.ndarray | None = None,
) -> np.ndarray:
    """Open-loop prediction x(k+1) = A x(k) + B u(k) [+ B_prev u(k-1)] from x(0) = x0.

    Parameters
    ----------
    A : ndarray, shape (6, 6)
    B : ndarray, shape (6, 3)
        Coefficient of u(k): the model's B, or ``B_now`` of a delayed-input fit.
    x0 : ndarray, shape (6,)
    u : ndarray, shape (K, 3)
        u[k] drives step k -> k + 1 (u[K-1] unused).
    B_prev : ndarray, shape (6, 3), optional
        Coefficient of u(k-1) (delayed-input fit, :func:`fit_unconstrained`); a segment holds no
        input before u(0), so u(-1) = u(0).

    Returns
    -------
    ndarray, shape (K, 6)
        Row 0 is x0.
    """
    u = np.asarray(u, dtype=float)
    x = np.empty((u.shape[0], A.shape[0]))
    x[0] = x0
    for k in range(u.shape[0] - 1):
        x[k + 1] = A @ x[k] + B @ u[k]
        if B_prev is not None:
            x[k + 1] += B_prev @ u[max(k - 1, 0)]
    return x


@dataclass(frozen=True)
class ValidationResult:
    """Open-loop validation (Fig. 8).

    Attributes
    ----------
    predicted : ndarray, shape (K, 6)
    measured : ndarray, shape (K, 6)
    rms_error : ndarray, shape (6,)
        RMS of predicted - measured [rad, rad/s].
    nrmse : ndarray, shape (6,)
        rms_error divided by the normaliser of ``normalisation``. A state whose normaliser is zero
        (a constant measured signal, e.g. an axis without noise or excitation) has no relative
        error: its nrmse is 0 when the prediction matches it exactly and inf otherwise (never NaN).
    normalisation : str
        'range': max - min of the measured signal; 'rms': RMS of the measured signal.
    """

    predicted: np.ndarray
    measured: np.ndarray
    rms_error: np.ndarray
    nrmse: np.ndarray
    normalisation: str

    @property
    def angles_within_target(self) -> bool:
        """True when every angle's nrmse is below :data:`ANGLE_NRMSE_TARGET`."""
        return bool(np.all(self.nrmse[:_N_ANGLES] < ANGLE_NRMSE_TARGET))

    def as_dict(self) -> dict:
        """JSON-safe summary; an infinite nrmse (see the class) is written as None and its state
        named in ``nrmse_undefined``."""
        return {
            'n_wingbeats': int(self.measured.shape[0]),
            'normalisation': self.normalisation,
            'rms_error': {n: float(v) for n, v in zip(STATE_NAMES, self.rms_error, strict=True)},
            'nrmse': {n: float(v) if np.isfinite(v) else None
                      for n, v in zip(STATE_NAMES, self.nrmse, strict=True)},
            'nrmse_undefined': [n for n, v in zip(STATE_NAMES, self.nrmse, strict=True)
                                if not np.isfinite(v)],
            'angles_within_target': self.angles_within_target,
            'target': ANGLE_NRMSE_TARGET,
        }


def validate_open_loop(
    A: np.ndarray,
    B: np.ndarray,
    segment: Segment,
    normalisation: str = 'range',
    B_prev: np.ndarray | None = None,
) -> ValidationResult:
    """Predict a fresh experiment open loop from its first measured state (Fig. 8).

    Parameters
    ----------
    A, B : ndarray
        Model (B: the coefficient of u(k), see :func:`predict_open_loop`).
    segment : Segment
        The recorded experiment (y measured, u recorded).
    normalisation : {'range', 'rms'}
        Normaliser of the RMS error per state: the measured signal's range (max - min, default; it
        does not reward a signal with a large offset) or its RMS.
    B_prev : ndarray, optional
        Coefficient of u(k-1) (the delayed-input term of the fit).
    """
    if normalisation not in ('range', 'rms'):
        raise ControlConfigError(
            f"normalisation: expected 'range' or 'rms', found {normalisation!r}")
    if segment.y.shape[0] < 2:
        raise InsufficientDataError(f'{segment.name}: validation needs at least 2 wingbeats')
    pred = predict_open_loop(A, B, segment.y[0], segment.u, B_prev)
    rms = np.sqrt(np.mean((pred - segment.y) ** 2, axis=0))
    if normalisation == 'range':
        scale = np.ptp(segment.y, axis=0)
    else:
        scale = np.sqrt(np.mean(segment.y**2, axis=0))
    constant = scale == 0.0
    nrmse = np.where(constant, np.where(rms == 0.0, 0.0, np.inf),
                     rms / np.where(constant, 1.0, scale))
    return ValidationResult(
        predicted=pred, measured=segment.y, rms_error=rms, nrmse=nrmse, normalisation=normalisation
    )


def plot_validation(
    result: ValidationResult, path: str | Path, title: str = 'LTI model vs simulation'
) -> Path:
    """Write a PNG of all six states, measured (solid) and predicted (dashed), as in Fig. 8."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    k = np.arange(result.measured.shape[0])
    fig, axes = plt.subplots(2, 3, figsize=(12, 6), sharex=True)
    units = ('deg', 'deg', 'deg', 'deg/s', 'deg/s', 'deg/s')
    for j, ax in enumerate(axes.flat):
        ax.plot(k, np.degrees(result.measured[:, j]), '-', label='simulation')
        ax.plot(k, np.degrees(result.predicted[:, j]), '--', label='LTI model')
        e = result.nrmse[j]
        ax.set_title(f'{STATE_NAMES[j]}  (nRMSE '
                     + (f'{100 * e:.1f}%)' if np.isfinite(e) else 'undefined: constant signal)'))
        ax.set_ylabel(units[j])
        ax.grid(True, alpha=0.3)
        if j >= _N_ANGLES:
            ax.set_xlabel('wingbeat')
    axes[0, 0].legend()
    fig.suptitle(f'{title} ({result.normalisation}-normalised)')
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
