"""A bare message chain of the identification graph's topology doing no work (the floor that the
middleware and rclpy set for it; scripts/bench_graph.py compares the real graph with it).

Six nodes with the real node names, topics, message types and sizes, QoS profiles, executor
(runner.make_executor and spin_nodes), use_sim_time and /clock, start-up barrier and hello: the
"plant" publishes pre-built messages, the "sensors" answer with pre-built readings, the
"excitation" collects the three readings and answers with a pre-built command, the "recorder"
subscribes (raw, keep-all) to every topic the real recorder records and drops what it gets.
:func:`run_bare` runs them as separate processes or one (``python -m mfi_bringup.bare_chain
ROLES WINGBEATS``) and returns the plant's steady speed, read from the same log line as the real
plant's (mfi_sim.plant_node._log_speed).
"""

from __future__ import annotations

import contextlib
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

from mfi_common.timing import WINGBEAT_FREQUENCY_HZ

__all__ = ['BARE_NODES', 'SPEED_RE', 'bare_main', 'run_bare', 'steady_speed']

#: This module, run as a program for a group of bare nodes.
MODULE = 'mfi_bringup.bare_chain'
#: The plant's speed line (mfi_sim.plant_node._log_speed; the bare plant prints the same).
SPEED_RE = re.compile(
    r'speed: ([0-9.]+) wingbeats/s from wingbeat 0, ([0-9.]+) wingbeats/s steady')
#: Bound on one bare-chain run [s, wall].
BARE_TIMEOUT_S = 600.0
#: Bare plant: re-publish the hold this often until command 0 arrives [s] (as the real plant).
HOLD_RETRY_S = 0.5
#: Node names of the bare chain, as the launcher names the real nodes.
SENSORS = ('ocelli', 'compass', 'halteres')
BARE_NODES = ('plant', *SENSORS, 'excitation', 'recorder')
#: Bounds of the stop sequence of the bare processes [s] (SIGINT, then SIGKILL).
STOP_TIMEOUT_S = 10.0


class BenchRunError(RuntimeError):
    """A benchmark's run failed or left no figure; the message says where its logs are."""


def steady_speed(text: str, where: Path) -> float:
    """The steady speed [wingbeats/s] of a plant's log text (BenchRunError naming ``where``)."""
    m = SPEED_RE.search(text)
    if not m:
        raise BenchRunError(f'no speed line from the plant; see {where}')
    return float(m.group(2))


