"""Bag-replay driver against an in-test stand-in controller: the driver contract
(tests/contract.py), lockstep, command comparison with the bag, liveness, and the contract
checker itself catching violations.

A synthetic bag is written here with rosbags' Writer and our registered types. Everything runs in
this process on a private context with an explicit executor; every wait is bounded.
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from contract import check_driver_contract, group_readings
from node_harness import private_context
from rclpy.parameter import Parameter
from ros_isolation import unique_domain_id
from rosbags.rosbag2 import StoragePlugin, Writer
from rosgraph_msgs.msg import Clock

from mfi_bringup.bag_replay_node import EXIT_LIVENESS, BagReplayNode
from mfi_common import bags, topics
from mfi_common.ros import qos
from mfi_common.ros.params import ParameterError
from mfi_common.ros.runner import make_executor
from mfi_common.timing import WINGBEAT_FREQUENCY_HZ
from mfi_msgs.msg import (
    CompassReading,
    HalteresReading,
    Heartbeat,
    KinematicCommand,
    OcelliReading,
)

pytestmark = pytest.mark.node

WAIT_S = 20.0  # bound on every wait [s]
FREQ_HZ = WINGBEAT_FREQUENCY_HZ  # nominal wingbeat frequency [Hz]
PERIOD_NS = round(1e9 / FREQ_HZ)
N_WINGBEATS = 30  # k = -1 .. 28
GAIN = 0.5  # stand-in control law: gamma = -GAIN * roll estimate [1/rad]

DOMAIN = unique_domain_id()
os.environ['ROS_DOMAIN_ID'] = str(DOMAIN)
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'


def control_law(roll: float) -> float:
    return max(-1.0, min(1.0, -GAIN * roll))


def roll_of(k: int) -> float:
    return 0.1 * math.sin(0.3 * k)


def stamp_of(k: int) -> int:
    return (k + 1) * PERIOD_NS


def write_bag(path: Path, n: int = N_WINGBEATS) -> None:
    """A bag as the recorder would leave it: /clock, the three readings, and the commands."""
    store = bags.make_typestore()
    T = store.types
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    try:
        conns = {name: writer.add_connection(name, bags.type_for_topic(name), typestore=store)
                 for name in ('/clock', '/mfi/sensors/ocelli', '/mfi/sensors/compass',
                              '/mfi/sensors/halteres', '/mfi/command')}

        def put(name: str, ts: int, msg) -> None:
            writer.write(conns[name], ts, store.serialize_cdr(msg, msg.__msgtype__))

        for k in range(-1, n - 1):
            ns = stamp_of(k)
            stamp = T['builtin_interfaces/msg/Time'](sec=ns // 10**9, nanosec=ns % 10**9)
            header = T['std_msgs/msg/Header'](stamp=stamp, frame_id='body')
            put('/clock', ns, T['rosgraph_msgs/msg/Clock'](clock=stamp))
            roll = roll_of(k)
            put('/mfi/sensors/ocelli', ns, T['mfi_msgs/msg/OcelliReading'](
                header=header, wingbeat_index=k, intensity=np.full(4, 0.5), y1=roll, y2=0.0,
                roll=roll, pitch=0.0))
            put('/mfi/sensors/compass', ns, T['mfi_msgs/msg/CompassReading'](
                header=header, wingbeat_index=k, strain_signal=0.0, yaw=0.01 * k))
            put('/mfi/sensors/halteres', ns, T['mfi_msgs/msg/HalteresReading'](
                header=header, wingbeat_index=k, raw=np.zeros(3),
                angular_velocity=T['geometry_msgs/msg/Vector3'](x=0.0, y=0.0, z=0.0)))
            put('/mfi/command', ns, T['mfi_msgs/msg/KinematicCommand'](
                header=header, wingbeat_index=k + 1, gamma=control_law(roll), alpha_l=0.0,
                alpha_r=0.0, frequency_hz=FREQ_HZ))
    finally:
        writer.close()


class StandInController:
    """Subscribes to the sensors, answers each complete wingbeat k with command k+1."""

    def __init__(self, ctx, stop_after: int | None = None) -> None:
        self.node = rclpy.create_node('stand_in_controller', context=ctx)
        self.records: list[tuple[str, object]] = []
        self.clock_ns: list[int] = []
        self.commands: list[KinematicCommand] = []
        self.stop_after = stop_after
        self._pending: dict[int, dict[str, object]] = {}
        self.pub = self.node.create_publisher(KinematicCommand, topics.COMMAND, qos.WINGBEAT_QOS)
        self.ready_pub = self.node.create_publisher(Heartbeat, topics.READY, qos.READY_QOS)
        self.subs = [self.node.create_subscription(
            t, name, lambda m, name=name: self._on_reading(name, m), qos.WINGBEAT_QOS)
            for name, t in ((topics.OCELLI, OcelliReading), (topics.COMPASS, CompassReading),
                            (topics.HALTERES, HalteresReading))]
        self.subs.append(self.node.create_subscription(
            Clock, topics.CLOCK,
            lambda m: self.clock_ns.append(m.clock.sec * 10**9 + m.clock.nanosec),
            qos.CLOCK_QOS))
        self.announced = False

    def announce_when_matched(self) -> bool:
        """Heartbeat ready once every endpoint matched (the driver waits for it)."""
        if not self.announced and self.pub.get_subscription_count() > 0 and all(
                s.get_publisher_count() > 0 for s in self.subs):
            msg = Heartbeat(node_name=self.node.get_fully_qualified_name(), ready=True,
                            matched_publishers=1, matched_subscriptions=len(self.subs))
            self.ready_pub.publish(msg)
            self.announced = True
        return self.announced

    def _on_reading(self, topic: str, msg) -> None:
        self.records.append((topic, msg))
        slot = self._pending.setdefault(msg.wingbeat_index, {})
        slot[topic] = msg
        if len(slot) < 3:
            return
        k = msg.wingbeat_index
        del self._pending[k]
        if self.stop_after is not None and k >= self.stop_after:
            return  # falls silent
        cmd = KinematicCommand(wingbeat_index=k + 1, gamma=control_law(slot[topics.OCELLI].roll),
                               alpha_l=0.0, alpha_r=0.0, frequency_hz=FREQ_HZ)
        cmd.header.stamp = slot[topics.OCELLI].header.stamp
        self.commands.append(cmd)
        self.pub.publish(cmd)

    def destroy(self) -> None:
        self.node.destroy_node()


@pytest.fixture(scope='module')
def context():
    with private_context(DOMAIN) as ctx:
        yield ctx


def run_replay(ctx, bag: Path, stop_after: int | None = None, **params):
    """Run driver and stand-in to the driver's done_code; return (driver, controller)."""
    overrides = [Parameter('bag', value=str(bag)),
                 Parameter('wait_for', value=['stand_in_controller'])]
    overrides += [Parameter(k, value=v) for k, v in params.items()]
    executor = make_executor(context=ctx)
    controller = StandInController(ctx, stop_after)
    driver = BagReplayNode(context=ctx, parameter_overrides=overrides)
    executor.add_node(controller.node)
    executor.add_node(driver)
    deadline = time.monotonic() + WAIT_S
    try:
        while driver.done_code is None:
            assert time.monotonic() < deadline, f'replay did not end within {WAIT_S} s'
            controller.announce_when_matched()
            executor.spin_once(timeout_sec=0.01)
        # Let the readings already sent reach the controller (bounded).
        want = driver.wingbeats_published * 3
        while len(controller.records) < want and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.01)
    finally:
        executor.shutdown()
        driver.destroy_node()
        controller.destroy()
    return driver, controller


