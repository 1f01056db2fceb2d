"""Halteres: angular rates from gyroscopic forces (paper Sec. III-C, Eq. 7).

Smoothed model (the paper's Eq. 7, default)
-------------------------------------------
``y_h = k_o * mean(omega)`` over the last wingbeat, computed from the plant's fine-step samples
(the mean over the n samples after each fine step, docs/architecture.md), not from a wingbeat-mean
state. Over one period of uniformly spaced samples this mean removes every harmonic of the
wingbeat frequency below n exactly, which is how the halteres filter out the large periodic
pitch-rate oscillation of flapping the paper's Fig. 9 shows.

Coriolis model (beyond the paper, ``model='coriolis'``)
--------------------------------------------------------
A knob of mass ``m`` on a stalk of length ``l`` beats on each side at the wingbeat frequency,
``beta(t) = A sin(2 pi f t + phase)``, in a plane that contains the body z axis and the stalk's
mid-stroke direction ``u``; the two planes are turned backwards by ``tilt`` about z (a V seen from
above, mirror images, the non-coplanarity the paper says is essential)::

    u_L = (-sin(tilt),  cos(tilt), 0),  u_R = (-sin(tilt), -cos(tilt), 0),  w = (0, 0, 1)
    r = l (cos(beta) u + sin(beta) w),   v = dr/dt (body frame)

The Coriolis force ``F = -2 m (Omega x v)`` is computed per sample and its component normal to the
beat plane (``n_L = u_L x w``, ``n_R`` its mirror image) is what the campaniform sensilla read. One
finds ``F . n = -2 m l beta_dot (cos(beta) Omega . u + sin(beta) Omega . w)`` (tested): the rate
along the mid-stroke stalk direction is carried by ``beta_dot cos(beta)`` (odd harmonics: the beat
frequency f) and the rate along ``w`` by ``beta_dot sin(beta)`` (even harmonics: 2 f). Each side is
demodulated over the last wingbeat with those two references (one-period lock-in), giving four
amplitudes ``d = [L_f, L_2f, R_f, R_2f]``; a calibration matrix ``M`` (d for unit constant rates,
computed from the same model) is inverted by least squares: ``Omega = pinv(M) d``. With this
geometry: pitch from the sum L + R at f, roll from the difference L - R at f, yaw from the
difference L - R at 2 f. (The physics notes assign roll to 2 f and yaw to f; which rate lands on
which harmonic depends on the beat-plane geometry: the 2 f channel always measures the rate along
``w``, the vertical here for a dorsoventral beat. The least-squares read-out works for any
geometry whose M has rank 3.)

Against Eq. 7 the demodulated rate is a weighted mean of ``Omega(t)`` with weights ``beta_dot^2
cos^2(beta)`` (or ``sin^2``), so it is exact for constant rates and rejects a rate oscillation at
the beat frequency f exactly on the pitch axis; oscillations at 2 f and within-beat ramps leak in
with the gains :func:`coriolis_leakage` computes (docs/sensors.md states the figures). Inertial,
centrifugal and angular-acceleration forces on the knob are not modelled.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mfi_common.timing import WINGBEAT_FREQUENCY_HZ

from .errors import (
    SensorConfigError,
    check_rates,
    require_choice,
    require_range,
)
from .noise import NoiseModel

# Blowfly haltere figures [physics notes, lit]: knob 5.9 ug, stalk 1.2 mm, amplitude 90 deg
# (a 180 deg beat, paper Sec. III-C "nearly 180 deg"), beat planes tilted 30 deg.
DEFAULT_KNOB_MASS_KG = 5.9e-9
DEFAULT_STALK_LENGTH_M = 1.2e-3
DEFAULT_AMPLITUDE_RAD = np.deg2rad(90.0)
DEFAULT_TILT_RAD = np.deg2rad(30.0)
# Beat frequency = wingbeat frequency [paper: f = 150 Hz; halteres beat at the wingbeat frequency].
DEFAULT_BEAT_FREQUENCY_HZ = WINGBEAT_FREQUENCY_HZ
# Beat phase at the wingbeat start: beta = A sin(w t - pi/2) = -A cos(w t), anti-phase to the wing
# stroke phi = Phi cos(w t) of Eq. 10 [paper Sec. III-C, "anti-phase to the wings"].
DEFAULT_PHASE_RAD = -0.5 * np.pi
# Eq. 7 gains k_o1..k_o3 [raw output units per rad/s]; 1 makes the raw output read in rad/s.
DEFAULT_GAIN = (1.0, 1.0, 1.0)
# Default noise: 2 deg/s rms per axis [physics notes].
DEFAULT_NOISE_RAD_S = np.deg2rad(2.0)
# Smallest number of samples per wingbeat the Coriolis demodulation accepts: it needs the 2 f
# reference resolved (Nyquist) with margin.
MIN_SAMPLES_CORIOLIS = 8


@dataclass(frozen=True)
class CoriolisHalteresConfig:
    """Beating-knob haltere geometry.

    Attributes
    ----------
    knob_mass_kg : float
        Knob mass [kg], in (0, 1e-6].
    stalk_length_m : float
        Stalk length [m], in (0, 0.01].
    amplitude_rad : float
        Beat semi-amplitude A [rad], in (0, pi/2].
    tilt_rad : float
        Backward turn of each beat plane about body z [rad], in (0, pi/2) (0 makes the planes
        coplanar and roll unobservable).
    beat_frequency_hz : float
        Beat frequency [Hz] = wingbeat frequency, in (0, 1000].
    phase_rad : float
        Beat phase at the wingbeat start [rad], in [-2 pi, 2 pi].
    """

    knob_mass_kg: float = DEFAULT_KNOB_MASS_KG
    stalk_length_m: float = DEFAULT_STALK_LENGTH_M
    amplitude_rad: float = DEFAULT_AMPLITUDE_RAD
    tilt_rad: float = DEFAULT_TILT_RAD
    beat_frequency_hz: float = DEFAULT_BEAT_FREQUENCY_HZ
    phase_rad: float = DEFAULT_PHASE_RAD

    def __post_init__(self) -> None:
        require_range(
            'halteres.coriolis.knob_mass_kg', self.knob_mass_kg, 0.0, 1e-6, low_open=True
        )
        require_range(
            'halteres.coriolis.stalk_length_m', self.stalk_length_m, 0.0, 0.01, low_open=True
        )
        require_range(
            'halteres.coriolis.amplitude_rad', self.amplitude_rad, 0.0, 0.5 * np.pi, low_open=True
        )
        require_range(
            'halteres.coriolis.tilt_rad',
            self.tilt_rad,
            0.0,
            0.5 * np.pi,
            low_open=True,
            high_open=True,
        )
        require_range(
            'halteres.coriolis.beat_frequency_hz',
            self.beat_frequency_hz,
            0.0,
            1000.0,
            low_open=True,
        )
        require_range('halteres.coriolis.phase_rad', self.phase_rad, -2 * np.pi, 2 * np.pi)


@dataclass(frozen=True)
class HalteresConfig:
    """Haltere sensor parameters.

    Attributes
    ----------
    model : str
        ``'smoothed'`` (Eq. 7) or ``'coriolis'`` (beating knobs, demodulated).
    gain : tuple of 3 float
        Eq. 7 gains k_o1..k_o3 [raw units per rad/s], each in (0, 1e6].
    coriolis : CoriolisHalteresConfig
        Knob geometry for ``model='coriolis'``.
    noise : NoiseModel
        Per-wingbeat noise of the three rates in rad/s (converted to raw units with ``gain``).
    """

    model: str = 'smoothed'
    gain: tuple[float, float, float] = DEFAULT_GAIN
    coriolis: CoriolisHalteresConfig = field(default_factory=CoriolisHalteresConfig)
    noise: NoiseModel = field(default_factory=lambda: NoiseModel(std=DEFAULT_NOISE_RAD_S))

    def __post_init__(self) -> None:
        require_choice('halteres.model', self.model, ('smoothed', 'coriolis'))
        if not isinstance(self.gain, tuple | list) or len(self.gain) != 3:
            raise SensorConfigError(
                f'halteres.gain must be a tuple of 3 floats, got {self.gain!r}'
            )
        for g in self.gain:
            require_range('halteres.gain', g, 0.0, 1e6, low_open=True)
        if not isinstance(self.coriolis, CoriolisHalteresConfig):
            raise TypeError('halteres.coriolis must be a CoriolisHalteresConfig')
        if not isinstance(self.noise, NoiseModel):
            raise TypeError('halteres.noise must be a NoiseModel')
        self.noise.check_channels(3, 'halteres')


class HalteresReading(NamedTuple):
    """One wingbeat of the halteres.

    Attributes
    ----------
    raw : ndarray, shape (..., 3)
        ``y_h = k_o * rate`` (Eq. 7) with noise, bias and scale error [raw units].
    rates_rad_s : ndarray, shape (..., 3)
        Calibrated body rates (w_x, w_y, w_z) [rad/s].
    """

    raw: NDArray[np.float64]
    rates_rad_s: NDArray[np.float64]


class BeatKinematics(NamedTuple):
    """Prescribed knob motion over one wingbeat at the n sample times (body frame).

    Attributes
    ----------
    t_s : (n,) sample times from the wingbeat start, ``(i + 1) / (n f)`` [s]
    beta_rad, beta_dot_rad_s : (n,) beat angle and rate
    velocity_m_s : (2, n, 3) knob velocity relative to the body [m/s; body], left then right
    normal : (2, 3) unit beat-plane normals (sensing directions), left then right
    references : (2, n) demodulation references ``beta_dot cos(beta)`` (f) and
        ``beta_dot sin(beta)`` (2 f) [rad/s]
    """

    t_s: NDArray[np.float64]
    beta_rad: NDArray[np.float64]
    beta_dot_rad_s: NDArray[np.float64]
    velocity_m_s: NDArray[np.float64]
    normal: NDArray[np.float64]
    references: NDArray[np.float64]


def beat_kinematics(config: CoriolisHalteresConfig, n_samples: int) -> BeatKinematics:
    """Knob kinematics of both halteres at the n fine-step sample times of one wingbeat."""
    c = config
    w = 2.0 * np.pi * c.beat_frequency_hz
    t = (np.arange(n_samples) + 1.0) / (n_samples * c.beat_frequency_hz)
    beta = c.amplitude_rad * np.sin(w * t + c.phase_rad)
    beta_dot = c.amplitude_rad * w * np.cos(w * t + c.phase_rad)
    st, ct = np.sin(c.tilt_rad), np.cos(c.tilt_rad)
    up = np.array([0.0, 0.0, 1.0])
    u = np.array([[-st, ct, 0.0], [-st, -ct, 0.0]])
    # dr/dt = l beta_dot (-sin(beta) u + cos(beta) w)
    vel = (
        c.stalk_length_m
        * beta_dot[None, :, None]
        * (-np.sin(beta)[None, :, None] * u[:, None, :] + np.cos(beta)[None, :, None] * up)
    )
    n_left = np.cross(u[0], up)
    mirror = np.array([1.0, -1.0, 1.0])  # bilateral symmetry: reflect y
    normal = np.stack([n_left, mirror * n_left])
    refs = np.stack([beta_dot * np.cos(beta), beta_dot * np.sin(beta)])
    return BeatKinematics(t, beta, beta_dot, vel, normal, refs)


class CoriolisHalteres:
    """Beating-knob halteres with lock-in demodulation (see module docstring)."""

    def __init__(self, config: CoriolisHalteresConfig | None = None) -> None:
        self.config = config if config is not None else CoriolisHalteresConfig()

    def kinematics(self, n_samples: int) -> BeatKinematics:
        """Knob kinematics at ``n_samples`` samples per wingbeat (cached)."""
        return _cached_kinematics(self.config, n_samples)

    def forces(self, omega_rad_s: ArrayLike) -> NDArray[np.float64]:
        """Sensed Coriolis forces [N], shape (..., n, 3) -> (..., n, 2) (left, right).

        ``(-2 m Omega x v) . n`` per sample, with v the knob velocity relative to the body.
        """
        om = np.asarray(omega_rad_s, dtype=float)
        kin = self.kinematics(om.shape[-2])
        f = (
            -2.0 * self.config.knob_mass_kg * np.cross(om[..., None, :, :], kin.velocity_m_s)
        )  # (..., 2, n, 3)
        sensed = np.einsum('...snk,sk->...sn', f, kin.normal)
        return np.swapaxes(sensed, -1, -2)

    def demodulate(self, forces: ArrayLike) -> NDArray[np.float64]:
        """Lock-in amplitudes ``[L_f, L_2f, R_f, R_2f]`` [N], (..., n, 2) -> (..., 4)."""
        f = np.asarray(forces, dtype=float)
        refs = self.kinematics(f.shape[-2]).references  # (2, n)
        amp = np.einsum('...ns,hn->...sh', f, refs) / np.sum(refs**2, axis=-1)
        return amp.reshape(*amp.shape[:-2], 4)

    def calibration_matrix(self, n_samples: int) -> NDArray[np.float64]:
        """``M`` (4, 3) [N per rad/s]: demodulated amplitudes for unit constant rates per axis."""
        return _cached_calibration(self.config, n_samples)[0]

    def rates(self, omega_rad_s: ArrayLike) -> NDArray[np.float64]:
        """Demodulated rate estimate [rad/s], shape (..., n, 3) -> (..., 3)."""
        om = check_rates(omega_rad_s)
        if om.shape[-2] < MIN_SAMPLES_CORIOLIS:
            raise SensorConfigError(
                f'halteres.model=coriolis needs at least {MIN_SAMPLES_CORIOLIS} samples per '
                f'wingbeat, got {om.shape[-2]}'
            )
        pinv = _cached_calibration(self.config, om.shape[-2])[1]
        return self.demodulate(self.forces(om)) @ pinv.T

    def kernel(self, n_samples: int) -> NDArray[np.float64]:
        """Linear read-out kernel K (n, 3, 3): ``rates = sum_i K[i] @ omega[i]``."""
        basis = np.zeros((n_samples * 3, n_samples, 3))
        basis.reshape(n_samples * 3, n_samples * 3)[:] = np.eye(n_samples * 3)
        out = self.rates(basis)  # (n*3, 3): response to a unit rate on sample i, axis a
        return out.reshape(n_samples, 3, 3).transpose(0, 2, 1)


@lru_cache(maxsize=32)
def _cached_kinematics(config: CoriolisHalteresConfig, n_samples: int) -> BeatKinematics:
    return beat_kinematics(config, n_samples)


@lru_cache(maxsize=32)
def _cached_calibration(
    config: CoriolisHalteresConfig, n_samples: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    model = CoriolisHalteres(config)
    unit = np.broadcast_to(np.eye(3)[:, None, :], (3, n_samples, 3))
    M = model.demodulate(model.forces(unit)).T  # (4, 3)
    return M, np.linalg.pinv(M)


def coriolis_leakage(
    config: CoriolisHalteresConfig | None = None,
    n_samples: int = 100,
    harmonics: tuple[int, ...] = (1, 2, 3, 4),
) -> NDArray[np.float64]:
    """Worst-phase gain of a rate oscillation at harmonic k into the Coriolis estimate.

    For an input ``Omega_a(t) = cos(2 pi k f t + theta)`` on axis a, the estimate error against
    Eq. 7 (whose mean of the n samples is exactly 0 for 1 <= k < n) is
    ``sum_i K[i, :, a] cos(2 pi k (i + 1) / n + theta)``; its worst case over theta is the modulus
    of the complex sum.

    Returns
    -------
    ndarray, shape (len(harmonics), 3, 3)
        ``[k, out_axis, in_axis]`` error amplitude per unit oscillation amplitude [dimensionless].
    """
    model = CoriolisHalteres(config)
    K = model.kernel(n_samples)
    phase = 2.0 * np.pi * (np.arange(n_samples) + 1.0) / n_samples
    return np.stack([np.abs(np.einsum('ioa,i->oa', K, np.exp(1j * k * phase))) for k in harmonics])


class Halteres:
    """The haltere sensor: Eq. 7 or the Coriolis model, then gain, noise and calibration."""

    def __init__(self, config: HalteresConfig | None = None) -> None:
        self.config = config if config is not None else HalteresConfig()
        self.coriolis = CoriolisHalteres(self.config.coriolis)
        self._gain = np.asarray(self.config.gain, dtype=float)

    @staticmethod
    def smoothed_rates(omega_rad_s: ArrayLike) -> NDArray[np.float64]:
        """Eq. 7 mean rate over the wingbeat's samples [rad/s], shape (..., n, 3) -> (..., 3)."""
        return check_rates(omega_rad_s).mean(axis=-2)

    def true_rates(self, omega_rad_s: ArrayLike) -> NDArray[np.float64]:
        """Noise-free rate the configured model reports [rad/s], shape (..., n, 3) -> (..., 3)."""
        if self.config.model == 'coriolis':
            return self.coriolis.rates(omega_rad_s)
        return self.smoothed_rates(omega_rad_s)

    def estimate(self, raw: ArrayLike) -> NDArray[np.float64]:
        """Calibrated rates [rad/s] from raw outputs: ``raw / k_o``."""
        return np.asarray(raw, dtype=float) / self._gain

    def measure(
        self, omega_rad_s: ArrayLike, rng: np.random.Generator | None = None
    ) -> HalteresReading:
        """One wingbeat of haltere output.

        Parameters
        ----------
        omega_rad_s : array_like, shape (..., n, 3)
            Body angular rate at the wingbeat's fine-step samples [rad/s; body].
        rng : numpy.random.Generator, optional
            Needed if the noise model has ``std > 0``.
        """
        clean = self._gain * self.true_rates(omega_rad_s)
        raw = self.config.noise.apply(clean, rng, unit=self._gain)
        return HalteresReading(raw, self.estimate(raw))
