"""Excitation schedules and random initial conditions for the identification experiments (Sec. VI).

The paper identifies Eq. 12 from experiments whose "inputs and initial conditions are generated
from random signals near trim condition". This module makes those signals reproducible:

* :class:`RandomExcitation` -- a seeded, piecewise-constant random schedule of the kinematic
  parameters u = (gamma, alpha_l, alpha_r) (Eq. 11). The value of hold block j is drawn from
  ``np.random.default_rng([seed, stream, j])``, so ``command_for(k)`` is a pure function of k: the
  same command comes back whatever order wingbeats are asked in, in a node or in the batch path.
* :class:`DeterministicSchedule` -- a list of (wingbeat, u) breakpoints, held until the next one.
* :func:`sample_initial_conditions` -- random Euler angles and body rates near hover.

All inputs are dimensionless and lie in [-1, 1] (Eq. 11's admissible range).
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mfi_common.command import INPUT_LIMIT, N_PARAMETERS, saturate

from .errors import ControlConfigError

__all__ = [
    'BASES',
    'DISTRIBUTIONS',
    'SQUARE_JITTER',
    'SQUARE_PERIOD_BLOCKS',
    'DeterministicSchedule',
    'ExcitationConfig',
    'InitialConditionConfig',
    'InitialConditions',
    'RandomExcitation',
    'sample_initial_conditions',
]

# 'uniform': offset + amplitude * U(-1, 1); 'gaussian': offset + amplitude * N(0, 1), clipped to
# the admissible box; 'prbs': offset +- amplitude with a random sign per hold block (PRBS-like);
# 'square': offset + amplitude * s * w(j) * U(0.5, 1.5), the sign w(j) of block j a square wave
# of SQUARE_PERIOD_BLOCKS blocks (+1 for the first and last quarter of each period, -1 between)
# and s a random sign per input drawn once per experiment. The held inputs integrate to a rate
# that swings about its start like a triangle wave instead of random-walking, so every axis moves
# by a similar, bounded amount (the Fig. 8 validation design, docs/identification.md).
DISTRIBUTIONS = ('uniform', 'gaussian', 'prbs', 'square')
#: 'square': blocks per period of the sign wave. 16 blocks of the 3-wingbeat hold are 48 wingbeats:
#: one swing of each angle over a 50-wingbeat validation experiment (Fig. 8).
SQUARE_PERIOD_BLOCKS = 16
#: 'square': each block's magnitude is amplitude times U(low, high) (mean 1), so the experiments
#: differ in more than their signs.
SQUARE_JITTER = (0.5, 1.5)

# Coordinates of the random draw d = (d0, d1, d2):
# 'inputs': u = d, each kinematic parameter drawn on its own (what the excitation node's random
#   mode does itself);
# 'torque': the decoupled torque directions of Figs. 6-7, u = (d0, d1 + d2, d1 - d2): d0 drives
#   roll (gamma), d1 pitch (alpha_l + alpha_r), d2 yaw (alpha_l - alpha_r). The plant's pitch
#   authority per unit alpha is about 8x below the yaw one (docs/identification.md), so with
#   independent alphas pitch is barely excited; this basis gives each axis its own amplitude.
BASES = ('inputs', 'torque')

_N_INPUTS = N_PARAMETERS  # (gamma, alpha_l, alpha_r), Eq. 11


def _as_triple(value: float | Sequence[float], field: str) -> tuple[float, float, float]:
    """Broadcast a scalar or a length-3 sequence to a tuple of three finite floats."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(_N_INPUTS, float(arr))
    if arr.shape != (_N_INPUTS,):
        raise ControlConfigError(
            f'{field}: expected a scalar or 3 values, found shape {arr.shape}')
    if not np.all(np.isfinite(arr)):
        raise ControlConfigError(f'{field}: values must be finite, found {arr.tolist()}')
    return (float(arr[0]), float(arr[1]), float(arr[2]))


