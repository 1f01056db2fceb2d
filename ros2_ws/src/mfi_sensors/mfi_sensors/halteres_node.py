"""Halteres node: the mean body rate over the last wingbeat (paper Sec. III-C, Eq. 7), once per
wingbeat, from the Eq. 7 smoothed model or the demodulated Coriolis model (parameter `model`)."""

from __future__ import annotations

from dataclasses import replace

from mfi_common import topics
from mfi_common.ros import conversions as conv
from mfi_common.ros.runner import main_for
from mfi_msgs.msg import HalteresReading
from mfi_sensors.halteres import Halteres, HalteresConfig
from mfi_sensors.node_params import HALTERES_PARAMS
from mfi_sensors.sensor_node import SensorNode


class HalteresNode(SensorNode):
    sensor_name = 'halteres'
    params = HALTERES_PARAMS

    def __init__(self, **kwargs) -> None:
        super().__init__(HalteresReading, topics.HALTERES, **kwargs)

    def build(self) -> None:
        p = self.p
        config = replace(
            HalteresConfig(),
            model=p['model'],
            gain=tuple(p['gain']),
            noise=self.noise(),
        )
        self.core = Halteres(config)

    def measure(self, s: conv.WingbeatSamples) -> HalteresReading:
        r = self.core.measure(s.omega_rad_s, self.rng)
        return conv.halteres_msg(s.index, s.end_ns, r.raw, r.rates_rad_s)


def main(args: list[str] | None = None) -> int:
    return main_for(HalteresNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
