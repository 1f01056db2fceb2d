"""Typed errors and boundary checks shared by the sensor cores.

Every check raises a subclass of ``ValueError`` whose message names the offending field and the
allowed range, so a node can log it and a caller can catch it without string matching.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
from numpy.typing import NDArray


class MfiSensorsError(ValueError):
    """Root of every error raised by mfi_sensors."""


class SensorConfigError(MfiSensorsError):
    """A sensor configuration field lies outside its allowed range."""


class SensorInputError(MfiSensorsError):
    """Sample arrays handed to a sensor are malformed (shape) or non-finite."""


def require_range(
    field: str,
    value: float,
    low: float,
    high: float,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """Return ``float(value)`` if it is finite and inside the interval, else raise.

    Parameters
    ----------
    field : str
        Dotted name of the configuration field, used in the message.
    value : float
        Value to check.
    low, high : float
        Interval ends (``math.inf`` allowed).
    low_open, high_open : bool
        Exclude the corresponding end.

    Raises
    ------
    SensorConfigError
        If ``value`` is not a finite real number inside the interval.
    """
    lo_b = '(' if low_open else '['
    hi_b = ')' if high_open else ']'
    allowed = f'{lo_b}{low:g}, {high:g}{hi_b}'
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise SensorConfigError(
            f'{field} must be a real number in {allowed}, got {value!r}'
        ) from exc
    if not math.isfinite(v):
        raise SensorConfigError(f'{field} must be finite and in {allowed}, got {v!r}')
    below = v <= low if low_open else v < low
    above = v >= high if high_open else v > high
    if below or above:
        raise SensorConfigError(f'{field} must be in {allowed}, got {v!r}')
    return v


def require_int_range(field: str, value: int, low: int, high: int) -> int:
    """Return ``value`` if it is an integer in ``[low, high]``, else raise SensorConfigError."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise SensorConfigError(f'{field} must be an integer in [{low}, {high}], got {value!r}')
    if not low <= int(value) <= high:
        raise SensorConfigError(f'{field} must be in [{low}, {high}], got {value!r}')
    return int(value)


def require_choice(field: str, value: str, choices: Iterable[str]) -> str:
    """Return ``value`` if it is one of ``choices``, else raise SensorConfigError."""
    options = tuple(choices)
    if value not in options:
        raise SensorConfigError(f'{field} must be one of {options}, got {value!r}')
    return value


def check_rotations(R: object, name: str = 'R') -> NDArray[np.float64]:
    """Validate rotation samples of shape (..., n, 3, 3) and return them as float arrays.

    Only shape and finiteness are checked: orthonormality is the plant's contract, and checking it
    here at every wingbeat would cost more than the sensor models themselves.

    Raises
    ------
    SensorInputError
        If the array is not (..., n, 3, 3) with n >= 1 or holds non-finite entries.
    """
    try:
        arr = np.asarray(R, dtype=float)
    except (TypeError, ValueError) as exc:
        raise SensorInputError(f'{name} must be a real array of shape (..., n, 3, 3)') from exc
    if arr.ndim < 3 or arr.shape[-2:] != (3, 3) or arr.shape[-3] < 1:
        raise SensorInputError(f'{name} must have shape (..., n, 3, 3), found {arr.shape}')
    if not np.all(np.isfinite(arr)):
        raise SensorInputError(f'{name} must be finite, found NaN or inf')
    return arr


def check_rates(omega: object, name: str = 'omega_rad_s') -> NDArray[np.float64]:
    """Validate angular-rate samples of shape (..., n, 3) [rad/s; body] and return them.

    Raises
    ------
    SensorInputError
        If the array is not (..., n, 3) with n >= 1 or holds non-finite entries.
    """
    try:
        arr = np.asarray(omega, dtype=float)
    except (TypeError, ValueError) as exc:
        raise SensorInputError(f'{name} must be a real array of shape (..., n, 3)') from exc
    if arr.ndim < 2 or arr.shape[-1] != 3 or arr.shape[-2] < 1:
        raise SensorInputError(f'{name} must have shape (..., n, 3), found {arr.shape}')
    if not np.all(np.isfinite(arr)):
        raise SensorInputError(f'{name} must be finite, found NaN or inf')
    return arr
