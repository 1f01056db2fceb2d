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
from mfi_control.position import INNER_Q_DIAG, Dither, OuterLoopConfig
from mfi_control.reduced_rate import MAX_COMMAND_PERIOD_WINGBEATS, PERIOD_ESTIMATES
from mfi_control.trajectory import TRAJECTORY_KINDS, Trajectory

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
    ParamSpec('command_period_wingbeats', 1,
              'Command every N wingbeats, held in between; the LQR designed on the lifted '
              'N-wingbeat model (1 = the paper\'s law; docs/control.md).', low=1,
              high=MAX_COMMAND_PERIOD_WINGBEATS),
    ParamSpec('period_estimate', 'last', 'N > 1: the state at a boundary from the period\'s '
              'readings (the last one, or all propagated with the model and averaged).',
              choices=PERIOD_ESTIMATES),
    *(ParamSpec(f'setpoint.{axis}', 0.0, f'Initial {axis} setpoint [rad].', low=-math.pi,
                high=math.pi) for axis in ('roll', 'pitch', 'yaw')),
)

#: The position controller's synchronisation: 'lockstep' waits for wingbeat k's MocapWingbeat
#: bundle and its three readings; 'latest' acts on the readings with the latest poses (paced mode,
#: or a real arena's pose topic).
POSITION_SYNC_MODES = ('lockstep', 'latest')
_OUT = OuterLoopConfig()
_TRAJ = Trajectory()
#: Largest reference offset accepted [m] (an arena is a few metres).
MAX_REFERENCE_M = 100.0

POSITION_CONTROLLER_PARAMS = (
    ParamSpec('model_file', '', 'Model YAML with the attitude model at the hover frequency and '
              'the translational model ("" = the shipped hover model).'),
    ParamSpec('q_diag', list(INNER_Q_DIAG), 'Inner attitude LQR state weights (diagonal of Q).',
              low=0.0, high=1e9, length=N_STATES),
    ParamSpec('r_diag', list(DEFAULT_R_DIAG), 'Inner attitude LQR input weights, > 0.',
              low=1e-12, high=1e9, length=N_INPUTS),
    ParamSpec('outer.q_horizontal', list(_OUT.q_horizontal),
              'Outer LQR weights (integral, position, velocity) of x and y.', low=0.0, high=1e12,
              length=3),
    ParamSpec('outer.q_vertical', list(_OUT.q_vertical),
              'Outer LQR weights (integral, position, velocity) of z.', low=0.0, high=1e12,
              length=3),
    ParamSpec('outer.r', list(_OUT.r), 'Outer LQR weights on (roll_sp, pitch_sp [rad], df [Hz]).',
              low=1e-12, high=1e12, length=3),
    ParamSpec('max_tilt_rad', _OUT.max_tilt_rad, 'Largest tilt setpoint [rad].', low=0.01,
              high=1.0),
    ParamSpec('frequency_min_hz', _OUT.frequency_range_hz[0], 'Lowest lift frequency [Hz].',
              low=1.0, high=1000.0),
    ParamSpec('frequency_max_hz', _OUT.frequency_range_hz[1], 'Highest lift frequency [Hz].',
              low=1.0, high=1000.0),
    ParamSpec('max_frequency_step_hz', _OUT.max_frequency_step_hz,
              'Largest frequency change between wingbeats [Hz] (continuous thorax inputs).',
              low=0.01, high=100.0),
    ParamSpec('attitude_frequency_rtol', _OUT.attitude_frequency_rtol,
              'Allowed relative gap between the attitude model and the hover frequency.',
              low=0.0, high=1.0),
    ParamSpec('sync', 'lockstep', 'Wait for each wingbeat\'s mocap bundle, or use the latest '
              'poses.', choices=POSITION_SYNC_MODES),
    ParamSpec('filter.position_noise_m', 1e-4, 'Mocap position noise the filter assumes [m].',
              low=1e-9, high=1.0),
    ParamSpec('filter.accel_noise_m_s2', 0.3, 'Model acceleration error the filter assumes '
              '[m/s^2].', low=1e-6, high=100.0),
    ParamSpec('trajectory.kind', _TRAJ.kind, 'Reference: point, step or circle.',
              choices=TRAJECTORY_KINDS),
    ParamSpec('trajectory.position', list(_TRAJ.position_m), 'Hold / start point [m, fixed '
              'frame].', low=-MAX_REFERENCE_M, high=MAX_REFERENCE_M, length=3),
    ParamSpec('trajectory.yaw', 0.0, 'Heading [rad].', low=-math.pi, high=math.pi),
    ParamSpec('trajectory.step', list(_TRAJ.step_m), 'Step: offset [m, fixed frame].',
              low=-MAX_REFERENCE_M, high=MAX_REFERENCE_M, length=3),
    ParamSpec('trajectory.start_s', _TRAJ.start_s, 'Step / circle start [s, sim time].',
              low=0.0, high=1e6),
    ParamSpec('trajectory.radius_m', _TRAJ.radius_m, 'Circle radius [m].', low=1e-4,
              high=MAX_REFERENCE_M),
    ParamSpec('trajectory.speed_m_s', _TRAJ.speed_m_s, 'Circle speed [m/s].', low=-10.0,
              high=10.0),
    ParamSpec('trajectory.ramp_s', _TRAJ.ramp_s, 'Circle speed ramp [s].', low=0.0, high=1e3),
    ParamSpec('dither.frequency_hz', 0.0, 'Identification dither: frequency amplitude [Hz].',
              low=0.0, high=20.0),
    ParamSpec('dither.tilt_rad', 0.0, 'Identification dither: tilt amplitude [rad].', low=0.0,
              high=0.3),
    ParamSpec('dither.hold_wingbeats', 10, 'Identification dither: wingbeats per draw.', low=1,
              high=100_000),
    ParamSpec('seed', 0, 'Seed of the dither.', low=0, high=MAX_SEED),
)


def trajectory_from(p: dict) -> Trajectory:
    """The Trajectory of the position controller's ``trajectory.*`` parameters."""
    return Trajectory(kind=p['trajectory.kind'], position_m=tuple(p['trajectory.position']),
                      yaw_rad=p['trajectory.yaw'], step_m=tuple(p['trajectory.step']),
                      start_s=p['trajectory.start_s'], radius_m=p['trajectory.radius_m'],
                      speed_m_s=p['trajectory.speed_m_s'], ramp_s=p['trajectory.ramp_s'])


def outer_config_from(p: dict) -> OuterLoopConfig:
    """The OuterLoopConfig of the position controller's parameters."""
    return OuterLoopConfig(
        q_horizontal=tuple(p['outer.q_horizontal']), q_vertical=tuple(p['outer.q_vertical']),
        r=tuple(p['outer.r']), max_tilt_rad=p['max_tilt_rad'],
        frequency_range_hz=(p['frequency_min_hz'], p['frequency_max_hz']),
        attitude_frequency_rtol=p['attitude_frequency_rtol'],
        max_frequency_step_hz=p['max_frequency_step_hz'],
        dither=Dither(p['dither.frequency_hz'], p['dither.tilt_rad'], p['dither.hold_wingbeats'],
                      p['seed']))
