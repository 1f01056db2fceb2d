"""Every node declares exactly its table (the one the launcher checks scenarios against), takes an
int where a float is declared, and refuses a wrong type, a parameter it does not declare and a
malformed -p in one line naming it (mfi_common.ros.params)."""

from __future__ import annotations

import importlib

import pytest
from node_harness import private_graph
from rclpy.parameter import Parameter
from test_bag_replay import write_bag

from mfi_common.param_spec import ParameterError
from mfi_common.ros.params import reject_undeclared, ros_args_error

pytestmark = pytest.mark.node

PACKAGES = ('mfi_sim', 'mfi_sensors', 'mfi_control', 'mfi_bringup')


def _specs():
    return [s for pkg in PACKAGES for s in importlib.import_module(f'{pkg}.graph_nodes').NODES]


def _build(spec, ctx, tmp_path, overrides=()):
    module, cls = spec.factory.split(':')
    required = {'recorder_node': [Parameter('output', value=str(tmp_path / 'bag'))],
                'bag_replay_node': [Parameter('bag', value=str(tmp_path / 'replayed'))]}
    if spec.executable == 'bag_replay_node':
        write_bag(tmp_path / 'replayed')
    node_class = getattr(importlib.import_module(module), cls)
    return node_class(context=ctx, parameter_overrides=[*required.get(spec.executable, []),
                                                        *overrides])


@pytest.mark.parametrize('spec', _specs(), ids=lambda s: s.executable)
def test_a_node_declares_exactly_its_table(spec, tmp_path) -> None:
    with private_graph() as (ctx, _):
        node = _build(spec, ctx, tmp_path)
        try:
            declared = set(node.list_parameters([], 0).names)
            assert declared == set(spec.parameters())
            for name, param in spec.parameters().items():
                if name not in ('output', 'bag'):  # the ones given above
                    assert node.get_parameter(name).value == param.default, name
        finally:
            close = getattr(node, 'close', None)
            if close:
                close()
            node.destroy_node()


def test_int_is_taken_where_a_float_is_declared(tmp_path) -> None:
    from mfi_sensors.ocelli_node import OcelliNode

    with private_graph() as (ctx, _):
        node = OcelliNode(context=ctx, parameter_overrides=[
            Parameter('acceptance_half_angle_rad', value=1)])
        try:
            param = node.get_parameter('acceptance_half_angle_rad')
            assert param.type_ == Parameter.Type.DOUBLE and param.value == 1.0
        finally:
            node.destroy_node()


@pytest.mark.parametrize('name,value,words', [
    ('elevation_rad', 'high', ["'elevation_rad'", "'high'", 'is a string', 'a float']),
    ('seed', 1.5, ["'seed'", 'an integer in [0, 2147483647]']),
    ('sky_model', 'cloudy', ["'cloudy'", "one of ['horizon', 'cosine']"]),
])
def test_wrong_value_is_one_line_naming_it(name, value, words) -> None:
    from mfi_sensors.ocelli_node import OcelliNode

    with private_graph() as (ctx, _), pytest.raises(ParameterError) as err:
        OcelliNode(context=ctx, parameter_overrides=[Parameter(name, value=value)])
    text = str(err.value)
    assert '\n' not in text
    for word in words:
        assert word in text, text


def test_undeclared_parameter_is_refused_with_the_nearest(tmp_path) -> None:
    from mfi_sensors.ocelli_node import OcelliNode

    with private_graph() as (ctx, _):
        node = OcelliNode(context=ctx, parameter_overrides=[
            Parameter('elevaton_rad', value=0.5)])
        try:
            with pytest.raises(ParameterError) as err:
                reject_undeclared(node)
            assert str(err.value) == ("parameter 'elevaton_rad' is not a parameter of node "
                                      "'ocelli'; did you mean 'elevation_rad'?")
        finally:
            node.destroy_node()


def test_malformed_ros_args_are_named() -> None:
    assert ros_args_error(['x', '--ros-args', '-p', 'a:=1', '-r', '__node:=b']) is None
    assert ros_args_error(['x', '-p', 'a']) is None  # not ROS arguments: the node's own
    assert ros_args_error(['x', '--ros-args', '-p', 'elevation_rad']) == (
        "--ros-args '-p elevation_rad': expected -p NAME:=VALUE")
    assert ros_args_error(['x', '--ros-args', '-p']) == (
        "--ros-args '-p (nothing after it)': expected -p NAME:=VALUE")
    assert 'FROM:=TO' in ros_args_error(['x', '--ros-args', '--remap', 'a'])
    assert ros_args_error(['x', '--ros-args', '-p', ':=1']) is not None
