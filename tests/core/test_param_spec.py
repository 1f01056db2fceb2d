"""ParamSpec, the one check of a parameter value (ROS-free): the launcher's and the node's. Types
follow the default as ROS's do (an int is taken where a float is declared, a bool is never a
number), bounds are inclusive and element-wise, and every refusal is one line naming the
parameter, the value and what is allowed. Every node's table is checked against itself."""

from __future__ import annotations

import importlib
import math

import numpy as np
import pytest

from mfi_common.param_spec import (
    ROS_BUILTIN_PARAMS,
    ParameterError,
    ParamSpec,
    nearest,
    table,
    unknown_text,
)

pytestmark = pytest.mark.core

NODE_PACKAGES = ('mfi_sim', 'mfi_sensors', 'mfi_control', 'mfi_bringup')
RATE = ParamSpec('real_time_factor', 1.0, 'sim s per wall s', low=1e-3, high=1e3)
STEPS = ParamSpec('steps_per_wingbeat', 100, 'steps', low=100, high=100_000)
MODE = ParamSpec('mode', 'lockstep', 'time mode', choices=('lockstep', 'paced'))
OMEGA = ParamSpec('initial.angular_velocity', [0.0, 0.0, 0.0], 'rad/s', low=-100.0,
                  high=100.0, length=3)


def _refusal(spec: ParamSpec, value, *words: str) -> str:
    with pytest.raises(ParameterError) as err:
        spec.check(value)
    text = str(err.value)
    assert '\n' not in text
    for word in (repr(spec.name), *words):
        assert word in text, text
    return text


def test_int_is_taken_as_float_and_kept_exact() -> None:
    got = RATE.check(2)
    assert type(got) is float and got == 2.0
    assert OMEGA.check([1, 0, -3]) == [1.0, 0.0, -3.0]
    assert all(type(v) is float for v in OMEGA.check([1, 0, -3]))


def test_types_follow_the_default() -> None:
    _refusal(RATE, 'fast', "'fast'", 'is a string', 'a float in [0.001, 1000]')
    _refusal(RATE, True, 'True', 'a float')  # a bool is never a number
    _refusal(STEPS, 2.5, '2.5', 'an integer in [100, 100000]')  # a float is no integer
    _refusal(MODE, 3, 'one of')
    _refusal(OMEGA, 0.5, 'not a list', 'a list of 3 floats')
    _refusal(OMEGA, [0.0, 'x', 0.0], "'x'")
    flag = ParamSpec('publish_truth', True, 'flag')
    assert flag.check(False) is False
    _refusal(flag, 1, 'true or false')


def test_bounds_are_inclusive_and_element_wise() -> None:
    rng = np.random.default_rng(3)
    for v in rng.uniform(1e-3, 1e3, 50):
        assert RATE.check(float(v)) == float(v)
    assert RATE.check(1e-3) == 1e-3 and RATE.check(1e3) == 1e3
    _refusal(RATE, math.nextafter(1e-3, 0.0), 'out of range')
    _refusal(RATE, math.inf, 'not finite')
    _refusal(RATE, math.nan, 'not finite')
    _refusal(OMEGA, [0.0, 100.5, 0.0], 'out of range', 'each in [-100, 100]')
    _refusal(STEPS, 99, '99', '[100, 100000]')


def test_lists_length_and_emptiness() -> None:
    _refusal(OMEGA, [0.0, 0.0], 'has 2 entries', 'a list of 3 floats')
    names = ParamSpec('wait_for', [''], 'nodes')
    assert names.check(['plant', 'ocelli']) == ['plant', 'ocelli']
    _refusal(names, [], 'empty', "['']")


def test_choices() -> None:
    assert MODE.check('paced') == 'paced'
    _refusal(MODE, 'fast', "'fast'", "one of ['lockstep', 'paced']")


def test_where_names_the_key_given() -> None:
    with pytest.raises(ParameterError, match=r'^run\.real_time_factor = 0 is out of range'):
        RATE.check(0, 'run.real_time_factor')


def test_a_default_must_be_a_ros_value() -> None:
    for bad in ([], [1, 'a'], None, {'a': 1}):
        with pytest.raises(ParameterError, match='not a ROS parameter value'):
            ParamSpec('x', bad, 'bad')


def test_nearest_names_a_typo_and_nothing_far() -> None:
    known = ['roll', 'pitch', 'yaw', 'angular_velocity', 'thorax']
    assert nearest('rol', known) == 'roll'
    assert nearest('angular_velocty', known) == 'angular_velocity'
    assert nearest('banana', known) is None
    assert unknown_text('banana', known).startswith('known: angular_velocity, pitch')
    assert unknown_text('ptich', known) == "did you mean 'pitch'?"


def test_table_refuses_a_name_twice() -> None:
    with pytest.raises(ParameterError, match="'mode' is declared twice"):
        table([MODE], [MODE])


@pytest.mark.parametrize('pkg', NODE_PACKAGES)
def test_every_node_table_holds_its_own_defaults(pkg: str) -> None:
    """Each default passes its own check unchanged, no name is declared twice, and rclpy's own
    parameters are never redeclared."""
    for spec in importlib.import_module(f'{pkg}.graph_nodes').NODES:
        assert spec.params, spec.executable
        names = [p.name for p in spec.params]
        assert len(set(names)) == len(names), spec.executable
        assert not set(names) & {p.name for p in ROS_BUILTIN_PARAMS}
        for param in spec.params:
            assert param.check(param.default) == param.default, (spec.executable, param.name)
