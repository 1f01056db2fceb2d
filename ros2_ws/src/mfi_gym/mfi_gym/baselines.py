"""Baseline policies and their scores over seeded episodes (docs/learning.md).

* :class:`RandomPolicy`: actions uniform in [-1, 1] from a seeded generator.
* :class:`LqrPolicy`: the law the controller node flies, ``mfi_control.lqr.LqrController``
  designed on the shipped identified model with the node's defaults (the paper's Q and R, plain
  saturated LQR), stepped on the observation's sensor readings and ocelli intensities with the
  observation's target as setpoint; its command divided by the environment's ``input_limit``
  is the action (the env multiplies it back: one scaling).
* :class:`CascadePolicy` (policy 'lqr' on the hover task): the position controller node's
  cascade, the outer LQR over the attitude LQR, with the lift input.

:func:`evaluate` runs N seeded episodes at once in the vector environment (environment i
seeded ``seed + i``, its first episode scored) and :func:`summary` gives the mean, median,
spread of the return and length and the success rate.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from mfi_control.lqr import ControllerConfig, LqrController
from mfi_control.model_file import load_model

from .envs import MfiVectorEnv
from .options import GymConfigError

__all__ = ['POLICIES', 'CascadePolicy', 'EpisodeScores', 'LqrPolicy', 'RandomPolicy', 'evaluate',
           'summary']


def shipped_model_path() -> Path:
    """The identified model controller_node loads by default (mfi_control's config)."""
    from mfi_control.fit_report import SHIPPED_MODEL

    return SHIPPED_MODEL


class RandomPolicy:
    """Uniform actions in [-1, 1]^m, seeded."""

    def __init__(self, n_envs: int, n_actions: int, seed: int = 0) -> None:
        self.shape = (n_envs, n_actions)
        self.rng = np.random.default_rng(seed)

    def __call__(self, obs: NDArray, starts: NDArray) -> NDArray:
        return self.rng.uniform(-1.0, 1.0, self.shape)


class LqrPolicy:
    """The controller node's LQR law per environment (module docstring); attitude task only."""

    def __init__(self, env: MfiVectorEnv, model_path: str | Path | None = None) -> None:
        if env.options.hover:
            raise GymConfigError('LqrPolicy: the attitude LQR flies MfiAttitude-v0 only (the '
                                 'hover task needs the position cascade for its lift input)')
        names = env.observation_names
        self._y = [names.index(f'sensor.{m}') for m in
                   ('roll', 'pitch', 'yaw', 'w_x', 'w_y', 'w_z')]
        self._i = [names.index(f'ocelli.I{k}') for k in range(1, 5)]
        self._t = [names.index(f'target.{a}') for a in ('roll', 'pitch', 'yaw')]
        self.limit = env.options.input_limit
        model = load_model(model_path or shipped_model_path())
        self._config = ControllerConfig(input_limit=self.limit)
        proto, _ = LqrController.from_model(model, config=self._config)
        self.K = proto.K
        self.controllers = [LqrController(self.K, self._config) for _ in range(env.num_envs)]

    def __call__(self, obs: NDArray, starts: NDArray) -> NDArray:
        out = np.empty((obs.shape[0], 3))
        for i, row in enumerate(obs):
            if starts[i]:  # a new episode: a fresh controller (the node starts with each run)
                self.controllers[i] = LqrController(self.K, self._config)
            ref = [*row[self._t], 0.0, 0.0, 0.0]
            u = self.controllers[i].step(row[self._y], ref, ocelli_intensity=row[self._i])
            out[i] = u / self.limit
        return out


class CascadePolicy:
    """The position controller node's law for the hover task: ``PositionController`` (the outer
    LQR over the attitude LQR, its defaults: a point reference at the hover point, the inner
    weights INNER_Q_DIAG) on the shipped hover model, fed the observation's readings and its
    noise-free motion capture (no mocap filter needed); its inputs over ``input_limit`` and its
    frequency on the lift range's [-1, 1] are the action."""

    def __init__(self, env: MfiVectorEnv, model_path: str | Path | None = None) -> None:
        from mfi_control.lqr import DEFAULT_R_DIAG
        from mfi_control.position import INNER_Q_DIAG
        from mfi_control.position_identify import SHIPPED_HOVER_MODEL

        if not env.options.hover:
            raise GymConfigError('CascadePolicy: for MfiHover-v0 (the lift input) only')
        names = env.observation_names
        self._y = [names.index(f'sensor.{m}') for m in
                   ('roll', 'pitch', 'yaw', 'w_x', 'w_y', 'w_z')]
        self._i = [names.index(f'ocelli.I{k}') for k in range(1, 5)]
        self._p = [names.index(f'mocap.position_{a}') for a in 'xyz']
        self._v = [names.index(f'mocap.velocity_{a}') for a in 'xyz']
        self._f = names.index('frequency')
        self.limit = env.options.input_limit
        self.range_hz = env.core.frequency_range_hz
        self.model = load_model(model_path or SHIPPED_HOVER_MODEL)
        f_att = 1.0 / self.model.wingbeat_period_s
        self._att = (INNER_Q_DIAG, DEFAULT_R_DIAG, ControllerConfig(frequency_hz=f_att))
        self.controllers = [self._new() for _ in range(env.num_envs)]
        self.t_s = np.zeros(env.num_envs)

    def _new(self):
        from mfi_control.position import PositionController

        q, r, config = self._att
        attitude, _ = LqrController.from_model(self.model, np.diag(q), np.diag(r), config)
        return PositionController(self.model.translational, self.model, attitude)

    def __call__(self, obs: NDArray, starts: NDArray) -> NDArray:
        lo, hi = self.range_hz
        out = np.empty((obs.shape[0], 4))
        for i, row in enumerate(obs):
            f = lo + 0.5 * (row[self._f] + 1.0) * (hi - lo)  # the wingbeat just flown [Hz]
            if starts[i]:  # the hold (wingbeat -1) ends at t = 0
                self.controllers[i], self.t_s[i] = self._new(), 0.0
            else:
                self.t_s[i] += 1.0 / f
            cmd = self.controllers[i].step(self.t_s[i], row[self._y], row[self._p], row[self._v],
                                           1.0 / f, ocelli_intensity=row[self._i])
            out[i, :3] = np.clip(cmd.inputs / self.limit, -1.0, 1.0)
            out[i, 3] = np.clip(2.0 * (cmd.frequency_hz - lo) / (hi - lo) - 1.0, -1.0, 1.0)
        return out


#: Policy names of :func:`evaluate` and the scripts.
POLICIES = ('random', 'lqr')


@dataclass(frozen=True)
class EpisodeScores:
    """One scored episode per environment: return, length [wingbeats], success."""

    returns: NDArray[np.float64]
    lengths: NDArray[np.int64]
    success: NDArray[np.bool_]


def evaluate(env_id: str, policy: str, n_episodes: int = 100, seed: int = 0,
             **options) -> EpisodeScores:
    """Score ``policy`` ('random' or 'lqr': LqrPolicy, on the hover task CascadePolicy) over
    ``n_episodes`` seeded episodes of ``env_id`` (environment i seeded ``seed + i``; the random
    policy's generator seeded ``seed``)."""
    import gymnasium as gym

    import mfi_gym  # noqa: F401 (registers the ids)

    if policy not in POLICIES:
        raise GymConfigError(f'policy: expected one of {POLICIES}, found {policy!r}')
    env = gym.make_vec(env_id, num_envs=n_episodes, **options)
    if policy == 'random':
        act = RandomPolicy(n_episodes, env.core.n_actions, seed)
    else:
        act = CascadePolicy(env) if env.options.hover else LqrPolicy(env)
    obs, _ = env.reset(seed=seed)
    starts = np.ones(n_episodes, dtype=bool)
    ended = np.zeros(n_episodes, dtype=bool)
    ret = np.zeros(n_episodes)
    length = np.zeros(n_episodes, dtype=np.int64)
    success = np.zeros(n_episodes, dtype=bool)
    open_ = np.ones(n_episodes, dtype=bool)
    while open_.any():
        obs, reward, term, trunc, info = env.step(act(obs, starts))
        starts, ended = ended, term | trunc  # NEXT_STEP: a reset obs comes the step after
        ret[open_] += reward[open_]
        length[open_] += 1
        done = open_ & (term | trunc)
        success[done] = info['success'][done]
        open_ &= ~done
    env.close()
    return EpisodeScores(ret, length, success)


def summary(s: EpisodeScores) -> dict:
    """Mean, median, std and 10/90th percentiles of return and length; success rate."""
    out: dict = {'episodes': int(s.returns.size), 'success_rate': float(np.mean(s.success))}
    for name, v in (('return', s.returns), ('length', s.lengths.astype(float))):
        p10, p50, p90 = np.percentile(v, [10, 50, 90])
        out[name] = {'mean': float(np.mean(v)), 'median': float(p50), 'std': float(np.std(v)),
                     'p10': float(p10), 'p90': float(p90)}
    return out
