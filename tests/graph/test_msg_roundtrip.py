"""Every custom message and the ResetPlant service round-trip between two processes on an isolated
domain (ROS_DOMAIN_ID of our own, discovery limited to localhost)."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from interface_fill import as_plain, fill
from ros_isolation import unique_domain_id

import mfi_msgs.msg
from mfi_common.ros.qos import WINGBEAT_QOS
from mfi_common.ros.runner import make_executor
from mfi_msgs.srv import ResetPlant

pytestmark = pytest.mark.graph

ECHO = Path(__file__).with_name('echo_interfaces.py')
MSG_DIR = Path(__file__).resolve().parents[2] / 'ros2_ws' / 'src' / 'mfi_msgs' / 'msg'
NAMES = sorted(p.stem for p in MSG_DIR.glob('*.msg'))
#: Bound on every wait [s]: discovery on localhost takes well under a second.
WAIT_S = 20.0
#: Resend period while waiting for an echo [s].
RESEND_S = 0.5


@pytest.fixture(scope='module')
def graph():
    domain = unique_domain_id()
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    proc = subprocess.Popen([sys.executable, str(ECHO)], env=env, stdout=subprocess.PIPE,
                            text=True)
    assert proc.stdout.readline().strip() == 'ECHO READY'
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node('roundtrip_test', context=ctx)
    executor = make_executor(context=ctx)
    executor.add_node(node)
    try:
        yield node, executor
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
        proc.terminate()
        proc.wait(timeout=WAIT_S)


def _spin_until(executor, predicate, what: str) -> None:
    deadline = time.monotonic() + WAIT_S
    while not predicate():
        assert time.monotonic() < deadline, f'timed out waiting for {what}'
        executor.spin_once(timeout_sec=0.05)


@pytest.mark.parametrize('name', NAMES)
def test_message_round_trip(graph, name: str) -> None:
    node, executor = graph
    cls = getattr(mfi_msgs.msg, name)
    received = []
    pub = node.create_publisher(cls, f'rt/in/{name}', WINGBEAT_QOS)
    sub = node.create_subscription(cls, f'rt/out/{name}', received.append, WINGBEAT_QOS)
    try:
        _spin_until(executor, lambda: pub.get_subscription_count() > 0
                    and sub.get_publisher_count() > 0, f'{name} endpoints to match')
        sent = fill(cls(), np.random.default_rng(len(name)))
        # Matching is asynchronous on each end: our reader can see the echo's writer before that
        # writer has matched our reader, and a reply sent in between is lost. The echo is
        # idempotent, so send again (bounded) until the reply comes back.
        deadline = time.monotonic() + WAIT_S
        while not received:
            assert time.monotonic() < deadline, f'timed out waiting for {name} to come back'
            pub.publish(sent)
            resend_at = time.monotonic() + RESEND_S
            while not received and time.monotonic() < resend_at:
                executor.spin_once(timeout_sec=0.05)
        assert all(as_plain(r) == as_plain(sent) for r in received)
    finally:
        node.destroy_publisher(pub)
        node.destroy_subscription(sub)


def test_reset_service_round_trip(graph) -> None:
    node, executor = graph
    client = node.create_client(ResetPlant, 'rt/reset')
    _spin_until(executor, client.service_is_ready, 'the reset service')
    req = ResetPlant.Request(roll=0.1, pitch=-0.2, yaw=3.0, reset_thorax=True)
    req.angular_velocity.x, req.angular_velocity.y, req.angular_velocity.z = 1.0, 2.0, -3.0
    future = client.call_async(req)
    _spin_until(executor, future.done, 'the reset response')
    res = future.result()
    assert res.success and res.wingbeat_index == -1
    assert res.message == repr((0.1, -0.2, 3.0, 1.0, 2.0, -3.0, True))
