"""The shared shape of the three sensor nodes: subscribe to the plant's per-wingbeat output,
convert it, call the sensor core, publish one reading per wingbeat stamped with the wingbeat's end
in sim time and carrying its wingbeat index.

A malformed or non-finite plant message is rejected, logged and counted (`rejected`), never a
crash.
Noise comes from a numpy Generator seeded by the `seed` parameter through the same SeedSequence
spawn as mfi_sensors.suite.SensorSuite, so a node and the batch path draw the same noise.
"""

from __future__ import annotations

from typing import Any

from rclpy.node import Node

from mfi_common import topics
from mfi_common.param_spec import ParamSpec
from mfi_common.ros import conversions as conv
from mfi_common.ros import qos
from mfi_common.ros.barrier import ReadyReporter
from mfi_common.ros.params import declare_all
from mfi_msgs.msg import PlantWingbeat
from mfi_sensors.errors import SensorInputError
from mfi_sensors.noise import NoiseModel
from mfi_sensors.suite import sensor_generator


class SensorNode(Node):
    """Base: subclasses set `sensor_name` and `params` (their table, mfi_sensors.node_params),
    build their core in `build` from the declared values `self.p`, implement `measure`."""

    sensor_name = ''
    params: tuple[ParamSpec, ...] = ()

    def __init__(self, out_type: type, out_topic: str, **kwargs: Any) -> None:
        super().__init__(self.sensor_name, **kwargs)
        self.p = declare_all(self, self.params)
        self.seed = self.p['seed']
        self.build()
        self.rng = sensor_generator(self.seed, self.sensor_name)
        self.rejected = 0
        self.published = 0
        # The last reply and what it answered: a repeated plant message (the plant's hello
        # retry) gets the same reply, without a new noise draw.
        self._last_key: tuple[int, bytes] | None = None
        self._last_out = None
        self.pub = self.create_publisher(out_type, out_topic, qos.WINGBEAT_QOS)
        self.sub = self.create_subscription(
            PlantWingbeat, topics.PLANT_WINGBEAT, self._on_wingbeat, qos.WINGBEAT_QOS
        )
        self.ready = ReadyReporter(self, [self.pub], [self.sub])

    def noise(self) -> NoiseModel:
        """The declared noise.std, noise.bias, noise.scale_error as the core's NoiseModel."""
        return NoiseModel(std=self.p['noise.std'], bias=self.p['noise.bias'],
                          scale_error=self.p['noise.scale_error'])

    def build(self) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def measure(self, samples: conv.WingbeatSamples):  # pragma: no cover - abstract
        raise NotImplementedError

    def _on_wingbeat(self, msg: PlantWingbeat) -> None:
        key = (int(msg.wingbeat_index), bytes(msg.rotation))
        if key == self._last_key:
            self.pub.publish(self._last_out)
            return
        try:
            samples = conv.samples_from_msg(msg)
            out = self.measure(samples)
        except (conv.MessageError, SensorInputError) as err:
            self.rejected += 1
            self.get_logger().warn(
                f'rejected plant message {msg.wingbeat_index} ({self.rejected} so far): {err}'
            )
            return
        self.pub.publish(out)
        self.published += 1
        self._last_key, self._last_out = key, out