def test_replay_honours_the_driver_contract(context, tmp_path):
    bag = tmp_path / 'bag'
    write_bag(bag)
    driver, controller = run_replay(context, bag)
    assert driver.done_code == 0, driver.error
    assert driver.wingbeats_published == N_WINGBEATS
    # Lockstep: the last wingbeat's command was awaited too, so N commands 0 .. N-1.
    assert [c.wingbeat_index for c in driver.commands] == list(range(N_WINGBEATS))
    check_driver_contract(group_readings(controller.records), controller.commands,
                          clock_ns=controller.clock_ns)
    # The stand-in computes what was recorded: the commands agree exactly.
    assert driver.max_command_difference == 0.0
    # Readings are republished byte for byte: the roll estimates are the bag's.
    ocelli = [m for t, m in controller.records if t == topics.OCELLI]
    assert [m.roll for m in ocelli] == [roll_of(k) for k in range(-1, N_WINGBEATS - 1)]


def test_liveness_names_the_silent_topic(context, tmp_path):
    bag = tmp_path / 'bag'
    write_bag(bag)
    t0 = time.monotonic()
    driver, controller = run_replay(context, bag, stop_after=5, liveness_timeout_s=0.3)
    assert driver.done_code == EXIT_LIVENESS
    assert '/mfi/command' in driver.error and 'wingbeat_index 6' in driver.error
    assert driver.wingbeats_published == 7  # -1 .. 5, then silence
    assert time.monotonic() - t0 < WAIT_S
    # Whatever was delivered before the silence still honours the contract.
    check_driver_contract(group_readings(controller.records), controller.commands)


