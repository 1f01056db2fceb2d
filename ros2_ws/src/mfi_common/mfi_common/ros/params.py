"""Typed, described, validated parameter declaration.

Every node declares each parameter with a typed default and a ParameterDescriptor (description,
range, read-only). A value outside its range stops the node at start with the parameter's name and
the allowed range (ParameterError), never a silent default.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import InvalidParameterValueException
from rclpy.node import Node

from mfi_common.errors import MfiCommonError


class ParameterError(MfiCommonError):
    """An invalid node parameter: the message names the parameter and the allowed values."""


def _range_text(low: float | None, high: float | None) -> str:
    lo = '-inf' if low is None else f'{low:g}'
    hi = 'inf' if high is None else f'{high:g}'
    return f'[{lo}, {hi}]'


def declare(
    node: Node,
    name: str,
    default: Any,
    description: str,
    *,
    low: float | None = None,
    high: float | None = None,
    choices: Sequence[str] | None = None,
    read_only: bool = True,
) -> Any:
    """Declare `name` with a typed `default` and return its validated value.

    `low`/`high` bound numbers (inclusive); `choices` restricts strings. Lists of numbers are
    checked element-wise against the bounds. Raises ParameterError naming the parameter and its
    range.
    """
    extra = ''
    descriptor = ParameterDescriptor(description=description, read_only=read_only)
    is_int = isinstance(default, int) and not isinstance(default, bool)
    if low is not None or high is not None:
        extra = f' Allowed range {_range_text(low, high)}.'
        if is_int:
            descriptor.integer_range = [IntegerRange(
                from_value=int(low if low is not None else -(2**63)),
                to_value=int(high if high is not None else 2**63 - 1), step=0)]
        elif isinstance(default, float):
            descriptor.floating_point_range = [FloatingPointRange(
                from_value=float(low if low is not None else -math.inf),
                to_value=float(high if high is not None else math.inf), step=0.0)]
    if choices is not None:
        extra = f' One of {list(choices)}.'
    descriptor.description = description + extra
    try:
        value = node.declare_parameter(name, default, descriptor).value
    except InvalidParameterValueException as err:
        raise ParameterError(
            f"parameter '{name}': {err}; allowed range {_range_text(low, high)}") from None
    _check(name, value, low, high, choices)
    return value


def _check(name: str, value: Any, low: float | None, high: float | None,
           choices: Sequence[str] | None) -> None:
    values = list(value) if isinstance(value, (list, tuple)) else [value]
    for v in values:
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            if not math.isfinite(float(v)):
                raise ParameterError(f"parameter '{name}' = {value!r} is not finite; "
                                     f'allowed range {_range_text(low, high)}')
            if (low is not None and v < low) or (high is not None and v > high):
                raise ParameterError(f"parameter '{name}' = {value!r} is out of range; "
                                     f'allowed range {_range_text(low, high)}')
    if choices is not None and value not in choices:
        raise ParameterError(f"parameter '{name}' = {value!r} is not one of {list(choices)}")
