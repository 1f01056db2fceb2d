"""Synthetic fine-step attitude sequences for tests, figures and reports (no plant needed).

Rates are integrated with the exact exponential map per fine step, ``R_{i+1} = R_i exp([w_i dt]x)``
(``dR/dt = R [w]x``, docs/architecture.md), and split into wingbeats of n samples taken after each
fine step, the plant's sample format.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mfi_common.rotation import expm_so3 as _expm
from mfi_common.timing import WINGBEAT_FREQUENCY_HZ

# Flapping-induced pitch-rate oscillation of the synthetic runs [rad/s] at f and 2 f: about 30 and
# 10 rad/s make a +-2 deg pitch wobble per beat, the size the paper's Fig. 9 (centre) shows
# [assumed from the figure].
FLAP_PITCH_RATE_AMPLITUDES_RAD_S = (30.0, 10.0)
# Default wingbeat frequency and fine steps per wingbeat [paper: 150 Hz; architecture: >= 100].
DEFAULT_FREQUENCY_HZ = WINGBEAT_FREQUENCY_HZ
DEFAULT_STEPS_PER_WINGBEAT = 100


def integrate_rates(R0: ArrayLike, omega_rad_s: ArrayLike, dt_s: float) -> NDArray[np.float64]:
    """Attitudes after each fine step for piecewise-constant body rates.

    Parameters
    ----------
    R0 : array_like, shape (3, 3)
        Initial body-to-fixed rotation.
    omega_rad_s : array_like, shape (m, 3)
        Body rate held over each fine step [rad/s; body].
    dt_s : float
        Fine step [s].

    Returns
    -------
    ndarray, shape (m, 3, 3)
        ``R`` after step i for i = 0 .. m-1.
    """
    om = np.asarray(omega_rad_s, dtype=float)
    steps = _expm(om * dt_s)
    out = np.empty((len(om), 3, 3))
    R = np.asarray(R0, dtype=float)
    for i in range(len(om)):
        R = R @ steps[i]
        out[i] = R
    return out


def flapping_maneuver(
    n_wingbeats: int = 60,
    steps_per_wingbeat: int = DEFAULT_STEPS_PER_WINGBEAT,
    frequency_hz: float = DEFAULT_FREQUENCY_HZ,
    R0: ArrayLike | None = None,
    flap_amplitudes_rad_s: tuple[float, ...] = FLAP_PITCH_RATE_AMPLITUDES_RAD_S,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Open-loop-like manoeuvre: slow roll/pitch wobble and a yaw turn, plus flapping pitch rate.

    The slow rates are smooth sines over the run (a ~45 deg yaw turn, +-10 deg roll and pitch
    excursions); the pitch rate carries the wingbeat harmonics ``flap_amplitudes_rad_s`` (1 f, 2 f,
    ...), which average to zero over each wingbeat.

    Returns
    -------
    R : ndarray, shape (K, n, 3, 3)
    omega_rad_s : ndarray, shape (K, n, 3)
    t_s : ndarray, shape (K, n)
        Sample times after each fine step [s].
    """
    n = steps_per_wingbeat
    T = 1.0 / frequency_hz
    dt = T / n
    t = (np.arange(n_wingbeats * n) + 1.0) * dt
    duration = n_wingbeats * T
    w0 = 2.0 * np.pi / duration
    # Slow rates [rad/s]: amplitudes chosen for the excursions in the docstring.
    slow = np.stack(
        [
            np.deg2rad(10.0) * w0 * 2 * np.cos(2 * w0 * t),
            np.deg2rad(10.0) * w0 * np.cos(w0 * t + 0.3),
            np.deg2rad(45.0) / duration * (1.0 - np.cos(w0 * t)),
        ],
        axis=-1,
    )
    # Flapping harmonics, phase-locked to the wingbeat (sample i of beat k at phase (i+1)/n).
    phase = 2.0 * np.pi * frequency_hz * (t - dt)
    flap = np.zeros_like(t)
    for k, amp in enumerate(flap_amplitudes_rad_s, start=1):
        flap += amp * np.sin(k * phase)
    omega = slow.copy()
    omega[:, 1] += flap
    R = integrate_rates(np.eye(3) if R0 is None else R0, omega, dt)
    return R.reshape(n_wingbeats, n, 3, 3), omega.reshape(n_wingbeats, n, 3), t.reshape(-1, n)
