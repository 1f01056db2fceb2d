"""Ocelli node: roll and pitch from four photoreceptors (paper Sec. III-A), once per wingbeat."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from mfi_common import topics
from mfi_common.ros import conversions as conv
from mfi_common.ros.runner import main_for
from mfi_msgs.msg import OcelliReading
from mfi_sensors.node_params import OCELLI_PARAMS
from mfi_sensors.ocelli import Ocelli, OcelliConfig
from mfi_sensors.sensor_node import SensorNode


class OcelliNode(SensorNode):
    sensor_name = 'ocelli'
    params = OCELLI_PARAMS

    def __init__(self, **kwargs) -> None:
        super().__init__(OcelliReading, topics.OCELLI, **kwargs)

    def build(self) -> None:
        p = self.p
        config = replace(
            OcelliConfig(),
            elevation_rad=p['elevation_rad'],
            acceptance_half_angle_rad=p['acceptance_half_angle_rad'],
            sky_model=p['sky_model'],
            noise=self.noise(),
        )
        self.core = Ocelli(config)
        self.core.receptor_intensities(np.eye(3))  # load the numba spline now, not in wingbeat -1
        c = self.core.constants
        self.get_logger().info(
            f'ocelli: Proposition 1 constants k_min={c.k_min:.4f}, '
            f'k_o={c.k_o:.4f}, k_max={c.k_max:.4f}'
        )

    def measure(self, s: conv.WingbeatSamples) -> OcelliReading:
        r = self.core.measure(s.R, self.rng)
        return conv.ocelli_msg(s.index, s.end_ns, r.receptors, r.raw, r.roll_pitch_rad)


def warm_up() -> None:
    """Load the numba spline from its cache (the zygote runs this once, NodeSpec.warm_up)."""
    Ocelli().receptor_intensities(np.eye(3))


def main(args: list[str] | None = None) -> int:
    return main_for(OcelliNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
