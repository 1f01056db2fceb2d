"""The mocap node in process: per plant wingbeat one MocapWingbeat bundle (also when no sample was
released), every released sample on mfi/mocap/pose and its velocity estimate on mfi/mocap/twist;
noise-free poses on the path itself, noisy ones equal to the core with the same seed; malformed,
non-finite and position-less plant messages rejected and counted, never a crash; a repeated plant
message answered with the cached bundle and no second copy of its samples."""

from __future__ import annotations

import array
import math

import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import PoseStamped, TwistStamped
from node_harness import matched, private_graph, spin_until
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message

from mfi_common import topics
from mfi_common.ros import conversions as conv
from mfi_common.ros import qos
from mfi_common.ros.params import ParameterError
from mfi_common.rotation import expm_so3, matrix_from_euler
from mfi_common.timing import NS_PER_S, WINGBEAT_FREQUENCY_HZ, wingbeat_end_ns
from mfi_msgs.msg import MocapWingbeat, PlantWingbeat
from mfi_sensors.mocap import Mocap, MocapConfig
from mfi_sensors.mocap_node import MocapNode
from mfi_sensors.suite import sensor_generator

pytestmark = pytest.mark.node

SEED = 5
STEPS = 100
N_WINGBEATS = 8
P0, V = np.array([0.1, -0.05, 0.2]), np.array([0.25, -0.1, 0.05])
R0, W = matrix_from_euler(0.2, -0.1, 0.4), np.array([1.0, -2.0, 0.5])


def _path(t):
    t = np.maximum(t, 0.0)  # the hold: the initial pose
    return P0 + np.outer(t, V), R0 @ expm_so3(np.outer(t, W))


def _wingbeat(k: int, with_position: bool = True) -> PlantWingbeat:
    start = -wingbeat_end_ns(0) if k < 0 else (wingbeat_end_ns(k - 1) if k else 0)
    end = 0 if k < 0 else wingbeat_end_ns(k)
    t = start / NS_PER_S + (end - start) / NS_PER_S * np.arange(1, STEPS + 1) / STEPS
    p, R = _path(t)
    msg = conv.plant_wingbeat_msg(k, end, WINGBEAT_FREQUENCY_HZ, start / NS_PER_S, t, R,
                                  np.broadcast_to(W, (STEPS, 3)), np.zeros(3), W)
    if with_position:
        msg.position = array.array('d', p.ravel().tolist())
        msg.velocity = array.array('d', np.broadcast_to(V, (STEPS, 3)).ravel().tolist())
    else:  # a source without translation (plant_wingbeat_msg fills the held origin otherwise)
        msg.position = array.array('d')
        msg.velocity = array.array('d')
    return msg


def _flight():
    return [_wingbeat(k) for k in range(-1, N_WINGBEATS)]


@pytest.fixture
def graph(request):
    overrides = [Parameter('seed', value=SEED)] + [
        Parameter(name, value=value) for name, value in getattr(request, 'param', {}).items()]
    with private_graph() as (ctx, executor):
        node = MocapNode(context=ctx, parameter_overrides=overrides)
        test = rclpy.create_node('mocap_test', context=ctx)
        got = {'pose': [], 'twist': [], 'bundle': [], 'latest': []}
        subs = [test.create_subscription(PoseStamped, topics.MOCAP_POSE, got['pose'].append,
                                         qos.MOCAP_QOS),
                test.create_subscription(TwistStamped, topics.MOCAP_TWIST, got['twist'].append,
                                         qos.MOCAP_QOS),
                # A paced controller's reader (latest only, best effort) matches the node too.
                test.create_subscription(PoseStamped, topics.MOCAP_POSE, got['latest'].append,
                                         qos.MOCAP_LATEST_QOS),
                test.create_subscription(MocapWingbeat, topics.MOCAP_WINGBEAT,
                                         got['bundle'].append, qos.WINGBEAT_QOS)]
        pub = test.create_publisher(PlantWingbeat, topics.PLANT_WINGBEAT, qos.WINGBEAT_QOS)
        executor.add_node(node)
        executor.add_node(test)
        spin_until(executor, matched(pub, *subs), 'endpoints')
        try:
            yield executor, node, pub, got
        finally:
            node.destroy_node()
            test.destroy_node()


