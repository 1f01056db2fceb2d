"""Excitation node: kinematic commands per wingbeat from a seeded random process or a fixed
schedule. The stand-in controller until the LQR exists, and the input source for identification.

Parameters mirror mfi_control.excitation.ExcitationConfig; `schedule` is a flat list
[k0, gamma, alpha_l, alpha_r, k1, ...] of wingbeats from which a command holds (mode 'schedule').
"""

from __future__ import annotations

import numpy as np

from mfi_common.param_spec import ParameterError
from mfi_common.ros.runner import main_for
from mfi_control.command_source import CommandSource
from mfi_control.excitation import DeterministicSchedule, ExcitationConfig, RandomExcitation
from mfi_control.node_params import EXCITATION_PARAMS, SCHEDULE_ROW
from mfi_control.sensor_sync import Readings


class ExcitationNode(CommandSource):
    params = EXCITATION_PARAMS

    def __init__(self, **kwargs) -> None:
        super().__init__('excitation', **kwargs)
        p = self.p
        kind = p['kind']
        if kind == 'random':
            config = ExcitationConfig(
                distribution=p['distribution'],
                amplitude=tuple(p['amplitude']),
                hold_wingbeats=p['hold_wingbeats'],
                offset=tuple(p['offset']),
                seed=p['seed'],
            )
            self.source = RandomExcitation(config)
        else:
            flat = p['schedule']
            if len(flat) % SCHEDULE_ROW:
                raise ParameterError("parameter 'schedule' needs rows of 4 numbers "
                                     '(wingbeat, gamma, alpha_l, alpha_r)')
            rows = np.asarray(flat, dtype=float).reshape(-1, SCHEDULE_ROW)
            self.source = DeterministicSchedule([(int(r[0]), tuple(r[1:])) for r in rows])
        self.get_logger().info(f'excitation: {kind}')

    def command(self, index: int, y: np.ndarray, readings: Readings) -> tuple[float, float, float]:
        return self.source.command_for(index)


def main(args: list[str] | None = None) -> int:
    return main_for(ExcitationNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
