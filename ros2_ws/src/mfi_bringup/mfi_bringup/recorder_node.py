"""Bag recorder node: every topic of the run into a rosbag2 bag (rosbags), crash tolerant.

Parameters (read-only; docs/bags.md):
  output               bag directory to create; must not exist yet (required)
  storage              'mcap' (default) or 'sqlite3'
  topics               topics to record; 'name' for a topic of topics.py, 'name:pkg/msg/Type'
                       for any other; default: every topic of topics.py except /mfi/ready
  optional_topics      recorded if published, but not waited for by the ready barrier
                       (default: the setpoint, which a run may not have)
  flush_period_s       sim-time period of a bag segment [s]; a segment is closed and listed in
                       metadata.yaml when a message two periods later arrives (one period of
                       grace for late topics); 0 = never by sim time (default 0.5 s = 75
                       wingbeats at 150 Hz)
  flush_wall_period_s  wall-clock bound [s] on how long received messages stay unflushed;
                       0 = no bound (default 1.0 s)
  size_budget_bytes    largest bag [bytes] (default 4 GiB), capped at the free disk space
                       less FREE_SPACE_MARGIN_BYTES (512 MiB); past it, or once the disk keeps
                       less than the margin free, the bag is closed (readable), one error line
                       is logged and the recorder exits with EXIT_OVER_BUDGET (5). No room for
                       a bag at start is a configuration error (exit 2, nothing created)

Subscriptions are raw (serialized CDR in, written as is), with the reliability and durability of
the stream's named profile (qos.py) but keep-all history, so the recorder never drops a message
that reached it. The bag timestamp is the message's header stamp (sim time) when it has one;
otherwise the latest /clock time, or the receive time before any /clock. The offered QoS profile
of each topic's publishers (the named profile of qos.py) goes into the bag's metadata.

Stops: SIGINT or SIGTERM ends the spin loop without an exception (mfi_common.ros.runner), so no
signal cuts a bag write in half; then `close()` (called by the runner before destroy_node, on a
valid context, alone or composed) first takes every message still queued in the subscriptions,
then closes the bag, so a stopped run keeps every message that reached the recorder. SIGKILL
keeps every closed segment (mfi_common.bags.BagWriter): at most two periods (2 flush_period_s of
sim time) and at most flush_wall_period_s of wall time are lost.

Publishes a Heartbeat on /mfi/ready (latched) once every required subscription has matched a
publisher, and again whenever that changes.
"""

from __future__ import annotations

from typing import Any

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)

from mfi_bringup.node_params import (
    FREE_SPACE_MARGIN_BYTES,
    RECORDER_PARAMS,
)
from mfi_common import bags, cpu_weight, topics
from mfi_common.ros import qos
from mfi_common.ros.params import ParameterError, declare_all
from mfi_common.ros.runner import main_for
from mfi_common.timing import NS_PER_S
from mfi_msgs.msg import Heartbeat

NODE_NAME = 'recorder'
#: How often readiness is re-checked [s, wall]: short next to the start-up barrier, little load.
READY_CHECK_PERIOD_S = 0.05
#: How often the free disk space is checked [s, wall] (the bag's own size is checked at every
#: message): the graph records ~17 MB/s at most, far less than the margin kept free per period.
FREE_SPACE_CHECK_PERIOD_S = 0.5
#: cpu_nice: the autogroup's change tried again this often [s, wall], so many times: the kernel
#: allows unprivileged changes once per 100 ms system-wide (mfi_common.cpu_weight), and graphs
#: started together (a campaign's jobs) take turns; 5 s in all.
AUTOGROUP_RETRY_S, AUTOGROUP_TRIES = 0.11, 45
#: Exit status when the bag reached its size budget (or the disk its margin).
EXIT_OVER_BUDGET = 5
#: Named profile each stream's publishers offer (qos.py); anything else is per-wingbeat data.
_STREAM_QOS = {
    topics.CLOCK: qos.CLOCK_QOS,
    topics.SETPOINT: qos.SETPOINT_QOS,
    topics.POSITION_SETPOINT: qos.SETPOINT_QOS,
    topics.READY: qos.READY_QOS,
    topics.TRUTH_POSE: qos.VIEW_QOS,
    topics.TRUTH_TWIST: qos.VIEW_QOS,
    topics.MOCAP_POSE: qos.MOCAP_QOS,
    topics.MOCAP_TWIST: qos.MOCAP_QOS,
}