@dataclass(frozen=True)
class ExcitationConfig:
    """Random excitation of the kinematic parameters.

    Parameters
    ----------
    distribution : str
        One of :data:`DISTRIBUTIONS`.
    amplitude : tuple of 3 float
        Per input (gamma, alpha_l, alpha_r), in [0, 1]: the half-width (uniform), the standard
        deviation (gaussian), the level (prbs) or the mean level (square). Default 0.5: half the
        admissible range, enough to excite every input well above the sensor noise while keeping
        20-30 wingbeat experiments near hover (an assumed starting point, checked by the
        identification's condition number).
    hold_wingbeats : int
        Each drawn value is held this many wingbeats (>= 1). Default 3: holds longer than the
        thorax settling time (2-3 wingbeats, paper Sec. IV) so each step is seen at steady state.
    offset : tuple of 3 float
        Trim value added to every draw, each in [-1, 1] (default hover trim 0).
    seed : int
        Seed of the schedule (>= 0).
    basis : str
        One of :data:`BASES`: 'inputs' (default; amplitude per (gamma, alpha_l, alpha_r)) or
        'torque' (amplitude per (roll, pitch, yaw) direction, u = (d0, d1 + d2, d1 - d2)); the
        offset is always in inputs.
    lead_in_wingbeats : int
        Wingbeats flown at the trim ``offset`` before the random blocks start (>= 0, default 0).
        A validation experiment starts with one (docs/identification.md): the command of the
        first wingbeat still acts on the rate after it (the delayed-input effect), so an
        open-loop prediction from the first state would miss it; flown at trim, it does not.
        Block j then covers wingbeats lead_in + j * hold .. lead_in + (j + 1) * hold - 1.
    """

    distribution: str = 'uniform'
    amplitude: tuple[float, float, float] = (0.5, 0.5, 0.5)
    hold_wingbeats: int = 3
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    seed: int = 0
    basis: str = 'inputs'
    lead_in_wingbeats: int = 0

    def __post_init__(self) -> None:
        if self.distribution not in DISTRIBUTIONS:
            raise ControlConfigError(
                f'distribution: expected one of {DISTRIBUTIONS}, found {self.distribution!r}'
            )
        amplitude = _as_triple(self.amplitude, 'amplitude')
        offset = _as_triple(self.offset, 'offset')
        if any(a < 0.0 or a > INPUT_LIMIT for a in amplitude):
            raise ControlConfigError(f'amplitude: each value must be in [0, 1], found {amplitude}')
        if any(abs(o) > INPUT_LIMIT for o in offset):
            raise ControlConfigError(f'offset: each value must be in [-1, 1], found {offset}')
        if (
            isinstance(self.hold_wingbeats, bool)
            or int(self.hold_wingbeats) != self.hold_wingbeats
        ):
            raise ControlConfigError(
                f'hold_wingbeats: expected an integer, found {self.hold_wingbeats!r}'
            )
        if self.hold_wingbeats < 1:
            raise ControlConfigError(f'hold_wingbeats: must be >= 1, found {self.hold_wingbeats}')
        if int(self.seed) != self.seed or self.seed < 0:
            raise ControlConfigError(f'seed: expected a non-negative integer, found {self.seed!r}')
        if self.basis not in BASES:
            raise ControlConfigError(f'basis: expected one of {BASES}, found {self.basis!r}')
        if (isinstance(self.lead_in_wingbeats, bool)
                or int(self.lead_in_wingbeats) != self.lead_in_wingbeats
                or self.lead_in_wingbeats < 0):
            raise ControlConfigError(
                f'lead_in_wingbeats: expected an integer >= 0, found {self.lead_in_wingbeats!r}')
        object.__setattr__(self, 'lead_in_wingbeats', int(self.lead_in_wingbeats))
        object.__setattr__(self, 'amplitude', amplitude)
        object.__setattr__(self, 'offset', offset)
        object.__setattr__(self, 'hold_wingbeats', int(self.hold_wingbeats))
        object.__setattr__(self, 'seed', int(self.seed))