def _send(executor, pub, got, msgs) -> None:
    for msg in msgs:
        n = len(got['bundle'])
        pub.publish(msg)
        spin_until(executor, lambda n=n: len(got['bundle']) > n, f'bundle {msg.wingbeat_index}')


def _pose(msg: PoseStamped):
    p, o = msg.pose.position, msg.pose.orientation
    return conv.time_ns(msg.header.stamp), [p.x, p.y, p.z], [o.x, o.y, o.z, o.w]


def _matrix(q):
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


QUIET = {'position_noise_m': 0.0, 'orientation_noise_rad': 0.0}


@pytest.mark.parametrize('graph', [QUIET], indirect=True)
def test_noise_free_poses_lie_on_the_path_and_twist_is_the_velocity(graph) -> None:
    executor, node, pub, got = graph
    _send(executor, pub, got, _flight())
    bundles = [conv.mocap_samples_from_msg(b) for b in got['bundle']]
    assert [b.index for b in bundles] == list(range(-1, N_WINGBEATS))
    counts = [len(b.t_s) for b in bundles]
    # 500 Hz, 4 ms latency: grid j released in wingbeat k when 2j + 4 ms falls in it.
    ends = [0] + [wingbeat_end_ns(k) for k in range(N_WINGBEATS)]
    expected = [sum(1 for j in range(100) if (ends[i - 1] if i else -1) < 2_000_000 * j
                    + 4_000_000 <= ends[i]) for i in range(len(ends))]
    assert counts == expected and counts[0] == 0  # the hold's bundle is empty, still published
    spin_until(executor, lambda: len(got['pose']) == sum(counts), 'the poses')
    spin_until(executor, lambda: len(got['twist']) == sum(counts) - 1, 'the twists')
    t_ns = np.array([_pose(m)[0] for m in got['pose']])
    np.testing.assert_array_equal(t_ns, 2_000_000 * np.arange(sum(counts)))
    p_true, R_true = _path(t_ns / NS_PER_S)
    np.testing.assert_allclose([_pose(m)[1] for m in got['pose']], p_true, atol=1e-12)
    np.testing.assert_allclose([_matrix(_pose(m)[2]) for m in got['pose']], R_true, atol=1e-12)
    assert {m.header.frame_id for m in got['pose'] + got['twist']} == {conv.FIXED_FRAME}
    lin = [[m.twist.linear.x, m.twist.linear.y, m.twist.linear.z] for m in got['twist']]
    np.testing.assert_allclose(lin, np.broadcast_to(V, (len(lin), 3)), atol=1e-10)
    ang = [[m.twist.angular.x, m.twist.angular.y, m.twist.angular.z] for m in got['twist']]
    assert not np.any(ang)
    np.testing.assert_allclose(bundles[-1].velocity, V, atol=1e-10)
    assert bundles[-1].velocity_valid and not bundles[0].velocity_valid  # no sample by then
    spin_until(executor, lambda: len(got['latest']) > 0, 'a pose for the latest-only reader')
    assert node.published == N_WINGBEATS + 1 and node.rejected == 0


def test_noisy_samples_equal_the_core_with_the_same_seed(graph) -> None:
    executor, _, pub, got = graph
    flight = _flight()
    _send(executor, pub, got, flight)
    core = Mocap(MocapConfig(), sensor_generator(SEED, 'mocap'))
    want_t, want_p = [], []
    for msg, bundle in zip(flight, got['bundle'], strict=True):
        s = conv.pose_samples_from_msg(msg)
        r = core.step(s.start_ns, s.end_ns, s.t_s, s.position, s.R)
        b = conv.mocap_samples_from_msg(bundle)
        np.testing.assert_array_equal(b.t_s, r.t_ns / NS_PER_S)
        np.testing.assert_array_equal(b.position, r.position)
        np.testing.assert_allclose(b.velocity, r.last_velocity, rtol=0, atol=0)
        want_t += r.t_ns.tolist()
        want_p += r.position.tolist()
    spin_until(executor, lambda: len(got['pose']) == len(want_t), 'the poses')
    assert [_pose(m)[0] for m in got['pose']] == want_t
    np.testing.assert_array_equal([_pose(m)[1] for m in got['pose']], want_p)
    err = np.array(want_p) - _path(np.array(want_t) / NS_PER_S)[0]
    assert 0 < np.abs(err).max() < 10 * MocapConfig().position_noise_m


