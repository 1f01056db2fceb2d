"""LQR controller node in process on a private Context (issue 7, items 1 and 6).

The truth topics are never published: a test publisher plays the three sensors, the node must
answer each complete set of wingbeat k with the command of wingbeat k + 1 equal to the saturated
LQR law computed here independently with control.dlqr. Bad model files fail at start with a clear
error; a non-finite setpoint is rejected and the last valid one kept. Every wait is bounded.
"""

from __future__ import annotations

import contextlib
import os
import re
import subprocess
from pathlib import Path

import control
import numpy as np
import pytest
import rclpy
import yaml
from node_harness import private_context, spin_until
from paper import PAPER_Q, PAPER_R
from rclpy.parameter import Parameter
from ros_isolation import isolated_env, unique_domain_id

from mfi_common import topics
from mfi_common.param_spec import ParameterError
from mfi_common.ros import qos
from mfi_common.ros.runner import make_executor
from mfi_common.timing import wingbeat_period_s
from mfi_control.controller_node import ControllerNode
from mfi_control.errors import ModelFileError, ModelPeriodError, UncontrollableError
from mfi_control.lqr import DEFAULT_Q_DIAG, DEFAULT_R_DIAG
from mfi_msgs.msg import (
    AttitudeSetpoint,
    CompassReading,
    HalteresReading,
    KinematicCommand,
    OcelliReading,
)

pytestmark = pytest.mark.node

#: Bound on every wait [s] (in-process discovery takes well under a second).
#: Wingbeat period [s] at the nominal frequency.
PERIOD_S = wingbeat_period_s()
DOMAIN = unique_domain_id()
os.environ['ROS_DOMAIN_ID'] = str(DOMAIN)
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
ROOT = Path(__file__).resolve().parents[2]
#: Bound on a controller process that must stop at start [s] (it never spins).
START_FAILURE_TIMEOUT_S = 120.0


def model_dict(A: np.ndarray, B: np.ndarray, period_s: float = PERIOD_S) -> dict:
    return {
        'format': 'mfi_lti_model', 'format_version': 1, 'wingbeat_period_s': period_s,
        'state_names': ['roll', 'pitch', 'yaw', 'w_x', 'w_y', 'w_z'],
        'state_units': ['rad', 'rad', 'rad', 'rad/s', 'rad/s', 'rad/s'],
        'input_names': ['gamma', 'alpha_l', 'alpha_r'],
        'A': np.asarray(A).tolist(), 'B': np.asarray(B).tolist(), 'provenance': {'source': 'test'},
        'fit_statistics': {},
    }


def structured_model() -> tuple[np.ndarray, np.ndarray]:
    """The paper's structure: A = [[I, T I], [0, I]], B = [[0], [B22]] with a decoupled B22."""
    A = np.eye(6)
    A[:3, 3:] = PERIOD_S * np.eye(3)
    B = np.zeros((6, 3))
    B[3:] = [[-33.5, 0.0, 0.0], [0.0, -2.6, -2.6], [0.0, 22.0, -22.0]]
    return A, B


def write_model(path: Path, A, B, period_s: float = PERIOD_S) -> Path:
    path.write_text(yaml.safe_dump(model_dict(A, B, period_s)))
    return path


@pytest.fixture(scope='module')
def context():
    with private_context(DOMAIN) as ctx:
        yield ctx


def make_controller(context, model: Path, **params) -> ControllerNode:
    overrides = [Parameter('model_file', value=str(model))]
    overrides += [Parameter(k, value=v) for k, v in params.items()]
    return ControllerNode(context=context, parameter_overrides=overrides)




def readings(k: int, y: np.ndarray):
    stamp = rclpy.time.Time(nanoseconds=round((k + 1) * PERIOD_S * 1e9)).to_msg()
    o, c, h = OcelliReading(), CompassReading(), HalteresReading()
    for m in (o, c, h):
        m.header.stamp = stamp
        m.header.frame_id = 'base_link'
        m.wingbeat_index = k
    o.roll, o.pitch = float(y[0]), float(y[1])
    o.intensity = [0.9, 0.9, 0.9, 0.9]
    c.yaw = float(y[2])
    h.angular_velocity.x, h.angular_velocity.y, h.angular_velocity.z = map(float, y[3:])
    return o, c, h


