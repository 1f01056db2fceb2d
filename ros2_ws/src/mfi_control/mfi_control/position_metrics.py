"""Position metrics of a flight (issue 10, item 5), ROS-free, JSON-able results.

Inputs per wingbeat k: the sim time t_k [s] at the end of wingbeat k, the true CoM position
p_k [m] (mfi/truth/state position_end) and the reference r_k [m] at t_k (fixed frame). The error
is e_k = p_k - r_k, its size |e_k| (3-D).

* :func:`tracking_metrics`: RMS and peak |e| over t >= ``skip_s`` (default 1 s: the issue's "after
  the first second"), per axis RMS too.
* :func:`step_metrics_3d`: a step of the reference by delta at t_step: the settling time to
  ``fraction`` (5%) of |delta| (first wingbeat after the step from which |p - r_final| stays
  <= fraction |delta|), and the overshoot: the largest excursion past the target along the step
  direction, over |delta|.
* :func:`disturbance_metrics`: a disturbance from t_d (a wind step): the peak |e| after it, and
  the recovery time: from t_d until |e| stays within ``band_m``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .errors import ControlConfigError, ShapeError

__all__ = ['RECOVERY_BAND_M', 'SKIP_S', 'STEP_FRACTION', 'disturbance_metrics',
           'step_metrics_3d', 'tracking_metrics']

#: Time left out of the tracking statistics [s] (issue 10: "after the first second").
SKIP_S = 1.0
#: Settling band of a position step, fraction of the step size (issue 10: "settling to 5%").
STEP_FRACTION = 0.05
#: Recovery band after a gust [m]: back within the hover target (5 mm RMS, issue 10).
RECOVERY_BAND_M = 5e-3


def _arrays(t_s, position_m, reference_m) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.asarray(t_s, dtype=float).reshape(-1)
    p = np.asarray(position_m, dtype=float)
    r = np.broadcast_to(np.asarray(reference_m, dtype=float), p.shape)
    if p.shape != (t.size, 3) or t.size < 2:
        raise ShapeError(f'position_m: expected ({t.size}, 3) with >= 2 wingbeats, found '
                         f'{p.shape}')
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(p)) and np.all(np.isfinite(r))):
        raise ShapeError('position metrics: non-finite values')
    return t, p, r


def tracking_metrics(t_s, position_m, reference_m, skip_s: float = SKIP_S) -> dict:
    """RMS and peak 3-D error [m] over t >= skip_s, per-axis RMS, the count of wingbeats used."""
    t, p, r = _arrays(t_s, position_m, reference_m)
    keep = t >= skip_s
    if not keep.any():
        raise ControlConfigError(f'skip_s = {skip_s} s leaves no wingbeat (flight ends at '
                                 f'{t[-1]:.3f} s)')
    e = p[keep] - r[keep]
    size = np.linalg.norm(e, axis=1)
    return {
        'rms_error_m': float(np.sqrt(np.mean(size ** 2))),
        'max_error_m': float(size.max()),
        'rms_error_axis_m': dict(zip('xyz', np.sqrt(np.mean(e ** 2, axis=0)).tolist(),
                                     strict=True)),
        'mean_error_m': dict(zip('xyz', e.mean(axis=0).tolist(), strict=True)),
        'skip_s': float(skip_s),
        'n_wingbeats_scored': int(keep.sum()),
    }


def step_metrics_3d(t_s, position_m, start_m: Sequence[float], step_m: Sequence[float],
                    t_step_s: float, fraction: float = STEP_FRACTION) -> dict:
    """Settling (wingbeats and seconds after t_step) and overshoot of a position step."""
    t, p, _ = _arrays(t_s, position_m, np.zeros(3))
    delta = np.asarray(step_m, dtype=float)
    size = float(np.linalg.norm(delta))
    if size == 0.0:
        raise ControlConfigError('step_m: zero step')
    if not 0.0 < fraction < 1.0:
        raise ControlConfigError(f'fraction: must be in (0, 1), found {fraction!r}')
    after = t >= t_step_s
    if not after.any():
        raise ControlConfigError(f't_step_s = {t_step_s} s after the flight\'s end')
    target = np.asarray(start_m, dtype=float) + delta
    pa, ta = p[after], t[after]
    dist = np.linalg.norm(pa - target, axis=1)
    outside = dist > fraction * size
    if outside[-1]:
        settle_k, settle_s = None, None
    else:
        last = np.flatnonzero(outside)
        settle_k = int(last[-1] + 1) if last.size else 0
        settle_s = float(ta[settle_k] - t_step_s) if settle_k < ta.size else None
    along = (pa - target) @ (delta / size)
    return {
        'settling_time_wingbeats': settle_k,
        'settling_time_s': settle_s,
        'settled': settle_k is not None,
        'overshoot': float(max(0.0, along.max()) / size),
        'overshoot_percent': float(100.0 * max(0.0, along.max()) / size),
        'step_m': delta.tolist(),
        'final_error_m': float(dist[-1]),
        'fraction': float(fraction),
    }


def disturbance_metrics(t_s, position_m, reference_m, t_disturbance_s: float,
                        band_m: float = RECOVERY_BAND_M) -> dict:
    """Peak 3-D error after t_d [m] and the recovery time (wingbeats, s) into ``band_m``."""
    t, p, r = _arrays(t_s, position_m, reference_m)
    after = t >= t_disturbance_s
    if not after.any():
        raise ControlConfigError(f't_disturbance_s = {t_disturbance_s} s after the flight\'s '
                                 'end')
    size = np.linalg.norm(p[after] - r[after], axis=1)
    outside = size > band_m
    if outside[-1]:
        rec_k, rec_s = None, None
    else:
        last = np.flatnonzero(outside)
        rec_k = int(last[-1] + 1) if last.size else 0
        rec_s = float(t[after][rec_k] - t_disturbance_s)
    return {
        'peak_deviation_m': float(size.max()),
        'peak_at_s': float(t[after][int(np.argmax(size))] - t_disturbance_s),
        'recovery_time_wingbeats': rec_k,
        'recovery_time_s': rec_s,
        'recovered': rec_k is not None,
        'band_m': float(band_m),
    }
