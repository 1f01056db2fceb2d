"""The plant node in process: the pre-flight hold after the barrier, one wingbeat per command with
the timing contract's indices and stamps, the core's physics in the messages, rejection of bad
commands (counted, never a crash), the reset service."""

from __future__ import annotations

import math

import numpy as np
import pytest
import rclpy
from node_harness import matched, private_graph, spin_until
from rclpy.parameter import Parameter

from mfi_common import topics
from mfi_common.command import KinematicCommand as CoreCommand
from mfi_common.ros import conversions as conv
from mfi_common.ros import qos
from mfi_common.ros.params import ParameterError
from mfi_common.rotation import matrix_from_euler
from mfi_common.timing import NS_PER_S, WINGBEAT_FREQUENCY_HZ
from mfi_msgs.msg import KinematicCommand, PlantWingbeat, ThoraxWingbeat, TruthState
from mfi_msgs.srv import ResetPlant
from mfi_sim.plant import Plant
from mfi_sim.plant_node import PlantNode
from mfi_sim.trim import hover_rate_offset

pytestmark = pytest.mark.node

PERIOD_NS = round(NS_PER_S / WINGBEAT_FREQUENCY_HZ)
INITIAL = (0.1, -0.05, 0.3)


@pytest.fixture
def graph():
    with private_graph() as (ctx, executor):
        plant = PlantNode(context=ctx, parameter_overrides=[
            Parameter('initial.roll', value=INITIAL[0]),
            Parameter('initial.pitch', value=INITIAL[1]),
            Parameter('initial.yaw', value=INITIAL[2]),
            Parameter('liveness_timeout_s', value=60.0)])
        test = rclpy.create_node('plant_test', context=ctx)
        out = {'wingbeat': [], 'thorax': [], 'truth': []}
        subs = [test.create_subscription(PlantWingbeat, topics.PLANT_WINGBEAT,
                                         out['wingbeat'].append, qos.WINGBEAT_QOS),
                test.create_subscription(ThoraxWingbeat, topics.THORAX, out['thorax'].append,
                                         qos.WINGBEAT_QOS),
                test.create_subscription(TruthState, topics.TRUTH, out['truth'].append,
                                         qos.WINGBEAT_QOS)]
        cmd_pub = test.create_publisher(KinematicCommand, topics.COMMAND, qos.WINGBEAT_QOS)
        executor.add_node(plant)
        executor.add_node(test)
        spin_until(executor, matched(cmd_pub, *subs), 'endpoints')
        spin_until(executor, lambda: out['wingbeat'], 'the pre-flight hold')
        try:
            yield executor, plant, test, cmd_pub, out
        finally:
            plant.destroy_node()
            test.destroy_node()


def _send(executor, pub, out, k: int, u, freq: float = WINGBEAT_FREQUENCY_HZ) -> None:
    before = len(out['truth'])
    pub.publish(conv.command_msg(k, u, freq, k * PERIOD_NS))
    spin_until(executor, lambda: len(out['truth']) > before and len(out['thorax']) > before,
               f'wingbeat {k}')


def test_hold_then_wingbeats_match_the_core(graph) -> None:
    executor, _, _, pub, out = graph
    hold = conv.samples_from_msg(out['wingbeat'][0])
    assert hold.index == -1 and hold.end_ns == 0
    R0 = matrix_from_euler(*INITIAL)
    np.testing.assert_allclose(hold.R, np.broadcast_to(R0, hold.R.shape), atol=1e-15)

    core = Plant()  # the node starts on the hover orbit: zero wingbeat-mean rate
    core.reset(R0=R0, omega0_rad_s=hover_rate_offset(), thorax='steady')
    commands = [(0.5, -0.2, 0.1), (0.0, 0.3, 0.3), (-1.0, 1.0, -1.0)]
    for k, u in enumerate(commands):
        _send(executor, pub, out, k, u)
        expected = core.step_wingbeat(CoreCommand(*u))
        got = conv.samples_from_msg(out['wingbeat'][-1])
        assert got.index == k
        assert got.end_ns == (k + 1) * PERIOD_NS  # integer nanoseconds: no drift
        np.testing.assert_array_equal(got.R, expected.R)
        np.testing.assert_array_equal(got.omega_rad_s, expected.omega_rad_s)
        thorax = out['thorax'][-1]
        inputs = np.frombuffer(thorax.thorax_input).reshape(-1, 2, 2)
        np.testing.assert_array_equal(inputs, expected.thorax_input_uNm)
        assert np.max(np.abs(inputs)) <= ThoraxWingbeat.INPUT_LIMIT_UNM
        truth = out['truth'][-1]
        np.testing.assert_allclose(truth.mean_state[3:], expected.mean_omega_rad_s)


