"""Recorder node: sim-time stamps, QoS metadata, our types in the bag, the ready heartbeat, and
what survives Ctrl-C, SIGTERM and SIGKILL (the recorder as a `ros2 run` subprocess).

Every wait is bounded and spins the executor; nothing sleeps.
"""

from __future__ import annotations

import os
import signal
import subprocess
import warnings
from pathlib import Path

import pytest
import rclpy
from node_harness import private_context, spin_until
from rclpy.parameter import Parameter
from ros_isolation import default_sigint, isolated_env, unique_domain_id
from rosbags.interfaces import QosDurability, QosHistory, QosReliability
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from mfi_bringup.node_params import FREE_SPACE_MARGIN_BYTES
from mfi_bringup.recorder_node import EXIT_OVER_BUDGET, RecorderNode
from mfi_common import bags, topics
from mfi_common.ros import qos
from mfi_common.ros.params import ParameterError
from mfi_common.ros.runner import make_executor
from mfi_common.timing import NS_PER_S, WINGBEAT_FREQUENCY_HZ
from mfi_msgs.msg import Heartbeat, OcelliReading

pytestmark = pytest.mark.node

#: Bound on every wait [s]: localhost discovery and a child's start take well under this.
WAIT_S = 20.0
#: Wingbeat period [ns] at the nominal frequency, rounded as a plant stamping k T would.
PERIOD_NS = round(NS_PER_S / WINGBEAT_FREQUENCY_HZ)
#: Recorder segment length used here [s]: 0.1 s = 15 wingbeats, so a short run spans segments.
FLUSH_PERIOD_S = 0.1
FLUSH_PERIOD_NS = round(FLUSH_PERIOD_S * 1e9)
#: Wingbeats published per run: k = -1 .. N_WINGBEATS - 2, about 0.53 s of sim time (6 segments).
N_WINGBEATS = 80
#: What a segment file of two topics holds beyond its messages (definitions, index, summary),
#: twice: the two segments a BagWriter keeps open [bytes].
SEGMENT_OVERHEAD_BYTES = 16_000

DOMAIN = unique_domain_id()
os.environ['ROS_DOMAIN_ID'] = str(DOMAIN)
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope='module')
def context():
    with private_context(DOMAIN) as ctx:
        yield ctx


@pytest.fixture
def ros(context):
    """A fresh executor and source node per test (no stale events of destroyed entities)."""
    executor = make_executor(context=context)
    node = rclpy.create_node('recorder_test_source', context=context)
    executor.add_node(node)
    try:
        yield context, executor, node
    finally:
        executor.shutdown()
        node.destroy_node()




def stamp_of(k: int) -> int:
    """Sim time [ns] at the end of wingbeat k (wingbeat -1, the hold, ends at 0)."""
    return (k + 1) * PERIOD_NS


def ocelli(k: int) -> OcelliReading:
    msg = OcelliReading()
    ns = stamp_of(k)
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 1_000_000_000)
    msg.header.frame_id = 'body'
    msg.wingbeat_index = k
    msg.roll = 0.001 * k
    return msg


def clock(k: int) -> Clock:
    msg = Clock()
    msg.clock.sec, msg.clock.nanosec = divmod(stamp_of(k), 1_000_000_000)
    return msg


class Source:
    """Publishers of /clock and ocelli readings plus a listener for the recorder's heartbeat."""

    def __init__(self, node) -> None:
        self.node = node
        # Keep-all reliable, as CLOCK_QOS: the recorder's keep-all reliable subscription gets all.
        self.clock = node.create_publisher(Clock, topics.CLOCK, qos.WINGBEAT_QOS)
        self.ocelli = node.create_publisher(OcelliReading, topics.OCELLI, qos.WINGBEAT_QOS)
        self.beats: list[Heartbeat] = []
        self.ready_sub = node.create_subscription(Heartbeat, topics.READY, self.beats.append,
                                                  qos.READY_QOS)

    def recorder_ready(self) -> bool:
        return (any(b.ready and b.node_name == '/recorder' for b in self.beats)
                and self.clock.get_subscription_count() > 0
                and self.ocelli.get_subscription_count() > 0)

    def publish(self, n: int, with_clock: bool = True) -> None:
        for k in range(-1, n - 1):
            if with_clock:
                self.clock.publish(clock(k))
            self.ocelli.publish(ocelli(k))

    def close(self) -> None:
        for entity in (self.clock, self.ocelli):
            self.node.destroy_publisher(entity)
        self.node.destroy_subscription(self.ready_sub)


