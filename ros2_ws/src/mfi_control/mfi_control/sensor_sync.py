"""Collect the three sensor readings of each wingbeat and hand over complete sets in order.

Controllers (the LQR and the excitation stand-in) act once per wingbeat on the readings of wingbeat
k, producing the command for wingbeat k+1. Readings carry their wingbeat index, so arrival order
between topics does not matter; a malformed or non-finite reading is rejected, logged and counted.

Flights (a campaign through one graph, mfi_sim.stepping): a plant reset shows on each sensor
topic as its wingbeat index going back (every topic has one publisher, in order). Each topic's
readings are counted into flights that way, and only readings of one flight and one wingbeat are
combined; `flight` is the flight of the last complete set. An incomplete set of an earlier flight
(a hold answer repeated after the others) is dropped when a later flight's set completes.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from rclpy.node import Node

from mfi_common import topics
from mfi_common.ros import conversions as conv
from mfi_common.ros import qos
from mfi_msgs.msg import CompassReading, HalteresReading, OcelliReading

#: Incomplete wingbeats kept before the oldest is dropped (a sensor died or restarted).
MAX_PENDING_WINGBEATS = 64


#: The complete readings of one wingbeat, by sensor: {'ocelli': OcelliReading, 'compass': ...,
#: 'halteres': ...}.
Readings = dict[str, object]


class SensorSync:
    """Calls `on_measurement(index, end_ns, y, readings)` once per wingbeat: y of Eq. 12 (6,)
    and the three messages it came from (for controllers that use more than y)."""

    def __init__(self, node: Node,
                 on_measurement: Callable[[int, int, np.ndarray, Readings], None]) -> None:
        self._node = node
        self._on = on_measurement
        self._pending: dict[tuple[int, int], dict[str, object]] = {}  # (flight, index) -> set
        self._last: dict[str, tuple[int, int]] = {}  # per sensor: (flight, index) of the last
        self.flight = 0
        self.rejected = 0
        self.subscriptions = [
            node.create_subscription(cls, topic, lambda m, key=key: self._add(key, m),
                                     qos.WINGBEAT_QOS)
            for key, cls, topic in (('ocelli', OcelliReading, topics.OCELLI),
                                    ('compass', CompassReading, topics.COMPASS),
                                    ('halteres', HalteresReading, topics.HALTERES))
        ]

    def _add(self, key: str, msg) -> None:
        index = int(msg.wingbeat_index)
        flight, last = self._last.get(key, (0, None))
        if last is not None and index < last:
            flight += 1
        self._last[key] = (flight, index)
        slot = self._pending.setdefault((flight, index), {})
        slot[key] = msg
        if len(slot) < 3:
            if len(self._pending) > MAX_PENDING_WINGBEATS:
                oldest = min(self._pending)
                self._node.get_logger().warn(f'dropping incomplete wingbeat {oldest[1]} of '
                                             f'flight {oldest[0]}: have '
                                             f'{sorted(self._pending[oldest])}')
                del self._pending[oldest]
            return
        del self._pending[(flight, index)]
        if flight > self.flight:
            for old in [k for k in self._pending if k[0] < flight]:
                del self._pending[old]
            self.flight = flight
        try:
            y = conv.measurement_from_msgs(slot['ocelli'], slot['compass'], slot['halteres'])
        except conv.MessageError as err:
            self.rejected += 1
            self._node.get_logger().warn(f'rejected readings of wingbeat {index} '
                                         f'({self.rejected} so far): {err}')
            return
        self._on(index, conv.time_ns(msg.header.stamp), y, slot)
