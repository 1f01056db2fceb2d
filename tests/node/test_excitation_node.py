"""The excitation node (the stand-in controller) in process: the readings of wingbeat k, arriving
in any order across the three sensor topics, yield the command for wingbeat k+1 from the seeded
random process; a non-finite reading is rejected and counted."""

from __future__ import annotations

import contextlib
import math

import numpy as np
import pytest
import rclpy
from node_harness import matched, private_graph, spin_until
from rclpy.parameter import Parameter

from mfi_common import topics
from mfi_common.ros import conversions as conv
from mfi_common.ros import qos
from mfi_common.ros.params import ParameterError
from mfi_common.timing import wingbeat_end_ns
from mfi_control.excitation import ExcitationConfig, RandomExcitation
from mfi_control.excitation_node import ExcitationNode
from mfi_msgs.msg import CompassReading, HalteresReading, KinematicCommand, OcelliReading

pytestmark = pytest.mark.node

SEED = 5
AMPLITUDE = [0.3, 0.2, 0.1]


@contextlib.contextmanager
def _excitation_graph(overrides: list[Parameter]):
    """An excitation node with `overrides`, a test node publishing the three readings and
    recording the commands, matched: (executor, node, publishers by topic, commands)."""
    with private_graph() as (ctx, executor):
        node = ExcitationNode(context=ctx, parameter_overrides=overrides)
        test = rclpy.create_node('excitation_test', context=ctx)
        commands = []
        sub = test.create_subscription(KinematicCommand, topics.COMMAND, commands.append,
                                       qos.WINGBEAT_QOS)
        pubs = {t: test.create_publisher(c, t, qos.WINGBEAT_QOS) for t, c in (
            (topics.OCELLI, OcelliReading), (topics.COMPASS, CompassReading),
            (topics.HALTERES, HalteresReading))}
        executor.add_node(node)
        executor.add_node(test)
        spin_until(executor, matched(sub, *pubs.values()), 'endpoints')
        try:
            yield executor, node, pubs, commands
        finally:
            node.destroy_node()
            test.destroy_node()


@pytest.fixture
def graph():
    with _excitation_graph([Parameter('seed', value=SEED),
                            Parameter('amplitude', value=AMPLITUDE)]) as g:
        yield g


def _readings(k: int, value: float = 0.0) -> dict:
    end = wingbeat_end_ns(k)
    return {topics.OCELLI: conv.ocelli_msg(k, end, [1, 1, 1, 1], [0, 0], [value, 0.0]),
            topics.COMPASS: conv.compass_msg(k, end, 0.0, 0.0),
            topics.HALTERES: conv.halteres_msg(k, end, [0, 0, 0], [0, 0, 0])}


def test_commands_follow_the_seeded_process_in_any_arrival_order(graph) -> None:
    executor, _, pubs, commands = graph
    expected = RandomExcitation(ExcitationConfig(amplitude=tuple(AMPLITUDE), seed=SEED))
    order = [topics.HALTERES, topics.OCELLI, topics.COMPASS]
    msgs = [_readings(k) for k in range(-1, 6)]
    # Wingbeat k+1's ocelli reading arrives before wingbeat k's compass reading.
    for k, (now, nxt) in enumerate(zip(msgs, [*msgs[1:], None], strict=True), start=-1):
        for topic in order[:2]:
            pubs[topic].publish(now[topic])
        if nxt is not None:
            pubs[topics.OCELLI].publish(nxt[topics.OCELLI])
        pubs[order[2]].publish(now[order[2]])
        spin_until(executor, lambda k=k: len(commands) == k + 2, f'command {k + 1}')
    for k, cmd in enumerate(commands):
        assert cmd.wingbeat_index == k
        np.testing.assert_array_equal([cmd.gamma, cmd.alpha_l, cmd.alpha_r],
                                      expected.command_for(k))
        assert np.all(np.abs([cmd.gamma, cmd.alpha_l, cmd.alpha_r]) <= np.array(AMPLITUDE))


def test_non_finite_reading_is_rejected_and_counted(graph) -> None:
    executor, node, pubs, commands = graph
    for topic, msg in _readings(-1, value=math.nan).items():
        pubs[topic].publish(msg)
    spin_until(executor, lambda: node.sync.rejected == 1, 'the rejection')
    assert not commands
    for topic, msg in _readings(0).items():
        pubs[topic].publish(msg)
    spin_until(executor, lambda: len(commands) == 1, 'a command after the rejection')


def test_schedule_needs_rows_of_four() -> None:
    with private_graph() as (ctx, _), pytest.raises(ParameterError, match='schedule'):
        ExcitationNode(context=ctx, parameter_overrides=[
            Parameter('kind', value='schedule'),
            Parameter('schedule', value=[0.0, 0.1, 0.2])])


def test_each_flight_flies_its_own_schedule_and_no_reading_crosses_flights() -> None:
    """schedule_flights: flight n (the wingbeat index going back on the sensor topics, a plant
    reset) draws from the n-th schedule; an incomplete set of flight 0 (wingbeat 1 without its
    ocelli reading) is not completed by flight 1's ocelli reading of wingbeat 1."""
    rows = [[0.0, 0.1, 0.0, 0.0, 2.0, 0.2, 0.0, 0.0], [0.0, -0.3, 0.1, 0.1]]
    with _excitation_graph([
            Parameter('kind', value='schedule'),
            Parameter('schedule', value=[v for r in rows for v in r]),
            Parameter('schedule_flights', value=[len(r) // 4 for r in rows])]) as (
            executor, node, pubs, commands):

        def send(k: int, skip: tuple[str, ...] = ()) -> None:
            for topic, msg in _readings(k).items():
                if topic not in skip:
                    pubs[topic].publish(msg)

        for k in range(-1, 3):  # flight 0; wingbeat 1 without its ocelli reading
            send(k, (topics.OCELLI,) if k == 1 else ())
        spin_until(executor, lambda: len(commands) == 3, 'flight 0: commands 0, 1, 3')
        send(-1)  # flight 1: the hold after the reset
        spin_until(executor, lambda: len(commands) == 4, 'flight 1: command 0')
        send(1, (topics.COMPASS, topics.HALTERES))  # mixed with flight 0's: a command 2
        send(4)
        spin_until(executor, lambda: len(commands) == 5, 'flight 1: command 5')
    got = [(c.wingbeat_index, round(c.gamma, 6)) for c in commands]
    assert got == [(0, 0.1), (1, 0.1), (3, 0.2), (0, -0.3), (5, -0.3)]
    assert node.sync.flight == 1
