"""The batched environment core: N insects of ``mfi_sim.plant.BatchPlant`` (one kernel call per
step for all of them), one ``mfi_sensors.suite.SensorSuite`` measuring all N with per-environment
noise streams (:mod:`mfi_gym.streams`), reward and termination as numpy over the N rows. The
single environment is this core with N = 1, so both have one definition.

One step is one wingbeat, as the controller node flies it (mfi_control.closed_loop): a reset
puts the insect on its hover orbit with the thorax steady and returns the readings of the
pre-flight hold (the initial state held still at the planned mean rate, wingbeat -1); the action
of step k is the command of wingbeat k, and the step returns that wingbeat's readings. With the
LQR policy (mfi_gym.baselines) an episode is exactly ``fly_closed_loop``'s flight of the same
seeds (tests/core/test_gym_env.py).

Sensor noise: a seeded reset restarts an environment's noise streams from a sensor seed drawn
from its generator (``info['sensor_seed']``: the ``SensorSuiteConfig.seed`` that gives the same
noise); resets without a seed (and autoresets) continue the streams, as one suite would over a
sequence of flights, and cost no generator construction.

Autoreset (vector form, gymnasium's NEXT_STEP mode): the step after an episode ended resets that
environment (its action is ignored, its reward 0) and returns the new episode's first
observation; the kernel still steps every row, and the reset rows' state is written after it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from gymnasium.utils import seeding
from numpy.typing import ArrayLike, NDArray

from mfi_common.rotation import matrix_from_euler, wrap_angle
from mfi_control.position import DEFAULT_FREQUENCY_RANGE_HZ
from mfi_control.position_loop import six_dof_config
from mfi_sensors.suite import MEASUREMENT_NAMES, SensorSuite, SensorSuiteConfig
from mfi_sim.params import PlantConfig
from mfi_sim.plant import BatchPlant, Plant
from mfi_sim.trim import hover_orbit, hover_rate_offset, load_hover_trim

from .options import EnvOptions, GymConfigError
from .streams import EnvStreams, seed_streams

__all__ = ['ActionError', 'BatchCore', 'observation_names']

#: Channels of each sensor's per-wingbeat noise (ocelli y1, y2; compass y_c; halteres 3 rates).
NOISE_CHANNELS = {'ocelli': 2, 'compass': 1, 'halteres': 3}
#: Sensor seeds are drawn in [0, 2^32) from the environment's generator (any is valid).
SENSOR_SEED_SPAN = 2**32
_N_COMMAND = 3


class ActionError(ValueError):
    """An action outside the action space (shape, non-finite, or beyond [-1, 1])."""


def observation_names(options: EnvOptions) -> tuple[str, ...]:
    """Names of the observation's entries, in order (docs/learning.md)."""
    names = [f'sensor.{m}' for m in MEASUREMENT_NAMES]
    names += [f'ocelli.I{i}' for i in range(1, 5)]
    names += [f'target.{a}' for a in ('roll', 'pitch', 'yaw')]
    if options.observe_truth:
        names += [f'truth.{m}' for m in MEASUREMENT_NAMES]
    if options.hover:
        names += [f'mocap.{q}_{a}' for q in ('position', 'velocity') for a in 'xyz']
        names.append('frequency')
    return tuple(names)


@dataclass(frozen=True)
class _Start:
    """What every reset starts from: the hold frequency and the hover orbit's offsets."""

    frequency_hz: float
    rate_offset: NDArray[np.float64]
    velocity_offset: NDArray[np.float64]
    wing_angle: NDArray[np.float64]
    wing_rate: NDArray[np.float64]


def _start(config: PlantConfig, hover: bool) -> _Start:
    # The orbit's start offsets as plant_node finds them (mfi_sim.trim), but for the command the
    # env's first wingbeat flies: the hover trim in 6 DOF (plant_node: 150 Hz, zero command).
    if hover:
        trim = load_hover_trim()
        f = trim.frequency_hz
        w_off, v_off = hover_orbit(config, trim)
    else:
        f = config.kinematics.nominal_frequency_hz
        w_off, v_off = hover_rate_offset(config), np.zeros(3)
    p = Plant(config)
    p.reset(thorax='steady')
    s = p.state
    return _Start(float(f), np.asarray(w_off), np.asarray(v_off), s.wing_angle_rad,
                  s.wing_rate_rad_s)


