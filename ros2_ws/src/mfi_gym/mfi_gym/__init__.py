"""MFI learning environments (ROS-free): Gymnasium single and vectorised environments over the
batch plant and the sensor suite (docs/learning.md).

Importing this package registers the environment ids with gymnasium:

* ``MfiAttitude-v0``: attitude control on the paper's plant (CoM fixed); action (gamma, alpha_l,
  alpha_r) in [-1, 1].
* ``MfiHover-v0``: 6-DOF free flight about a hover point; a fourth action, the wingbeat
  frequency (the lift input), in [-1, 1] over the lift range.

Both have a ``vector_entry_point``: ``gymnasium.make_vec(id, num_envs=N)`` builds
:class:`MfiVectorEnv` (one plant kernel call per step for all N); ``gymnasium.make(id)`` builds
:class:`MfiEnv`.
"""

from __future__ import annotations

import gymnasium as gym

from .envs import MfiEnv, MfiVectorEnv
from .options import EnvOptions, GymConfigError

__all__ = ['ENV_IDS', 'EnvOptions', 'GymConfigError', 'MfiEnv', 'MfiVectorEnv', 'register']

#: The registered ids and their task.
ENV_IDS = {'MfiAttitude-v0': 'attitude', 'MfiHover-v0': 'hover'}


def register() -> None:
    """Register :data:`ENV_IDS` with gymnasium (done on import; idempotent)."""
    for env_id, task in ENV_IDS.items():
        if env_id in gym.registry:
            continue
        gym.register(id=env_id, entry_point='mfi_gym.envs:MfiEnv',
                     vector_entry_point='mfi_gym.envs:MfiVectorEnv', kwargs={'task': task},
                     disable_env_checker=False)


register()
