"""Halteres node: the mean body rate over the last wingbeat (paper Sec. III-C, Eq. 7), once per
wingbeat, from the Eq. 7 smoothed model or the demodulated Coriolis model (parameter `model`)."""

from __future__ import annotations

from dataclasses import replace

from mfi_common import topics
from mfi_common.ros import conversions as conv
from mfi_common.ros.params import declare
from mfi_common.ros.runner import main_for
from mfi_msgs.msg import HalteresReading
from mfi_sensors.halteres import Halteres, HalteresConfig
from mfi_sensors.sensor_node import SensorNode


class HalteresNode(SensorNode):
    sensor_name = 'halteres'

    def __init__(self, **kwargs) -> None:
        super().__init__(HalteresReading, topics.HALTERES, **kwargs)

    def build(self) -> None:
        d = HalteresConfig()
        config = replace(
            d,
            model=declare(
                self, 'model', d.model, 'Haltere model.', choices=('smoothed', 'coriolis')
            ),
            gain=tuple(
                declare(
                    self,
                    'gain',
                    [float(g) for g in d.gain],
                    'Eq. 7 gains k_o1..k_o3 [raw units per rad/s].',
                )
            ),
            noise=self.declare_noise(d.noise, 'rad/s'),
        )
        self.core = Halteres(config)

    def measure(self, s: conv.WingbeatSamples) -> HalteresReading:
        r = self.core.measure(s.omega_rad_s, self.rng)
        return conv.halteres_msg(s.index, s.end_ns, r.raw, r.rates_rad_s)


def main(args: list[str] | None = None) -> int:
    return main_for(HalteresNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
