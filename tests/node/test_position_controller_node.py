"""Position controller node in process (issue 10, item 4): given synthetic sensor readings and a
motion-capture bundle of the same wingbeat it answers with the command of the next wingbeat: a
higher frequency below the reference, a pitch-down setpoint ahead of it (a_x = +g pitch), nothing
before both inputs of a wingbeat are there (lockstep), a bad bundle rejected and counted."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import PoseStamped
from node_harness import private_context, spin_until
from rclpy.parameter import Parameter
from ros_isolation import unique_domain_id

from mfi_common import topics
from mfi_common.ros import conversions as conv
from mfi_common.ros import qos
from mfi_common.ros.runner import make_executor
from mfi_control.model_file import load_model
from mfi_control.position_controller_node import PositionControllerNode
from mfi_msgs.msg import (
    AttitudeSetpoint,
    CompassReading,
    HalteresReading,
    KinematicCommand,
    MocapWingbeat,
    OcelliReading,
    PositionSetpoint,
)

pytestmark = pytest.mark.node

DOMAIN = unique_domain_id()
os.environ['ROS_DOMAIN_ID'] = str(DOMAIN)
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
MODEL = Path(__file__).resolve().parents[2] / 'ros2_ws/src/mfi_control/config/hover_model.yaml'
HOVER_HZ = load_model(MODEL).translational.hover_frequency_hz
PERIOD_NS = round(1e9 / HOVER_HZ)
#: Mocap sample spacing [ns] (500 Hz).
SAMPLE_NS = 2_000_000


@pytest.fixture(scope='module')
def context():
    with private_context(DOMAIN) as ctx:
        yield ctx


def readings(k: int):
    stamp = conv.time_msg((k + 1) * PERIOD_NS)
    o, c, h = OcelliReading(), CompassReading(), HalteresReading()
    for m in (o, c, h):
        m.header.stamp = stamp
        m.wingbeat_index = k
    o.intensity = [0.9, 0.9, 0.9, 0.9]
    return o, c, h


def bundle(k: int, position) -> MocapWingbeat:
    end = (k + 1) * PERIOD_NS
    t = np.arange(k * PERIOD_NS // SAMPLE_NS + 1, end // SAMPLE_NS + 1) * SAMPLE_NS
    pos = np.broadcast_to(np.asarray(position, float), (t.size, 3))
    return conv.mocap_wingbeat_msg(k, end, t, pos, np.broadcast_to(np.eye(3), (t.size, 3, 3)),
                                   np.zeros(3), True, 0)


class Rig:
    def __init__(self, context, **params):
        overrides = [Parameter('model_file', value=str(MODEL))]
        overrides += [Parameter(k, value=v) for k, v in params.items()]
        self.node = PositionControllerNode(context=context, parameter_overrides=overrides)
        self.peer = rclpy.create_node('position_test_peer', context=context)
        self.executor = make_executor(context=context)
        self.executor.add_node(self.node)
        self.executor.add_node(self.peer)
        self.commands: list[KinematicCommand] = []
        self.setpoints: list[AttitudeSetpoint] = []
        self.peer.create_subscription(KinematicCommand, topics.COMMAND, self.commands.append,
                                      qos.WINGBEAT_QOS)
        self.peer.create_subscription(AttitudeSetpoint, topics.POSITION_ATTITUDE_SETPOINT,
                                      self.setpoints.append, qos.WINGBEAT_QOS)
        self.sensors = [self.peer.create_publisher(cls, t, qos.WINGBEAT_QOS) for cls, t in (
            (OcelliReading, topics.OCELLI), (CompassReading, topics.COMPASS),
            (HalteresReading, topics.HALTERES))]
        self.mocap = self.peer.create_publisher(MocapWingbeat, topics.MOCAP_WINGBEAT,
                                                qos.WINGBEAT_QOS)
        spin_until(self.executor, lambda: all(
            p.get_subscription_count() > 0 for p in (*self.sensors, self.mocap))
            and self.node.pub.get_subscription_count() > 0
            and self.node.sp_pub.get_subscription_count() > 0, 'discovery')

    def wingbeat(self, k: int, position, mocap_first: bool = True) -> KinematicCommand:
        n = len(self.commands)
        if mocap_first:
            self.mocap.publish(bundle(k, position))
        for pub, msg in zip(self.sensors, readings(k), strict=True):
            pub.publish(msg)
        if not mocap_first:
            self.mocap.publish(bundle(k, position))
        spin_until(self.executor, lambda: len(self.commands) > n and len(self.setpoints) > n,
                   f'command of wingbeat {k + 1}')
        return self.commands[-1]

    def close(self) -> None:
        self.executor.shutdown()
        self.peer.destroy_node()
        self.node.destroy_node()


def test_below_the_reference_it_flies_faster_than_hover(context):
    rig = Rig(context, **{'trajectory.position': [0.0, 0.0, 0.3]})
    try:
        cmds = [rig.wingbeat(k, (0.0, 0.0, 0.29)) for k in range(4)]
        assert [c.wingbeat_index for c in cmds] == [1, 2, 3, 4]
        assert cmds[-1].frequency_hz > HOVER_HZ + 0.5  # 1 cm low: more lift
        assert all(-1.0 <= v <= 1.0 for c in cmds for v in (c.gamma, c.alpha_l, c.alpha_r))
    finally:
        rig.close()


def test_ahead_in_x_it_pitches_down_and_waits_for_both_inputs(context):
    rig = Rig(context, **{'trajectory.position': [0.0, 0.0, 0.3]})
    try:
        rig.wingbeat(0, (0.01, 0.0, 0.3))
        rig.wingbeat(1, (0.01, 0.0, 0.3), mocap_first=False)
        assert rig.setpoints[-1].pitch < 0.0  # a_x = +g pitch: back towards -x
        assert abs(rig.setpoints[-1].roll) < abs(rig.setpoints[-1].pitch)
        # readings alone do not make a command in lockstep
        n = len(rig.commands)
        for pub, msg in zip(rig.sensors, readings(2), strict=True):
            pub.publish(msg)
        for _ in range(50):
            rig.executor.spin_once(timeout_sec=0.01)
        assert len(rig.commands) == n
    finally:
        rig.close()


def test_a_malformed_bundle_is_rejected_and_counted(context):
    rig = Rig(context)
    try:
        rig.wingbeat(0, (0.0, 0.0, 0.0))
        bad = bundle(1, (0.0, 0.0, 0.0))
        bad.num_samples = bad.num_samples + 1  # sizes no longer match
        n = len(rig.commands)
        rig.mocap.publish(bad)
        for pub, msg in zip(rig.sensors, readings(1), strict=True):
            pub.publish(msg)
        spin_until(rig.executor, lambda: len(rig.commands) > n, 'command despite the bad bundle')
        assert rig.node.rejected_mocap == 1
    finally:
        rig.close()


def test_a_model_without_the_hover_attitude_model_fails_at_start(context):
    old = MODEL.parent / 'identified_model.yaml'  # the 150 Hz attitude model
    with pytest.raises(ValueError, match='hover'):
        PositionControllerNode(context=context,
                               parameter_overrides=[Parameter('model_file', value=str(old))])


def test_latest_mode_fuses_poses_and_acts_on_the_readings_alone(context):
    """sync: latest (paced mode, a real arena): poses on mfi/mocap/pose, no bundle; the
    readings of wingbeat k alone make the command of wingbeat k + 1."""
    node = PositionControllerNode(context=context, parameter_overrides=[
        Parameter('model_file', value=str(MODEL)), Parameter('sync', value='latest'),
        Parameter('trajectory.position', value=[0.0, 0.0, 0.3])])
    peer = rclpy.create_node('position_latest_peer', context=context)
    executor = make_executor(context=context)
    executor.add_node(node)
    executor.add_node(peer)
    got: list[KinematicCommand] = []
    try:
        peer.create_subscription(KinematicCommand, topics.COMMAND, got.append, qos.WINGBEAT_QOS)
        sensors = [peer.create_publisher(cls, t, qos.WINGBEAT_QOS) for cls, t in (
            (OcelliReading, topics.OCELLI), (CompassReading, topics.COMPASS),
            (HalteresReading, topics.HALTERES))]
        poses = peer.create_publisher(PoseStamped, topics.MOCAP_POSE, qos.MOCAP_QOS)
        spin_until(executor, lambda: all(p.get_subscription_count() > 0
                                         for p in (*sensors, poses)), 'discovery')
        for k in range(3):
            # 1 cm below the reference; the latest-pose reader (keep last 1) may drop the older
            for j in range(4):
                before = node.filter.fused
                t_ns = k * PERIOD_NS + j * SAMPLE_NS + 1
                poses.publish(conv.mocap_pose_msg(t_ns, (0.0, 0.0, 0.29), np.eye(3)))
                spin_until(executor, lambda b=before: node.filter.fused > b, 'pose fused')
            for pub, msg in zip(sensors, readings(k), strict=True):
                pub.publish(msg)
            spin_until(executor, lambda n=k: len(got) > n, f'command of wingbeat {k + 1}')
        assert got[-1].wingbeat_index == 3
        assert got[-1].frequency_hz > HOVER_HZ
    finally:
        executor.shutdown()
        peer.destroy_node()
        node.destroy_node()


def test_position_setpoints_replace_the_trajectory_and_bad_ones_are_counted(context):
    rig = Rig(context)
    try:
        pub = rig.peer.create_publisher(PositionSetpoint, topics.POSITION_SETPOINT,
                                        qos.SETPOINT_QOS)
        spin_until(rig.executor, lambda: pub.get_subscription_count() > 0, 'setpoint discovery')
        pub.publish(conv.position_setpoint_msg(0, (0.1, -0.2, 0.5), yaw=0.3))
        spin_until(rig.executor, lambda: rig.node.controller.reference(9.0).position_m[2] == 0.5,
                   'setpoint taken')
        bad = conv.position_setpoint_msg(0, (0.0, float('nan'), 0.5))
        pub.publish(bad)
        spin_until(rig.executor, lambda: rig.node.rejected_setpoints == 1, 'rejection')
        ref = rig.node.controller.reference(9.0)
        np.testing.assert_array_equal(ref.position_m, [0.1, -0.2, 0.5])
        assert ref.yaw_rad == 0.3
    finally:
        rig.close()