class RandomExcitation:
    """Seeded piecewise-constant random schedule; ``command_for(k)`` is pure in k.

    Parameters
    ----------
    config : ExcitationConfig
        Distribution, amplitude, hold length and seed.
    stream : int
        Index of the experiment (>= 0): experiments of one campaign share the seed and differ in
        stream, so each is reproducible on its own.
    """

    def __init__(self, config: ExcitationConfig | None = None, stream: int = 0) -> None:
        self.config = config if config is not None else ExcitationConfig()
        if int(stream) != stream or stream < 0:
            raise ControlConfigError(f'stream: expected a non-negative integer, found {stream!r}')
        self.stream = int(stream)
        self._amplitude = np.asarray(self.config.amplitude)
        self._offset = np.asarray(self.config.offset)
        self._last_block: tuple[int, np.ndarray] | None = None
        self._square_signs: np.ndarray | None = None  # 'square': the experiment's, drawn once

    def _block(self, j: int) -> np.ndarray:
        """Block j's command; the last one is kept, as a block holds for hold_wingbeats and a
        new Generator per wingbeat was most of the excitation node's own time."""
        if self._last_block is not None and self._last_block[0] == j:
            return self._last_block[1].copy()
        u = self._draw_block(j)
        self._last_block = (j, u)
        return u.copy()

    def _draw_block(self, j: int) -> np.ndarray:
        rng = np.random.default_rng([self.config.seed, self.stream, j])
        dist = self.config.distribution
        if dist == 'uniform':
            draw = rng.uniform(-1.0, 1.0, _N_INPUTS)
        elif dist == 'gaussian':
            draw = rng.standard_normal(_N_INPUTS)
        elif dist == 'prbs':
            draw = np.where(rng.integers(0, 2, _N_INPUTS) == 1, 1.0, -1.0)
        else:  # 'square': the experiment's signs, the block's place in the wave, a jitter
            if self._square_signs is None:  # they depend on (seed, stream) only
                once = np.random.default_rng([self.config.seed, self.stream])
                self._square_signs = np.where(once.integers(0, 2, _N_INPUTS) == 1, 1.0, -1.0)
            q, quarter = j % SQUARE_PERIOD_BLOCKS, SQUARE_PERIOD_BLOCKS // 4
            wave = 1.0 if q < quarter or q >= 3 * quarter else -1.0
            draw = self._square_signs * wave * rng.uniform(*SQUARE_JITTER, _N_INPUTS)
        d = self._amplitude * draw
        if self.config.basis == 'torque':
            d = np.array([d[0], d[1] + d[2], d[1] - d[2]])
        return saturate(self._offset + d)

    def command_for(self, k: int) -> tuple[float, float, float]:
        """Kinematic command (gamma, alpha_l, alpha_r) for wingbeat k (>= 0), each in [-1, 1]."""
        if int(k) != k or k < 0:
            raise ControlConfigError(f'k: expected a non-negative wingbeat index, found {k!r}')
        lead = self.config.lead_in_wingbeats
        if k < lead:
            u = self._offset
        else:
            u = self._block((int(k) - lead) // self.config.hold_wingbeats)
        return (float(u[0]), float(u[1]), float(u[2]))

    def commands(self, n_wingbeats: int, start: int = 0) -> np.ndarray:
        """Commands of wingbeats start .. start + n_wingbeats - 1, shape (n_wingbeats, 3).

        Row i equals ``command_for(start + i)``.
        """
        if n_wingbeats < 0 or start < 0:
            raise ControlConfigError(
                f'n_wingbeats and start must be >= 0, found {n_wingbeats} and {start}'
            )
        hold = self.config.hold_wingbeats
        lead = self.config.lead_in_wingbeats
        k = np.arange(start, start + n_wingbeats)
        blocks = np.where(k < lead, -1, (k - lead) // hold)
        out = np.empty((n_wingbeats, _N_INPUTS))
        if n_wingbeats == 0:
            return out
        out[blocks < 0] = self._offset
        for j in range(max(int(blocks[0]), 0), int(blocks[-1]) + 1):
            out[blocks == j] = self._block(j)
        return out


class DeterministicSchedule:
    """Piecewise-constant schedule from (wingbeat, u) breakpoints, each held until the next.

    Parameters
    ----------
    entries : sequence of (int, sequence of 3 float)
        Breakpoints; wingbeats strictly increasing and >= 0, u in [-1, 1]^3.
    default : sequence of 3 float
        Command before the first breakpoint (default hover trim 0).
    """

    def __init__(
        self,
        entries: Sequence[tuple[int, Sequence[float]]],
        default: Sequence[float] = (0.0, 0.0, 0.0),
    ) -> None:
        self._default = self._check_u(default, 'default')
        ks: list[int] = []
        us: list[tuple[float, float, float]] = []
        for i, entry in enumerate(entries):
            if len(entry) != 2:
                raise ControlConfigError(f'entries[{i}]: expected (wingbeat, u), found {entry!r}')
            k, u = entry
            if int(k) != k or k < 0:
                raise ControlConfigError(
                    f'entries[{i}]: wingbeat must be an integer >= 0, found {k!r}')
            if ks and k <= ks[-1]:
                raise ControlConfigError(
                    f'entries[{i}]: wingbeats must increase strictly, found {k} after {ks[-1]}'
                )
            ks.append(int(k))
            us.append(self._check_u(u, f'entries[{i}].u'))
        self._ks = ks
        self._us = us

    @staticmethod
    def _check_u(u: Sequence[float], field: str) -> tuple[float, float, float]:
        triple = _as_triple(u, field)
        if any(abs(v) > INPUT_LIMIT for v in triple):
            raise ControlConfigError(f'{field}: each value must be in [-1, 1], found {triple}')
        return triple

    def command_for(self, k: int) -> tuple[float, float, float]:
        """Kinematic command (gamma, alpha_l, alpha_r) for wingbeat k (>= 0)."""
        if int(k) != k or k < 0:
            raise ControlConfigError(f'k: expected a non-negative wingbeat index, found {k!r}')
        i = bisect.bisect_right(self._ks, int(k)) - 1
        return self._default if i < 0 else self._us[i]

    def commands(self, n_wingbeats: int, start: int = 0) -> np.ndarray:
        """Commands of wingbeats start .. start + n_wingbeats - 1, shape (n_wingbeats, 3)."""
        return np.array([self.command_for(k) for k in range(start, start + n_wingbeats)]).reshape(
            n_wingbeats, _N_INPUTS
        )


@dataclass(frozen=True)
class InitialConditionConfig:
    """Random initial attitude and body rate near hover (uniform in a box).

    Parameters
    ----------
    angle_amplitude_rad : float
        Half-width of roll, pitch and yaw [rad], in [0, pi/2). Default 0.1745 rad (10 deg): the
        small-angle range where sin(a) and a differ by 0.5%, so Eq. 12's linearisation holds.
    rate_amplitude_rad_s : float
        Half-width of each body rate [rad/s; body frame], >= 0. Default 2 rad/s: 0.8 deg per
        wingbeat at 150 Hz, a few percent of the rate reached in one wingbeat at full torque
        authority (about 2000 rad/s^2, physics notes), so the state stays near hover.
    """

    angle_amplitude_rad: float = 0.1745
    rate_amplitude_rad_s: float = 2.0

    def __post_init__(self) -> None:
        a, r = self.angle_amplitude_rad, self.rate_amplitude_rad_s
        if not (np.isfinite(a) and 0.0 <= a < np.pi / 2):
            raise ControlConfigError(f'angle_amplitude_rad: must be in [0, pi/2), found {a!r}')
        if not (np.isfinite(r) and r >= 0.0):
            raise ControlConfigError(f'rate_amplitude_rad_s: must be finite and >= 0, found {r!r}')


@dataclass(frozen=True)
class InitialConditions:
    """Initial conditions of N experiments.

    Attributes
    ----------
    euler_rad : ndarray, shape (N, 3)
        (roll, pitch, yaw) [rad], intrinsic Z-Y-X (docs/architecture.md).
    omega_rad_s : ndarray, shape (N, 3)
        Body rate [rad/s; body frame].
    """

    euler_rad: np.ndarray
    omega_rad_s: np.ndarray


def sample_initial_conditions(
    config: InitialConditionConfig, n: int, seed: int
) -> InitialConditions:
    """Draw N initial conditions uniformly in the box of ``config``.

    Parameters
    ----------
    config : InitialConditionConfig
        Angle and rate half-widths.
    n : int
        Number of experiments (>= 1).
    seed : int
        Seed (``np.random.default_rng(seed)``).

    Returns
    -------
    InitialConditions
        Arrays of shape (n, 3).
    """
    if int(n) != n or n < 1:
        raise ControlConfigError(f'n: expected an integer >= 1, found {n!r}')
    rng = np.random.default_rng(seed)
    euler = rng.uniform(-1.0, 1.0, (int(n), 3)) * config.angle_amplitude_rad
    omega = rng.uniform(-1.0, 1.0, (int(n), 3)) * config.rate_amplitude_rad_s
    return InitialConditions(euler_rad=euler, omega_rad_s=omega)
