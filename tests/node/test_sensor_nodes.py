"""The three sensor nodes in process: per plant wingbeat one reading, equal to the sensor core with
the same seed (the same noise stream as the batch path), stamped with the wingbeat's end and its
index; malformed or non-finite plant messages (garbled bytes too: the subscription is raw)
rejected and counted, never a crash; a repeated plant message answered with the cached reading
(no new noise draw)."""

from __future__ import annotations

import array
import math

import numpy as np
import pytest
import rclpy
from node_harness import matched, private_graph, spin_until
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message

from mfi_common import topics
from mfi_common.ros import conversions as conv
from mfi_common.ros import qos
from mfi_common.ros.params import ParameterError
from mfi_common.rotation import matrix_from_euler
from mfi_common.timing import WINGBEAT_FREQUENCY_HZ, wingbeat_end_ns
from mfi_msgs.msg import CompassReading, HalteresReading, OcelliReading
from mfi_sensors.compass import Compass
from mfi_sensors.compass_node import CompassNode
from mfi_sensors.halteres import Halteres
from mfi_sensors.halteres_node import HalteresNode
from mfi_sensors.ocelli import Ocelli
from mfi_sensors.ocelli_node import OcelliNode
from mfi_sensors.suite import sensor_generator
from mfi_sim.plant import KinematicCommand, Plant

pytestmark = pytest.mark.node

SEED = 11
N_WINGBEATS = 4


def _wingbeats():
    plant = Plant()
    plant.reset(R0=matrix_from_euler(0.2, -0.1, 0.4), omega0_rad_s=np.array([1.0, -2.0, 0.5]),
                thorax='steady')
    rng = np.random.default_rng(3)
    out = []
    for k in range(N_WINGBEATS):
        wb = plant.step_wingbeat(KinematicCommand(*rng.uniform(-1, 1, 3)))
        n = wb.R.shape[0]
        out.append(conv.plant_wingbeat_msg(k, wingbeat_end_ns(k), WINGBEAT_FREQUENCY_HZ,
                                           k / WINGBEAT_FREQUENCY_HZ, wb.t_s, wb.R, wb.omega_rad_s,
                                           wb.mean_euler_rad, wb.mean_omega_rad_s))
        assert n == len(wb.t_s)
    return out


CASES = {
    'ocelli': (OcelliNode, OcelliReading, topics.OCELLI,
               lambda core, s, rng: core.measure(s.R, rng).roll_pitch_rad,
               lambda m: [m.roll, m.pitch], lambda node: Ocelli(node.core.config)),
    'compass': (CompassNode, CompassReading, topics.COMPASS,
                lambda core, s, rng: [core.measure(s.R, rng).yaw_rad],
                lambda m: [m.yaw], lambda node: Compass(node.core.config)),
    'halteres': (HalteresNode, HalteresReading, topics.HALTERES,
                 lambda core, s, rng: core.measure(s.omega_rad_s, rng).rates_rad_s,
                 lambda m: [m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z],
                 lambda node: Halteres(node.core.config)),
}


@pytest.fixture(params=sorted(CASES))
def sensor(request):
    cls, msg_type, topic, core_measure, estimate, make_core = CASES[request.param]
    with private_graph() as (ctx, executor):
        node = cls(context=ctx, parameter_overrides=[Parameter('seed', value=SEED)])
        test = rclpy.create_node('sensor_test', context=ctx)
        got = []
        sub = test.create_subscription(msg_type, topic, got.append, qos.WINGBEAT_QOS)
        pub = test.create_publisher(type(_wingbeats()[0]), topics.PLANT_WINGBEAT,
                                    qos.WINGBEAT_QOS)
        executor.add_node(node)
        executor.add_node(test)
        spin_until(executor, matched(pub, sub), 'endpoints')
        try:
            yield (request.param, executor, node, pub, got, core_measure, estimate,
                   make_core(node))
        finally:
            node.destroy_node()
            test.destroy_node()


def test_readings_equal_the_core_with_the_same_noise(sensor) -> None:
    name, executor, _, pub, got, core_measure, estimate, core = sensor
    rng = sensor_generator(SEED, name)
    for k, msg in enumerate(_wingbeats()):
        pub.publish(msg)
        spin_until(executor, lambda k=k: len(got) > k, f'reading {k}')
        reading = got[-1]
        s = conv.samples_from_msg(msg)
        assert reading.wingbeat_index == k
        assert conv.time_ns(reading.header.stamp) == s.end_ns
        np.testing.assert_array_equal(estimate(reading), np.ravel(core_measure(core, s, rng)))


def test_repeated_wingbeat_gets_the_cached_reading(sensor) -> None:
    _, executor, node, pub, got, *_ = sensor
    msg = _wingbeats()[0]
    pub.publish(msg)
    spin_until(executor, lambda: len(got) == 1, 'the reading')
    pub.publish(msg)
    spin_until(executor, lambda: len(got) == 2, 'the repeat')
    assert got[0] == got[1] and node.published == 1


