"""Start-up barrier: no message is published before its subscribers are matched.

Every node reports on /mfi/ready (Heartbeat, latched) once each of its publishers has matched every
subscription the graph shows on its topic (at least one), each of its subscriptions every
publisher (at least one) and each of its service clients its service. The plant (or a
driver) starts the first wingbeat only when every node it waits for has reported ready and its own
publishers are matched. Checks run on a steady-clock timer, never a sleep.

Matching is asynchronous on both sides of an edge, so a report can still race a peer's discovery.
The hello round trip closes that gap: the plant re-publishes the pre-flight hold until command 0
comes back, and every node answers a repeated wingbeat index with its cached reply (no new noise
draw), so a repeat changes nothing in the recorded data.
"""

from __future__ import annotations

from collections.abc import Iterable

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from mfi_common import topics
from mfi_common.param_spec import EXPECTED_SUBSCRIBERS
from mfi_common.phases import mark
from mfi_msgs.msg import Heartbeat

from . import qos

#: How often endpoint matching is checked [s] (steady clock) until the node is ready.
CHECK_PERIOD_S = 0.02
#: ... and once it is [s]: a loss of readiness during a flight is still reported, while the graph
#: queries (a few % of each node's CPU at 50 Hz in a flight) mostly stop.
READY_RECHECK_PERIOD_S = 1.0


def steady_clock() -> Clock:
    return Clock(clock_type=ClockType.STEADY_TIME)


def declare_expected_subscribers(node: Node) -> dict[str, int]:
    """The `expected_subscribers` parameter: ['topic=count', ...] from the launcher, which knows
    the whole graph. A publisher is matched only when it has that many subscriptions: the graph's
    own view can lag behind (most of all across hosts), and a message sent before a subscriber
    has matched is lost to it. Empty (nodes started by hand): the graph's view is used."""
    from .params import ParameterError, declare_spec

    entries = declare_spec(node, EXPECTED_SUBSCRIBERS)
    out: dict[str, int] = {}
    for entry in entries:
        if not entry:
            continue
        topic, sep, count = entry.partition('=')
        if not sep or not count.isdigit():
            raise ParameterError(f"parameter 'expected_subscribers': {entry!r} is not "
                                 "'topic=count' with a count >= 0")
        out[topic.strip('/')] = int(count)
    return out


def subscribers_needed(node: Node, publisher, expected: dict[str, int], minimum: int = 1) -> int:
    """How many matched subscriptions make `publisher` ready."""
    name = publisher.topic_name
    return max(minimum, node.count_subscribers(name), expected.get(name.strip('/'), 0))


class ReadyReporter:
    """Publishes this node's readiness on /mfi/ready when its endpoints have matched.

    `publishers`: each a publisher (ready with at least one subscription, and what the graph
    expects) or (publisher, minimum): a stream that may have no reader at all (the mocap's pose
    views) passes minimum 0 and is ready once it has what the graph expects."""

    def __init__(self, node: Node, publishers: Iterable = (),
                 subscriptions: Iterable = (), clients: Iterable = ()) -> None:
        self._node = node
        self._pubs = [p if isinstance(p, tuple) else (p, 1) for p in publishers]
        self._subs = list(subscriptions)
        self._clients = list(clients)  # service clients: ready once their service is
        self._expected = declare_expected_subscribers(node)
        self._out = node.create_publisher(Heartbeat, topics.READY, qos.READY_QOS)
        self._last: tuple | None = None
        self.ready = False
        self._clock = steady_clock()
        self._checked_ns = 0
        self._timer = node.create_timer(CHECK_PERIOD_S, self._check, clock=self._clock)

    def watch(self, publishers: Iterable = (), subscriptions: Iterable = ()) -> None:
        """Also wait for these endpoints (created after the reporter, by a subclass); a
        publisher as in the constructor (alone, or (publisher, minimum))."""
        self._pubs.extend(p if isinstance(p, tuple) else (p, 1) for p in publishers)
        self._subs.extend(subscriptions)

    def _check(self) -> None:
        now_ns = self._clock.now().nanoseconds
        if self.ready and now_ns - self._checked_ns < READY_RECHECK_PERIOD_S * 1e9:
            return
        self._checked_ns = now_ns
        node = self._node
        pubs = sum(1 for p, minimum in self._pubs if p.get_subscription_count()
                   >= subscribers_needed(node, p, self._expected, minimum))
        subs = sum(1 for s in self._subs if s.get_publisher_count()
                   >= max(1, node.count_publishers(s.topic_name)))
        ready = (pubs == len(self._pubs) and subs == len(self._subs)
                 and all(c.service_is_ready() for c in self._clients))
        state = (ready, pubs, subs)
        if state != self._last:
            msg = Heartbeat(node_name=self._node.get_fully_qualified_name(), ready=ready,
                            matched_publishers=pubs, matched_subscriptions=subs)
            msg.header.stamp = self._node.get_clock().now().to_msg()
            self._out.publish(msg)
            self._last = state
            if ready:
                mark(f'ready {self._node.get_name()}')
        self.ready = ready


class ReadyBarrier:
    """Waits for the nodes named in `required` to report ready (names with or without '/') and
    for the waiting node's own `publishers`, given as (publisher, minimum): each must match what
    the graph will have on its topic (`expected_subscribers`), and at least `minimum`."""

    def __init__(self, node: Node, required: Iterable[str],
                 publishers: Iterable[tuple[object, int]] = ()) -> None:
        self.required = {('/' + n.lstrip('/')) for n in required if n}
        self.seen: dict[str, bool] = {}
        self._node = node
        self._pubs = list(publishers)
        self._expected = declare_expected_subscribers(node) if self._pubs else {}
        self._sub = node.create_subscription(Heartbeat, topics.READY, self._on_ready,
                                             qos.READY_QOS)

    def _on_ready(self, msg: Heartbeat) -> None:
        self.seen[msg.node_name] = bool(msg.ready)

    def missing(self) -> list[str]:
        """The nodes not ready yet, then the own publishers not matched yet."""
        nodes = sorted(n for n in self.required if not self.seen.get(n, False))
        return nodes + [
            f'{p.topic_name} ({have}/{need} subscriptions)' for p, minimum in self._pubs
            if (have := p.get_subscription_count())
            < (need := subscribers_needed(self._node, p, self._expected, minimum))]

    @property
    def passed(self) -> bool:
        return not self.missing()
