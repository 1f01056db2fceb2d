"""Maneuver metrics (issue 7): settling time, overshoot, thorax input limits and continuity.

Per-wingbeat series come as arrays indexed by wingbeat k (k = 0 is the first wingbeat of the
maneuver); thorax inputs as fine-step samples of shape (K, n, ...) following docs/architecture.md
(sample i of wingbeat k at t_k + (i + 1) dt, so the last sample of wingbeat k and the first of
wingbeat k + 1 are one fine step dt apart). Every function returns JSON-able values.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mfi_common.rotation import wrap_angle

from .errors import ControlConfigError, ShapeError

__all__ = [
    'CONTINUITY_MARGIN',
    'SETTLING_FRACTION',
    'THORAX_LIMIT_UNM',
    'maneuver_report',
    'step_metrics',
    'thorax_continuity',
    'thorax_limits',
]

# Settling band: within 5% of the step size (issue 7, "within 5% of the step").
SETTLING_FRACTION = 0.05

# Thorax actuator limit [uNm] per actuator (paper Sec. IV: "limited to 10 uNm").
THORAX_LIMIT_UNM = 10.0

# Round-off allowance on the limit check [uNm]: the inverse-dynamics inputs are computed in double
# precision from O(10 uNm) terms, so 1e-9 uNm is far above round-off and far below any real breach.
_LIMIT_ROUNDOFF_UNM = 1e-9

# Continuity tolerance factor. Consecutive fine samples of a continuous input differ by at most
# max|du/dt| dt + max|d2u/dt2| dt^2 / 2; the largest difference between consecutive samples inside
# wingbeats estimates max|du/dt| dt. With >= 100 samples per wingbeat of a signal at the wingbeat
# frequency (and its low harmonics), the curvature term is below pi/100 ~ 3% of the slope term, so
# a factor 1.5 covers it and sampling phase while any real jump (a wingbeat-boundary step of a
# discontinuous parameterisation, O(1 uNm)) is many times larger than one fine-step increment.
CONTINUITY_MARGIN = 1.5


def _series(values: Sequence[float] | np.ndarray, name: str) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    if v.ndim != 1 or v.size < 2:
        raise ShapeError(f'{name}: expected a 1-D series of >= 2 wingbeats, found {v.shape}')
    if not np.all(np.isfinite(v)):
        raise ShapeError(f'{name}: non-finite values')
    return v


def step_metrics(
    angle_rad: Sequence[float] | np.ndarray,
    target_rad: float,
    initial_rad: float | None = None,
    settling_fraction: float = SETTLING_FRACTION,
    unwrap: bool = True,
) -> dict:
    """Settling time and overshoot of a step response.

    Parameters
    ----------
    angle_rad : array_like, shape (K,)
        Per-wingbeat angle [rad], k = 0 at the start of the step.
    target_rad : float
        Step target [rad].
    initial_rad : float, optional
        Start value of the step (default ``angle_rad[0]``).
    settling_fraction : float
        Band half-width as a fraction of |step| (default 5%).
    unwrap : bool
        Unwrap the series first (a roll recovery starting at +-pi must not jump by 2 pi); the
        target is then taken on the branch nearest the start + step.

    Returns
    -------
    dict
        ``settling_time_wingbeats``: first k from which |angle - target| <= band for every later
        wingbeat (None if it never settles); ``overshoot_fraction``: largest excursion past the
        target in the step's direction over |step| (0 if none); ``overshoot_percent``;
        ``step_rad``; ``final_error_rad``; ``settled`` (bool).
    """
    a = _series(angle_rad, 'angle_rad')
    if not (0.0 < settling_fraction < 1.0):
        raise ControlConfigError(
            f'settling_fraction: must be in (0, 1), found {settling_fraction!r}')
    if not np.isfinite(target_rad):
        raise ControlConfigError(f'target_rad: must be finite, found {target_rad!r}')
    if unwrap:
        a = np.unwrap(a)
    a0 = float(a[0]) if initial_rad is None else float(initial_rad)
    if unwrap:
        # Put the target on the 2 pi branch closest to the final value of the unwrapped series.
        target_rad = float(target_rad + 2.0 * np.pi * np.round((a[-1] - target_rad) / (2 * np.pi)))
        if initial_rad is not None:
            a0 = float(a0 + 2.0 * np.pi * np.round((a[0] - a0) / (2 * np.pi)))
    step = target_rad - a0
    if step == 0.0:
        raise ControlConfigError('target_rad: equals the initial value, the step size is zero')
    band = settling_fraction * abs(step)
    outside = np.abs(a - target_rad) > band
    if not outside[-1]:
        last_out = np.flatnonzero(outside)
        settling = int(last_out[-1] + 1) if last_out.size else 0
    else:
        settling = None
    past = (a - target_rad) * np.sign(step)
    overshoot = float(max(0.0, np.max(past)) / abs(step))
    return {
        'settling_time_wingbeats': settling,
        'settled': settling is not None,
        'overshoot_fraction': overshoot,
        'overshoot_percent': 100.0 * overshoot,
        'step_rad': float(step),
        'final_error_rad': float(a[-1] - target_rad),
        'settling_fraction': float(settling_fraction),
    }


def _thorax(samples: np.ndarray) -> np.ndarray:
    u = np.asarray(samples, dtype=float)
    if u.ndim < 2 or u.shape[0] < 1 or u.shape[1] < 2:
        raise ShapeError(f'thorax samples: expected shape (K, n >= 2, ...) [uNm], found {u.shape}')
    if not np.all(np.isfinite(u)):
        raise ShapeError('thorax samples: non-finite values')
    return u.reshape(u.shape[0], u.shape[1], -1)


def thorax_limits(thorax_input_uNm: np.ndarray, limit_uNm: float = THORAX_LIMIT_UNM) -> dict:
    """Peak thorax input and the +-limit check.

    Parameters
    ----------
    thorax_input_uNm : ndarray, shape (K, n, ...)
        Fine-step samples per wingbeat, e.g. (K, n, 2, 2) [wing, actuator] [uNm].
    limit_uNm : float
        Limit (default 10 uNm, paper).
    """
    u = _thorax(thorax_input_uNm)
    peak = float(np.max(np.abs(u)))
    over = np.abs(u) > limit_uNm + _LIMIT_ROUNDOFF_UNM
    wingbeats_over = np.flatnonzero(over.any(axis=(1, 2)))
    return {
        'peak_thorax_input_uNm': peak,
        'limit_uNm': float(limit_uNm),
        'within_limit': bool(not over.any()),
        'n_samples_over_limit': int(over.sum()),
        'first_wingbeat_over_limit': int(wingbeats_over[0]) if wingbeats_over.size else None,
    }


def thorax_continuity(thorax_input_uNm: np.ndarray, margin: float = CONTINUITY_MARGIN) -> dict:
    """Check the thorax inputs are continuous at wingbeat boundaries.

    The jump between the last sample of wingbeat k and the first of k + 1 (one fine step apart) is
    compared with ``margin`` times the largest one-step change inside wingbeats, per channel (the
    estimate of max|du/dt| dt; see :data:`CONTINUITY_MARGIN`).

    Parameters
    ----------
    thorax_input_uNm : ndarray, shape (K, n, ...)
    margin : float
        Tolerance factor (>= 1).
    """
    if not (np.isfinite(margin) and margin >= 1.0):
        raise ControlConfigError(f'margin: must be finite and >= 1, found {margin!r}')
    u = _thorax(thorax_input_uNm)
    if u.shape[0] < 2:
        raise ShapeError('thorax samples: continuity needs at least 2 wingbeats')
    interior = np.max(np.abs(np.diff(u, axis=1)), axis=(0, 1))  # (channels,)
    tolerance = margin * interior
    jumps = np.abs(u[1:, 0, :] - u[:-1, -1, :])  # (K-1, channels)
    bad = jumps > tolerance
    bad_k = np.flatnonzero(bad.any(axis=1))
    return {
        'continuous': bool(not bad.any()),
        'max_boundary_jump_uNm': float(np.max(jumps)),
        'tolerance_uNm': tolerance.tolist(),
        'max_interior_step_uNm': interior.tolist(),
        'margin': float(margin),
        'n_discontinuities': int(bad.sum()),
        'first_discontinuity_after_wingbeat': int(bad_k[0]) if bad_k.size else None,
    }


def maneuver_report(
    angles_rad: np.ndarray,
    target_rad: Sequence[float],
    axis: int,
    thorax_input_uNm: np.ndarray | None = None,
    name: str = 'maneuver',
    wingbeat_period_s: float | None = None,
) -> dict:
    """JSON-able report of one maneuver.

    Parameters
    ----------
    angles_rad : ndarray, shape (K, 3)
        Per-wingbeat (roll, pitch, yaw) [rad].
    target_rad : sequence of 3 float
        Target attitude [rad].
    axis : int
        The stepped axis (0 roll, 1 pitch, 2 yaw); the step metrics are computed on it, the other
        axes report their peak deviation from the target.
    thorax_input_uNm : ndarray, shape (K, n, 2, 2), optional
        Fine-step thorax inputs; adds the limit and continuity checks.
    name : str
    wingbeat_period_s : float, optional
        Adds the settling time in seconds.
    """
    ang = np.asarray(angles_rad, dtype=float)
    if ang.ndim != 2 or ang.shape[1] != 3:
        raise ShapeError(f'angles_rad: expected (K, 3), found {ang.shape}')
    if axis not in (0, 1, 2):
        raise ControlConfigError(f'axis: expected 0, 1 or 2, found {axis!r}')
    target = np.asarray(target_rad, dtype=float)
    report: dict = {'name': name, 'n_wingbeats': int(ang.shape[0]), 'axis': int(axis)}
    report['step'] = step_metrics(ang[:, axis], float(target[axis]))
    others = [i for i in range(3) if i != axis]
    report['peak_off_axis_deviation_rad'] = {
        ('roll', 'pitch', 'yaw')[i]: float(np.max(np.abs(wrap_angle(ang[:, i] - target[i]))))
        for i in others
    }
    settling = report['step']['settling_time_wingbeats']
    if wingbeat_period_s is not None and settling is not None:
        report['step']['settling_time_s'] = float(settling * wingbeat_period_s)
    if thorax_input_uNm is not None:
        report['thorax_limits'] = thorax_limits(thorax_input_uNm)
        report['thorax_continuity'] = thorax_continuity(thorax_input_uNm)
    return report
