"""The options of the MFI environments: one table (key, default, allowed range, meaning), one
validation, shared by the single and the vectorised environment.

Every option is checked at construction; a bad value raises :class:`GymConfigError` naming the key
and its allowed range, an unknown key raises it with the closest known key (as scenario validation
does). Defaults come from the stack's own definitions (the paper's Q and R from mfi_control.lqr,
the command limit from mfi_common.command, the lift range from mfi_control.position).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from typing import Any

from mfi_common.command import INPUT_LIMIT
from mfi_control.lqr import DEFAULT_Q_DIAG, DEFAULT_R_DIAG
from mfi_control.position import DEFAULT_MAX_FREQUENCY_STEP_HZ

__all__ = ['TASKS', 'EnvOptions', 'GymConfigError', 'options_from']

#: The two tasks: 'attitude' (the paper's plant, the CoM fixed; action (gamma, alpha_l, alpha_r))
#: and 'hover' (6-DOF free flight; a 4th action, the wingbeat frequency, is the lift input).
TASKS = ('attitude', 'hover')
#: Largest episode [wingbeats]: 1e6 wingbeats is ~1.9 h of flight at 150 Hz, beyond any use.
MAX_EPISODE_WINGBEATS = 1_000_000
#: Largest initial |body rate| range [rad/s]: the plant's own range of recoveries (a 90 deg
#: maneuver peaks near 20 rad/s, docs/control.md); beyond it the mean-rate model breaks.
MAX_INITIAL_RATE_RAD_S = 50.0
#: Largest distance limit of the hover task [m]: the arena's scale (docs/interfaces.md mocap).
MAX_DISTANCE_LIMIT_M = 10.0


class GymConfigError(ValueError):
    """A bad option of an MFI environment (the key and its allowed range are in the text)."""


@dataclass(frozen=True)
class EnvOptions:
    """Options of ``MfiAttitude-v0`` / ``MfiHover-v0`` (docs/learning.md has the same table).

    Attributes
    ----------
    task : 'attitude' or 'hover' (set by the registered id, not usually by hand).
    episode_wingbeats : episode length [wingbeats] before truncation, in [1, 1e6].
    initial_angle_range_rad : initial roll, pitch and yaw each uniform in +-this [rad], in
        [0, pi/2); the corner's tilt must stay below ``tilt_limit_rad``.
    initial_rate_range_rad_s : initial wingbeat-mean body rate, each axis uniform in +-this
        [rad/s], in [0, 50].
    target_rad : the target (roll, pitch, yaw) [rad], each in [-pi/2, pi/2] (default level).
    random_target : draw the target per episode, each angle uniform in ``target_rad`` +-
        ``target_range_rad``.
    target_range_rad : in [0, pi/2].
    tilt_limit_rad : terminate when the body z axis is tilted beyond this from vertical [rad],
        in (0, pi].
    observe_truth : append the true wingbeat-mean attitude and rate to the observation.
    sensor_noise : the sensors' default noise (False: ideal sensors, same models).
    q_diag : 6 weights >= 0 on the (roll, pitch, yaw [rad], w_x, w_y, w_z [rad/s]) error
        (default the paper's Q).
    r_diag : 3 weights >= 0 on (gamma, alpha_l, alpha_r) (default the paper's R).
    input_limit : the command limit an action of +-1 maps to, in (0, 1] (the controller's
        ControllerConfig.input_limit; 1 = Eq. 11's box, inside the +-10 uNm thorax limit).
    success_tolerance_rad : an episode succeeds when it is truncated (not terminated) with every
        angle error of its last wingbeat within this [rad], in (0, pi].
    position_weight : hover: weight on |position error|^2 [1/m^2], >= 0.
    velocity_weight : hover: weight on |velocity|^2 [1/(m/s)^2], >= 0.
    max_distance_m : hover: terminate beyond this distance from the hover point [m], (0, 10].
    max_frequency_step_hz : hover: largest frequency change between wingbeats [Hz], > 0 (the
        position controller's: Eq. 11's inputs stay continuous at the boundary).
    """

    task: str = 'attitude'
    episode_wingbeats: int = 300
    initial_angle_range_rad: float = 0.5
    initial_rate_range_rad_s: float = 0.0
    target_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    random_target: bool = False
    target_range_rad: float = 0.3
    tilt_limit_rad: float = 0.5 * math.pi
    observe_truth: bool = False
    sensor_noise: bool = True
    q_diag: tuple[float, ...] = DEFAULT_Q_DIAG
    r_diag: tuple[float, ...] = DEFAULT_R_DIAG
    input_limit: float = INPUT_LIMIT
    success_tolerance_rad: float = 0.1
    position_weight: float = 1e4
    velocity_weight: float = 1e2
    max_distance_m: float = 0.1
    max_frequency_step_hz: float = DEFAULT_MAX_FREQUENCY_STEP_HZ

    def __post_init__(self) -> None:
        if self.task not in TASKS:
            raise GymConfigError(f'task: expected one of {TASKS}, found {self.task!r}')
        _int('episode_wingbeats', self.episode_wingbeats, 1, MAX_EPISODE_WINGBEATS)
        half = 0.5 * math.pi
        _real('initial_angle_range_rad', self.initial_angle_range_rad, 0.0, half, '[0, pi/2)',
              high_open=True)
        _real('initial_rate_range_rad_s', self.initial_rate_range_rad_s, 0.0,
              MAX_INITIAL_RATE_RAD_S, f'[0, {MAX_INITIAL_RATE_RAD_S}]')
        target = _vec('target_rad', self.target_rad, 3, -half, half, '[-pi/2, pi/2]')
        object.__setattr__(self, 'target_rad', target)
        _bool('random_target', self.random_target)
        _real('target_range_rad', self.target_range_rad, 0.0, half, '[0, pi/2]')
        _real('tilt_limit_rad', self.tilt_limit_rad, 0.0, math.pi, '(0, pi]', low_open=True)
        _bool('observe_truth', self.observe_truth)
        _bool('sensor_noise', self.sensor_noise)
        object.__setattr__(self, 'q_diag', _vec('q_diag', self.q_diag, 6, 0.0, math.inf,
                                                '[0, inf)'))
        object.__setattr__(self, 'r_diag', _vec('r_diag', self.r_diag, 3, 0.0, math.inf,
                                                '[0, inf)'))
        _real('input_limit', self.input_limit, 0.0, INPUT_LIMIT, f'(0, {INPUT_LIMIT}]',
              low_open=True)
        _real('success_tolerance_rad', self.success_tolerance_rad, 0.0, math.pi, '(0, pi]',
              low_open=True)
        _real('position_weight', self.position_weight, 0.0, math.inf, '[0, inf)')
        _real('velocity_weight', self.velocity_weight, 0.0, math.inf, '[0, inf)')
        _real('max_distance_m', self.max_distance_m, 0.0, MAX_DISTANCE_LIMIT_M,
              f'(0, {MAX_DISTANCE_LIMIT_M}]', low_open=True)
        _real('max_frequency_step_hz', self.max_frequency_step_hz, 0.0, math.inf, '(0, inf)',
              low_open=True)
        # The worst initial tilt (roll and pitch both at the range's edge) must be flyable.
        a = self.initial_angle_range_rad
        corner = math.acos(math.cos(a) * math.cos(a))
        if corner >= self.tilt_limit_rad:
            raise GymConfigError(
                f'initial_angle_range_rad: {a!r} gives initial tilts up to {corner:.4f} rad, not '
                f'below tilt_limit_rad = {self.tilt_limit_rad!r}; lower it or raise the limit')

    @property
    def hover(self) -> bool:
        """True for the 6-DOF task (4 actions, position in the observation and the reward)."""
        return self.task == 'hover'


#: Options that only the hover task reads (given to the attitude task they are an error).
HOVER_ONLY = ('position_weight', 'velocity_weight', 'max_distance_m', 'max_frequency_step_hz')


def options_from(task: str, given: Mapping[str, Any]) -> EnvOptions:
    """EnvOptions of ``task`` from keyword options; unknown keys rejected with the closest one."""
    known = [f.name for f in fields(EnvOptions) if f.name != 'task']
    for key in given:
        if key == 'max_episode_steps':  # make_vec passes it through; make() consumes it
            raise GymConfigError("max_episode_steps: the episode length option is "
                                 "'episode_wingbeats' (gymnasium.make's max_episode_steps only "
                                 'adds a TimeLimit wrapper on top of it)')
        if key not in known:
            close = difflib.get_close_matches(str(key), known, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ''
            raise GymConfigError(f'unknown option {key!r}{hint} (known: {", ".join(known)})')
        if task != 'hover' and key in HOVER_ONLY:
            raise GymConfigError(f'option {key!r} is for the hover task (MfiHover-v0) only')
    return replace(EnvOptions(task=task), **dict(given))


def _bool(key: str, v: object) -> None:
    if not isinstance(v, bool):
        raise GymConfigError(f'{key}: expected True or False, found {v!r}')


def _number(key: str, v: object, allowed: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise GymConfigError(f'{key}: expected a finite number in {allowed}, found {v!r}')
    return float(v)


def _real(key: str, v: object, lo: float, hi: float, allowed: str, low_open: bool = False,
          high_open: bool = False) -> None:
    x = _number(key, v, allowed)
    if x < lo or x > hi or (low_open and x == lo) or (high_open and x == hi):
        raise GymConfigError(f'{key}: must be in {allowed}, found {v!r}')


def _int(key: str, v: object, lo: int, hi: int) -> None:
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        raise GymConfigError(f'{key}: expected an integer in [{lo}, {hi}], found {v!r}')


def _vec(key: str, v: object, n: int, lo: float, hi: float, allowed: str) -> tuple[float, ...]:
    try:
        items = tuple(v)  # type: ignore[arg-type]
    except TypeError:
        raise GymConfigError(f'{key}: expected {n} numbers in {allowed}, found {v!r}') from None
    if len(items) != n:
        raise GymConfigError(f'{key}: expected {n} numbers in {allowed}, found {len(items)}')
    out = []
    for i, x in enumerate(items):
        try:
            f = _number(f'{key}[{i}]', float(x), allowed)
        except (TypeError, ValueError):
            raise GymConfigError(f'{key}[{i}]: expected a number in {allowed}, '
                                 f'found {x!r}') from None
        if not lo <= f <= hi:
            raise GymConfigError(f'{key}[{i}]: must be in {allowed}, found {x!r}')
        out.append(f)
    return tuple(out)
