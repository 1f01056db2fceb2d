"""Magnetic compass node: heading from a Lorentz-force cantilever (paper Sec. III-B), once per
wingbeat."""

from __future__ import annotations

from dataclasses import replace

from mfi_common import topics
from mfi_common.ros import conversions as conv
from mfi_common.ros.params import declare
from mfi_common.ros.runner import main_for
from mfi_msgs.msg import CompassReading
from mfi_sensors.compass import Compass, CompassConfig
from mfi_sensors.sensor_node import SensorNode


class CompassNode(SensorNode):
    sensor_name = 'compass'

    def __init__(self, **kwargs) -> None:
        super().__init__(CompassReading, topics.COMPASS, **kwargs)

    def build(self) -> None:
        d = CompassConfig()
        config = replace(
            d,
            field_T=declare(self, 'field_T', d.field_T, 'Earth field magnitude [T].'),
            current_A=declare(self, 'current_A', d.current_A, 'Cantilever current [A].'),
            length_m=declare(self, 'length_m', d.length_m, 'Cantilever side length [m].'),
            noise=self.declare_noise(d.noise, 'rad of heading'),
        )
        self.core = Compass(config)
        self.get_logger().info(f'compass: k_c = {self.core.k_c:.4g} N')

    def measure(self, s: conv.WingbeatSamples) -> CompassReading:
        r = self.core.measure(s.R, self.rng)
        return conv.compass_msg(s.index, s.end_ns, float(r.raw), float(r.yaw_rad))


def main(args: list[str] | None = None) -> int:
    return main_for(CompassNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
