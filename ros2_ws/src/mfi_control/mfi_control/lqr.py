"""Discrete LQR attitude control on the identified wingbeat model (paper Sec. VII, Eq. 13).

Design: the discrete LQR of (A, B, Q, R) (:func:`design_lqr`: the DARE's stabilizing solution,
the one ``control.dlqr`` finds, by mfi_control.dare) with the paper's weights
Q = diag(10, 20, 20, 1, 1, 1) and R = diag(1, 2, 5) as defaults.
Control law (output feedback, one update per wingbeat):

    e = y - y_ref, with the yaw error wrapped to (-pi, pi]
    u = sat(-K e),  sat = mfi_common.command.saturate: clip to [-1, 1] (Eq. 11's admissible
                    kinematic parameters; the only clip of the command between this law and the
                    thorax, everything downstream validates)

The model must be identified at the wingbeat period the controller runs at (one update per
wingbeat, ``ControllerConfig.frequency_hz``): :meth:`LqrController.from_model` refuses another.

Reduced rate (option ``ControllerConfig.command_period_wingbeats`` N > 1, the paper's future
work): the gain is the LQR of the model lifted to N held wingbeats under the paper's cost summed
over each wingbeat (mfi_control.reduced_rate, derivation there); the command is computed at
every N-th wingbeat from the period's readings and held in between. N = 1 (default) is the law
above, unchanged.

Large-angle option (the paper's future work, ``large_angle='error_saturation'``): the angle part of
the error is scaled down, keeping its direction, so that the angle feedback K_theta e_theta uses
at most ``angle_authority_fraction`` of the input range and the rest stays available to the rate
feedback for braking. It targets the overshoot of a saturated recovery (Fig. 10: gamma saturates
and the roll overshoots); whether it helps depends on the plant (see docs/control.md for the
measured effect). For small errors (the linear region, |K_theta e_theta| below the cap) the law
is exactly the LQR.

Integral action (option, off by default so the paper's maneuvers keep their numbers): with
``ControllerConfig.integral_q_diag`` > 0 for an angle, the design augments the model with the
integral of that angle's error, z(k+1) = z(k) + T e_angle(k) [rad s], and solves the LQR of

    [x; z](k+1) = [[A, 0], [T C, I]] [x; z](k) + [B; 0] u(k),  Q_a = blkdiag(Q, diag(q_i))

(:func:`design_integral_lqr`; C selects the integrated angles). The law is u = sat(-K e - K_i z).
At a constant torque disturbance d the closed loop comes to rest only where z stops changing,
i.e. at zero angle error, with u = -B22^-1 d (the steady pitch a centre-of-mass offset leaves
under the plain LQR, docs/control.md). Anti-windup: z integrates only while the command is not
saturated, the angle's error is within ``integral_zone_rad`` (a 90 deg step does not wind it up)
and no large-angle mode replaced the error.

Large-angle option ``large_angle='tilt_recovery'`` (measured to help, docs/control.md): while the
ocelli receptor intensities say the insect is upside down (:class:`TiltEstimator`, r33 < 0), the
roll/pitch error magnitude is replaced by the estimated tilt (direction from the sensors) and the
yaw error, whose compass sign is flipped there, is zeroed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mfi_common.command import INPUT_LIMIT, saturate
from mfi_common.rotation import wrap_angle
from mfi_common.timing import WINGBEAT_FREQUENCY_HZ

from .dare import solve_dare
from .errors import ControlConfigError, ControllerInputError, GainError, SetpointError, ShapeError
from .model_file import INPUT_NAMES, N_INPUTS, N_STATES, STATE_NAMES, IdentifiedModel

__all__ = [
    'DEFAULT_INTEGRAL_Q_DIAG',
    'DEFAULT_INTEGRAL_ZONE_RAD',
    'DEFAULT_Q_DIAG',
    'DEFAULT_R_DIAG',
    'INTEGRAL_ON_Q_DIAG',
    'LARGE_ANGLE_MODES',
    'TILT_ENGAGE_R33',
    'ControllerConfig',
    'LqrController',
    'LqrDesign',
    'TiltEstimator',
    'design_integral_lqr',
    'design_lqr',
    'riccati_residual',
]

#: The paper's weights (Sec. VII: "Q = diag(10, 20, 20, 1, 1, 1) and R = diag(1, 2, 5)"), the one
#: source of the design's defaults and of the controller node's q_diag / r_diag parameters.
DEFAULT_Q_DIAG = (10.0, 20.0, 20.0, 1.0, 1.0, 1.0)
DEFAULT_R_DIAG = (1.0, 2.0, 5.0)

LARGE_ANGLE_MODES = ('none', 'error_saturation', 'tilt_recovery')

#: Integral weights off (the paper's law): no angle is integrated.
DEFAULT_INTEGRAL_Q_DIAG = (0.0, 0.0, 0.0)
#: The documented "on" setting [1/(rad s)^2] (docs/control.md, robustness table): roll and pitch
#: integrated (what a centre-of-mass offset disturbs), the paper's Q ratio between them; yaw not
#: (no steady yaw torque in the perturbations, and a yaw integral adds overshoot to a yaw step:
#: 200 insects, yaw_90 success 94.0% with yaw integrated at 1000, 96.5% without). On the shipped
#: model the slowest closed-loop modes are then |z| 0.98 (~40 wingbeats, as the plain LQR's), and
#: a constant pitch torque's steady error is gone to 0.01 deg within 150 wingbeats (hover hold).
INTEGRAL_ON_Q_DIAG = (500.0, 1000.0, 0.0)
#: Integrate an angle's error only while it is within this [rad] (about 29 deg): beyond the
#: steady pitch a 0.1 mm CoM offset leaves under the plain LQR (~23 deg, docs/control.md), so
#: that error is integrated, while the first two thirds of a 90 deg step do not wind it up.
DEFAULT_INTEGRAL_ZONE_RAD = 0.5

# 'tilt_recovery': the mean of the four ocelli receptor intensities tracks r33 = cos(tilt) over the
# whole sphere (docs/control.md: correlation 0.992, RMS 0.011 over random attitudes), while the
# calibrated roll/pitch read-out collapses near upside down (roll 170 deg reads 9.8 deg,
# docs/sensors.md). The option engages below this r33 estimate: 0 = the lower hemisphere, where the
# read-out is worst and the compass sign is flipped (r12 = +sin(yaw) at roll 180 deg); above it the
# intensity estimate is too coarse near hover (RMS 0.011 in r33 is 8.5 deg of tilt at r33 = 1).
TILT_ENGAGE_R33 = 0.0
# Calibration of r33 against the mean intensity: random attitudes through the noise-free sensor
# model, binned by intensity (enough for a monotone table; residual RMS 0.011 is the spread over
# attitudes of equal r33, not sampling error).
_TILT_CALIBRATION_SAMPLES = 800
_TILT_CALIBRATION_BINS = 40
_TILT_CALIBRATION_SEED = 0

_N_ANGLES = 3
_YAW = STATE_NAMES.index('yaw')


def _weight(
    value: Sequence[float] | np.ndarray | None, default: Sequence[float], n: int, name: str
):
    if value is None:
        value = default
    W = np.asarray(value, dtype=float)
    if W.ndim == 1:
        W = np.diag(W)
    if W.shape != (n, n):
        raise GainError(f'{name}: expected {n} diagonal entries or ({n}, {n}), found {W.shape}')
    if not np.all(np.isfinite(W)):
        raise GainError(f'{name}: entries must be finite')
    if not np.allclose(W, W.T):
        raise GainError(f'{name}: must be symmetric')
    return W


def _check_model(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise ShapeError(f'A: expected a square matrix, found {A.shape}')
    if B.ndim != 2 or B.shape[0] != A.shape[0]:
        raise ShapeError(f'B: expected ({A.shape[0]}, m), found {B.shape}')
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
        raise GainError('A, B: entries must be finite')
    return A, B


@dataclass(frozen=True)
class LqrDesign:
    """Result of :func:`design_lqr`.

    Attributes
    ----------
    K : ndarray, shape (m, n)
        Gain of u = -K x.
    S : ndarray, shape (n, n)
        Solution of the discrete algebraic Riccati equation.
    poles : ndarray, shape (n,), complex
        Eigenvalues of A - B K (inside the unit circle).
    Q, R : ndarray
        The weights used.
    """

    K: np.ndarray
    S: np.ndarray
    poles: np.ndarray
    Q: np.ndarray
    R: np.ndarray

    def as_dict(self) -> dict:
        """JSON-safe summary (gains, poles as [re, im], spectral radius)."""
        return {
            'K': self.K.tolist(),
            'poles': [[float(p.real), float(p.imag)] for p in self.poles],
            'pole_magnitudes': [float(abs(p)) for p in self.poles],
            'spectral_radius': float(np.max(np.abs(self.poles))),
            'Q_diag': np.diag(self.Q).tolist(),
            'R_diag': np.diag(self.R).tolist(),
        }


def design_lqr(
    A: np.ndarray,
    B: np.ndarray,
    Q: Sequence[float] | np.ndarray | None = None,
    R: Sequence[float] | np.ndarray | None = None,
    *,
    cross: np.ndarray | None = None,
) -> LqrDesign:
    """Discrete LQR minimising sum x'Qx + u'Ru (Eq. 13): S the stabilizing solution of the
    discrete algebraic Riccati equation (:func:`mfi_control.dare.solve_dare`, the solution
    ``control.dlqr`` finds by scipy.linalg.solve_discrete_are, to rounding), K = (R + B'SB)^-1
    B'SA. Neither python-control (~3 s to import: scipy.signal, matplotlib) nor, unless the
    doubling cannot solve the model, scipy.linalg (~0.3 s) is imported: this runs at every
    controller node's start (issue 12).

    Parameters
    ----------
    A : ndarray, shape (n, n)
    B : ndarray, shape (n, m)
    Q : diagonal (n,) or matrix (n, n), optional
        State weight, symmetric positive semidefinite (default :data:`DEFAULT_Q_DIAG` for n = 6).
    R : diagonal (m,) or matrix (m, m), optional
        Input weight, symmetric positive definite (default :data:`DEFAULT_R_DIAG` for m = 3).
    cross : ndarray, shape (n, m), optional
        Cross weight S of a cost sum x'Qx + 2 x'Su + u'Ru (the lifted cost of a held input,
        mfi_control.reduced_rate): the DARE's ``s=`` and K = (R + B'PB)^-1 (B'PA + S'). None
        (default): no cross term, the paper's cost, computed exactly as without this argument.

    Raises
    ------
    GainError
        Non-finite or indefinite weights, no stabilising solution, non-finite gains.
    """
    A, B = _check_model(A, B)
    n, m = B.shape
    Qm = _weight(Q, DEFAULT_Q_DIAG if n == N_STATES else np.ones(n), n, 'Q')
    Rm = _weight(R, DEFAULT_R_DIAG if m == N_INPUTS else np.ones(m), m, 'R')
    if np.min(np.linalg.eigvalsh(Qm)) < -1e-12 * max(1.0, np.max(np.abs(Qm))):
        raise GainError('Q: must be positive semidefinite')
    if np.min(np.linalg.eigvalsh(Rm)) <= 0.0:
        raise GainError('R: must be positive definite')
    try:
        if cross is None:
            S = solve_dare(A, B, Qm, Rm)
            K = np.linalg.solve(Rm + B.T @ S @ B, B.T @ S @ A)
        else:
            Sx = np.asarray(cross, dtype=float)
            if Sx.shape != (n, m) or not np.all(np.isfinite(Sx)):
                raise GainError(f'cross: expected finite ({n}, {m}), found {Sx.shape}')
            S = solve_dare(A, B, Qm, Rm, s=Sx)
            K = np.linalg.solve(Rm + B.T @ S @ B, B.T @ S @ A + Sx.T)
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise GainError(f'dlqr failed: {exc}') from exc
    K = np.asarray(K, dtype=float)
    S = np.asarray(S, dtype=float)
    if not (np.all(np.isfinite(K)) and np.all(np.isfinite(S))):
        raise GainError('dlqr returned non-finite gains')
    poles = np.linalg.eigvals(A - B @ K)
    if np.max(np.abs(poles)) >= 1.0:
        raise GainError(
            f'closed loop not stable: spectral radius {np.max(np.abs(poles)):.6f} >= 1'
        )
    return LqrDesign(K=K, S=S, poles=poles, Q=Qm, R=Rm)


@dataclass(frozen=True)
class IntegralLqrDesign:
    """Result of :func:`design_integral_lqr`: u = -K x - K_i z.

    Attributes
    ----------
    K : (m, n) gain on the state error
    K_i : (m, 3) gain on the integrated angle errors z [rad s] (zero columns for the angles that
        are not integrated)
    augmented : LqrDesign of the augmented system (its K = [K, K_i of the integrated angles],
        its poles the closed loop's)
    integrated : (3,) bool, which angles are integrated
    """

    K: np.ndarray
    K_i: np.ndarray
    augmented: LqrDesign
    integrated: np.ndarray

    @property
    def poles(self) -> np.ndarray:
        """Eigenvalues of the augmented closed loop."""
        return self.augmented.poles


def design_integral_lqr(
    A: np.ndarray,
    B: np.ndarray,
    period_s: float,
    q_integral: Sequence[float],
    Q: Sequence[float] | np.ndarray | None = None,
    R: Sequence[float] | np.ndarray | None = None,
) -> IntegralLqrDesign:
    """LQR with integral action on the angles whose weight in ``q_integral`` is > 0.

    Parameters
    ----------
    A (6, 6), B (6, 3) : the wingbeat model (Eq. 12)
    period_s : wingbeat period T [s] (z integrates T e per wingbeat)
    q_integral : 3 weights >= 0 on z (roll, pitch, yaw) [1/(rad s)^2]; 0: not integrated
    Q, R : as :func:`design_lqr`
    """
    A, B = _check_model(A, B)
    if A.shape != (N_STATES, N_STATES) or B.shape != (N_STATES, N_INPUTS):
        raise ShapeError(f'A, B: expected ({N_STATES}, {N_STATES}), ({N_STATES}, {N_INPUTS})')
    qi = np.asarray(q_integral, dtype=float).reshape(-1)
    if qi.shape != (_N_ANGLES,) or not np.all(np.isfinite(qi)) or np.any(qi < 0):
        raise GainError(f'integral weights: expected {_N_ANGLES} finite values >= 0, found '
                        f'{np.asarray(q_integral).tolist()}')
    if not (np.isfinite(period_s) and period_s > 0):
        raise GainError(f'period_s: expected > 0 s, found {period_s!r}')
    sel = np.flatnonzero(qi > 0)
    n, m, ni = N_STATES, N_INPUTS, sel.size
    Qm = _weight(Q, DEFAULT_Q_DIAG, n, 'Q')
    K_i = np.zeros((m, _N_ANGLES))
    if ni == 0:
        d = design_lqr(A, B, Qm, R)
        return IntegralLqrDesign(K=d.K, K_i=K_i, augmented=d, integrated=qi > 0)
    C = np.zeros((ni, n))
    C[np.arange(ni), sel] = 1.0
    Aa = np.block([[A, np.zeros((n, ni))], [period_s * C, np.eye(ni)]])
    Ba = np.vstack([B, np.zeros((ni, m))])
    Qa = np.block([[Qm, np.zeros((n, ni))], [np.zeros((ni, n)), np.diag(qi[sel])]])
    d = design_lqr(Aa, Ba, Qa, _weight(R, DEFAULT_R_DIAG, m, 'R'))
    K_i[:, sel] = d.K[:, n:]
    return IntegralLqrDesign(K=d.K[:, :n], K_i=K_i, augmented=d, integrated=qi > 0)


def riccati_residual(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, S: np.ndarray):
    """Residual of the DARE  A'SA - S - A'SB (R + B'SB)^-1 B'SA + Q  (zero at the solution)."""
    BtSA = B.T @ S @ A
    return A.T @ S @ A - S - BtSA.T @ np.linalg.solve(R + B.T @ S @ B, BtSA) + Q


class TiltEstimator:
    """r33 = cos(tilt) from the mean of the four ocelli receptor intensities (monotone table).

    Built once from the sensor model (``mfi_sensors.suite.SensorSuite``, noise-free, default
    ocelli and sky): random attitudes, mean intensity against the true r33, binned and made
    monotone. ``r33(mean_intensity)`` interpolates; outside the table it clips to [-1, 1].
    """

    def __init__(self, sensor_config: object | None = None) -> None:
        from mfi_common.rotation import matrix_from_euler
        from mfi_sensors.suite import SensorSuite, SensorSuiteConfig

        cfg = (sensor_config or SensorSuiteConfig()).noiseless()
        suite = SensorSuite(cfg)
        rng = np.random.default_rng(_TILT_CALIBRATION_SEED)
        n = _TILT_CALIBRATION_SAMPLES
        # Uniform on the sphere of body z directions: r33 uniform in [-1, 1] (Archimedes).
        r33 = rng.uniform(-1.0, 1.0, n)
        roll = np.arccos(r33)  # pure roll gives any r33; pitch and yaw spread the attitude
        pitch = rng.uniform(-0.5, 0.5, n)
        yaw = rng.uniform(-np.pi, np.pi, n)
        R = np.stack([matrix_from_euler(r, p, y) for r, p, y in zip(roll, pitch, yaw,
                                                                        strict=True)])
        true_r33 = R[:, 2, 2]
        reading = suite.measure_batch(R[:, None], np.zeros((n, 1, 3)))
        mean_i = np.asarray(reading.ocelli_receptors, float).mean(axis=-1).reshape(n)
        edges = np.quantile(mean_i, np.linspace(0.0, 1.0, _TILT_CALIBRATION_BINS + 1))
        which = np.clip(np.searchsorted(edges, mean_i, side='right') - 1, 0,
                        _TILT_CALIBRATION_BINS - 1)
        xs = np.array([mean_i[which == b].mean() for b in range(_TILT_CALIBRATION_BINS)])
        ys = np.array([true_r33[which == b].mean() for b in range(_TILT_CALIBRATION_BINS)])
        self.intensity_table = xs
        self.r33_table = np.maximum.accumulate(ys)  # monotone: brighter sky = more upright

    def r33(self, mean_intensity: float) -> float:
        """Estimate of r33 = cos(tilt) from the mean receptor intensity [relative radiance]."""
        return float(np.clip(np.interp(mean_intensity, self.intensity_table, self.r33_table),
                             -1.0, 1.0))


@dataclass(frozen=True)
class ControllerConfig:
    """Options of :class:`LqrController`.

    Parameters
    ----------
    input_limit : float
        Saturation of each kinematic parameter (> 0, <= INPUT_LIMIT; default INPUT_LIMIT = 1,
        Eq. 11).
    wrap_yaw : bool
        Wrap the yaw error to (-pi, pi] (default True: the compass yaw is an angle on a circle).
    large_angle : str
        'none' (plain saturated LQR), 'error_saturation' or 'tilt_recovery' (see the module
        docstring and :class:`TiltEstimator`).
    angle_authority_fraction : float
        In (0, 1]: share of ``input_limit`` the angle feedback may use in 'error_saturation'.
        Default 0.5: half the range for the angle demand, half kept for rate damping (an assumed
        starting point; docs/control.md reports the measured effect).
    frequency_hz : float
        Wingbeat frequency the controller runs at [Hz] (one update per wingbeat: the plant's
        frequency, default the nominal 150 Hz); the model's period must match it.
    integral_q_diag : 3 floats >= 0
        Weights on the integrated (roll, pitch, yaw) errors [1/(rad s)^2] (module docstring);
        default all 0: no integral action (the paper's law). :data:`INTEGRAL_ON_Q_DIAG` is the
        documented setting.
    integral_zone_rad : float
        In (0, pi]: an angle's error is integrated only while its magnitude is below this.
    command_period_wingbeats : int
        N in 1..64: the command changes every N wingbeats and is held in between, designed on
        the lifted N-wingbeat model (mfi_control.reduced_rate); default 1, the paper's law.
        Integral action is not lifted: N > 1 with integral weights is refused.
    period_estimate : str
        N > 1: how the N readings of a period give the state at the boundary, 'last' (default)
        or 'propagated_mean' (mfi_control.reduced_rate).
    """

    input_limit: float = INPUT_LIMIT
    wrap_yaw: bool = True
    large_angle: str = 'none'
    angle_authority_fraction: float = 0.5
    frequency_hz: float = WINGBEAT_FREQUENCY_HZ
    integral_q_diag: tuple[float, float, float] = DEFAULT_INTEGRAL_Q_DIAG
    integral_zone_rad: float = DEFAULT_INTEGRAL_ZONE_RAD
    command_period_wingbeats: int = 1
    period_estimate: str = 'last'

    def __post_init__(self) -> None:
        from .reduced_rate import PERIOD_ESTIMATES, check_period

        object.__setattr__(self, 'command_period_wingbeats',
                           check_period(self.command_period_wingbeats))
        if self.period_estimate not in PERIOD_ESTIMATES:
            raise ControlConfigError(f'period_estimate: expected one of {PERIOD_ESTIMATES}, '
                                     f'found {self.period_estimate!r}')
        if not (np.isfinite(self.input_limit) and 0.0 < self.input_limit <= INPUT_LIMIT):
            raise ControlConfigError(
                f'input_limit: must be in (0, {INPUT_LIMIT}], found {self.input_limit!r}')
        if not (np.isfinite(self.frequency_hz) and self.frequency_hz > 0.0):
            raise ControlConfigError(
                f'frequency_hz: must be finite and > 0 Hz, found {self.frequency_hz!r}')
        if self.large_angle not in LARGE_ANGLE_MODES:
            raise ControlConfigError(
                f'large_angle: expected one of {LARGE_ANGLE_MODES}, found {self.large_angle!r}'
            )
        f = self.angle_authority_fraction
        if not (np.isfinite(f) and 0.0 < f <= 1.0):
            raise ControlConfigError(f'angle_authority_fraction: must be in (0, 1], found {f!r}')
        try:
            qi = tuple(float(v) for v in self.integral_q_diag)
        except (TypeError, ValueError) as exc:
            raise ControlConfigError(f'integral_q_diag: not numeric ({exc})') from exc
        if len(qi) != _N_ANGLES or not all(np.isfinite(v) and v >= 0.0 for v in qi):
            raise ControlConfigError(
                f'integral_q_diag: expected {_N_ANGLES} finite values >= 0, found {qi!r}')
        object.__setattr__(self, 'integral_q_diag', qi)
        z = self.integral_zone_rad
        if not (np.isfinite(z) and 0.0 < z <= np.pi):
            raise ControlConfigError(f'integral_zone_rad: must be in (0, pi], found {z!r}')
        if self.integral and self.command_period_wingbeats > 1:
            raise ControlConfigError('integral_q_diag: integral action is not implemented with '
                                     'command_period_wingbeats > 1 (set one of them to default)')

    @property
    def integral(self) -> bool:
        """True when some angle is integrated."""
        return any(v > 0.0 for v in self.integral_q_diag)


def _vector(value, name: str, error: type[Exception]) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise error(f'{name}: not numeric ({exc})') from exc
    if v.shape != (N_STATES,):
        raise error(f'{name}: expected {N_STATES} values {list(STATE_NAMES)}, found {v.shape}')
    bad = ~np.isfinite(v)
    if bad.any():
        names = [STATE_NAMES[i] for i in np.flatnonzero(bad)]
        raise error(f'{name}: non-finite entries {names}')
    return v


class LqrController:
    """Wingbeat-rate output-feedback controller u = sat(-K (y - y_ref)).

    Parameters
    ----------
    K : ndarray, shape (3, 6)
        Gain (e.g. ``design_lqr(...).K``).
    config : ControllerConfig, optional
    setpoint : sequence of 6 float, optional
        Initial reference y_ref (default hover at zero attitude and rate).

    Notes
    -----
    ``set_setpoint`` raises :class:`SetpointError` on a bad setpoint and keeps the last valid one,
    so a node can log the rejection and carry on.
    """

    def __init__(
        self,
        K: np.ndarray,
        config: ControllerConfig | None = None,
        setpoint: Sequence[float] | None = None,
        K_i: np.ndarray | None = None,
        period_s: float | None = None,
        model: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        K = np.asarray(K, dtype=float)
        if K.shape != (N_INPUTS, N_STATES):
            raise GainError(f'K: expected shape ({N_INPUTS}, {N_STATES}), found {K.shape}')
        if not np.all(np.isfinite(K)):
            raise GainError('K: non-finite gain entries')
        self.K = K
        self.config = config if config is not None else ControllerConfig()
        K_i = np.zeros((N_INPUTS, _N_ANGLES)) if K_i is None else np.asarray(K_i, dtype=float)
        if K_i.shape != (N_INPUTS, _N_ANGLES) or not np.all(np.isfinite(K_i)):
            raise GainError(f'K_i: expected finite ({N_INPUTS}, {_N_ANGLES}), found {K_i.shape}')
        self.K_i = K_i
        self.period_s = 1.0 / self.config.frequency_hz if period_s is None else float(period_s)
        self.integral = np.zeros(_N_ANGLES)  # z [rad s], the integrated angle errors
        self._setpoint = np.zeros(N_STATES)
        if setpoint is not None:
            self.set_setpoint(setpoint)
        self.last_u = np.zeros(N_INPUTS)
        self.last_error = np.zeros(N_STATES)
        self.engaged = False  # True while a large-angle mode replaced the error this wingbeat
        self._tilt: TiltEstimator | None = None
        # Reduced rate (command_period_wingbeats N > 1): K is the lifted design's; the readings
        # of a period feed the estimator, the command is held between boundaries.
        self._estimator = None
        self._calls = 0
        self._last_index: int | None = None
        if self.config.command_period_wingbeats > 1:
            from .reduced_rate import PeriodEstimator

            if model is None:
                raise ControlConfigError('command_period_wingbeats > 1: the per-wingbeat model '
                                         '(A, B) is needed (LqrController.from_model passes it)')
            self._estimator = PeriodEstimator(*model, self.config.command_period_wingbeats,
                                              self.config.period_estimate)

    @classmethod
    def from_model(
        cls,
        model: IdentifiedModel,
        Q: Sequence[float] | np.ndarray | None = None,
        R: Sequence[float] | np.ndarray | None = None,
        config: ControllerConfig | None = None,
    ) -> tuple[LqrController, LqrDesign]:
        """Design the LQR on ``model`` and build the controller; returns (controller, design).

        Raises
        ------
        ModelPeriodError
            The model was identified at another wingbeat period than ``config.frequency_hz``'s
            (its A and B describe a different step; see ``IdentifiedModel.check_period``).
        """
        config = config if config is not None else ControllerConfig()
        model.check_period(config.frequency_hz)
        if config.integral:
            d = design_integral_lqr(model.A, model.B, model.wingbeat_period_s,
                                    config.integral_q_diag, Q, R)
            return cls(d.K, config, K_i=d.K_i, period_s=model.wingbeat_period_s), d.augmented
        if config.command_period_wingbeats > 1:
            from .reduced_rate import design_lifted_lqr

            design = design_lifted_lqr(model.A, model.B, config.command_period_wingbeats, Q, R)
            return cls(design.K, config, model=(model.A, model.B)), design
        design = design_lqr(model.A, model.B, Q, R)
        return cls(design.K, config), design

    @property
    def setpoint(self) -> np.ndarray:
        """Current reference y_ref, shape (6,) (a copy)."""
        return self._setpoint.copy()

    def set_setpoint(self, y_ref: Sequence[float]) -> None:
        """Set y_ref (6 finite values); on error the last valid setpoint is kept."""
        self._setpoint = _vector(y_ref, 'setpoint', SetpointError)

    def error(self, y: np.ndarray, y_ref: np.ndarray) -> np.ndarray:
        """e = y - y_ref with the yaw component wrapped (if configured), shape (6,)."""
        e = y - y_ref
        if self.config.wrap_yaw:
            e[_YAW] = wrap_angle(e[_YAW])
        return e

    def step(
        self,
        y: Sequence[float],
        y_ref: Sequence[float] | None = None,
        ocelli_intensity: Sequence[float] | None = None,
        wingbeat_index: int | None = None,
    ) -> np.ndarray:
        """One wingbeat update.

        Parameters
        ----------
        y : sequence of 6 float
            Measurement [roll, pitch, yaw (rad), w_x, w_y, w_z (rad/s)].
        y_ref : sequence of 6 float, optional
            New reference (validated and stored like ``set_setpoint``); default the stored one.
        ocelli_intensity : sequence of 4 float, optional
            Wingbeat-mean receptor intensities I(P1..P4) of the same wingbeat; used by
            'tilt_recovery' (without them that mode acts as plain LQR for this wingbeat).
        wingbeat_index : int, optional
            Command period N > 1 only: the wingbeat the command is for; a boundary is an index
            that is a multiple of N (so commands change at the same wingbeats in every run).
            Default: the calls are counted, the first call being a boundary. The first call, and
            the first after a gap in the indices, always computes a command.

        Returns
        -------
        ndarray, shape (3,)
            (gamma, alpha_l, alpha_r) in [-input_limit, input_limit].
        """
        y_vec = _vector(y, 'y', ControllerInputError)
        if y_ref is not None:
            self.set_setpoint(y_ref)
        if self._estimator is not None:
            if not self._period_boundary(y_vec, wingbeat_index):
                return self.last_u.copy()
            y_vec = self._estimator.estimate(self.last_u)
            self._estimator.reset()
        e = self.error(y_vec, self._setpoint)
        lim = self.config.input_limit
        self.engaged = False
        if self.config.large_angle == 'tilt_recovery' and ocelli_intensity is not None:
            e = self._tilt_recovery_error(e, y_vec, ocelli_intensity)
        if self.config.large_angle == 'error_saturation':
            K_theta = self.K[:, :_N_ANGLES]
            demand = np.max(np.abs(K_theta @ e[:_N_ANGLES]))
            cap = self.config.angle_authority_fraction * lim
            if demand > cap:
                e[:_N_ANGLES] *= cap / demand
        raw = -self.K @ e - self.K_i @ self.integral
        u = saturate(raw, lim)
        if self.config.integral and not self.engaged and np.all(np.abs(raw) < lim):
            # Conditional integration (anti-windup): z(k+1) = z(k) + T e(k) inside the zone.
            ea = e[:_N_ANGLES]
            active = (np.abs(ea) < self.config.integral_zone_rad) & np.any(self.K_i != 0, axis=0)
            self.integral = self.integral + np.where(active, self.period_s * ea, 0.0)
        self.last_error = e
        self.last_u = u
        return u.copy()

    def _period_boundary(self, y: np.ndarray, index: int | None) -> bool:
        """Add reading y to the period; True when this call computes a new command."""
        est, N = self._estimator, self.config.command_period_wingbeats
        first = self._calls == 0
        if index is None:
            boundary = self._calls % N == 0
        else:
            index = int(index)
            if self._last_index is not None and index != self._last_index + 1:
                est.reset()  # a gap or a new flight: the buffered readings are not this period's
                first = True
            boundary = index % N == 0
            self._last_index = index
        self._calls += 1
        est.add(y)
        return boundary or first

    def _tilt_recovery_error(self, e: np.ndarray, y: np.ndarray, intensity) -> np.ndarray:
        """Replace the roll/pitch error by the intensity tilt when upside down; freeze yaw.

        The calibrated roll/pitch keep their sign everywhere (k_min > 0, docs/sensors.md) but
        shrink towards zero near 180 deg, so their direction is kept and their magnitude replaced
        by the tilt acos(r33_hat); the compass yaw changes sign in the lower hemisphere
        (r12 = +sin(yaw) at roll 180 deg), so its error is set to zero there (no positive
        feedback on yaw while the insect rights itself).
        """
        i4 = np.asarray(intensity, dtype=float).reshape(-1)
        if i4.shape != (4,) or not np.all(np.isfinite(i4)):
            raise ControllerInputError(f'ocelli_intensity: expected 4 finite values, found {i4!r}')
        if self._tilt is None:
            self._tilt = TiltEstimator()
        r33 = self._tilt.r33(float(i4.mean()))
        if r33 >= TILT_ENGAGE_R33:
            return e
        tilt = float(np.arccos(r33))
        direction = y[:2] - self._setpoint[:2]
        norm = float(np.hypot(*direction))
        # No direction information (exactly zero readings): roll, the axis with most authority.
        unit = direction / norm if norm > 0.0 else np.array([1.0, 0.0])
        e = e.copy()
        e[:2] = unit * max(tilt, norm)
        e[_YAW] = 0.0
        self.engaged = True
        return e

    def describe(self) -> dict:
        """JSON-safe description for a start-up log line."""
        return {
            'K': self.K.tolist(),
            'input_names': list(INPUT_NAMES),
            'state_names': list(STATE_NAMES),
            'config': dict(self.config.__dict__),
            'K_i': self.K_i.tolist(),
            'setpoint': self._setpoint.tolist(),
        }