def test_bag_without_readings_is_a_configuration_error(context, tmp_path):
    with pytest.raises(ParameterError, match="'bag'"):
        BagReplayNode(context=context, parameter_overrides=[
            Parameter('bag', value=str(tmp_path / 'missing'))])


def _good_records(n: int = 5):
    """(topic, msg) records and commands of a correct n-wingbeat exchange."""
    records, commands = [], []
    for k in range(-1, n - 1):
        for name, t in ((topics.OCELLI, OcelliReading), (topics.COMPASS, CompassReading),
                        (topics.HALTERES, HalteresReading)):
            msg = t(wingbeat_index=k)
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_of(k), 10**9)
            records.append((name, msg))
        commands.append(KinematicCommand(wingbeat_index=k + 1, frequency_hz=FREQ_HZ))
    return records, commands


def test_contract_checker_catches_violations():
    records, commands = _good_records()
    check_driver_contract(group_readings(records), commands)
    # A missing reading, a duplicate, a gap in the stamps, a NaN, running ahead: each is caught.
    with pytest.raises(AssertionError, match='0 messages on mfi/sensors/compass'):
        check_driver_contract(group_readings(r for r in records
                                             if not (r[0] == topics.COMPASS
                                                     and r[1].wingbeat_index == 2)), commands)
    with pytest.raises(AssertionError, match='2 messages'):
        check_driver_contract(group_readings([*records, records[3]]), commands)
    # The start-up hello: identical repeats of wingbeat -1 are allowed, differing ones are not.
    check_driver_contract(group_readings([*records[:3], *records]), commands)
    records2, _ = _good_records()
    records2[0][1].header.frame_id = 'other'
    with pytest.raises(AssertionError, match='2 messages'):
        check_driver_contract(group_readings([records2[0], *records]), commands)
    late = [(t, m) for t, m in records]
    late[-1][1].header.stamp.nanosec += 1000
    with pytest.raises(AssertionError, match='stamp'):
        check_driver_contract(group_readings(late), commands)
    records, commands = _good_records()
    records[3][1].roll = float('nan')  # the ocelli reading of wingbeat 0
    with pytest.raises(AssertionError, match='non-finite'):
        check_driver_contract(group_readings(records), commands)
    records, commands = _good_records()
    with pytest.raises(AssertionError, match='ran ahead'):
        check_driver_contract(group_readings(records), commands[:2])
    with pytest.raises(AssertionError, match='consecutive from -1'):
        check_driver_contract(group_readings(records[3:]), commands)