@contextlib.contextmanager
def sensor_rig(context, model: Path, peer_name: str, **params):
    """The controller node, a peer publishing the three readings and recording the commands,
    one executor, discovery done: yields (executor, node, reading publishers, commands)."""
    node = make_controller(context, model, **params)
    executor = make_executor(context=context)
    peer = rclpy.create_node(peer_name, context=context)
    executor.add_node(node)
    executor.add_node(peer)
    got: list[KinematicCommand] = []
    try:
        peer.create_subscription(KinematicCommand, topics.COMMAND, got.append, qos.WINGBEAT_QOS)
        pubs = [peer.create_publisher(cls, t, qos.WINGBEAT_QOS) for cls, t in (
            (OcelliReading, topics.OCELLI), (CompassReading, topics.COMPASS),
            (HalteresReading, topics.HALTERES))]
        spin_until(executor, lambda: all(p.get_subscription_count() > 0 for p in pubs)
                   and node.pub.get_subscription_count() > 0, 'discovery')
        yield executor, node, pubs, got
    finally:
        executor.shutdown()
        peer.destroy_node()
        node.destroy_node()


def test_commands_follow_the_lqr_law_from_sensor_readings_only(context, tmp_path):
    A, B = structured_model()
    with sensor_rig(context, write_model(tmp_path / 'm.yaml', A, B),
                    'controller_test_peer') as (executor, node, pubs, got):
        # The node listens to the sensors and the setpoint only, never to ground truth.
        subscribed = {s.topic_name.lstrip('/') for s in node.subscriptions}
        for truth in (topics.TRUTH, topics.TRUTH_POSE, topics.TRUTH_TWIST, topics.PLANT_WINGBEAT):
            assert truth.lstrip('/') not in subscribed
        K, _, _ = control.dlqr(A, B, PAPER_Q, PAPER_R)
        rng = np.random.default_rng(3)
        ys = rng.uniform(-0.3, 0.3, (5, 6))
        ys[4, :3] = (0.2, -0.1, 3.0)  # yaw error beyond pi: wrapped, and the alphas saturate
        for k, y in enumerate(ys):
            # Sensors arrive in any order: compass first, ocelli last.
            o, c, h = readings(k, y)
            for pub, msg in ((pubs[1], c), (pubs[2], h), (pubs[0], o)):
                pub.publish(msg)
            spin_until(executor, lambda n=k: len(got) > n, f'command for wingbeat {k + 1}')
        for k, y in enumerate(ys):
            e = y.copy()
            e[2] = np.pi - np.mod(np.pi - e[2], 2 * np.pi)
            expected = np.clip(-K @ e, -1.0, 1.0)
            msg = got[k]
            assert msg.wingbeat_index == k + 1
            np.testing.assert_allclose([msg.gamma, msg.alpha_l, msg.alpha_r], expected,
                                       rtol=1e-9, atol=1e-12)


def test_non_finite_setpoint_is_rejected_and_the_last_valid_kept(context, tmp_path):
    A, B = structured_model()
    node = make_controller(context, write_model(tmp_path / 'm.yaml', A, B))
    executor = make_executor(context=context)
    peer = rclpy.create_node('controller_test_setpoints', context=context)
    executor.add_node(node)
    executor.add_node(peer)
    try:
        pub = peer.create_publisher(AttitudeSetpoint, topics.SETPOINT, qos.SETPOINT_QOS)
        spin_until(executor, lambda: pub.get_subscription_count() > 0, 'setpoint discovery')
        good = AttitudeSetpoint(roll=0.1, pitch=-0.2, yaw=1.0)
        pub.publish(good)
        spin_until(executor, lambda: abs(node.controller.setpoint[2] - 1.0) < 1e-12,
                   'valid setpoint')
        bad = AttitudeSetpoint(roll=float('nan'), pitch=0.0, yaw=0.5)
        pub.publish(bad)
        spin_until(executor, lambda: node.rejected_setpoints == 1, 'rejection')
        np.testing.assert_array_equal(node.controller.setpoint, [0.1, -0.2, 1.0, 0.0, 0.0, 0.0])
        inf_rate = AttitudeSetpoint(yaw=0.2, angular_velocity=[0.0, float('inf'), 0.0])
        pub.publish(inf_rate)
        spin_until(executor, lambda: node.rejected_setpoints == 2, 'second rejection')
        assert node.controller.setpoint[2] == 1.0
    finally:
        executor.shutdown()
        peer.destroy_node()
        node.destroy_node()


def test_model_with_wrong_shapes_fails_at_start_naming_the_matrix(context, tmp_path):
    A, B = structured_model()
    path = write_model(tmp_path / 'bad.yaml', A[:5, :5], B)
    with pytest.raises(ModelFileError, match='A'):
        make_controller(context, path)


def test_uncontrollable_model_fails_at_start(context, tmp_path):
    A, B = structured_model()
    B[5] = 0.0  # no input reaches the yaw rate: yaw is uncontrollable
    with pytest.raises(UncontrollableError):
        make_controller(context, write_model(tmp_path / 'unc.yaml', A, B))


def test_missing_model_file_fails_at_start(context, tmp_path):
    with pytest.raises((ModelFileError, OSError), match='nowhere'):
        make_controller(context, tmp_path / 'nowhere.yaml')