def _initial_attitudes(value: ArrayLike, n_envs: int) -> NDArray:
    """The reset option euler0_rad as (N, 3), validated (finite, |angle| <= pi)."""
    try:
        e = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise GymConfigError(
            f'reset option euler0_rad: expected numbers, found {value!r}') from None
    if e.shape not in ((3,), (n_envs, 3)) or not np.all(np.abs(e) <= math.pi):
        raise GymConfigError(f'reset option euler0_rad: expected (3,) or ({n_envs}, 3) finite '
                             f'(roll, pitch, yaw) in [-pi, pi] rad, found {e.tolist()!r}')
    return np.broadcast_to(e, (n_envs, 3))


class BatchCore:
    """N environments stepped together (see the module docstring)."""

    def __init__(self, options: EnvOptions, n_envs: int, autoreset: bool = True) -> None:
        if isinstance(n_envs, bool) or not isinstance(n_envs, int | np.integer) or n_envs < 1:
            raise GymConfigError(f'num_envs: expected an integer >= 1, found {n_envs!r}')
        self.options = o = options
        self.n_envs = N = int(n_envs)
        self.autoreset = autoreset
        self.config = six_dof_config() if o.hover else PlantConfig()
        self.plant = BatchPlant(self.config, N)
        self.n_samples = self.plant.steps_per_wingbeat
        self.start = _start(self.config, o.hover)
        self.n_actions = _N_COMMAND + (1 if o.hover else 0)
        self.frequency_range_hz = DEFAULT_FREQUENCY_RANGE_HZ
        base = SensorSuiteConfig()
        self.suite = SensorSuite(base if o.sensor_noise else base.noiseless())
        self.streams = {k: EnvStreams(k, N, c) for k, c in NOISE_CHANNELS.items()}
        self.obs_names = observation_names(o)
        self.q = np.asarray(o.q_diag)
        self.r = np.asarray(o.r_diag)
        # Termination costs the remaining wingbeats at the least cost of flying at the tilt
        # limit (the smaller of the roll and pitch weights times the limit squared), so ending
        # an episode early never scores better than staying at the limit.
        self.limit_cost = min(o.q_diag[0], o.q_diag[1]) * o.tilt_limit_rad**2
        self.rngs: list[np.random.Generator | None] = [None] * N
        self.step_count = np.zeros(N, dtype=np.int64)
        self.target = np.zeros((N, 3))
        self.euler0 = np.zeros((N, 3))
        self.sensor_seed = np.zeros(N, dtype=np.int64)
        self.frequency = np.full(N, self.start.frequency_hz)
        self.needs_reset = np.zeros(N, dtype=bool)
        self._reseed = np.zeros(N, dtype=bool)  # restart the noise streams at the next reset
        self._mean_rate0 = np.zeros((N, 3))  # each episode's planned initial mean rate
        self._wb = None
        n = self.n_samples
        self._hold_R = np.empty((N, n, 3, 3))
        self._hold_w = np.empty((N, n, 3))

    # --- resets -------------------------------------------------------------------------------
    def seed(self, seeds: list[int | None]) -> None:
        """Give environment i the generator ``seeding.np_random(seeds[i])`` (gymnasium's)."""
        for i, s in enumerate(seeds):
            self.use_generator(i, seeding.np_random(s)[0])

    def use_generator(self, env: int, rng: np.random.Generator) -> None:
        """Draw environment ``env``'s episodes from ``rng`` from its next reset on, and restart
        its sensor noise there from a seed drawn from it (a seeded reset)."""
        self.rngs[env] = rng
        self._reseed[env] = True

    def reset(self, euler0_rad: ArrayLike | None = None) -> tuple[NDArray, dict]:
        """Reset every environment; returns (observations (N, d), info)."""
        N = self.n_envs
        rows = np.arange(N)
        for i in rows:
            if self.rngs[i] is None:
                self.use_generator(int(i), seeding.np_random(None)[0])
        self.plant.reset(thorax='steady')
        self._reset_rows(rows, euler0_rad, self._hold_R, self._hold_w)
        self.needs_reset[:] = False
        reading = self.suite.measure_batch(self._hold_R, self._hold_w, self.streams)
        truth = np.concatenate([self.euler0, self._mean_rate0], axis=1)
        zeros = np.zeros((N, 3))
        obs = self._observe(reading, truth, zeros, zeros)
        return obs, self._info(truth, np.zeros((N, _N_COMMAND)), np.zeros(N, bool))

    def _reset_rows(self, rows: NDArray, euler0_rad: ArrayLike | None, R_hold: NDArray,
                    w_hold: NDArray) -> None:
        """Draw and set the initial state of environments ``rows``; write their pre-flight hold
        samples into R_hold / w_hold (rows indexed like the batch)."""
        o = self.options
        a, b, t = o.initial_angle_range_rad, o.initial_rate_range_rad_s, o.target_range_rad
        given = None if euler0_rad is None else _initial_attitudes(euler0_rad, self.n_envs)
        mean_rate = np.zeros((rows.size, 3))
        R0 = np.empty((rows.size, 3, 3))
        for j, i in enumerate(rows):
            rng = self.rngs[i]
            e0 = rng.uniform(-a, a, 3)  # always drawn: the stream does not depend on options
            w0 = rng.uniform(-b, b, 3)
            dt = rng.uniform(-t, t, 3)
            sensor_seed = int(rng.integers(0, SENSOR_SEED_SPAN))
            if self._reseed[i]:  # a seeded reset; later episodes continue the noise streams
                self.sensor_seed[i] = sensor_seed
                seed_streams(self.streams, int(i), sensor_seed)
                self._reseed[i] = False
            if given is not None:
                e0 = given[i]
            self.euler0[i] = e0
            self.target[i] = (np.clip(np.asarray(o.target_rad) + dt, -0.5 * math.pi,
                                      0.5 * math.pi) if o.random_target else o.target_rad)
            mean_rate[j] = w0
            R0[j] = matrix_from_euler(*e0)
        self._mean_rate0[rows] = mean_rate
        s = self.plant.state
        st = self.start
        s.R[rows] = R0
        s.omega_rad_s[rows] = mean_rate + st.rate_offset
        s.wing_angle_rad[rows] = st.wing_angle
        s.wing_rate_rad_s[rows] = st.wing_rate
        s.t_s[rows] = 0.0
        s.position_m[rows] = 0.0
        s.velocity_m_s[rows] = st.velocity_offset if o.hover else 0.0
        self.plant.state = s
        self.step_count[rows] = 0
        self.frequency[rows] = st.frequency_hz
        R_hold[rows] = R0[:, None]
        w_hold[rows] = mean_rate[:, None]

    # --- stepping -----------------------------------------------------------------------------
    def commands(self, actions: ArrayLike) -> tuple[NDArray, NDArray]:
        """(kinematic commands (N, 3), frequencies (N,) [Hz]) of the actions (N, m) in [-1, 1]:
        the command is ``input_limit`` times the first three; the fourth (hover) maps [-1, 1]
        onto the lift range, moved at most ``max_frequency_step_hz`` from the last wingbeat's."""
        a = np.asarray(actions, dtype=float)
        shape = (self.n_envs, self.n_actions)
        if a.shape != shape:
            raise ActionError(f'action: expected shape {shape}, found {a.shape}')
        bad = ~(np.abs(a) <= 1.0)
        if bad.any():
            i, j = np.argwhere(bad)[0]
            raise ActionError(f'action[{i}][{j}] = {a[i, j]!r}: must be finite and in [-1, 1] '
                              '(wrap the env in gymnasium.wrappers.ClipAction to clip)')
        cmd = a[:, :_N_COMMAND] * self.options.input_limit
        if not self.options.hover:
            return cmd, np.full(self.n_envs, self.start.frequency_hz)
        lo, hi = self.frequency_range_hz
        want = lo + 0.5 * (a[:, _N_COMMAND] + 1.0) * (hi - lo)
        d = self.options.max_frequency_step_hz
        return cmd, np.clip(want, self.frequency - d, self.frequency + d)

    def step(self, actions: ArrayLike) -> tuple[NDArray, NDArray, NDArray, NDArray, dict]:
        """One wingbeat of every environment: (obs, reward, terminated, truncated, info)."""
        o = self.options
        cmd, freq = self.commands(actions)
        resetting = self.needs_reset.copy()
        if resetting.any():  # NEXT_STEP autoreset: these rows fly a dummy wingbeat
            cmd[resetting] = 0.0
            freq[resetting] = self.frequency[resetting]
        self._wb = wb = self.plant.step_wingbeat(cmd, freq, out=self._wb)
        self.step_count += 1
        self.frequency = freq
        R_end = wb.R[:, -1]
        pos, vel = wb.position_m[:, -1], wb.velocity_m_s[:, -1]
        finite = (np.isfinite(R_end).all(axis=(1, 2)) & np.isfinite(wb.omega_rad_s[:, -1]).all(1)
                  & np.isfinite(pos).all(1) & np.isfinite(vel).all(1))
        if not finite.all():  # the sensors reject non-finite samples: measure a placeholder
            bad = ~finite
            wb.R[bad] = np.eye(3)
            wb.omega_rad_s[bad] = 0.0
            self._park(bad)
        if resetting.any():
            self._reset_rows(np.flatnonzero(resetting), None, wb.R, wb.omega_rad_s)
        reading = self.suite.measure_batch(wb.R, wb.omega_rad_s, self.streams)
        truth = np.concatenate([wb.mean_euler_rad, wb.mean_omega_rad_s], axis=1)
        err = self.error(truth)
        cost = err**2 @ self.q + cmd**2 @ self.r
        tilt = np.arccos(np.clip(R_end[:, 2, 2], -1.0, 1.0))
        terminated = ~finite | (tilt > o.tilt_limit_rad)
        if o.hover:
            cost += o.position_weight * np.sum(pos**2, 1) + o.velocity_weight * np.sum(vel**2, 1)
            terminated |= np.sqrt(np.sum(pos**2, 1)) > o.max_distance_m
        truncated = ~terminated & (self.step_count >= o.episode_wingbeats)
        remaining = o.episode_wingbeats - self.step_count
        reward = -np.where(finite, cost, 0.0) - np.where(terminated, remaining * self.limit_cost,
                                                          0.0)
        success = truncated & (np.max(np.abs(np.nan_to_num(err[:, :3], nan=np.inf)), axis=1)
                               <= o.success_tolerance_rad)
        if resetting.any():
            reward[resetting] = 0.0
            terminated[resetting] = truncated[resetting] = success[resetting] = False
            truth[resetting, :3] = self.euler0[resetting]
            truth[resetting, 3:] = self._mean_rate0[resetting]
            pos = pos.copy()
            vel = vel.copy()
            pos[resetting] = vel[resetting] = 0.0
        if not finite.all():
            truth[~finite] = 0.0
        obs = self._observe(reading, truth, pos, vel)
        if self.autoreset:
            self.needs_reset = terminated | truncated
        info = self._info(truth, cmd, success)
        info['tilt_rad'] = tilt
        return obs, reward, terminated, truncated, info

    def _park(self, rows: NDArray) -> None:
        """Put non-finite rows on the start state until they reset (the plant accepts a state
        only if every row is finite, and the other rows' resets set it)."""
        s = self.plant.state
        s.R[rows] = np.eye(3)
        s.omega_rad_s[rows] = 0.0
        s.wing_angle_rad[rows] = self.start.wing_angle
        s.wing_rate_rad_s[rows] = self.start.wing_rate
        s.position_m[rows] = 0.0
        s.velocity_m_s[rows] = 0.0
        s.t_s[rows] = 0.0
        self.plant.state = s

    def error(self, truth: NDArray) -> NDArray:
        """(N, 6) tracking error: mean Euler angles minus the target (wrapped to (-pi, pi]), and
        the mean body rate (target zero)."""
        e = truth.copy()
        e[:, :3] = wrap_angle(truth[:, :3] - self.target)
        return e

    def _observe(self, reading, truth: NDArray, pos: NDArray, vel: NDArray) -> NDArray:
        parts = [reading.y, reading.ocelli_receptors, self.target]
        if self.options.observe_truth:
            parts.append(truth)
        if self.options.hover:
            lo, hi = self.frequency_range_hz
            parts += [pos, vel, (2.0 * (self.frequency - lo) / (hi - lo) - 1.0)[:, None]]
        return np.concatenate(parts, axis=1)

    def _info(self, truth: NDArray, cmd: NDArray, success: NDArray) -> dict:
        return {'truth': truth, 'command': cmd, 'frequency_hz': self.frequency.copy(),
                'episode_step': self.step_count.copy(), 'success': success,
                'target_rad': self.target.copy(), 'euler0_rad': self.euler0.copy(),
                'sensor_seed': self.sensor_seed.copy()}