@pytest.mark.parametrize('graph', [{**QUIET, 'latency_s': 0.015}], indirect=True)
def test_a_long_latency_gives_empty_bundles_first(graph) -> None:
    executor, _, pub, got = graph
    _send(executor, pub, got, _flight())
    counts = [b.num_samples for b in got['bundle']]
    # t = 0 is released at 15 ms, in wingbeat 2 (13.3 ms, 20 ms].
    assert counts[:3] == [0, 0, 0] and counts[3] > 0


def test_repeated_wingbeat_gets_the_cached_bundle_without_new_samples(graph) -> None:
    executor, node, pub, got = graph
    flight = _flight()
    _send(executor, pub, got, flight[:3])
    spin_until(executor, lambda: len(got['pose']) == node.samples, 'the poses')
    poses = len(got['pose'])
    _send(executor, pub, got, [flight[2]])
    assert got['bundle'][-1] == got['bundle'][-2] and node.published == 3
    _send(executor, pub, got, flight[3:4])  # the flight goes on where it was
    spin_until(executor, lambda: len(got['pose']) == node.samples, 'the next poses')
    assert len(got['pose']) > poses
    assert len({_pose(m)[0] for m in got['pose']}) == len(got['pose'])  # no sample twice


def test_a_new_hold_starts_a_new_flight(graph) -> None:
    executor, node, pub, got = graph
    flight = _flight()
    _send(executor, pub, got, flight[:4])
    first = [list(b.sample_time_s) for b in got['bundle']]
    _send(executor, pub, got, flight[:4])  # after the plant's reset: time starts again
    assert [list(b.sample_time_s) for b in got['bundle'][4:]] == first
    assert node.rejected == 0