def test_in_process_recording_stamps_qos_types(ros, tmp_path):
    ctx, executor, node = ros
    out = tmp_path / 'bag'
    extra = '/recorder_test/text'
    recorder = RecorderNode(context=ctx, parameter_overrides=[
        Parameter('output', value=str(out)),
        Parameter('topics', value=[topics.CLOCK, topics.OCELLI, f'{extra}:std_msgs/msg/String']),
        Parameter('optional_topics', value=[extra]),
    ])
    executor.add_node(recorder)
    source = Source(node)
    text = node.create_publisher(String, extra, qos.WINGBEAT_QOS)
    try:
        spin_until(executor, source.recorder_ready, 'the recorder heartbeat (ready)')
        assert recorder.is_ready()
        source.publish(N_WINGBEATS)
        # A header-less message gets the latest /clock time once /clock has been received.
        spin_until(executor, lambda: recorder.bag.counts()['/clock'] == N_WINGBEATS, '/clock')
        spin_until(executor, lambda: text.get_subscription_count() > 0, 'text matched')
        text.publish(String(data='after the last clock'))
        spin_until(executor, lambda: recorder.bag.counts() == {
            '/clock': N_WINGBEATS, '/mfi/sensors/ocelli': N_WINGBEATS, extra: 1}, 'counts')
    finally:
        executor.remove_node(recorder)
        recorder.close()
        recorder.destroy_node()
        node.destroy_publisher(text)
        source.close()

    data = bags.read_messages(out)
    oc = data['/mfi/sensors/ocelli']
    assert [m.wingbeat_index for _, m in oc] == list(range(-1, N_WINGBEATS - 1))
    # Bag timestamp = header stamp (sim time), not the receive time.
    assert [t for t, _ in oc] == [stamp_of(k) for k in range(-1, N_WINGBEATS - 1)]
    assert [t for t, _ in data['/clock']] == [t for t, _ in oc]
    assert data[extra][0][0] == stamp_of(N_WINGBEATS - 2)
    # Segments of FLUSH_PERIOD_S default are 1 s: all of this fits one segment.
    reader = bags.open_reader(out)
    try:
        conns = {c.topic: c for c in reader.connections}
        wing = conns['/mfi/sensors/ocelli']
        assert wing.msgdef.data and 'wingbeat_index' in wing.msgdef.data  # our type, registered
        (offered,) = wing.ext.offered_qos_profiles
        assert offered.reliability == QosReliability.RELIABLE
        assert offered.history == QosHistory.KEEP_ALL
        assert offered.durability == QosDurability.VOLATILE
        (clock_qos,) = conns['/clock'].ext.offered_qos_profiles
        assert clock_qos.history == QosHistory.KEEP_ALL  # CLOCK_QOS, as offered by the source
    finally:
        reader.close()


def test_unknown_recorded_type_is_a_configuration_error(ros, tmp_path):
    ctx, _, _ = ros
    with pytest.raises(ParameterError, match=r"'topics': /x: type 'no_such_pkg/msg/Foo': no "
                                             r"interface definition"):
        RecorderNode(context=ctx, parameter_overrides=[
            Parameter('output', value=str(tmp_path / 'bag')),
            Parameter('topics', value=[topics.CLOCK, '/x:no_such_pkg/msg/Foo'])])
    assert not (tmp_path / 'bag').exists()


def test_existing_output_is_a_configuration_error(ros, tmp_path):
    ctx, _, _ = ros
    with pytest.raises(ParameterError, match=r"'output'.*exists"):
        RecorderNode(context=ctx, parameter_overrides=[Parameter('output', value=str(tmp_path))])
    with pytest.raises(ParameterError, match="'storage'"):
        RecorderNode(context=ctx, parameter_overrides=[
            Parameter('output', value=str(tmp_path / 'new')), Parameter('storage', value='zip')])
    assert not (tmp_path / 'new').exists()


def start_recorder(out: Path, storage: str) -> subprocess.Popen:
    cmd = [str(ROOT / 'scripts' / 'ros2'), 'run', 'mfi_bringup', 'recorder_node', '--ros-args',
           '-p', f'output:={out}', '-p', f'storage:={storage}',
           '-p', f'topics:=[{topics.CLOCK}, {topics.OCELLI}]',
           '-p', f'flush_period_s:={FLUSH_PERIOD_S}', '-p', 'flush_wall_period_s:=0.0']
    return subprocess.Popen(cmd, env=isolated_env(DOMAIN), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, preexec_fn=default_sigint)


def run_and_stop(ros, out: Path, storage: str, sig: int, until=None,
                 with_clock: bool = True) -> tuple[int, str]:
    """Start a recorder, publish N_WINGBEATS, wait (`until`), send `sig`; return (status, log)."""
    _, executor, node = ros
    proc = start_recorder(out, storage)
    source = Source(node)
    try:
        spin_until(executor, source.recorder_ready, 'the recorder subprocess to be ready')
        source.publish(N_WINGBEATS, with_clock)
        if until is None:
            # Reliable: every sample acknowledged = in the recorder's reader queue. (Fast DDS
            # acknowledges on its heartbeat period, so this takes up to about 3 s.)
            for pub in (source.ocelli, source.clock):
                assert pub.wait_for_all_acked(rclpy.duration.Duration(seconds=WAIT_S))
        else:
            spin_until(executor, until, 'the recorder to flush')
        proc.send_signal(sig)
        status = proc.wait(timeout=WAIT_S)
    finally:
        source.close()
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=WAIT_S)
    return status, proc.stdout.read()


