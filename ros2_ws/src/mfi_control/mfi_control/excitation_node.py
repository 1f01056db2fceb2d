"""Excitation node: kinematic commands per wingbeat from a seeded random process or a fixed
schedule. The stand-in controller until the LQR exists, and the input source for identification.

Parameters mirror mfi_control.excitation.ExcitationConfig; `schedule` is a flat list
[k0, gamma, alpha_l, alpha_r, k1, ...] of wingbeats from which a command holds (mode 'schedule').
"""

from __future__ import annotations

import numpy as np

from mfi_common.ros.params import ParameterError, declare
from mfi_common.ros.runner import main_for
from mfi_control.command_source import CommandSource
from mfi_control.excitation import DeterministicSchedule, ExcitationConfig, RandomExcitation
from mfi_control.sensor_sync import Readings

KINDS = ('random', 'schedule')


class ExcitationNode(CommandSource):
    def __init__(self, **kwargs) -> None:
        super().__init__('excitation', **kwargs)
        d = ExcitationConfig()
        kind = declare(self, 'kind', 'random', 'Random process or fixed schedule.',
                       choices=KINDS)
        if kind == 'random':
            config = ExcitationConfig(
                distribution=declare(self, 'distribution', d.distribution,
                                     'Distribution of the held inputs.',
                                     choices=('uniform', 'gaussian', 'prbs')),
                amplitude=tuple(declare(self, 'amplitude', [float(a) for a in d.amplitude],
                                        'Amplitude per input (gamma, alpha_l, alpha_r) [-].',
                                        low=0.0, high=1.0)),
                hold_wingbeats=declare(self, 'hold_wingbeats', d.hold_wingbeats,
                                       'Wingbeats each random value is held.', low=1,
                                       high=100_000),
                offset=tuple(declare(self, 'offset', [float(a) for a in d.offset],
                                     'Offset per input [-].', low=-1.0, high=1.0)),
                seed=declare(self, 'seed', d.seed, 'Seed of the random process.', low=0,
                             high=2**31 - 1),
            )
            self.source = RandomExcitation(config)
        else:
            flat = declare(self, 'schedule', [0.0, 0.0, 0.0, 0.0],
                           'Flat list of (wingbeat, gamma, alpha_l, alpha_r) rows.')
            if len(flat) % 4:
                raise ParameterError("parameter 'schedule' needs rows of 4 numbers "
                                     '(wingbeat, gamma, alpha_l, alpha_r)')
            rows = np.asarray(flat, dtype=float).reshape(-1, 4)
            self.source = DeterministicSchedule([(int(r[0]), tuple(r[1:])) for r in rows])
        self.get_logger().info(f'excitation: {kind}')

    def command(self, index: int, y: np.ndarray, readings: Readings) -> tuple[float, float, float]:
        return self.source.command_for(index)


def main(args: list[str] | None = None) -> int:
    return main_for(ExcitationNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
