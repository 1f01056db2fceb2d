"""Excitation node: kinematic commands per wingbeat from a seeded random process or a fixed
schedule. The stand-in controller until the LQR exists, and the input source for identification.

Parameters mirror mfi_control.excitation.ExcitationConfig; `schedule` is a flat list
[k0, gamma, alpha_l, alpha_r, k1, ...] of wingbeats from which a command holds (mode 'schedule').
With `schedule_flights` (rows per flight) the rows are one schedule per flight, flight n's
commands drawn from the n-th (flights as mfi_control.sensor_sync counts them: plant resets).
"""

from __future__ import annotations

import numpy as np

from mfi_common.param_spec import ParameterError
from mfi_common.ros.runner import main_for
from mfi_control.command_source import CommandSource
from mfi_control.excitation import DeterministicSchedule, ExcitationConfig, RandomExcitation
from mfi_control.node_params import EXCITATION_PARAMS, ONE_SCHEDULE, SCHEDULE_ROW
from mfi_control.sensor_sync import Readings


class ExcitationNode(CommandSource):
    params = EXCITATION_PARAMS

    def __init__(self, **kwargs) -> None:
        super().__init__('excitation', **kwargs)
        p = self.p
        kind = p['kind']
        self.flights: list[DeterministicSchedule] = []  # schedule_flights: one per flight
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
            counts = p['schedule_flights']
            one = counts == [ONE_SCHEDULE]
            if not one and (sum(counts) != len(rows) or ONE_SCHEDULE in counts):
                raise ParameterError(f"parameter 'schedule_flights' = {counts}: the rows per "
                                     f'flight must be >= 1 and add up to the {len(rows)} rows '
                                     "of 'schedule'")
            ends = np.cumsum([len(rows)] if one else counts)
            schedules = [DeterministicSchedule([(int(r[0]), tuple(r[1:])) for r in rows[a:b]])
                         for a, b in zip([0, *ends[:-1]], ends, strict=True)]
            self.source = schedules[0]
            self.flights = [] if one else schedules
        self._warned = False
        self.get_logger().info(f'excitation: {kind}')

    def command(self, index: int, y: np.ndarray, readings: Readings) -> tuple[float, float, float]:
        flight = self.sync.flight
        if flight and self.flights:
            if flight < len(self.flights):
                return self.flights[flight].command_for(index)
            if not self._warned:
                self._warned = True
                self.get_logger().error(f'flight {flight}: schedule_flights has only '
                                        f'{len(self.flights)} flights; the last one is repeated')
            return self.flights[-1].command_for(index)
        return self.source.command_for(index)


def main(args: list[str] | None = None) -> int:
    return main_for(ExcitationNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
