"""Per-wingbeat measurement noise, bias and scale-factor error.

Each sensor owns one :class:`NoiseModel` stated in that sensor's *natural unit* (ocelli: fraction
of full scale; compass: rad of heading near hover; halteres: rad/s). The sensor converts it to its
raw signal unit with ``unit`` when it calls :meth:`NoiseModel.apply`, so the defaults read like the
physics notes: ocelli 1 % of full scale, halteres 2 deg/s rms, compass 1 deg.

The error model of one reading (per wingbeat, per channel) is::

    raw_measured = (1 + scale_error) * raw_true + unit * (bias + std * N(0, 1))

Noise is drawn from a ``numpy.random.Generator`` handed in by the caller (the suite spawns one
independent generator per sensor from its seed), so a run is repeatable.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import SensorConfigError, require_range

# Largest fractional scale-factor error accepted: beyond +-100 % the sign of a reading could flip,
# which is a wiring fault rather than a calibration error.
MAX_SCALE_ERROR = 1.0


def _as_channels(field: str, value: float | tuple[float, ...]) -> tuple[float, ...]:
    """Normalise a scalar or per-channel tuple to a tuple of floats (validation only)."""
    if isinstance(value, tuple | list):
        if len(value) == 0:
            raise SensorConfigError(f'{field} must be a float or a non-empty tuple, got ()')
        return tuple(float(v) for v in value)
    return (float(value),)


@dataclass(frozen=True)
class NoiseModel:
    """White noise, constant bias and scale-factor error of one sensor's per-wingbeat reading.

    Attributes
    ----------
    std : float or tuple of float
        Standard deviation of the additive white noise, in the sensor's natural unit, >= 0.
        A tuple gives one value per channel.
    bias : float or tuple of float
        Constant additive bias in the sensor's natural unit (any finite value).
    scale_error : float or tuple of float
        Fractional scale-factor error, in (-1, 1] (0 = perfect gain).
    """

    std: float | tuple[float, ...] = 0.0
    bias: float | tuple[float, ...] = 0.0
    scale_error: float | tuple[float, ...] = 0.0

    def __post_init__(self) -> None:
        for v in _as_channels('noise.std', self.std):
            require_range('noise.std', v, 0.0, np.inf, high_open=True)
        for v in _as_channels('noise.bias', self.bias):
            require_range('noise.bias', v, -np.inf, np.inf, low_open=True, high_open=True)
        for v in _as_channels('noise.scale_error', self.scale_error):
            require_range('noise.scale_error', v, -MAX_SCALE_ERROR, MAX_SCALE_ERROR, low_open=True)

    @classmethod
    def zero(cls) -> NoiseModel:
        """The ideal sensor: no noise, no bias, unit gain."""
        return cls(0.0, 0.0, 0.0)

    @property
    def is_zero(self) -> bool:
        """True if this model leaves every signal unchanged."""
        return all(
            v == 0.0
            for f in (self.std, self.bias, self.scale_error)
            for v in _as_channels('noise', f)
        )

    def check_channels(self, n_channels: int, owner: str) -> None:
        """Raise SensorConfigError unless each per-channel tuple has 1 or ``n_channels`` items."""
        for name in ('std', 'bias', 'scale_error'):
            n = len(_as_channels(name, getattr(self, name)))
            if n not in (1, n_channels):
                raise SensorConfigError(
                    f'{owner}.noise.{name} must be a float or a tuple of {n_channels} floats, '
                    f'got {n} values'
                )

    @functools.cached_property
    def _channels(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
        """(std, bias, scale_error) as arrays and whether any std > 0: built once per model,
        not at every wingbeat's apply (the model is frozen)."""
        std = np.asarray(_as_channels('std', self.std))
        return (std, np.asarray(_as_channels('bias', self.bias)),
                np.asarray(_as_channels('scale_error', self.scale_error)), bool(np.any(std > 0.0)))

    def apply(
        self,
        signal: ArrayLike,
        rng: np.random.Generator | None,
        unit: ArrayLike = 1.0,
    ) -> NDArray[np.float64]:
        """Return the corrupted signal.

        Parameters
        ----------
        signal : array_like, shape (..., c)
            True raw signal of one wingbeat per leading index, c channels.
        rng : numpy.random.Generator or None
            Source of the white noise; may be None only if ``std`` is zero.
        unit : float or array_like, shape (c,)
            Raw-signal value of one natural unit (e.g. the ocelli full scale, the compass gain
            k_c [N/rad], the haltere gains [raw/(rad/s)]).

        Returns
        -------
        ndarray, shape (..., c)
        """
        x = np.asarray(signal, dtype=float)
        unit_arr = np.asarray(unit, dtype=float)
        std, bias, scale, noisy = self._channels
        out = (1.0 + scale) * x + unit_arr * bias
        if noisy:
            if rng is None:
                raise SensorConfigError('noise.std > 0 needs a numpy Generator, got rng=None')
            out = out + unit_arr * std * rng.standard_normal(x.shape)
        return out


# Order of the sensors when spawning their generators from the suite seed: fixed so that a given
# seed always gives each sensor the same stream.
_SENSOR_ORDER = ('ocelli', 'compass', 'halteres')
#: Every seeded stream of a run, in spawn order: the suite's sensors, then the motion capture
#: (appended: SeedSequence children depend only on their index, so the first three are unchanged).
_STREAM_ORDER = (*_SENSOR_ORDER, 'mocap')


def sensor_generator(seed: int | None, sensor_name: str) -> np.random.Generator:
    """The noise generator the suite gives ``sensor_name`` for ``seed`` (for per-sensor nodes).

    Parameters
    ----------
    seed : int or None
        Suite seed (None: fresh OS entropy).
    sensor_name : str
        One of ``'ocelli'``, ``'compass'``, ``'halteres'``, ``'mocap'``.

    Returns
    -------
    numpy.random.Generator
        The same stream as ``SensorSuite(SensorSuiteConfig(seed=seed))`` uses for that sensor
        (``'mocap'``: a fourth, independent stream of the same seed, for the mocap node).
    """
    if sensor_name not in _STREAM_ORDER:
        raise SensorConfigError(f'sensor_name must be one of {_STREAM_ORDER}, got {sensor_name!r}')
    return sensor_generators(seed, (sensor_name,))[sensor_name]


def sensor_generators(seed: int | None,
                      names: tuple[str, ...] = _SENSOR_ORDER) -> dict[str, np.random.Generator]:
    """:func:`sensor_generator` of each of ``names`` from one spawn of ``seed`` (the suite's
    three by default): what a batch of many seeds needs, at a third of the cost."""
    children = np.random.SeedSequence(seed).spawn(len(_STREAM_ORDER))
    return {name: np.random.default_rng(children[_STREAM_ORDER.index(name)]) for name in names}