def test_a_repeat_with_other_padding_bytes_is_still_a_repeat(sensor) -> None:
    """CDR padding is unspecified (rmw_fastrtps leaves what the buffer held): the cache keys on
    the index and rotation samples, not on the bytes."""
    _, executor, node, pub, got, *_ = sensor
    msg = _wingbeats()[0]
    pub.publish(msg)
    spin_until(executor, lambda: len(got) == 1, 'the reading')
    data = bytearray(serialize_message(msg))
    # frame_id 'world': sample_time_s's doubles from body offset 56; then rotation's count, pad
    pad = 4 + 56 + 8 * msg.num_samples + 4
    data[pad:pad + 4] = b'\xa5' * 4
    pub.publish(bytes(data))
    spin_until(executor, lambda: len(got) == 2, 'the repeat')
    assert got[0] == got[1] and node.published == 1 and node.rejected == 0


def _malformed():
    good = _wingbeats()[0]
    short = type(good)()
    short.num_samples = good.num_samples
    short.sample_time_s = good.sample_time_s
    short.rotation = array.array('d', list(good.rotation)[:-9])
    short.angular_velocity = good.angular_velocity
    short.frequency_hz = WINGBEAT_FREQUENCY_HZ
    nan = _wingbeats()[1]
    r = list(nan.rotation)
    r[4] = math.nan
    nan.rotation = array.array('d', r)
    empty = type(good)()
    # Bytes no typed message can be: the node's subscription is raw and decodes them itself.
    data = serialize_message(good)
    garbled = [data[:len(data) // 2], b'\x00\x00' + data[2:], data[:3]]
    return [short, nan, empty, *garbled]


def test_malformed_plant_messages_are_rejected_and_counted(sensor) -> None:
    _, executor, node, pub, got, *_ = sensor
    bad = _malformed()
    for msg in bad:
        pub.publish(msg)
    spin_until(executor, lambda: node.rejected == len(bad), 'the rejections')
    assert not got
    pub.publish(_wingbeats()[0])  # still alive and measuring
    spin_until(executor, lambda: len(got) == 1, 'a reading after the rejections')


@pytest.mark.parametrize('cls,name,value,words', [
    (OcelliNode, 'elevation_rad', 0.0, ['elevation_rad', '1.5708']),
    (CompassNode, 'current_A', 5.0, ['current_A', '1']),
    (HalteresNode, 'gain', [1.0, -1.0, 1.0], ['gain', '1e+06']),
    (OcelliNode, 'noise.scale_error', -2.0, ['scale_error']),
    (CompassNode, 'seed', -1, ['seed', '[0']),
])
def test_invalid_parameters(cls, name, value, words) -> None:
    with private_graph() as (ctx, _):
        with pytest.raises(ValueError) as err:
            cls(context=ctx, parameter_overrides=[Parameter(name, value=value)])
        for word in words:
            assert word in str(err.value), str(err.value)
        assert isinstance(err.value, (ParameterError, ValueError))


@pytest.mark.parametrize('name', sorted(CASES))
def test_a_plant_reset_starts_the_next_flight_with_its_own_seed(name) -> None:
    """The index going back (a reset's new hold) starts flight 1: its readings are a fresh
    stream of flight_seeds[1] (as the batch path's fresh SensorSuite), nothing of flight 0."""
    cls, msg_type, topic, core_measure, estimate, make_core = CASES[name]
    seeds = [SEED, SEED + 100]
    wingbeats = _wingbeats()
    with private_graph() as (ctx, executor):
        node = cls(context=ctx, parameter_overrides=[Parameter('flight_seeds', value=seeds)])
        test = rclpy.create_node('sensor_test', context=ctx)
        got = []
        sub = test.create_subscription(msg_type, topic, got.append, qos.WINGBEAT_QOS)
        pub = test.create_publisher(type(wingbeats[0]), topics.PLANT_WINGBEAT, qos.WINGBEAT_QOS)
        executor.add_node(node)
        executor.add_node(test)
        spin_until(executor, matched(pub, sub), 'endpoints')
        core = make_core(node)
        try:
            flights = [wingbeats, wingbeats[:2]]  # flight 1 repeats flight 0's first wingbeats
            for seed, flight in zip(seeds, flights, strict=True):
                rng = sensor_generator(seed, name)
                for msg in flight:
                    want = len(got) + 1
                    pub.publish(msg)
                    spin_until(executor, lambda n=want: len(got) == n, 'a reading')
                    s = conv.samples_from_msg(msg)
                    np.testing.assert_array_equal(estimate(got[-1]),
                                                  np.ravel(core_measure(core, s, rng)))
            assert node.flight == 1 and node.published == len(wingbeats) + 2
        finally:
            node.destroy_node()
            test.destroy_node()
