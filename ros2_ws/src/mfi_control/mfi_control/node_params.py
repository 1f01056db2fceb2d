"""The control nodes' parameter tables (ROS-free): what the excitation and controller nodes
declare and the launcher checks a scenario against (mfi_common.param_spec). Defaults come from
the cores' configurations."""

from __future__ import annotations

import math

from mfi_common.param_spec import ParamSpec
from mfi_common.timing import WINGBEAT_FREQUENCY_HZ
from mfi_control.excitation import DISTRIBUTIONS, ExcitationConfig
from mfi_control.lqr import (
    DEFAULT_INTEGRAL_Q_DIAG,
    DEFAULT_INTEGRAL_ZONE_RAD,
    DEFAULT_Q_DIAG,
    DEFAULT_R_DIAG,
    LARGE_ANGLE_MODES,
)
from mfi_control.model_file import N_INPUTS, N_STATES

#: Largest seed (31 bits, as the sensors').
MAX_SEED = 2**31 - 1
#: Excitation kinds: a seeded random process or a fixed schedule.
KINDS = ('random', 'schedule')
#: Entries of one schedule row: (wingbeat, gamma, alpha_l, alpha_r).
SCHEDULE_ROW = 4
#: `schedule_flights` meaning: the one schedule serves every flight.
ONE_SCHEDULE = 0

#: Both command sources (mfi_control.command_source).
COMMAND_SOURCE_PARAMS = (
    ParamSpec('frequency_hz', WINGBEAT_FREQUENCY_HZ, 'Wingbeat frequency commanded [Hz].',
              low=1.0, high=1000.0),
)

_EXC = ExcitationConfig()
#: Every parameter of both kinds is declared (a static table); each kind reads its own.
EXCITATION_PARAMS = (
    *COMMAND_SOURCE_PARAMS,
    ParamSpec('kind', 'random', 'Random process or fixed schedule.', choices=KINDS),
    ParamSpec('distribution', _EXC.distribution, 'Random: distribution of the held inputs.',
              choices=DISTRIBUTIONS),
    ParamSpec('amplitude', [float(a) for a in _EXC.amplitude],
              'Random: amplitude per input (gamma, alpha_l, alpha_r) [-].', low=0.0, high=1.0,
              length=N_INPUTS),
    ParamSpec('hold_wingbeats', _EXC.hold_wingbeats,
              'Random: wingbeats each random value is held.', low=1, high=100_000),
    ParamSpec('offset', [float(a) for a in _EXC.offset], 'Random: offset per input [-].',
              low=-1.0, high=1.0, length=N_INPUTS),
    ParamSpec('seed', _EXC.seed, 'Random: seed of the random process.', low=0, high=MAX_SEED),
    ParamSpec('schedule', [0.0] * SCHEDULE_ROW,
              'Schedule: flat list of (wingbeat, gamma, alpha_l, alpha_r) rows.'),
    ParamSpec('schedule_flights', [ONE_SCHEDULE],
              'Schedule: rows of flight 0, 1, ... in order (a flight starts at each plant reset, '
              'mfi_control.sensor_sync); [0]: one schedule for every flight.', low=0),
)

CONTROLLER_PARAMS = (
    *COMMAND_SOURCE_PARAMS,
    ParamSpec('model_file', '', 'Identified model YAML ("" = the shipped one).'),
    ParamSpec('q_diag', list(DEFAULT_Q_DIAG), 'LQR state weights (diagonal of Q).', low=0.0,
              high=1e9, length=N_STATES),
    ParamSpec('r_diag', list(DEFAULT_R_DIAG), 'LQR input weights (diagonal of R), > 0.',
              low=1e-12, high=1e9, length=N_INPUTS),
    ParamSpec('large_angle', 'none', 'Large-angle option.', choices=LARGE_ANGLE_MODES),
    ParamSpec('integral_q_diag', list(DEFAULT_INTEGRAL_Q_DIAG),
              'Integral action: weights on the integrated roll, pitch, yaw errors '
              '[1/(rad s)^2]; 0 = that angle not integrated (default: off, the paper\'s law; '
              'docs/control.md gives the documented setting).', low=0.0, high=1e9,
              length=3),
    ParamSpec('integral_zone_rad', DEFAULT_INTEGRAL_ZONE_RAD,
              'Integral action: an angle error is integrated only below this [rad].',
              low=1e-6, high=math.pi),
    *(ParamSpec(f'setpoint.{axis}', 0.0, f'Initial {axis} setpoint [rad].', low=-math.pi,
                high=math.pi) for axis in ('roll', 'pitch', 'yaw')),
)