def test_bad_commands_are_rejected_and_counted(graph) -> None:
    executor, plant, _, pub, out = graph
    bad = [conv.command_msg(0, (math.nan, 0.0, 0.0), WINGBEAT_FREQUENCY_HZ, 0),
           conv.command_msg(0, (1.5, 0.0, 0.0), WINGBEAT_FREQUENCY_HZ, 0),
           conv.command_msg(0, (0.0, 0.0, 0.0), -WINGBEAT_FREQUENCY_HZ, 0)]
    for msg in bad:
        pub.publish(msg)
    spin_until(executor, lambda: plant.stats['rejected'] == len(bad), 'the rejections')
    assert not out['truth']  # nothing was flown
    _send(executor, pub, out, 0, (0.0, 0.0, 0.0))  # and the node still flies
    assert out['truth'][-1].wingbeat_index == 0


def test_command_out_of_order_is_dropped(graph) -> None:
    executor, plant, _, pub, out = graph
    pub.publish(conv.command_msg(5, (0.0, 0.0, 0.0), WINGBEAT_FREQUENCY_HZ, 0))
    spin_until(executor, lambda: plant.stats['out_of_order'] == 1, 'the drop')
    assert not out['truth']


def test_reset_service_restarts_at_the_hold(graph) -> None:
    executor, _, test, pub, out = graph
    _send(executor, pub, out, 0, (0.0, 0.0, 0.0))
    client = test.create_client(ResetPlant, topics.RESET)
    spin_until(executor, client.service_is_ready, 'the reset service')
    n_before = len(out['wingbeat'])
    future = client.call_async(ResetPlant.Request(roll=0.2, reset_thorax=True))
    spin_until(executor, future.done, 'the reset')
    assert future.result().success and future.result().wingbeat_index == -1
    spin_until(executor, lambda: len(out['wingbeat']) > n_before, 'the new hold')
    hold = conv.samples_from_msg(out['wingbeat'][-1])
    assert hold.index == -1
    np.testing.assert_allclose(hold.R[0], matrix_from_euler(0.2, 0.0, 0.0), atol=1e-15)
    _send(executor, pub, out, 0, (0.0, 0.0, 0.0))  # command 0 is expected again


@pytest.mark.parametrize('name,value,words', [
    ('steps_per_wingbeat', 99, ['steps_per_wingbeat', '[100']),
    ('mode', 'fast', ['mode', 'lockstep']),
    ('real_time_factor', 0.0, ['real_time_factor', '0.001']),
    ('initial.pitch', 2.0, ['initial.pitch', '1.5708']),
])
def test_invalid_parameter_names_itself_and_range(name, value, words) -> None:
    with private_graph() as (ctx, _):
        with pytest.raises(ParameterError) as err:
            PlantNode(context=ctx, parameter_overrides=[Parameter(name, value=value)])
        for word in words:
            assert word in str(err.value)


