"""The shared shape of the three sensor nodes: subscribe to the plant's per-wingbeat output,
convert it, call the sensor core, publish one reading per wingbeat stamped with the wingbeat's end
in sim time and carrying its wingbeat index.

A malformed or non-finite plant message is rejected, logged and counted (`rejected`), never a
crash. The subscription is raw: the callback reads the serialized message's fields itself
(conversions.samples_from_cdr), without rclpy building a PlantWingbeat first (which cost more
than the measurement).
Noise comes from a numpy Generator seeded by the `seed` parameter through the same SeedSequence
spawn as mfi_sensors.suite.SensorSuite, so a node and the batch path draw the same noise.

Flights: a plant reset shows here as the wingbeat index going back (the new pre-flight hold
follows the last flown wingbeat on the one plant topic, in order). That starts the next flight:
the repeat cache is cleared and, with `flight_seeds`, the noise stream restarts from the flight's
seed, as a fresh SensorSuite(seed) does in the batch path. The cores keep nothing else between
wingbeats (each reading is computed from one wingbeat's samples; noise bias and scale are
constants), so nothing of one flight reaches the next.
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
from mfi_sensors.node_params import NO_FLIGHT_SEEDS
from mfi_sensors.noise import NoiseModel, sensor_generator


class SensorNode(Node):
    """Base: subclasses set `sensor_name` and `params` (their table, mfi_sensors.node_params),
    build their core in `build` from the declared values `self.p`, implement `measure`."""

    sensor_name = ''
    params: tuple[ParamSpec, ...] = ()

    def __init__(self, out_type: type, out_topic: str, **kwargs: Any) -> None:
        super().__init__(self.sensor_name, **kwargs)
        self.p = declare_all(self, self.params)
        self.seed = self.p['seed']
        seeds = self.p['flight_seeds']
        self.flight_seeds = [] if seeds == [NO_FLIGHT_SEEDS] else seeds
        self.build()
        self.flight = 0  # flights seen (plant resets)
        self._last_index: int | None = None
        self.rng = sensor_generator(self.flight_seeds[0] if self.flight_seeds else self.seed,
                                    self.sensor_name)
        self.rejected = 0
        self.published = 0
        # The last reply and what it answered: a repeated plant message (the plant's hello
        # retry) gets the same reply, without a new noise draw.
        self._last_key: tuple[int, bytes] | None = None
        self._last_out = None
        self.pub = self.create_publisher(out_type, out_topic, qos.WINGBEAT_QOS)
        self.sub = self.create_subscription(
            PlantWingbeat, topics.PLANT_WINGBEAT, self._on_wingbeat, qos.WINGBEAT_QOS, raw=True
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

    def _new_flight(self) -> None:
        """The plant was reset: the next flight starts (see the module docstring)."""
        self.flight += 1
        self._last_key = self._last_out = None
        if self.flight < len(self.flight_seeds):
            self.rng = sensor_generator(self.flight_seeds[self.flight], self.sensor_name)
        elif self.flight_seeds:
            self.get_logger().error(f'flight {self.flight}: flight_seeds has only '
                                    f'{len(self.flight_seeds)} seeds; the noise stream goes on')

    def _on_wingbeat(self, data: bytes) -> None:
        """One serialized PlantWingbeat (the raw subscription's bytes)."""
        try:
            samples = conv.samples_from_cdr(data)
        except conv.MessageError as err:
            self._reject(conv.wingbeat_index_from_cdr(data), err)
            return
        # Not the bytes themselves: a republished message may differ in its padding bytes.
        key = (samples.index, samples.R.tobytes())
        if key == self._last_key:
            self.pub.publish(self._last_out)
            return
        try:
            if self._last_index is not None and samples.index < self._last_index:
                self._new_flight()
            self._last_index = samples.index
            out = self.measure(samples)
        except SensorInputError as err:
            self._reject(samples.index, err)
            return
        self.pub.publish(out)
        self.published += 1
        self._last_key, self._last_out = key, out

    def _reject(self, index: int | None, err: Exception) -> None:
        self.rejected += 1
        self.get_logger().warn(f'rejected plant message {"?" if index is None else index} '
                               f'({self.rejected} so far): {err}')
