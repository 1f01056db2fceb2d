"""Typed, described, validated parameter declaration: the one declaration path of every node.

Every node declares each parameter with a typed default and a ParameterDescriptor (description,
range, read-only), from its ROS-free table (mfi_common.param_spec.ParamSpec, `declare_all`) or
one at a time (`declare`). The value given (parameter file or ``-p``) is checked by
ParamSpec.check before it is declared, so a wrong type, a value out of range or not among the
choices stops the node at start with ParameterError naming the parameter, the value and what is
allowed, never a silent default. An int given for a float parameter is taken as that float.

`reject_undeclared` (called by mfi_common.ros.runner once a node is built) refuses a parameter
given to a node that does not declare it (a typo would otherwise be ignored), and
`ros_args_error` words a malformed ``-p``/``-r`` before rcl rejects it with a traceback.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.node import Node
from rclpy.parameter import Parameter

from mfi_common.param_spec import ParameterError, ParamSpec, range_text, unknown_text

__all__ = ['ParameterError', 'declare', 'declare_all', 'declare_spec', 'reject_undeclared',
           'ros_args_error']

#: Bounds of ROS integer parameters (int64).
_INT64 = (-(2**63), 2**63 - 1)
#: --ros-args flags whose argument must be NAME:=VALUE (rcl's rules).
_RULE_FLAGS = ('-p', '--param', '-r', '--remap')


def declare(
    node: Node,
    name: str,
    default: Any,
    description: str,
    *,
    low: float | None = None,
    high: float | None = None,
    choices: Sequence[str] | None = None,
    length: int | None = None,
    read_only: bool = True,
) -> Any:
    """Declare `name` with a typed `default` and return its validated value (see ParamSpec)."""
    spec = ParamSpec(name, default, description, low, high,
                     tuple(choices) if choices is not None else None, length)
    return declare_spec(node, spec, read_only=read_only)


def declare_spec(node: Node, spec: ParamSpec, *, read_only: bool = True) -> Any:
    """Declare one parameter from its table entry; return the checked value."""
    descriptor = ParameterDescriptor(read_only=read_only)
    extra = ''
    if spec.low is not None or spec.high is not None:
        extra = f' Allowed range {range_text(spec.low, spec.high)}.'
        if spec.kind is int:
            descriptor.integer_range = [IntegerRange(
                from_value=int(spec.low if spec.low is not None else _INT64[0]),
                to_value=int(spec.high if spec.high is not None else _INT64[1]), step=0)]
        elif spec.kind is float:
            descriptor.floating_point_range = [FloatingPointRange(
                from_value=float(spec.low if spec.low is not None else -float('inf')),
                to_value=float(spec.high if spec.high is not None else float('inf')), step=0.0)]
    if spec.choices is not None:
        extra = f' One of {list(spec.choices)}.'
    descriptor.description = spec.description + extra
    value = spec.default
    # rclpy keeps the node's overrides (parameter files, -p, parameter_overrides=) in this
    # attribute and has no public accessor; reading it lets the value be checked (and an int
    # taken as a float) before rclpy's own type check raises its bare exception.
    override = node._parameter_overrides.get(spec.name)
    if override is not None:
        if override.type_ == Parameter.Type.NOT_SET:
            raise ParameterError(f'parameter {spec.name!r} is given without a value (an empty '
                                 f'list?); allowed: {spec.allowed()}')
        value = override.value
    value = spec.check(value)
    node.declare_parameter(spec.name, value, descriptor, ignore_override=True)
    return value


def declare_all(node: Node, specs: Iterable[ParamSpec], *,
                read_only: bool = True) -> dict[str, Any]:
    """Declare every parameter of a table; return {name: checked value}."""
    return {s.name: declare_spec(node, s, read_only=read_only) for s in specs}


def reject_undeclared(node: Node) -> None:
    """ParameterError for a parameter given to `node` that it did not declare."""
    declared = node.list_parameters([], 0).names
    for name in sorted(node._parameter_overrides):  # see declare_spec on the attribute
        if not node.has_parameter(name):
            raise ParameterError(
                f'parameter {name!r} is not a parameter of node {node.get_name()!r}; '
                f'{unknown_text(name, declared)}')


def ros_args_error(argv: Sequence[str]) -> str | None:
    """The mistake in a malformed ``-p NAME:=VALUE`` / ``-r FROM:=TO`` of `argv`, or None."""
    args = list(argv)
    if '--ros-args' not in args:
        return None
    rest = args[args.index('--ros-args') + 1:]
    for i, arg in enumerate(rest):
        if arg == '--':
            break
        if arg in _RULE_FLAGS:
            rule = rest[i + 1] if i + 1 < len(rest) else ''
            if ':=' not in rule or rule.startswith(':='):
                what = 'NAME:=VALUE' if arg in ('-p', '--param') else 'FROM:=TO'
                given = f'{arg} {rule}' if rule else f'{arg} (nothing after it)'
                return f'--ros-args {given!r}: expected {arg} {what}'
    return None