def test_6dof_node_publishes_the_core_translation() -> None:
    """dof 6dof with wind and an initial position: PlantWingbeat position/velocity (3 n each),
    TruthState's position fields and the truth pose equal the core's 6-DOF plant."""
    from geometry_msgs.msg import PoseStamped

    from mfi_sim.params import FlightParams, PlantConfig

    x0, v0, wind = [0.1, -0.2, 0.5], [0.05, 0.0, 0.02], [0.3, 0.1, 0.0]
    with private_graph() as (ctx, executor):
        plant = PlantNode(context=ctx, parameter_overrides=[
            Parameter('dof', value='6dof'), Parameter('wind.velocity', value=wind),
            Parameter('initial.position', value=x0), Parameter('initial.velocity', value=v0),
            Parameter('liveness_timeout_s', value=60.0)])
        test = rclpy.create_node('plant_test', context=ctx)
        out = {'wingbeat': [], 'truth': [], 'pose': []}
        subs = [test.create_subscription(PlantWingbeat, topics.PLANT_WINGBEAT,
                                         out['wingbeat'].append, qos.WINGBEAT_QOS),
                test.create_subscription(TruthState, topics.TRUTH, out['truth'].append,
                                         qos.WINGBEAT_QOS),
                test.create_subscription(PoseStamped, topics.TRUTH_POSE, out['pose'].append,
                                         qos.VIEW_QOS)]
        pub = test.create_publisher(KinematicCommand, topics.COMMAND, qos.WINGBEAT_QOS)
        executor.add_node(plant)
        executor.add_node(test)
        try:
            spin_until(executor, matched(pub, *subs), 'endpoints')
            spin_until(executor, lambda: out['wingbeat'], 'the pre-flight hold')
            hold = conv.samples_from_msg(out['wingbeat'][0])
            np.testing.assert_array_equal(hold.position_m, np.broadcast_to(x0, (hold.t_s.size, 3)))
            cfg = PlantConfig(flight=FlightParams(dof='6dof', wind_m_s=tuple(wind),
                                                  wind_step_time_s=0.0))
            from mfi_sim.trim import hover_orbit

            w_off, v_off = hover_orbit(cfg)
            core = Plant(cfg)
            core.reset(omega0_rad_s=w_off, thorax='steady', position_m=x0,
                       velocity_m_s=np.asarray(v0) + v_off)
            for k in range(3):
                before = len(out['truth'])
                pub.publish(conv.command_msg(k, (0.0, 0.2, 0.2), 124.0, 0))
                spin_until(executor, lambda b=before: len(out['truth']) > b
                           and len(out['pose']) > b, f'wingbeat {k}')
                expected = core.step_wingbeat(CoreCommand(0.0, 0.2, 0.2, frequency_hz=124.0))
                got = conv.samples_from_msg(out['wingbeat'][-1])
                np.testing.assert_array_equal(got.position_m, expected.position_m)
                np.testing.assert_array_equal(got.velocity_m_s, expected.velocity_m_s)
                truth = out['truth'][-1]
                np.testing.assert_array_equal(truth.position_end, expected.position_m[-1])
                np.testing.assert_array_equal(truth.velocity_end, expected.velocity_m_s[-1])
                np.testing.assert_array_equal(truth.mean_position, expected.mean_position_m)
                np.testing.assert_array_equal(truth.mean_velocity, expected.mean_velocity_m_s)
                p = out['pose'][-1].pose.position
                assert (p.x, p.y, p.z) == tuple(expected.position_m[-1])
            assert np.linalg.norm(expected.velocity_m_s[-1] - v0) > 0.0  # it did move
        finally:
            plant.destroy_node()
            test.destroy_node()


@pytest.mark.parametrize('params,words', [
    ([('initial.velocity', [0.1, 0.0, 0.0])], ['initial.velocity', "dof 'attitude'"]),
    ([('wind.velocity', [0.5, 0.0, 0.0])], ['wind_m_s', "'6dof'"]),
    ([('dof', '3dof')], ['dof', '6dof']),
])
def test_invalid_flight_parameters_stop_the_node(params, words) -> None:
    with private_graph() as (ctx, _):
        with pytest.raises(ParameterError) as err:
            PlantNode(context=ctx, parameter_overrides=[Parameter(n, value=v) for n, v in params])
        for word in words:
            assert word in str(err.value)
