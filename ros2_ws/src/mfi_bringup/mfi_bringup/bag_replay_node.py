"""Bag-replay driver: republishes recorded sensor readings and /clock from a bag to drive a
controller, standing in for the plant and the sensors (hardware swap, docs/bags.md).

Timing contract (docs/interfaces.md, the plant's): for wingbeat k = -1, 0, 1, ... publish /clock
(time = end of wingbeat k, the readings' stamp), then the ocelli, compass and halteres readings of
wingbeat k, byte for byte as recorded. In lockstep mode wingbeat k+1 goes out only when the
KinematicCommand with wingbeat_index k+1 has arrived on mfi/command; after the last wingbeat of
the bag the driver waits for its command too, then ends with done_code 0. A command that does not
come within `liveness_timeout_s` ends the run with an error naming the silent topic (done_code
EXIT_LIVENESS). In paced mode, as the plant's, pacing starts once command 0 has answered the
first wingbeat (waited for as in lockstep); then the wingbeats go out one per mean wingbeat
period of the bag divided by `real_time_factor` (a steady-clock timer) and late commands are
counted, never waited for.

Start-up barrier: the first wingbeat goes out once every sensor publisher has a matched
subscription, the command subscription has a matched publisher, and every node named in
`wait_for` has published a Heartbeat with ready = true (bounded by `startup_timeout_s`). The
driver publishes its own Heartbeat once its endpoints have matched.

Parameters (read-only):
  bag                  the recorded bag (directory) to replay (required)
  mode                 'lockstep' (default) or 'paced'
  real_time_factor     paced mode: sim seconds per wall second (default 1.0)
  liveness_timeout_s   lockstep: bound on the wait for each command [s, wall] (default 5.0)
  startup_timeout_s    bound on the start-up barrier [s, wall] (default 30.0)
  wait_for             node names whose ready Heartbeat is awaited (default none: [''])
  compare_commands     compare received commands with the bag's (default true)

Results (attributes, also logged at the end): commands (received KinematicCommand messages),
wingbeats_published, late_commands (paced), max_command_difference (None without bag commands),
latencies (paced: per answered wingbeat k >= 0, from its readings' publish to the arrival of
command k + 1 [s, steady clock], the hardware loop's round trip; summarised in the log as the
plant does, mfi_common.latency).
"""

from __future__ import annotations

import time
from typing import Any

from builtin_interfaces.msg import Time
from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from mfi_bringup.node_params import BAG_REPLAY_PARAMS
from mfi_common import bags, latency, topics
from mfi_common.ros import qos
from mfi_common.ros.params import ParameterError, declare_all
from mfi_common.ros.runner import main_for
from mfi_common.timing import NS_PER_S, wingbeat_period_s
from mfi_msgs.msg import (
    CompassReading,
    HalteresReading,
    Heartbeat,
    KinematicCommand,
    OcelliReading,
)

NODE_NAME = 'bag_replay'
#: Exit status when a lockstep peer stops answering (liveness, issue 5 item 8).
EXIT_LIVENESS = 3
#: Exit status when the start-up barrier is not met in time.
EXIT_STARTUP = 4
#: Period of the supervision timer [s, wall]: barrier checks and liveness (paced mode has its own).
TICK_S = 0.005
#: The replayed streams in publication order within a wingbeat, with their types.
SENSORS = ((topics.OCELLI, OcelliReading), (topics.COMPASS, CompassReading),
           (topics.HALTERES, HalteresReading))
#: KinematicCommand fields compared with the bag's commands.
COMMAND_FIELDS = ('gamma', 'alpha_l', 'alpha_r', 'frequency_hz')


def _bag_topic(available: list[str], name: str) -> str | None:
    """The bag's topic for relative `name`: '/name' or a unique '/ns/name'."""
    exact = '/' + name.lstrip('/')
    if exact in available:
        return exact
    matches = [t for t in available if t.endswith(exact)]
    return matches[0] if len(matches) == 1 else None


