"""A node's parameters as a ROS-free table: name, typed default, description, range, choices.

Each package lists its nodes' tables in a ROS-free module (``<package>.node_params``) and points
at them from its NodeSpecs (``graph_nodes``): the node declares from the table
(mfi_common.ros.params.declare_all), and the launcher checks a scenario's parameters against the
same table before it starts anything. One check, `ParamSpec.check`, serves both, so a value the
launcher lets through is one the node accepts, with the same message otherwise.

Types follow the default, as ROS parameters do: bool, int, float, str, or a non-empty list of one
of them. An int where a float is declared is accepted and converted (ROS users type
``-p real_time_factor:=2``); a bool is never a number.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from mfi_common.errors import MfiCommonError

#: Scalar types of ROS parameters, and how a message names them.
_TYPE_NAMES = {bool: 'true or false', int: 'an integer', float: 'a float', str: 'a string'}
_PLURAL = {bool: 'booleans', int: 'integers', float: 'floats', str: 'strings'}
#: difflib similarity above which a known name is offered as "did you mean" (its default, 0.6).
SUGGEST_CUTOFF = 0.6


class ParameterError(MfiCommonError):
    """An invalid node parameter: the message names the parameter and the allowed values."""


def _type_of(value: Any) -> type | None:
    """The ROS scalar type of `value` (bool before int: True is an int in Python)."""
    for kind in (bool, int, float, str):
        if isinstance(value, kind):
            return kind
    return None


def _is_list(value: Any) -> bool:
    return isinstance(value, Sequence) and not isinstance(value, (str, bytes))


def _bound(value: float) -> str:
    return str(value) if isinstance(value, int) else f'{value:g}'


def range_text(low: float | None, high: float | None) -> str:
    lo = '-inf' if low is None else _bound(low)
    hi = 'inf' if high is None else _bound(high)
    return f'[{lo}, {hi}]'


def nearest(name: str, known: Iterable[str]) -> str | None:
    """The known name closest to a mistyped `name` (difflib), or None if none is close."""
    found = difflib.get_close_matches(name, list(known), n=1, cutoff=SUGGEST_CUTOFF)
    return found[0] if found else None


def unknown_text(name: str, known: Iterable[str]) -> str:
    """'did you mean 'x'?' when a known name is close, else the list of known names."""
    known = sorted(known)
    guess = nearest(name, known)
    return f'did you mean {guess!r}?' if guess else f'known: {", ".join(known) or "(none)"}'


@dataclass(frozen=True)
class ParamSpec:
    """One declared parameter. `low`/`high` bound numbers (inclusive, element-wise for lists),
    `choices` restricts strings, `length` fixes a list's length."""

    name: str
    default: Any
    description: str
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] | None = None
    length: int | None = None

    def __post_init__(self) -> None:
        if self.choices is not None:
            object.__setattr__(self, 'choices', tuple(self.choices))
        values = self.default if _is_list(self.default) else [self.default]
        kinds = {_type_of(v) for v in values}
        if not values or len(kinds) != 1 or None in kinds:
            raise ParameterError(f'ParamSpec {self.name!r}: default {self.default!r} is not a '
                                 'ROS parameter value (a scalar or a non-empty uniform list)')

    @property
    def is_list(self) -> bool:
        return _is_list(self.default)

    @property
    def kind(self) -> type:
        """The scalar type: of the value, or of each element of a list."""
        return _type_of(self.default[0] if self.is_list else self.default)

    def allowed(self) -> str:
        """What the parameter accepts, in words: 'a float in [0, 1]', 'one of [...]'."""
        if self.choices is not None:
            return f'one of {list(self.choices)}'
        bounds = (f' in {range_text(self.low, self.high)}'
                  if self.low is not None or self.high is not None else '')
        if not self.is_list:
            return _TYPE_NAMES[self.kind] + bounds
        count = f'{self.length} ' if self.length is not None else ''
        return f'a list of {count}{_PLURAL[self.kind]}' + (f', each{bounds}' if bounds else '')

    def check(self, value: Any, where: str | None = None) -> Any:
        """`value` as the declared type (an int where a float is declared becomes a float);
        ParameterError naming `where` (default "parameter 'name'"), the value and what is
        allowed."""
        where = where or f'parameter {self.name!r}'

        def fail(problem: str) -> ParameterError:
            return ParameterError(f'{where} = {value!r} {problem}; allowed: {self.allowed()}')

        if self.is_list:
            if not _is_list(value):
                raise fail('is not a list')
            if not value:
                raise fail("is empty (ROS parameters cannot be empty lists; for no strings "
                           "give [''])")
            if self.length is not None and len(value) != self.length:
                raise fail(f'has {len(value)} entries')
            items = [self._scalar(v, fail) for v in value]
        else:
            items = [self._scalar(value, fail)]
        for v in items:
            if self.kind in (int, float):
                if not math.isfinite(v):
                    raise fail('is not finite')
                if (self.low is not None and v < self.low) or (
                        self.high is not None and v > self.high):
                    raise fail('is out of range')
            if self.choices is not None and v not in self.choices:
                raise fail('is not a valid choice')
        return items if self.is_list else items[0]

    def _scalar(self, v: Any, fail) -> Any:
        kind = _type_of(v)
        if kind is self.kind:
            return v
        if self.kind is float and kind is int:
            return float(v)
        raise fail(f'is {_TYPE_NAMES.get(kind, type(v).__name__)}' if not self.is_list
                   else f'holds {v!r}, not {_TYPE_NAMES[self.kind]}')


def table(*parts: Iterable[ParamSpec]) -> tuple[ParamSpec, ...]:
    """Concatenate parameter tables; ParameterError if a name appears twice."""
    out: dict[str, ParamSpec] = {}
    for part in parts:
        for spec in part:
            if spec.name in out:
                raise ParameterError(f'parameter {spec.name!r} is declared twice')
            out[spec.name] = spec
    return tuple(out.values())


#: Parameters rclpy declares on every node itself.
ROS_BUILTIN_PARAMS = (
    ParamSpec('use_sim_time', False, 'Use /clock for ROS time (rclpy).'),
    ParamSpec('start_type_description_service', True,
              'Offer the type description service (rclpy).'),
)

#: The start-up barrier's table (mfi_common.ros.barrier.declare_expected_subscribers).
EXPECTED_SUBSCRIBERS = ParamSpec(
    'expected_subscribers', [''],
    "Subscriptions each published topic must have matched: 'topic=count'.")
