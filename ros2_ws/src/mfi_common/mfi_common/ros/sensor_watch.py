"""The liveness watch of the node that owns time (the plant, or a hardware driver), ROS side:
subscriptions to the answer topics (the sensors', and the mocap's bundle when the graph has the
mocap node: the owner's `watch_topics`) that exist only while a command is late (no
subscriptions on the per-wingbeat path). mfi_sim.stepping decides when to start and end the watch
and hears what it sees; this names the nodes behind a topic."""

from __future__ import annotations

from collections.abc import Callable, Iterable

from rclpy.node import Node

from mfi_common import topics
from mfi_common.ros import qos
from mfi_msgs.msg import CompassReading, HalteresReading, MocapWingbeat, OcelliReading

SENSOR_TYPES = {topics.OCELLI: OcelliReading, topics.COMPASS: CompassReading,
                topics.HALTERES: HalteresReading}
#: The message type of every topic the watch can listen to (mfi_common.topics.ANSWER_TOPICS).
ANSWER_TYPES = {**SENSOR_TYPES, topics.MOCAP_WINGBEAT: MocapWingbeat}


class SensorWatch:
    """`on_reading(topic, wingbeat_index)` for every reading seen while the watch is on."""

    def __init__(self, node: Node, on_reading: Callable[[str, int], None],
                 watched: Iterable[str] = topics.SENSOR_TOPICS) -> None:
        self._node = node
        self._on_reading = on_reading
        self._types = {name: ANSWER_TYPES[name] for name in watched}
        self._subs: list = []

    def set(self, on: bool) -> None:
        """Subscribe to the watched topics, or drop those subscriptions."""
        for sub in self._subs:
            self._node.destroy_subscription(sub)
        self._subs = [self._node.create_subscription(
            cls, name, lambda msg, name=name: self._on_reading(name, int(msg.wingbeat_index)),
            qos.WINGBEAT_QOS) for name, cls in self._types.items()] if on else []

    @property
    def matched(self) -> bool:
        """The watch is on and each of its subscriptions has a publisher."""
        return bool(self._subs) and all(sub.get_publisher_count() for sub in self._subs)

    def publishers(self, names: Iterable[str]) -> str:
        """The nodes that publish the topics `names` (the ones to look at)."""
        node = self._node
        found = sorted({f'{i.node_namespace.rstrip("/")}/{i.node_name}' for t in names
                        for i in node.get_publishers_info_by_topic(node.resolve_topic_name(t))})
        return ', '.join(found) or 'nobody'