@pytest.mark.parametrize(('storage', 'sig'), [('sqlite3', signal.SIGTERM),
                                               ('mcap', signal.SIGINT)])
def test_sigterm_and_ctrl_c_keep_every_message(ros, tmp_path, storage, sig):
    out = tmp_path / 'bag'
    status, log = run_and_stop(ros, out, storage, sig)
    assert status == 0, log
    summary = bags.bag_summary(out)
    assert summary.storage_id == storage, log
    counts = {t.name: t.count for t in summary.topics}
    assert counts == {'/clock': N_WINGBEATS, '/mfi/sensors/ocelli': N_WINGBEATS}, log
    oc = bags.read_messages(out, ['/mfi/sensors/ocelli'])['/mfi/sensors/ocelli']
    assert [m.wingbeat_index for _, m in oc] == list(range(-1, N_WINGBEATS - 1))
    assert 'closed' in log


def test_sigkill_keeps_every_wingbeat_up_to_the_last_flush(ros, tmp_path):
    out = tmp_path / 'bag'
    last_grid = stamp_of(N_WINGBEATS - 2) // FLUSH_PERIOD_NS
    # Closed when the last message is written: every period up to last_grid - 2 (one period of
    # grace stays open for late topics). One topic here, so the arrival order is the stamp order.
    expected_k = [k for k in range(-1, N_WINGBEATS - 1)
                  if stamp_of(k) // FLUSH_PERIOD_NS <= last_grid - 2]

    def flushed() -> bool:
        try:
            return bags.bag_summary(out).message_count == len(expected_k)
        except bags.BagError:
            return False

    status, log = run_and_stop(ros, out, 'mcap', signal.SIGKILL, until=flushed,
                               with_clock=False)
    assert status == -signal.SIGKILL, log
    summary = bags.bag_summary(out)  # the bag opens as it is, no repair step
    assert len(summary.files) == last_grid - 1
    data = bags.read_messages(out)
    assert [m.wingbeat_index for _, m in data['/mfi/sensors/ocelli']] == expected_k
    assert data['/clock'] == []
    # Reach: lost at most the two open periods of wingbeats.
    lost = N_WINGBEATS - len(expected_k)
    assert 0 < lost <= 2 * FLUSH_PERIOD_NS // PERIOD_NS + 1


def test_size_budget_closes_the_bag_and_stops_with_one_line(ros, tmp_path):
    """At size_budget_bytes the recorder closes the bag (readable, every message written so far)
    and ends with EXIT_OVER_BUDGET; the bag ends within two segments' definitions and summaries
    of the budget."""
    ctx, executor, node = ros
    out = tmp_path / 'bag'
    budget = 60_000
    recorder = RecorderNode(context=ctx, parameter_overrides=[
        Parameter('output', value=str(out)),
        Parameter('topics', value=[topics.CLOCK, topics.OCELLI]),
        Parameter('flush_period_s', value=FLUSH_PERIOD_S),
        Parameter('size_budget_bytes', value=budget),
    ])
    executor.add_node(recorder)
    source = Source(node)
    try:
        spin_until(executor, source.recorder_ready, 'the recorder heartbeat (ready)')
        source.publish(2000)
        spin_until(executor, lambda: recorder.done_code is not None, 'the budget stop')
    finally:
        executor.remove_node(recorder)
        recorder.close()
        recorder.destroy_node()
        source.close()
    assert recorder.done_code == EXIT_OVER_BUDGET and recorder.bag is None
    with warnings.catch_warnings():
        warnings.simplefilter('error')  # readable as it is: no repair
        summary = bags.bag_summary(out)
    assert 0 < summary.message_count < 2 * 2000
    size = sum(p.stat().st_size for p in out.iterdir())
    assert abs(size - budget) < SEGMENT_OVERHEAD_BYTES


def test_no_room_for_a_bag_is_a_configuration_error(ros, tmp_path, monkeypatch):
    ctx, _, _ = ros
    monkeypatch.setattr(bags, 'free_bytes', lambda path: FREE_SPACE_MARGIN_BYTES // 2)
    with pytest.raises(ParameterError) as err:
        RecorderNode(context=ctx, parameter_overrides=[Parameter('output',
                                                                 value=str(tmp_path / 'b'))])
    assert "'output'" in str(err.value) and 'free' in str(err.value)
    assert not (tmp_path / 'b').exists()
    # Less free than the budget: the budget is capped at the free space less the margin.
    monkeypatch.setattr(bags, 'free_bytes', lambda path: FREE_SPACE_MARGIN_BYTES + 10**6)
    recorder = RecorderNode(context=ctx, parameter_overrides=[
        Parameter('output', value=str(tmp_path / 'c'))])
    try:
        assert recorder.budget_bytes == 10**6
        assert 'free space' in recorder.budget_text
    finally:
        recorder.close()
        recorder.destroy_node()
