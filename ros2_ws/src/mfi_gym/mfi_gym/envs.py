"""Gymnasium environments over :class:`mfi_gym.core.BatchCore`: :class:`MfiEnv` (one insect,
``gymnasium.Env``) and :class:`MfiVectorEnv` (N insects, ``gymnasium.vector.VectorEnv``, one
plant kernel call and one vectorised sensor pass per step). Spaces, reward and options:
docs/learning.md.

Seeding: ``MfiEnv.reset(seed=s)`` and environment i of ``MfiVectorEnv.reset(seed=s)`` (seed
``s + i``, gymnasium's convention for vector seeds) use the same generator, so they fly the same
episode; later resets continue each environment's generator.
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from .core import BatchCore
from .options import EnvOptions, GymConfigError, options_from

__all__ = ['MfiEnv', 'MfiVectorEnv']

#: The options ``reset(options=...)`` accepts: a fixed initial attitude (roll, pitch, yaw)
#: [rad], (3,) or (N, 3) for the vector form, instead of the random draw (for the paper's
#: maneuvers; the draw is still made, so the seeds' streams do not change).
RESET_OPTIONS = ('euler0_rad',)


def _spaces(core: BatchCore) -> tuple[gym.spaces.Box, gym.spaces.Box]:
    n_obs = len(core.obs_names)
    obs = gym.spaces.Box(-np.inf, np.inf, (n_obs,), dtype=np.float64)
    act = gym.spaces.Box(-1.0, 1.0, (core.n_actions,), dtype=np.float64)
    return obs, act


def _reset_options(options: dict | None) -> dict:
    options = dict(options or {})
    for key in options:
        if key not in RESET_OPTIONS:
            raise GymConfigError(f'reset option {key!r}: unknown (known: {RESET_OPTIONS})')
    return options


class MfiEnv(gym.Env):
    """One MFI insect, one wingbeat per step (registered as ``MfiAttitude-v0``, ``MfiHover-v0``).

    Parameters
    ----------
    task : 'attitude' or 'hover'
    render_mode : only None (no rendering)
    **options : :class:`mfi_gym.options.EnvOptions` keys (validated; unknown keys raise)
    """

    metadata: ClassVar[dict] = {'render_modes': []}

    def __init__(self, task: str = 'attitude', render_mode: str | None = None,
                 **options: Any) -> None:
        if render_mode is not None:
            raise GymConfigError(f'render_mode: only None is supported, found {render_mode!r}')
        self.options: EnvOptions = options_from(task, options)
        self.core = BatchCore(self.options, 1, autoreset=False)
        self.observation_space, self.action_space = _spaces(self.core)
        self.observation_names = self.core.obs_names

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        opts = _reset_options(options)
        if seed is not None or self.core.rngs[0] is None:
            self.core.use_generator(0, self.np_random)
        obs, info = self.core.reset(opts.get('euler0_rad'))
        return obs[0], _row(info)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.core.step(
            np.asarray(action, dtype=float)[None])
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), _row(info)


def _row(info: dict) -> dict:
    return {k: v[0] for k, v in info.items()}


class MfiVectorEnv(VectorEnv):
    """N MFI insects stepped together; ``gymnasium.make_vec(id, num_envs=N)`` builds it.

    Autoreset: gymnasium's NEXT_STEP mode (see :mod:`mfi_gym.core`). ``info`` holds one array
    per key with the environments on the first axis ('success' is meaningful where an episode
    ended this step).
    """

    metadata: ClassVar[dict] = {'autoreset_mode': AutoresetMode.NEXT_STEP, 'render_modes': []}

    def __init__(self, num_envs: int = 1, task: str = 'attitude',
                 render_mode: str | None = None, **options: Any) -> None:
        if render_mode is not None:
            raise GymConfigError(f'render_mode: only None is supported, found {render_mode!r}')
        self.options: EnvOptions = options_from(task, options)
        self.core = BatchCore(self.options, num_envs, autoreset=True)
        self.num_envs = self.core.n_envs
        self.single_observation_space, self.single_action_space = _spaces(self.core)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space,
                                                              self.num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space,
                                                         self.num_envs)
        self.observation_names = self.core.obs_names
        self.render_mode = None

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict | None = None):
        super().reset(seed=seed)
        opts = _reset_options(options)
        N = self.num_envs
        if seed is None:
            seeds: list[int | None] = [None] * N if self.core.rngs[0] is None else []
        elif isinstance(seed, int | np.integer):
            seeds = [int(seed) + i for i in range(N)]
        else:
            seeds = list(seed)
            if len(seeds) != N:
                raise GymConfigError(f'seed: expected {N} seeds (one per env), found '
                                     f'{len(seeds)}')
        if seeds:
            self.core.seed(seeds)
        return self.core.reset(opts.get('euler0_rad'))

    def step(self, actions):
        return self.core.step(actions)