def load_wingbeats(path: str) -> tuple[list[tuple[int, int, list[bytes]]], dict[int, Any]]:
    """Read a bag into [(k, stamp_ns, [ocelli, compass, halteres CDR])] sorted by k, and the
    recorded commands {k: KinematicCommand}. BagError for a bag the driver cannot replay."""
    summary = bags.bag_summary(path)
    available = [t.name for t in summary.topics]
    store = bags.make_typestore()
    names = []
    for name, _ in SENSORS:
        found = _bag_topic(available, name)
        if found is None:
            raise bags.BagError(f"bag {path} has no (unique) '{name}' topic; it has {available}")
        names.append(found)
    raw = bags.read_raw(path, names)
    per_k: dict[int, dict[str, tuple[int, bytes]]] = {}
    for name in names:
        msgtype = next(t.msgtype for t in summary.topics if t.name == name)
        for _, data in raw[name]:
            msg = store.deserialize_cdr(data, msgtype)
            stamp = msg.header.stamp.sec * NS_PER_S + msg.header.stamp.nanosec
            slot = per_k.setdefault(int(msg.wingbeat_index), {})
            if name in slot:
                # The start-up hello repeats wingbeat -1 and the sensors answer from cache:
                # identical fields are one reading; different ones are two sources.
                if (bytes(store.serialize_cdr(store.deserialize_cdr(slot[name][1], msgtype),
                                              msgtype))
                        == bytes(store.serialize_cdr(msg, msgtype))):
                    continue
                raise bags.BagError(f'bag {path}: two different {name} readings for wingbeat '
                                    f'{msg.wingbeat_index}')
            slot[name] = (stamp, data)
    wingbeats = []
    for k in sorted(per_k):
        slot = per_k[k]
        missing = [n for n in names if n not in slot]
        if missing:
            raise bags.BagError(f'bag {path}: wingbeat {k} lacks {missing}')
        stamp = max(slot[n][0] for n in names)
        wingbeats.append((k, stamp, [slot[n][1] for n in names]))
    commands: dict[int, Any] = {}
    cmd_topic = _bag_topic(available, topics.COMMAND)
    if cmd_topic is not None:
        for _, msg in bags.read_messages(path, [cmd_topic])[cmd_topic]:
            commands[int(msg.wingbeat_index)] = msg
    return wingbeats, commands


