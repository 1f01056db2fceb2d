"""Magnetic compass node: heading from a Lorentz-force cantilever (paper Sec. III-B), once per
wingbeat."""

from __future__ import annotations

from dataclasses import replace

from mfi_common import topics
from mfi_common.ros import conversions as conv
from mfi_common.ros.runner import main_for
from mfi_msgs.msg import CompassReading
from mfi_sensors.compass import Compass, CompassConfig
from mfi_sensors.node_params import COMPASS_PARAMS
from mfi_sensors.sensor_node import SensorNode


class CompassNode(SensorNode):
    sensor_name = 'compass'
    params = COMPASS_PARAMS

    def __init__(self, **kwargs) -> None:
        super().__init__(CompassReading, topics.COMPASS, **kwargs)

    def build(self) -> None:
        p = self.p
        config = replace(
            CompassConfig(),
            field_T=p['field_T'],
            current_A=p['current_A'],
            length_m=p['length_m'],
            noise=self.noise(),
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
