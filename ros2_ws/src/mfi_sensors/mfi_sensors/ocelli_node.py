"""Ocelli node: roll and pitch from four photoreceptors (paper Sec. III-A), once per wingbeat."""

from __future__ import annotations

from dataclasses import replace

from mfi_common import topics
from mfi_common.ros import conversions as conv
from mfi_common.ros.params import declare
from mfi_common.ros.runner import main_for
from mfi_msgs.msg import OcelliReading
from mfi_sensors.ocelli import Ocelli, OcelliConfig
from mfi_sensors.sensor_node import SensorNode


class OcelliNode(SensorNode):
    sensor_name = 'ocelli'

    def __init__(self, **kwargs) -> None:
        super().__init__(OcelliReading, topics.OCELLI, **kwargs)

    def build(self) -> None:
        d = OcelliConfig()
        config = replace(
            d,
            elevation_rad=declare(
                self,
                'elevation_rad',
                d.elevation_rad,
                'Receptor elevation above the body x-y plane [rad].',
            ),
            acceptance_half_angle_rad=declare(
                self,
                'acceptance_half_angle_rad',
                d.acceptance_half_angle_rad,
                'Acceptance cone half-angle [rad].',
            ),
            sky_model=declare(
                self,
                'sky_model',
                d.sky_model,
                'Sky radiance model.',
                choices=('horizon', 'cosine'),
            ),
            noise=self.declare_noise(d.noise, 'fraction of full scale'),
        )
        self.core = Ocelli(config)
        c = self.core.constants
        self.get_logger().info(
            f'ocelli: Proposition 1 constants k_min={c.k_min:.4f}, '
            f'k_o={c.k_o:.4f}, k_max={c.k_max:.4f}'
        )

    def measure(self, s: conv.WingbeatSamples) -> OcelliReading:
        r = self.core.measure(s.R, self.rng)
        return conv.ocelli_msg(s.index, s.end_ns, r.receptors, r.raw, r.roll_pitch_rad)


def main(args: list[str] | None = None) -> int:
    return main_for(OcelliNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