class BagReplayNode(Node):
    """Replays a bag's sensor readings in lockstep with a controller; see the module docstring."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        try:
            self._setup()
        except Exception:
            self.destroy_node()
            raise

    def _setup(self) -> None:
        self.done_code: int | None = None
        self.error: str | None = None
        p = declare_all(self, BAG_REPLAY_PARAMS)
        path, self.mode, self.rtf = p['bag'], p['mode'], p['real_time_factor']
        self.liveness_s, self.startup_s = p['liveness_timeout_s'], p['startup_timeout_s']
        wait_for, self.compare = p['wait_for'], p['compare_commands']
        if not path:
            raise ParameterError("parameter 'bag' is required: a recorded bag directory")
        try:
            self.wingbeats, self.bag_commands = load_wingbeats(path)
        except (bags.BagError, FileNotFoundError) as err:
            raise ParameterError(f"parameter 'bag': {err}") from None
        if not self.wingbeats:
            raise ParameterError(f"parameter 'bag': {path} holds no sensor readings")
        self.wait_for = {_fq(n) for n in wait_for if n}
        self.ready_nodes: set[str] = set()

        self.clock_pub = self.create_publisher(Clock, topics.CLOCK, qos.CLOCK_QOS)
        self.sensor_pubs = [self.create_publisher(t, name, qos.WINGBEAT_QOS)
                            for name, t in SENSORS]
        self.command_sub = self.create_subscription(KinematicCommand, topics.COMMAND,
                                                    self._on_command, qos.WINGBEAT_QOS)
        self.command_topic = self.command_sub.topic_name
        self.ready_pub = self.create_publisher(Heartbeat, topics.READY, qos.READY_QOS)
        self.ready_sub = self.create_subscription(Heartbeat, topics.READY, self._on_heartbeat,
                                                  qos.READY_QOS)

        self.commands: list[Any] = []
        self.wingbeats_published = 0
        self.late_commands = 0
        self.latencies = latency.Tracker()  # paced: [s, monotonic]
        self._pacing = False  # paced, once command 0 has answered the first wingbeat
        self.max_command_difference: float | None = None
        self._next = 0  # index into self.wingbeats of the next wingbeat to publish
        self._awaiting: int | None = None  # command index awaited (lockstep)
        self._started = False
        self._own_ready: bool | None = None
        self._steady = RosClock(clock_type=ClockType.STEADY_TIME)
        self._t0 = time.monotonic()
        self._deadline = self._t0 + self.startup_s
        self._timer = self.create_timer(TICK_S, self._tick, clock=self._steady)
        first, last = self.wingbeats[0][0], self.wingbeats[-1][0]
        self.get_logger().info(
            f'replaying {len(self.wingbeats)} wingbeats ({first} .. {last}) from {path}, '
            f'{self.mode}, {len(self.bag_commands)} commands in the bag')

    # -- barrier
    def _on_heartbeat(self, msg: Heartbeat) -> None:
        name = _fq(msg.node_name)
        if msg.ready:
            self.ready_nodes.add(name)
        else:
            self.ready_nodes.discard(name)

    def unmatched(self) -> list[str]:
        """What the start-up barrier still waits for (empty once it is met)."""
        out = [f'a subscriber of {p.topic_name}' for p in self.sensor_pubs
               if p.get_subscription_count() < 1]
        if self.command_sub.get_publisher_count() < 1:
            out.append(f'a publisher of {self.command_topic}')
        out += [f'a ready Heartbeat from {n}' for n in sorted(self.wait_for - self.ready_nodes)]
        return out

    def _publish_own_ready(self) -> None:
        matched = sum(1 for p in self.sensor_pubs if p.get_subscription_count() > 0)
        ready = matched == len(self.sensor_pubs) and self.command_sub.get_publisher_count() > 0
        if ready == self._own_ready:
            return
        self._own_ready = ready
        msg = Heartbeat()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.node_name = self.get_fully_qualified_name()
        msg.ready = ready
        msg.matched_publishers = matched
        msg.matched_subscriptions = int(self.command_sub.get_publisher_count() > 0)
        self.ready_pub.publish(msg)

    # -- the run
    def _tick(self) -> None:
        if self.done_code is not None:
            return
        self._publish_own_ready()
        now = time.monotonic()
        if not self._started:
            waiting = self.unmatched()
            if not waiting:
                self._start()
            elif now > self._deadline:
                self._fail(EXIT_STARTUP, f'start-up barrier not met within {self.startup_s:g} s: '
                                         f'still waiting for {", ".join(waiting)}')
            return
        if not self._pacing and self._awaiting is not None and now > self._deadline:
            self._fail(EXIT_LIVENESS, f'liveness: no KinematicCommand with wingbeat_index '
                                      f'{self._awaiting} on {self.command_topic} within '
                                      f'{self.liveness_s:g} s (silent topic: '
                                      f'{self.command_topic})')

    def _pace(self) -> None:
        """Paced: the next wingbeat, one per period of the pace timer; after the last, one more
        period for its command, then done."""
        if self.done_code is not None:
            return
        if self._next < len(self.wingbeats):
            self._publish_next()
        else:
            self._finish()

    def _period_s(self) -> float:
        if len(self.wingbeats) > 1:
            return (self.wingbeats[-1][1] - self.wingbeats[0][1]) / NS_PER_S / (
                len(self.wingbeats) - 1)
        return wingbeat_period_s()  # one wingbeat in the bag: the nominal period

    def _start(self) -> None:
        self._started = True
        self.get_logger().info('start-up barrier met: replay starts')
        self._publish_next()  # paced too: pacing starts once its command (0) is in, as the plant's

    def _start_pacing(self) -> None:
        """Paced, command 0 is in: a timer of its own (the supervision tick, TICK_S, would
        publish in bursts), one wingbeat per period from now."""
        self._pacing = True
        self._pace_timer = self.create_timer(self._period_s() / self.rtf, self._pace,
                                             clock=self._steady)

    def _publish_next(self) -> None:
        k, stamp, payloads = self.wingbeats[self._next]
        if self._pacing:
            prev_k = self.wingbeats[self._next - 1][0]
            if not any(int(c.wingbeat_index) == prev_k + 1 for c in self.commands[-2:]):
                self.late_commands += 1
        self._next += 1
        sec, nanosec = divmod(stamp, NS_PER_S)
        self.clock_pub.publish(Clock(clock=Time(sec=sec, nanosec=nanosec)))
        if self._pacing:  # the round trip starts with the first reading out
            self.latencies.sent(k, time.monotonic())
        for pub, data in zip(self.sensor_pubs, payloads, strict=True):
            pub.publish(data)
        self.wingbeats_published += 1
        self._awaiting = k + 1
        self._deadline = time.monotonic() + self.liveness_s

    def _on_command(self, msg: KinematicCommand) -> None:
        self.latencies.answered(int(msg.wingbeat_index), time.monotonic())
        self.commands.append(msg)
        recorded = self.bag_commands.get(int(msg.wingbeat_index))
        if self.compare and recorded is not None:
            diff = max(abs(float(getattr(msg, f)) - float(getattr(recorded, f)))
                       for f in COMMAND_FIELDS)
            if self.max_command_difference is None or not diff <= self.max_command_difference:
                self.max_command_difference = diff
        if self.done_code is not None or self._pacing:
            return
        if self._awaiting is not None and int(msg.wingbeat_index) == self._awaiting:
            self._awaiting = None
            if self.mode == 'paced':
                self._start_pacing()
            elif self._next < len(self.wingbeats):
                self._publish_next()
            else:
                self._finish()

    def _finish(self) -> None:
        diff = ('no bag commands to compare' if self.max_command_difference is None
                else f'max |command - bag command| = {self.max_command_difference:.3g}')
        self.get_logger().info(
            f'end of bag: {self.wingbeats_published} wingbeats published, '
            f'{len(self.commands)} commands received, {self.late_commands} late; {diff}')
        if (lat := self.latencies.summary()) is not None:  # paced; bench_graph reads it
            self.get_logger().info(latency.line(lat, self.late_commands))
        self.done_code = 0

    def _fail(self, code: int, reason: str) -> None:
        self.error = reason
        self.get_logger().error(reason)
        self.done_code = code


def _fq(name: str) -> str:
    return name if name.startswith('/') else '/' + name


def main(args: list[str] | None = None) -> int:
    """Entry point: `ros2 run mfi_bringup bag_replay_node --ros-args -p bag:=BAG`."""
    return main_for(BagReplayNode, args)


if __name__ == '__main__':
    import sys
    sys.exit(main())