def test_weights_default_to_the_papers_from_the_one_source(context, tmp_path):
    A, B = structured_model()
    node = make_controller(context, write_model(tmp_path / 'm.yaml', A, B))
    try:
        assert node.get_parameter('q_diag').value == list(DEFAULT_Q_DIAG)
        assert node.get_parameter('r_diag').value == list(DEFAULT_R_DIAG)
        np.testing.assert_allclose(np.diag(PAPER_Q), DEFAULT_Q_DIAG)  # paper Sec. VII
        np.testing.assert_allclose(np.diag(PAPER_R), DEFAULT_R_DIAG)
    finally:
        node.destroy_node()


def test_model_of_another_wingbeat_period_is_refused_at_start(context, tmp_path):
    A, B = structured_model()
    path = write_model(tmp_path / 'at_100_hz.yaml', A, B, period_s=1.0 / 100.0)
    with pytest.raises(ModelPeriodError, match=re.escape(f'{path}: wingbeat_period_s = 0.01 s, '
                                                         'expected 0.00666')):
        make_controller(context, path)
    # Flown at 100 Hz (the frequency_hz parameter), the same model is the right one.
    node = make_controller(context, path, frequency_hz=100.0)
    node.destroy_node()


def test_wrong_period_exits_2_with_one_line_naming_file_and_periods(tmp_path):
    A, B = structured_model()
    path = write_model(tmp_path / 'at_100_hz.yaml', A, B, period_s=1.0 / 100.0)
    proc = subprocess.run(
        [str(ROOT / 'scripts' / 'ros2'), 'run', 'mfi_control', 'controller_node', '--ros-args',
         '-p', f'model_file:={path}'],
        env=isolated_env(), capture_output=True, text=True, timeout=START_FAILURE_TIMEOUT_S)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    for word in (str(path), '0.01 s', '0.006666666666666667 s', '150 Hz'):
        assert word in lines[0]
    assert 'Traceback' not in proc.stdout + proc.stderr


def test_command_period_holds_the_lifted_law_between_boundaries(context, tmp_path):
    """command_period_wingbeats = 4: a command at the first answer and at indices 4, 8 (the lifted
    LQR, computed here with control.dlqr on the lifted model and cost, on the period's last
    reading), the held one repeated at every other wingbeat."""
    N = 4
    A, B = structured_model()
    with sensor_rig(context, write_model(tmp_path / 'm.yaml', A, B), 'controller_test_period',
                    command_period_wingbeats=N) as (executor, _node, pubs, got):
        ys = np.random.default_rng(4).uniform(-0.2, 0.2, (9, 6))
        for k, y in enumerate(ys):
            for pub, msg in zip(pubs, readings(k, y), strict=True):
                pub.publish(msg)
            spin_until(executor, lambda n=k: len(got) > n, f'command for wingbeat {k + 1}')
        # The lifted model and the paper's cost over a held period, written out independently.
        powers = [np.linalg.matrix_power(A, i) for i in range(N)]
        G = [sum((powers[j] @ B for j in range(i)), np.zeros_like(B)) for i in range(N)]
        QN = sum(P.T @ PAPER_Q @ P for P in powers)
        SN = sum(P.T @ PAPER_Q @ g for P, g in zip(powers, G, strict=True))
        RN = N * PAPER_R + sum(g.T @ PAPER_Q @ g for g in G)
        K, _, _ = control.dlqr(np.linalg.matrix_power(A, N), G[-1] + powers[-1] @ B, QN, RN, SN)
        cmds = np.array([[m.gamma, m.alpha_l, m.alpha_r] for m in got])
        assert [m.wingbeat_index for m in got] == list(range(1, 10))
        source = {1: 0, 2: 0, 3: 0, 4: 3, 5: 3, 6: 3, 7: 3, 8: 7, 9: 7}  # index -> reading used
        for j, msg_index in enumerate(range(1, 10)):
            np.testing.assert_allclose(cmds[j], np.clip(-K @ ys[source[msg_index]], -1, 1),
                                       rtol=1e-7, atol=1e-10)


@pytest.mark.parametrize('value', [0, 65])
def test_command_period_out_of_range_stops_the_node_naming_it(context, tmp_path, value):
    A, B = structured_model()
    with pytest.raises(ParameterError) as err:
        make_controller(context, write_model(tmp_path / 'm.yaml', A, B),
                        command_period_wingbeats=value)
    text = str(err.value)
    assert '\n' not in text
    for word in ("'command_period_wingbeats'", str(value), 'an integer in [1, 64]'):
        assert word in text, text


def test_command_period_defaults_to_every_wingbeat(context, tmp_path):
    A, B = structured_model()
    node = make_controller(context, write_model(tmp_path / 'm.yaml', A, B))
    try:
        assert node.get_parameter('command_period_wingbeats').value == 1
        assert node.controller.config.command_period_wingbeats == 1
    finally:
        node.destroy_node()