def _bare_classes():
    """The four bare node classes (built lazily: they need rclpy and mfi_msgs)."""
    import numpy as np
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock as ClockMsg

    from mfi_common import bags, topics
    from mfi_common.ros import conversions as conv
    from mfi_common.ros import qos
    from mfi_common.ros.barrier import ReadyBarrier, ReadyReporter, steady_clock
    from mfi_msgs.msg import (
        CompassReading,
        HalteresReading,
        KinematicCommand,
        OcelliReading,
        PlantWingbeat,
        ThoraxWingbeat,
        TruthState,
    )
    from mfi_sim.params import NumericsParams

    n = NumericsParams().steps_per_wingbeat
    sensor_types = {topics.OCELLI: OcelliReading, topics.COMPASS: CompassReading,
                    topics.HALTERES: HalteresReading}
    period_ns = round(conv.NS_PER_S / WINGBEAT_FREQUENCY_HZ)

    def sim_time(node_name: str) -> list:
        return [Parameter('use_sim_time', value=node_name != 'plant')]

    class BarePlant(Node):
        """Publishes the plant's six streams with pre-built payloads; flies on each command."""

        def __init__(self, num_wingbeats: int) -> None:
            super().__init__('plant', parameter_overrides=sim_time('plant'))
            self.num_wingbeats = num_wingbeats
            self.done_code = None
            eye = np.broadcast_to(np.eye(3), (n, 3, 3))
            t = np.arange(1, n + 1) / n / WINGBEAT_FREQUENCY_HZ
            self.wb = conv.plant_wingbeat_msg(-1, 0, WINGBEAT_FREQUENCY_HZ, 0.0, t, eye,
                                              np.zeros((n, 3)), np.zeros(3), np.zeros(3))
            z4 = np.zeros((n, 2, 2))
            self.thorax = conv.thorax_msg(0, 0, t, z4, z4, z4)
            self.truth, self.pose, self.twist = conv.truth_msgs(
                0, 0, np.zeros(6), np.eye(3), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3))
            self.clock_pub = self.create_publisher(ClockMsg, topics.CLOCK, qos.CLOCK_QOS)
            self.wb_pub = self.create_publisher(PlantWingbeat, topics.PLANT_WINGBEAT,
                                                qos.WINGBEAT_QOS)
            self.thorax_pub = self.create_publisher(ThoraxWingbeat, topics.THORAX,
                                                    qos.WINGBEAT_QOS)
            self.truth_pub = self.create_publisher(TruthState, topics.TRUTH, qos.WINGBEAT_QOS)
            self.pose_pub = self.create_publisher(PoseStamped, topics.TRUTH_POSE, qos.VIEW_QOS)
            self.twist_pub = self.create_publisher(TwistStamped, topics.TRUTH_TWIST,
                                                   qos.VIEW_QOS)
            self.create_subscription(KinematicCommand, topics.COMMAND, self._on_command,
                                     qos.WINGBEAT_QOS)
            self.upstream_subs = [self.create_subscription(cls, name, lambda m: None,
                                                           qos.WINGBEAT_QOS)
                                  for name, cls in sensor_types.items()
                                  if os.environ.get('MFI_BARE_PLANT_WATCH', '1') == '1']
            self.barrier = ReadyBarrier(self, [b for b in BARE_NODES if b != 'plant'])
            self.steady = steady_clock()
            self.expected = 0
            self.started = False
            self.marks: dict[int, int] = {}
            self.hold_at = None
            self.create_timer(0.05, self._watch, clock=self.steady)

        def _watch(self) -> None:
            now = self.steady.now().nanoseconds
            if not self.started:
                if self.barrier.passed and self.wb_pub.get_subscription_count() >= 3:
                    self.started = True
                    self._publish(-1, 0)
                    self.hold_at = now
                return
            if self.expected == 0 and now - self.hold_at > HOLD_RETRY_S * 1e9:
                self._publish(-1, 0)
                self.hold_at = now

        def _publish(self, index: int, end_ns: int) -> None:
            stamp = conv.time_msg(end_ns)
            self.clock_pub.publish(ClockMsg(clock=stamp))
            self.wb.wingbeat_index = index
            self.wb.header.stamp = stamp
            self.wb_pub.publish(self.wb)
            if index < 0:
                return
            for msg, pub in ((self.thorax, self.thorax_pub), (self.truth, self.truth_pub)):
                msg.wingbeat_index = index
                msg.header.stamp = stamp
                pub.publish(msg)
            for msg, pub in ((self.pose, self.pose_pub), (self.twist, self.twist_pub)):
                msg.header.stamp = stamp
                pub.publish(msg)

        def _on_command(self, msg: KinematicCommand) -> None:
            k = int(msg.wingbeat_index)
            if k != self.expected:
                return
            self.expected = k + 1
            self._publish(k, (k + 1) * period_ns)
            if k in (0, self.num_wingbeats // 2) or self.expected >= self.num_wingbeats:
                self.marks[k] = self.steady.now().nanoseconds
            if self.expected >= self.num_wingbeats:
                half = self.num_wingbeats // 2
                end = self.marks[k]
                whole = k / ((end - self.marks[0]) * 1e-9)
                steady = (k - half) / ((end - self.marks[half]) * 1e-9)
                print(f'[plant] speed: {whole:.1f} wingbeats/s from wingbeat 0, '
                      f'{steady:.1f} wingbeats/s steady (second half)', flush=True)
                for pub in (self.wb_pub, self.thorax_pub, self.truth_pub):
                    pub.wait_for_all_acked()
                self.done_code = 0

    class BareSensor(Node):
        """Answers each plant wingbeat with a pre-built reading of that index."""

        def __init__(self, name: str) -> None:
            super().__init__(name, parameter_overrides=sim_time(name))
            topic = {'ocelli': topics.OCELLI, 'compass': topics.COMPASS,
                     'halteres': topics.HALTERES}[name]
            cls = sensor_types[topic]
            self.out = cls()
            self.out.header.frame_id = conv.BODY_FRAME
            self.pub = self.create_publisher(cls, topic, qos.WINGBEAT_QOS)
            self.sub = self.create_subscription(PlantWingbeat, topics.PLANT_WINGBEAT,
                                                self._on_wingbeat, qos.WINGBEAT_QOS)
            self.ready = ReadyReporter(self, [self.pub], [self.sub])

        def _on_wingbeat(self, msg: PlantWingbeat) -> None:
            self.out.wingbeat_index = msg.wingbeat_index
            self.out.header.stamp = msg.header.stamp
            self.pub.publish(self.out)

    class BareExcitation(Node):
        """Collects the three readings of a wingbeat and answers with a pre-built command."""

        def __init__(self) -> None:
            super().__init__('excitation', parameter_overrides=sim_time('excitation'))
            self.cmd = conv.command_msg(0, (0.0, 0.0, 0.0), WINGBEAT_FREQUENCY_HZ, 0)
            self.pub = self.create_publisher(KinematicCommand, topics.COMMAND, qos.WINGBEAT_QOS)
            self.pending: dict[int, int] = {}
            subs = [self.create_subscription(cls, name, self._on_reading, qos.WINGBEAT_QOS)
                    for name, cls in sensor_types.items()]
            self.ready = ReadyReporter(self, [self.pub], subs)

        def _on_reading(self, msg) -> None:
            k = int(msg.wingbeat_index)
            count = self.pending.get(k, 0) + 1
            if count < 3:
                self.pending[k] = count
                return
            self.pending.pop(k, None)
            self.cmd.wingbeat_index = k + 1
            self.cmd.header.stamp = msg.header.stamp
            self.pub.publish(self.cmd)

    class BareRecorder(Node):
        """Raw keep-all subscriptions to every recorded topic; drops what it receives."""

        def __init__(self) -> None:
            import importlib

            from mfi_bringup.node_params import DEFAULT_OPTIONAL, DEFAULT_TOPICS
            from mfi_bringup.recorder_node import recording_qos, stream_qos

            def get_message(name: str):
                pkg, _, cls = name.split('/')
                return getattr(importlib.import_module(f'{pkg}.msg'), cls)

            super().__init__('recorder', parameter_overrides=sim_time('recorder'))
            subs = []
            for name in DEFAULT_TOPICS:
                if name in DEFAULT_OPTIONAL:
                    continue  # optional topics, absent from an open-loop run
                cls = get_message(bags.type_for_topic(name))
                subs.append(self.create_subscription(cls, name, lambda m: None,
                                                     recording_qos(stream_qos(name)), raw=True))
            self.ready = ReadyReporter(self, [], subs)

    return BarePlant, BareSensor, BareExcitation, BareRecorder


def bare_main(roles: list[str], num_wingbeats: int) -> int:
    """Run the bare nodes `roles` in this process (one executor); return the plant's status."""
    BarePlant, BareSensor, BareExcitation, BareRecorder = _bare_classes()
    from mfi_common.ros.runner import run_nodes

    builders = {'plant': lambda: BarePlant(num_wingbeats), 'excitation': BareExcitation,
                'recorder': BareRecorder}
    factories = []
    for role in roles:
        if role in SENSORS:
            factories.append(lambda role=role: BareSensor(role))
        elif role in builders:
            factories.append(builders[role])
        else:
            raise ValueError(f'unknown bare role {role!r}')
    return run_nodes(factories, None, 'bare')


def run_bare(num_wingbeats: int, log_dir: Path, composed: bool = False) -> float:
    """Run the bare chain (separate processes, or one) and return its steady speed [wb/s]."""
    from domain_coordinator import domain_id

    log_dir.mkdir(parents=True, exist_ok=True)
    groups = [list(BARE_NODES)] if composed else [[r] for r in BARE_NODES]
    with domain_id() as domain:
        env = dict(os.environ, ROS_DOMAIN_ID=str(domain), PYTHONUNBUFFERED='1')
        env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        procs, logs = [], []
        try:
            for group in groups:
                f = open(log_dir / f'{"+".join(group)}.log', 'w')  # noqa: SIM115 - closed below
                logs.append(f)
                procs.append(subprocess.Popen(
                    [sys.executable, '-m', MODULE, ','.join(group), str(num_wingbeats)],
                    env=env, stdout=f, stderr=subprocess.STDOUT, start_new_session=True))
            plant = procs[0]  # the plant is first in BARE_NODES
            deadline = time.monotonic() + BARE_TIMEOUT_S
            while plant.poll() is None:
                dead = [p for p in procs[1:] if p.poll() is not None]
                if dead or time.monotonic() > deadline:
                    raise BenchRunError(f'bare chain failed (a node died or timed out); '
                                       f'see {log_dir}')
                with contextlib.suppress(subprocess.TimeoutExpired):
                    plant.wait(timeout=0.1)
            if plant.returncode != 0:
                raise BenchRunError(f'bare plant exited with status {plant.returncode}; '
                                   f'see {log_dir}')
        finally:
            for p in procs:
                if p.poll() is None:
                    p.send_signal(signal.SIGINT)
            for p in procs:
                try:
                    p.wait(timeout=STOP_TIMEOUT_S)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
            for f in logs:
                f.close()
    text = (log_dir / f'{"+".join(groups[0])}.log').read_text()
    return steady_speed(text, log_dir)


if __name__ == '__main__':
    roles, wingbeats = sys.argv[1:]
    sys.exit(bare_main(roles.split(','), int(wingbeats)))