def _malformed():
    nan = _wingbeat(0)
    p = list(nan.position)
    p[7] = math.nan
    nan.position = array.array('d', p)
    short = _wingbeat(0)
    short.position = array.array('d', list(short.position)[:-3])
    bad_rotation = _wingbeat(0)
    r = list(bad_rotation.rotation)
    r[4] = math.inf
    bad_rotation.rotation = array.array('d', r)
    data = serialize_message(_wingbeat(0))  # garbled bytes: the node's subscription is raw
    return [nan, short, bad_rotation, PlantWingbeat(), data[:len(data) // 3],
            b'\x00\x00' + data[2:]]


def test_malformed_and_position_less_messages_are_rejected_and_counted(graph) -> None:
    executor, node, pub, got = graph
    bad = _malformed()
    for msg in bad:
        pub.publish(msg)
    spin_until(executor, lambda: node.rejected == len(bad), 'the rejections')
    assert node.no_position == 0
    pub.publish(_wingbeat(0, with_position=False))  # the attitude-only plant of today
    spin_until(executor, lambda: node.no_position == 1, 'the position-less rejection')
    assert node.rejected == len(bad) + 1 and not got['bundle'] and not got['pose']
    _send(executor, pub, got, _flight()[:2])  # still alive and tracking
    assert got['bundle'][-1].wingbeat_index == 0


@pytest.mark.parametrize('name,value,words', [
    ('rate_hz', 0.5, ['rate_hz', '[1, 10000]']),
    ('latency_s', -0.001, ['latency_s', '[0, 1]']),
    ('dropout.probability', 1.0, ['dropout.probability', '0.99']),
    ('dropout.burst_length', 0, ['dropout.burst_length', '[1']),
    ('velocity_cutoff_hz', 0.0, ['velocity_cutoff_hz']),
])
def test_invalid_parameters(name, value, words) -> None:
    with private_graph() as (ctx, _):
        with pytest.raises(ParameterError) as err:
            MocapNode(context=ctx, parameter_overrides=[Parameter(name, value=value)])
        for word in words:
            assert word in str(err.value), str(err.value)


def test_the_plants_liveness_watch_names_a_silent_mocap() -> None:
    """A mocap that never answers (a node named mocap with the bundle's publisher, silent: the
    attitude plant now publishes its held position, so the real node would answer): with the
    mocap's bundle among the plant's watch topics (as the launcher sets it when the graph has the
    mocap), a run whose loop stalls ends naming mfi/mocap/wingbeat, and only it."""
    from mfi_sensors.compass_node import CompassNode
    from mfi_sensors.halteres_node import HalteresNode
    from mfi_sensors.ocelli_node import OcelliNode
    from mfi_sim.plant_node import EXIT_LIVENESS, PlantNode

    with private_graph() as (ctx, executor):
        plant = PlantNode(context=ctx, parameter_overrides=[
            Parameter('liveness_timeout_s', value=1.0),
            Parameter('watch_topics', value=list(topics.ANSWER_TOPICS))])
        reasons: list[str] = []
        fail = plant._fail
        plant._fail = lambda reason: (reasons.append(reason), fail(reason))
        silent = rclpy.create_node('mocap', context=ctx)
        silent.create_publisher(MocapWingbeat, topics.MOCAP_WINGBEAT, qos.WINGBEAT_QOS)
        silent.create_subscription(PlantWingbeat, topics.PLANT_WINGBEAT, lambda m: None,
                                   qos.WINGBEAT_QOS)
        nodes = [plant, silent] + [
            cls(context=ctx) for cls in (OcelliNode, CompassNode, HalteresNode)]
        for node in nodes:
            executor.add_node(node)
        try:
            spin_until(executor, lambda: plant.done_code is not None, 'the liveness verdict')
            assert plant.done_code == EXIT_LIVENESS
            assert len(reasons) == 1
            assert 'silent topic(s): mfi/mocap/wingbeat (published by /mocap)' in reasons[0]
        finally:
            for node in nodes:
                node.destroy_node()


def test_pose_and_bundle_readers_round_trip_and_reject_bad_messages() -> None:
    """conversions: what the position controller reads, checked like every other message."""
    R = matrix_from_euler(0.3, -0.2, 2.5)
    t_ns, pos, q = conv.pose_from_msg(conv.mocap_pose_msg(123_456_789, [1.0, -2.0, 0.5], R))
    assert t_ns == 123_456_789 and pos.tolist() == [1.0, -2.0, 0.5]
    np.testing.assert_allclose(_matrix(q), R, atol=1e-12)
    bad = conv.mocap_pose_msg(0, [0.0, 0.0, 0.0], R)
    bad.pose.orientation.w = 2.0
    with pytest.raises(conv.MessageError, match='unit quaternion'):
        conv.pose_from_msg(bad)
    bad.pose.orientation.w, bad.pose.position.y = 1.0, math.nan
    with pytest.raises(conv.MessageError, match='non-finite'):
        conv.pose_from_msg(bad)
    rots = np.stack([R, R.T])
    msg = conv.mocap_wingbeat_msg(4, 33_333_333, [30_000_000, 32_000_000],
                                  np.array([[1.0, 2, 3], [4, 5, 6]]), rots, [0.1, 0.2, 0.3],
                                  True, 1)
    b = conv.mocap_samples_from_msg(msg)
    assert (b.index, b.end_ns, b.dropped, b.velocity_valid) == (4, 33_333_333, 1, True)
    np.testing.assert_array_equal(b.t_s, [0.03, 0.032])
    np.testing.assert_allclose([_matrix(x) for x in b.orientation], rots, atol=1e-12)
    empty = conv.mocap_samples_from_msg(conv.mocap_wingbeat_msg(
        -1, 0, [], np.empty((0, 3)), np.empty((0, 3, 3)), np.zeros(3), False, 0))
    assert empty.position.shape == (0, 3) and empty.orientation.shape == (0, 4)
    msg.position = array.array('d', list(msg.position)[:-1])
    with pytest.raises(conv.MessageError, match='sizes inconsistent'):
        conv.mocap_samples_from_msg(msg)
