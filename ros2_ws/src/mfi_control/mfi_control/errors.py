"""Typed errors of the mfi_control cores.

Every input check raises a subclass of :class:`MfiControlError` (itself a :class:`ValueError`), so
callers can catch one family and nodes can turn the message into a log line or a rejected setpoint.
Messages name the field or problem and the allowed range.
"""

from __future__ import annotations

__all__ = [
    'ControlConfigError',
    'ControllerInputError',
    'GainError',
    'IdentificationError',
    'IndexGapError',
    'InsufficientDataError',
    'MfiControlError',
    'ModelFileError',
    'ModelPeriodError',
    'NonFiniteDataError',
    'RankDeficientError',
    'SetpointError',
    'ShapeError',
    'UncontrollableError',
]


class MfiControlError(ValueError):
    """Base class of every input error raised by mfi_control."""


class ControlConfigError(MfiControlError):
    """A configuration field is out of its allowed range."""


class ShapeError(MfiControlError):
    """An array has the wrong shape (message says expected and found)."""


class IdentificationError(MfiControlError):
    """Base class of the errors of the least-squares identification."""


class InsufficientDataError(IdentificationError):
    """Too few (y(k), u(k), y(k+1)) triples for the regression."""


class IndexGapError(IdentificationError):
    """The wingbeat index of a segment is not consecutive (a gap or a repeat)."""


class NonFiniteDataError(IdentificationError):
    """The data hold NaN or infinity."""


class RankDeficientError(IdentificationError):
    """The regression matrix is (numerically) rank deficient: some column is not excited."""


class ModelFileError(MfiControlError):
    """A model file is unreadable or holds wrong shapes, non-finite values or names."""


class ModelPeriodError(ModelFileError):
    """A model identified at another wingbeat period than the one it is used at."""


class UncontrollableError(ModelFileError):
    """(A, B) is not controllable, so no stabilising LQR exists for it."""


class GainError(MfiControlError):
    """LQR weights or gains are invalid (non-finite, wrong shape, not definite)."""


class SetpointError(MfiControlError):
    """A setpoint is non-finite or has the wrong shape; the controller keeps the last valid one."""


class ControllerInputError(MfiControlError):
    """A measurement passed to the controller is non-finite or has the wrong shape."""
