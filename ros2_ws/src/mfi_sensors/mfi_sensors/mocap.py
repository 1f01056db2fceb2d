"""Motion capture: the external pose tracking of a real arena (Vicon, OptiTrack), ROS-free.

The tracker measures the body pose on a fixed grid of sim time ``t_j = j / rate_hz`` (j >= 0, in
integer nanoseconds ``round(j * 1e9 / rate_hz)`` so no grid point drifts) and releases each
measurement ``latency_s`` later. It sees the plant's fine-step samples of each wingbeat (times,
CoM position in the fixed frame, body-to-fixed rotation) and:

1. measures every grid point in the wingbeat's span ``(t_start, t_end]``: the true pose there is
   interpolated between the two fine-step samples around it (the previous wingbeat's last sample
   is the left end of the first interval): position linearly, rotation by slerp
   ``R_i exp(s log(R_i^T R_i+1))``. Both are exact for motion that is linear (constant velocity,
   constant angular velocity) within one fine step; otherwise the error is at most
   ``|a| h^2 / 8`` in position and ``|dw/dt| h^2 / 8`` in angle, with h the fine step (1/15,000 s
   by default): 5.6e-9 m at 10 m/s^2, 1/20,000 of the default position noise;
2. corrupts it: ``p_meas = p + sigma_p n_p`` and ``R_meas = R exp([sigma_o n_o]x)`` with n_p, n_o
   independent standard normal 3-vectors (the orientation error is a small rotation in the body
   frame; its angle follows sigma_o times a chi distribution with 3 degrees of freedom);
3. drops it with the dropout model (an occlusion): a sample not inside a burst starts one with
   probability ``dropout_probability``, and a burst loses ``dropout_burst`` consecutive samples,
   so the long-run lost fraction is ``p L / (1 - p + p L)`` (p for L = 1);
4. holds it until its release time ``t_j + latency_s``; a wingbeat releases the samples whose
   release time falls in ``(t_end of the previous wingbeat, t_end]``, so a latency longer than a
   wingbeat carries samples across wingbeats, exactly, as a buffer.

Velocity estimate (per released sample, fixed frame): the backward difference of consecutive
released positions, low-passed by a first-order filter of cutoff ``f_c``::

    u_j = (p_j - p_j-1) / dt_j,   v_j = v_j-1 + a_j (u_j - v_j-1),   a_j = 1 - exp(-2 pi f_c dt_j)

started with ``v_1 = u_1`` at the second released sample (the first has no estimate: invalid).
dt_j is the actual spacing, so a dropout widens one difference and the law stays exact on a
constant velocity. On a constant acceleration ``acc`` the estimate lags the velocity at t_j by
``tau = dt / 2 + dt (1 - a) / a`` (dt/2 from the difference, the rest from the filter; ~ 1/(2 pi
f_c) for dt << 1/f_c): ``v_j -> v(t_j) - acc tau``. With the defaults tau = 8.0 ms (1.2
wingbeats). Noise: on white position noise sigma_p at a steady spacing dt the estimate's noise is
``sigma_v = (a sigma_p / dt) sqrt(2 / (2 - a))`` per axis (the difference's sqrt(2) sigma_p / dt,
low-passed): 0.0118 m/s with the defaults.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mfi_common.rotation import expm_so3, log_so3
from mfi_common.timing import NS_PER_S

from .errors import SensorInputError, check_rotations, require_int_range, require_range

#: Measurement rate [Hz of sim time]: issue 10's default, within what commercial arenas run
#: (100 Hz - 2 kHz); 3.33 samples per 150 Hz wingbeat.
DEFAULT_RATE_HZ = 500.0
#: Lowest rate accepted [Hz]: slower is no longer motion capture.
MIN_RATE_HZ = 1.0
#: Highest rate accepted [Hz]: above the fastest commercial systems (~2 kHz at reduced field of
#: view) and below the plant's fine-step rate (15 kHz), so grid points stay between samples.
MAX_RATE_HZ = 10_000.0
#: Measurement-to-release delay [s]: a few ms, as a commercial system from exposure through
#: centroiding, pose solving and the network (vendors quote 2-5 ms); under one wingbeat (6.7 ms).
DEFAULT_LATENCY_S = 4e-3
#: Longest latency accepted [s]: beyond this a tracker is broken, not slow.
MAX_LATENCY_S = 1.0
#: Position noise [m rms per axis]: sub-millimetre jitter of a commercial system on a small rigid
#: body (0.1 mm).
DEFAULT_POSITION_NOISE_M = 1e-4
#: Orientation noise [rad rms per body axis]: the position noise over a marker baseline of about
#: 1 cm, the MFI's size (1e-4 m / 1e-2 m).
DEFAULT_ORIENTATION_NOISE_RAD = 1e-2
#: Largest noise accepted: 1 m and 1 rad are far beyond any tracker, still finite.
MAX_POSITION_NOISE_M = 1.0
MAX_ORIENTATION_NOISE_RAD = 1.0
#: Dropout probability per sample [-]: none by default (a clean, reproducible baseline); set it
#: (e.g. 0.01-0.05) to study occlusions.
DEFAULT_DROPOUT_PROBABILITY = 0.0
#: Highest dropout probability accepted [-]: at 1 the tracker is dead (stop the node instead).
MAX_DROPOUT_PROBABILITY = 0.99
#: Samples lost per dropout event [-]: 1 (isolated losses); longer for occlusion bursts.
DEFAULT_DROPOUT_BURST = 1
MAX_DROPOUT_BURST = 100_000
#: How far a wingbeat's start may precede the previous end [ns] and count as continuous: the
#: message carries the start in float seconds (rounding ~1e-16 relative), far under a fine step.
START_TOLERANCE_NS = 1_000
#: Velocity low-pass cutoff [Hz]: 20 Hz lags 8 ms (1.2 wingbeats) at the default rate, well inside
#: a position loop of a few Hz, and cuts the differenced noise (0.07 m/s rms raw) to ~0.01 m/s.
DEFAULT_VELOCITY_CUTOFF_HZ = 20.0
#: Cutoff range [Hz]: 1 mHz (a filter hours long) up to 1 MHz (the plain difference).
MIN_VELOCITY_CUTOFF_HZ = 1e-3
MAX_VELOCITY_CUTOFF_HZ = 1e6


@dataclass(frozen=True)
class MocapConfig:
    """Motion-capture parameters (units in the names; ranges checked here).

    Attributes
    ----------
    rate_hz : float
        Measurement rate [Hz of sim time], in [1, 10,000].
    latency_s : float
        Measurement-to-release delay [s], in [0, 1].
    position_noise_m : float
        Position noise [m rms per axis, fixed frame], in [0, 1].
    orientation_noise_rad : float
        Orientation noise [rad rms per body axis], in [0, 1].
    dropout_probability : float
        Probability that a sample outside a burst starts a dropout burst [-], in [0, 0.99].
    dropout_burst : int
        Samples lost per dropout burst [-], in [1, 100,000].
    velocity_cutoff_hz : float
        Cutoff of the velocity estimator's low-pass [Hz], in [1e-3, 1e6].
    """

    rate_hz: float = DEFAULT_RATE_HZ
    latency_s: float = DEFAULT_LATENCY_S
    position_noise_m: float = DEFAULT_POSITION_NOISE_M
    orientation_noise_rad: float = DEFAULT_ORIENTATION_NOISE_RAD
    dropout_probability: float = DEFAULT_DROPOUT_PROBABILITY
    dropout_burst: int = DEFAULT_DROPOUT_BURST
    velocity_cutoff_hz: float = DEFAULT_VELOCITY_CUTOFF_HZ

    def __post_init__(self) -> None:
        require_range('mocap.rate_hz', self.rate_hz, MIN_RATE_HZ, MAX_RATE_HZ)
        require_range('mocap.latency_s', self.latency_s, 0.0, MAX_LATENCY_S)
        require_range('mocap.position_noise_m', self.position_noise_m, 0.0, MAX_POSITION_NOISE_M)
        require_range('mocap.orientation_noise_rad', self.orientation_noise_rad, 0.0,
                      MAX_ORIENTATION_NOISE_RAD)
        require_range('mocap.dropout_probability', self.dropout_probability, 0.0,
                      MAX_DROPOUT_PROBABILITY)
        require_int_range('mocap.dropout_burst', self.dropout_burst, 1, MAX_DROPOUT_BURST)
        require_range('mocap.velocity_cutoff_hz', self.velocity_cutoff_hz,
                      MIN_VELOCITY_CUTOFF_HZ, MAX_VELOCITY_CUTOFF_HZ)

    @property
    def latency_ns(self) -> int:
        return round(self.latency_s * NS_PER_S)

    def grid_ns(self, j: ArrayLike) -> NDArray[np.int64]:
        """Measurement times ``round(j * 1e9 / rate_hz)`` [ns] of grid indices j."""
        return np.round(np.asarray(j, dtype=float) * (NS_PER_S / self.rate_hz)).astype(np.int64)

    @property
    def lost_fraction(self) -> float:
        """Long-run fraction of samples lost to dropouts, ``p L / (1 - p + p L)``."""
        p, n = self.dropout_probability, self.dropout_burst
        return p * n / (1.0 - p + p * n)

    def ramp_lag_s(self, dt_s: float | None = None) -> float:
        """Steady lag [s] of the velocity estimate on a constant acceleration at spacing dt_s
        (default 1 / rate_hz): ``dt / 2 + dt (1 - a) / a``, ``a = 1 - exp(-2 pi f_c dt)``."""
        dt = 1.0 / self.rate_hz if dt_s is None else float(dt_s)
        a = -math.expm1(-2.0 * math.pi * self.velocity_cutoff_hz * dt)
        return dt / 2.0 + dt * (1.0 - a) / a


    def velocity_noise_std(self, dt_s: float | None = None) -> float:
        """Noise [m/s rms per axis] of the velocity estimate on white position noise at spacing
        dt_s (default 1 / rate_hz): ``(a sigma_p / dt) sqrt(2 / (2 - a))``."""
        dt = 1.0 / self.rate_hz if dt_s is None else float(dt_s)
        a = -math.expm1(-2.0 * math.pi * self.velocity_cutoff_hz * dt)
        return a * self.position_noise_m / dt * math.sqrt(2.0 / (2.0 - a))


class VelocityEstimator:
    """Backward difference + first-order low-pass over released positions (module docstring)."""

    def __init__(self, cutoff_hz: float) -> None:
        self.cutoff_hz = float(cutoff_hz)
        self.reset()

    def reset(self) -> None:
        self._t: float | None = None
        self._p: NDArray[np.float64] | None = None
        self.v = np.zeros(3)
        self.valid = False

    def update(self, t_s: float, p: ArrayLike) -> NDArray[np.float64]:
        """Take the released position p [m] measured at t_s [s]; the estimate after it [m/s]."""
        p = np.asarray(p, dtype=float)
        if self._t is not None and t_s > self._t:
            dt = t_s - self._t
            u = (p - self._p) / dt
            if self.valid:
                self.v = self.v + -math.expm1(-2.0 * math.pi * self.cutoff_hz * dt) * (u - self.v)
            else:
                self.v, self.valid = u, True
        self._t, self._p = t_s, p
        return self.v.copy()


class MocapRelease(NamedTuple):
    """What one wingbeat releases (m samples, in time order).

    Attributes
    ----------
    t_ns : ndarray, shape (m,), int64
        Measurement times [ns, sim time] (release time = t_ns + latency).
    position : ndarray, shape (m, 3)
        Measured CoM positions [m, fixed frame].
    R : ndarray, shape (m, 3, 3)
        Measured body-to-fixed rotations.
    velocity : ndarray, shape (m, 3)
        Velocity estimate after each sample [m/s, fixed frame] (zero where not valid).
    velocity_valid : ndarray, shape (m,), bool
        False until the estimator has two samples.
    dropped : int
        Samples lost to dropouts whose release time fell in this wingbeat.
    last_velocity : ndarray, shape (3,)
        The latest estimate (carried over a wingbeat that released nothing) [m/s, fixed frame].
    last_valid : bool
        Whether ``last_velocity`` is an estimate yet.
    """

    t_ns: NDArray[np.int64]
    position: NDArray[np.float64]
    R: NDArray[np.float64]
    velocity: NDArray[np.float64]
    velocity_valid: NDArray[np.bool_]
    dropped: int
    last_velocity: NDArray[np.float64]
    last_valid: bool


class Mocap:
    """The tracker: feed it each wingbeat's fine-step samples in order; it returns what that
    wingbeat releases. ``reset()`` starts a new flight (grid, buffer and estimator restart)."""

    def __init__(self, config: MocapConfig | None = None,
                 rng: np.random.Generator | None = None) -> None:
        self.config = config if config is not None else MocapConfig()
        self.rng = rng if rng is not None else np.random.default_rng()
        self.velocity = VelocityEstimator(self.config.velocity_cutoff_hz)
        self.reset()

    def reset(self) -> None:
        self._end_ns: int | None = None
        self._last: tuple[float, NDArray[np.float64], NDArray[np.float64]] | None = None
        self._pending: list[tuple[int, bool, NDArray[np.float64], NDArray[np.float64]]] = []
        self._burst_left = 0
        self.velocity.reset()

    def step(self, start_ns: int, end_ns: int, t_s: ArrayLike, position: ArrayLike,
             R: ArrayLike) -> MocapRelease:
        """One wingbeat spanning (start_ns, end_ns] [ns, sim time] with its n fine-step samples:
        times t_s (n,) [s], CoM positions (n, 3) [m, fixed frame], rotations (n, 3, 3).

        Raises
        ------
        SensorInputError
            Malformed or non-finite samples, or a wingbeat that starts before the previous end
            (time went back without a reset).
        """
        t, p, Rs = self._check(start_ns, end_ns, t_s, position, R)
        lower = int(start_ns)
        if self._end_ns is not None:
            if lower < self._end_ns - START_TOLERANCE_NS:
                raise SensorInputError(f'wingbeat starts at {start_ns} ns, before the previous '
                                       f'end {self._end_ns} ns (a new flight needs a reset)')
            lower = max(lower, self._end_ns)  # a gap (a wingbeat never seen) is not measured
        grid = self._grid(lower, end_ns)
        if grid.size:
            self._measure(grid, t, p, Rs)
        self._end_ns = int(end_ns)
        self._last = (float(t[-1]), p[-1].copy(), Rs[-1].copy())
        return self._release(end_ns)

    # --- steps ---------------------------------------------------------------------------

    @staticmethod
    def _check(start_ns, end_ns, t_s, position, R):
        try:
            t = np.asarray(t_s, dtype=float).reshape(-1)
            p = np.asarray(position, dtype=float)
        except (TypeError, ValueError) as exc:
            raise SensorInputError('mocap samples must be real arrays') from exc
        Rs = check_rotations(R)
        n = t.size
        if n < 1 or p.shape != (n, 3) or Rs.shape != (n, 3, 3):
            raise SensorInputError(f'mocap samples must be t (n,), position (n, 3), R (n, 3, 3) '
                                   f'with n >= 1, found {t.shape}, {p.shape}, {Rs.shape}')
        if not (np.isfinite(t).all() and np.isfinite(p).all()):
            raise SensorInputError('mocap sample times and positions must be finite')
        if int(end_ns) < int(start_ns) or np.any(np.diff(t) <= 0.0):
            raise SensorInputError('mocap samples must be in increasing time, end >= start')
        return t, p, Rs

    def _grid(self, lower_ns: int, end_ns: int) -> NDArray[np.int64]:
        """Grid times in (lower_ns, end_ns], j >= 0 [ns]."""
        per = NS_PER_S / self.config.rate_hz
        j = np.arange(max(0, math.floor(lower_ns / per) - 1), math.ceil(end_ns / per) + 2)
        g = self.config.grid_ns(j)
        return g[(g > lower_ns) & (g <= end_ns)]

    def _truth(self, t_q: NDArray[np.float64], t, p, Rs):
        """Interpolated true pose at times t_q [s] (module docstring, item 1)."""
        if self._last is not None and self._last[0] < t[0]:
            t = np.concatenate([[self._last[0]], t])
            p = np.concatenate([self._last[1][None], p])
            Rs = np.concatenate([self._last[2][None], Rs])
        i = np.clip(np.searchsorted(t, t_q, side='left'), 1, t.size - 1) if t.size > 1 else None
        if i is None:  # one sample and no left neighbour: hold it
            return np.repeat(p, t_q.size, axis=0), np.repeat(Rs, t_q.size, axis=0)
        s = np.clip((t_q - t[i - 1]) / (t[i] - t[i - 1]), 0.0, 1.0)  # clamp: before the first
        pos = p[i - 1] + s[:, None] * (p[i] - p[i - 1])
        rel = log_so3(np.swapaxes(Rs[i - 1], -1, -2) @ Rs[i])
        rot = Rs[i - 1] @ expm_so3(s[:, None] * rel)
        return pos, rot

    def _measure(self, grid_ns: NDArray[np.int64], t, p, Rs) -> None:
        c, m = self.config, grid_ns.size
        # Fixed draws per sample (dropout, position, orientation), whatever the settings, so
        # changing one parameter does not shift the others' streams.
        u = self.rng.random(m)
        n_p = self.rng.standard_normal((m, 3))
        n_o = self.rng.standard_normal((m, 3))
        pos, rot = self._truth(grid_ns / NS_PER_S, t, p, Rs)
        pos = pos + c.position_noise_m * n_p
        rot = rot @ expm_so3(c.orientation_noise_rad * n_o)
        latency = c.latency_ns
        for j in range(m):
            if self._burst_left > 0:
                lost, self._burst_left = True, self._burst_left - 1
            elif u[j] < c.dropout_probability:
                lost, self._burst_left = True, c.dropout_burst - 1
            else:
                lost = False
            self._pending.append((int(grid_ns[j]) + latency, lost, pos[j], rot[j]))

    def _release(self, end_ns: int) -> MocapRelease:
        latency = self.config.latency_ns
        n_out = 0
        while n_out < len(self._pending) and self._pending[n_out][0] <= end_ns:
            n_out += 1
        out, self._pending = self._pending[:n_out], self._pending[n_out:]
        kept = [s for s in out if not s[1]]
        m = len(kept)
        t_ns = np.array([s[0] - latency for s in kept], dtype=np.int64)
        pos = np.array([s[2] for s in kept]).reshape(m, 3)
        rot = np.array([s[3] for s in kept]).reshape(m, 3, 3)
        vel, valid = np.zeros((m, 3)), np.zeros(m, dtype=bool)
        for j in range(m):
            vel[j] = self.velocity.update(t_ns[j] / NS_PER_S, pos[j])
            valid[j] = self.velocity.valid
        return MocapRelease(t_ns, pos, rot, vel, valid, n_out - m, self.velocity.v.copy(),
                            self.velocity.valid)