def stream_qos(topic: str) -> QoSProfile:
    """The named QoS profile the publishers of `topic` offer (WINGBEAT_QOS by default)."""
    key = topic.lstrip('/')
    for name, profile in _STREAM_QOS.items():
        if name.lstrip('/') == key:
            return profile
    return qos.WINGBEAT_QOS


def recording_qos(profile: QoSProfile) -> QoSProfile:
    """Subscription profile: the stream's reliability and durability, keep-all history."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL,
        reliability=profile.reliability,
        durability=profile.durability,
    )


def _qos_time(duration: Any) -> QosTime:
    ns = int(duration.nanoseconds)
    return QosTime(ns // NS_PER_S, ns % NS_PER_S)


def to_bag_qos(profile: QoSProfile) -> Qos:
    """rclpy QoSProfile as the rosbags Qos written to offered_qos_profiles (same enum values)."""
    history = QosHistory(int(profile.history))
    return Qos(
        history=history,
        depth=0 if history == QosHistory.KEEP_ALL else int(profile.depth),
        reliability=QosReliability(int(profile.reliability)),
        durability=QosDurability(int(profile.durability)),
        deadline=_qos_time(profile.deadline),
        lifespan=_qos_time(profile.lifespan),
        liveliness=QosLiveliness(int(profile.liveliness)),
        liveliness_lease_duration=_qos_time(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions),
    )


def parse_topic(entry: str) -> tuple[str, str]:
    """'name' or 'name:pkg/msg/Type' -> (name, type); ParameterError for an unknown name."""
    name, _, msgtype = entry.partition(':')
    if not name:
        raise ParameterError(f"parameter 'topics': empty topic name in {entry!r}")
    if msgtype:
        return name, msgtype
    try:
        return name, bags.type_for_topic(name)
    except bags.BagError as err:
        raise ParameterError(f"parameter 'topics': {err}") from None


class RecorderNode(Node):
    """Records topics into a crash-tolerant rosbag2 bag; see the module docstring."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, **kwargs)
        self.bag: bags.BagWriter | None = None
        try:
            self._setup()
        except Exception:
            self.destroy_node()  # nobody else holds this half-built node
            raise

    def _setup(self) -> None:
        p = declare_all(self, RECORDER_PARAMS)
        self.output, self.storage = p['output'], p['storage']
        entries, optional = p['topics'], p['optional_topics']
        flush_period_s, wall_period_s = p['flush_period_s'], p['flush_wall_period_s']
        self.size_budget_bytes = p['size_budget_bytes']
        if not self.output:
            raise ParameterError(
                "parameter 'output' is required: a bag directory that does not exist yet"
            )
        parsed = [parse_topic(e) for e in entries]
        names = [self.resolve_topic_name(n) for n, _ in parsed]
        if len(set(names)) != len(names):
            raise ParameterError(f"parameter 'topics' lists a topic twice: {names}")
        optional_names = {self.resolve_topic_name(n) for n in optional if n}

        store = bags.installed_typestore()  # the recorded types only (not the Jazzy store)
        ros_types = []
        for name, (_, msgtype) in zip(names, parsed, strict=True):
            try:
                bags.register_installed(store, msgtype)
                ros_types.append(_import_type(msgtype))
            except (bags.BagError, ImportError, AttributeError, ValueError) as err:
                raise ParameterError(f"parameter 'topics': {name}: {err}") from None

        self.budget_bytes, self.budget_text = self._budget()
        split_ns = round(flush_period_s * NS_PER_S) if flush_period_s > 0 else None
        try:
            self.bag = bags.BagWriter(
                self.output, self.storage, split_period_ns=split_ns, typestore=store
            )
        except bags.BagError as err:
            raise ParameterError(f"parameter 'output': {err}") from None

        self._last_clock_ns: int | None = None
        self._subs: dict[str, Any] = {}
        self._required: list[str] = []
        for (entry_name, msgtype), name, ros_type in zip(parsed, names, ros_types, strict=True):
            profile = stream_qos(entry_name)
            self.bag.add_topic(name, msgtype, [to_bag_qos(profile)])
            offset = bags.stamp_offset(msgtype, store)
            is_clock = msgtype == 'rosgraph_msgs/msg/Clock'
            self._subs[name] = self.create_subscription(
                ros_type,
                name,
                self._make_callback(name, offset, is_clock),
                recording_qos(profile),
                raw=True,
            )
            if name not in optional_names:
                self._required.append(name)

        self._ready_pub = self.create_publisher(Heartbeat, topics.READY, qos.READY_QOS)
        self._ready_state: tuple[bool, int] | None = None
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._ready_timer = self.create_timer(
            READY_CHECK_PERIOD_S, self._check_ready, clock=steady
        )
        if wall_period_s > 0:
            self._flush_timer = self.create_timer(wall_period_s, self._wall_flush, clock=steady)
        self.done_code: int | None = None
        self._disk_timer = self.create_timer(FREE_SPACE_CHECK_PERIOD_S, self._check_free_space,
                                             clock=steady)
        self._check_ready()
        weight, retry = cpu_weight.lower_cpu_weight(p['cpu_nice'])  # its threads exist by now
        self._nice_tries = 0
        if retry:  # the kernel's rate limit on autogroup changes: again from a timer
            weight.append('autogroup: again shortly')
            self._nice_timer = self.create_timer(
                AUTOGROUP_RETRY_S, lambda: self._lower_autogroup(p['cpu_nice']), clock=steady)
        self.get_logger().info(
            f'recording {len(names)} topics to {self.output} ({self.storage}, segments of '
            f'{flush_period_s:g} s sim time, wall bound {wall_period_s:g} s, size budget '
            f'{self.budget_text}{"; " + ", ".join(weight) if weight else ""})'
        )

    def _lower_autogroup(self, nice: int) -> None:
        self._nice_tries += 1
        done = cpu_weight.lower_autogroup_weight(nice)
        if done is None and self._nice_tries < AUTOGROUP_TRIES:
            return
        self._nice_timer.cancel()
        self.get_logger().info(done or f'autogroup unchanged: the kernel refused '
                                       f'{self._nice_tries} times (rate limit)')

    # -- size budget
    def _budget(self) -> tuple[int, str]:
        """The bag's size bound [bytes]: size_budget_bytes, but never more than the free space
        less FREE_SPACE_MARGIN_BYTES; ParameterError when there is no room at all."""
        room = bags.free_bytes(self.output) - FREE_SPACE_MARGIN_BYTES
        if room <= 0:
            raise ParameterError(
                f"parameter 'output': {self.output} is on a disk with "
                f'{_mib(room + FREE_SPACE_MARGIN_BYTES)} free, less than the '
                f'{_mib(FREE_SPACE_MARGIN_BYTES)} the recorder keeps free: free some space')
        if room < self.size_budget_bytes:
            return room, (f'{_mib(room)}: the free space less {_mib(FREE_SPACE_MARGIN_BYTES)}, '
                          f'below size_budget_bytes = {self.size_budget_bytes}')
        return self.size_budget_bytes, f'size_budget_bytes = {self.size_budget_bytes}'

    def _check_free_space(self) -> None:
        """The disk nearly full (by anything, not only this bag): stop before it is."""
        if self.bag is None:
            return
        free = bags.free_bytes(self.output)
        if free < FREE_SPACE_MARGIN_BYTES:
            self._stop_recording(f'the disk has only {_mib(free)} free (the recorder keeps '
                                 f'{_mib(FREE_SPACE_MARGIN_BYTES)})')

    def _stop_recording(self, why: str) -> None:
        """Over budget: close the bag (readable), log one error line, end with EXIT_OVER_BUDGET."""
        bag, self.bag = self.bag, None  # no drain: what is still queued stays out
        bag.close()
        self.get_logger().error(
            f'bag {bag.path}: {why}; bag closed (readable, {sum(bag.counts().values())} '
            'messages), recording stopped (raise record.size_budget_bytes in the scenario, or '
            'size_budget_bytes by hand)')
        self.done_code = EXIT_OVER_BUDGET

    # -- recording
    def _make_callback(self, name: str, offset: int | None, is_clock: bool):
        def on_message(data: bytes) -> None:
            self._record(name, data, offset, is_clock)

        return on_message

    def _record(self, name: str, data: bytes, offset: int | None, is_clock: bool) -> None:
        if offset is not None:
            stamp = bags.read_stamp_ns(data, offset)
        elif self._last_clock_ns is not None:
            stamp = self._last_clock_ns
        else:
            stamp = self.get_clock().now().nanoseconds
        if is_clock:
            self._last_clock_ns = (
                stamp if self._last_clock_ns is None else max(stamp, self._last_clock_ns)
            )
        if self.bag is not None:
            self.bag.write(name, stamp, data)
            if self.bag.size_bytes > self.budget_bytes:
                self._stop_recording(f'it reached its size budget ({self.bag.size_bytes} bytes '
                                     f'with its open segments closed; {self.budget_text})')

    def _wall_flush(self) -> None:
        if self.bag is not None and self.bag.pending_count:
            self.bag.flush()

    # -- start-up barrier
    def matched_subscriptions(self) -> int:
        """Subscriptions with at least one matched publisher."""
        return sum(1 for sub in self._subs.values() if sub.get_publisher_count() > 0)

    def is_ready(self) -> bool:
        """True once every required subscription has matched a publisher."""
        return all(self._subs[name].get_publisher_count() > 0 for name in self._required)

    def _check_ready(self) -> None:
        state = (self.is_ready(), self.matched_subscriptions())
        if state == self._ready_state:
            return
        self._ready_state = state
        msg = Heartbeat()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.node_name = self.get_fully_qualified_name()
        msg.ready, msg.matched_subscriptions = state
        msg.matched_publishers = 0  # the recorder has no data publishers
        self._ready_pub.publish(msg)
        if state[0]:
            self.get_logger().info(f'ready: {state[1]} subscriptions matched')

    # -- shutdown
    def drain(self) -> int:
        """Take every message still queued in the subscriptions (after a shutdown); count."""
        taken = 0
        for name, sub in self._subs.items():
            offset = (bags.stamp_offset(self.bag.topics[name].msgtype, self.bag.typestore)
                      if self.bag else None)
            is_clock = self.bag is not None and (
                self.bag.topics[name].msgtype == 'rosgraph_msgs/msg/Clock'
            )
            while True:
                try:
                    with sub.handle:
                        got = sub.handle.take_message(sub.msg_type, sub.raw)
                except Exception:  # handle already invalid: nothing more to take
                    break
                if got is None:
                    break
                self._record(name, got[0], offset, is_clock)
                taken += 1
        return taken

    def close(self) -> None:
        """Drain the subscriptions, close the bag and log the counts; idempotent."""
        if self.bag is None:
            return
        taken = self.drain()
        if self.bag is None:  # the drain took it over budget: closed already
            return
        bag, self.bag = self.bag, None
        bag.close()
        counts = bag.counts()
        lines = ', '.join(f'{name}: {n}' for name, n in counts.items())
        self.get_logger().info(
            f'bag {bag.path} closed: {sum(counts.values())} messages in '
            f'{len(bag.segments)} segments ({taken} drained at stop); {lines}'
        )


def _mib(size: int) -> str:
    return f'{size / 2**20:.0f} MiB'


def _import_type(msgtype: str) -> type:
    """The rclpy message class of 'pkg/msg/Type'."""
    package, kind, name = msgtype.split('/')
    module = __import__(f'{package}.{kind}', fromlist=[name])
    return getattr(module, name)


def main(args: list[str] | None = None) -> int:
    """Entry point: `ros2 run mfi_bringup recorder_node --ros-args -p output:=BAG`."""

    return main_for(RecorderNode, args)


if __name__ == '__main__':
    import sys

    sys.exit(main())
