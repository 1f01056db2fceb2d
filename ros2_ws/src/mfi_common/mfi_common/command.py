"""The kinematic command, ROS-free: Eq. 11's parameters for one wingbeat, their limit, the one
saturation and the one validation of the stack.

A command is (gamma, alpha_l, alpha_r) [dimensionless] flown at ``frequency_hz`` over wingbeat
``index``. The range rule, written once here:

* a controller law or a signal generator brings its demand into the admissible box with
  :func:`saturate`, the only clip of a command anywhere between the controller and the thorax;
* everything downstream *validates* (:class:`KinematicCommand`, :func:`check_parameters`,
  :func:`check_frequency`: the plant core, the batch plant, message conversion): a non-finite or
  out-of-range value is a :class:`CommandError`, never clipped again.

Batches are arrays (..., 3) in the order :data:`PARAMETER_NAMES`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import MfiCommonError
from .timing import WINGBEAT_FREQUENCY_HZ

#: Admissible |gamma|, |alpha_l|, |alpha_r| [dimensionless]: Eq. 11 is defined on [-1, 1]^3 (paper
#: Sec. V), and only on that box do the thorax's feed-forward inputs stay within the +-10 uNm
#: actuator limit (Fig. 5b).
INPUT_LIMIT = 1.0
#: Order of the parameters in a command and in every (..., 3) command array.
PARAMETER_NAMES = ('gamma', 'alpha_l', 'alpha_r')
N_PARAMETERS = len(PARAMETER_NAMES)


class CommandError(MfiCommonError):
    """A command value that is non-finite or outside its admissible range (named in the text)."""


def saturate(u: ArrayLike, limit: float = INPUT_LIMIT) -> NDArray[np.float64]:
    """The demand ``u`` (..., 3) clipped to [-limit, limit] (default the admissible box).

    A controller may saturate at a tighter ``limit`` (0 < limit <= INPUT_LIMIT) of its own.
    """
    return np.clip(np.asarray(u, dtype=float), -limit, limit)


def _out_of_range(name: str, value: float) -> CommandError:
    return CommandError(f'{name} = {value!r} must be finite and in '
                        f'[{-INPUT_LIMIT}, {INPUT_LIMIT}]')


def check_parameters(u: ArrayLike, name: str = 'commands') -> NDArray[np.float64]:
    """``u`` (..., 3) as a float array if every entry is finite and in [-INPUT_LIMIT, INPUT_LIMIT].

    Raises
    ------
    CommandError
        Wrong last axis, or the first offending entry named (``name[i].alpha_l = ...``).
    """
    a = np.asarray(u, dtype=float)
    if a.shape[-1:] != (N_PARAMETERS,):
        raise CommandError(f'{name} must have shape (..., {N_PARAMETERS}) '
                           f'{PARAMETER_NAMES}, got {a.shape}')
    bad = ~(np.abs(a) <= INPUT_LIMIT)  # NaN compares False: caught here too
    if bad.any():
        where = tuple(int(i) for i in np.argwhere(bad)[0])
        label = name + (str(list(where[:-1])) if len(where) > 1 else '')
        raise _out_of_range(f'{label}.{PARAMETER_NAMES[where[-1]]}', float(a[where]))
    return a


def check_frequency(f: ArrayLike, name: str = 'frequency_hz') -> NDArray[np.float64]:
    """Wingbeat frequency (scalar or array) [Hz] as a float array if finite and > 0."""
    a = np.asarray(f, dtype=float)
    if not (np.all(np.isfinite(a)) and np.all(a > 0.0)):
        raise CommandError(f'{name} must be finite and > 0 Hz, got {np.asarray(f).tolist()!r}')
    return a


@dataclass(frozen=True)
class KinematicCommand:
    """One wingbeat's command, validated at construction (see the module docstring).

    Attributes
    ----------
    gamma, alpha_l, alpha_r : Eq. 11 parameters [dimensionless], each in
        [-INPUT_LIMIT, INPUT_LIMIT].
    frequency_hz : wingbeat frequency [Hz], finite and > 0 (default the nominal 150 Hz).
    index : the wingbeat the command is for (the message's wingbeat_index); the plant core, which
        flies whatever it is given next, does not read it.
    """

    gamma: float = 0.0
    alpha_l: float = 0.0
    alpha_r: float = 0.0
    frequency_hz: float = WINGBEAT_FREQUENCY_HZ
    index: int = 0

    def __post_init__(self) -> None:
        # Scalar checks in plain Python: this runs once per wingbeat on the lockstep path.
        for name in PARAMETER_NAMES:
            v = float(getattr(self, name))
            if not abs(v) <= INPUT_LIMIT:
                raise _out_of_range(f'command.{name}', v)
            object.__setattr__(self, name, v)
        f = float(self.frequency_hz)
        if not (math.isfinite(f) and f > 0.0):
            raise CommandError(f'command.frequency_hz must be finite and > 0 Hz, got {f!r}')
        object.__setattr__(self, 'frequency_hz', f)
        object.__setattr__(self, 'index', int(self.index))

    @property
    def params(self) -> tuple[float, float, float]:
        """(gamma, alpha_l, alpha_r)."""
        return (self.gamma, self.alpha_l, self.alpha_r)
