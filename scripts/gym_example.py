"""The Gymnasium loop on the MFI: a few episodes of the random and the LQR policy, returns printed;
``--baselines N`` scores both over N seeded episodes (the docs/learning.md table).

Usage: ``python scripts/gym_example.py [--episodes 3] [--seed 0]``
       ``python scripts/gym_example.py --baselines 100 [--seed 0] [--env MfiAttitude-v0]
       [--options '{"random_target": true}']`` (env options as JSON; 'lqr' on MfiHover-v0 is
       the position controller's cascade over the attitude LQR)
Trains nothing: it shows the loop a learner would run (``gymnasium.make`` for one insect,
``gymnasium.make_vec`` for many) and the two reference scores a learned policy should sit between.
"""

from __future__ import annotations

import json

import _stack_env  # noqa: F401 (first: runs this script inside scripts/env.sh)
import gymnasium as gym
import numpy as np

import mfi_gym  # registers MfiAttitude-v0 and MfiHover-v0
from mfi_control.cli import OneLineParser, guarded, say
from mfi_gym.baselines import POLICIES, LqrPolicy, evaluate, summary


def single_episodes(n_episodes: int, seed: int) -> list[tuple[str, int, float, int, bool]]:
    """(policy, seed, return, length, success) of a few single-env episodes per policy."""
    env = gym.make('MfiAttitude-v0')
    lqr = LqrPolicy(gym.make_vec('MfiAttitude-v0', num_envs=1))  # the law, one controller
    rng = np.random.default_rng(seed)
    rows = []
    for policy in POLICIES:
        for i in range(n_episodes):
            obs, info = env.reset(seed=seed + i)
            start, total, done, steps = True, 0.0, False, 0
            while not done:
                if policy == 'random':
                    action = rng.uniform(-1.0, 1.0, 3)
                else:
                    action = lqr(obs[None], np.array([start]))[0]
                start = False
                obs, reward, terminated, truncated, info = env.step(action)
                total += reward
                steps += 1
                done = terminated or truncated
            rows.append((policy, seed + i, total, steps, bool(info['success'])))
    env.close()
    return rows


def baselines(n_episodes: int, seed: int, env_id: str = 'MfiAttitude-v0',
              options: dict | None = None) -> dict:
    """summary() of each policy over ``n_episodes`` seeded episodes (vector env)."""
    return {p: summary(evaluate(env_id, p, n_episodes, seed, **(options or {})))
            for p in POLICIES}


def main(argv: list[str] | None = None) -> int:
    ap = OneLineParser(description=__doc__)
    ap.add_argument('--episodes', type=int, default=3, help='single-env episodes per policy')
    ap.add_argument('--baselines', type=int, default=0, metavar='N',
                    help='score both policies over N seeded episodes instead')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--env', default='MfiAttitude-v0', choices=sorted(mfi_gym.ENV_IDS),
                    help='environment of --baselines')
    ap.add_argument('--options', default='{}', help='env options of --baselines, as JSON')
    a = ap.parse_args(argv)

    def body() -> int:
        if a.baselines:
            options = json.loads(a.options)  # a JSONDecodeError is a ValueError: one line
            if not isinstance(options, dict):
                raise ValueError(f'--options: expected a JSON object, found {a.options!r}')
            say(json.dumps(baselines(a.baselines, a.seed, a.env, options), indent=1))
            return 0
        say(f'{mfi_gym.ENV_IDS}; MfiAttitude-v0, {a.episodes} episodes per policy')
        for policy, s, ret, n, ok in single_episodes(a.episodes, a.seed):
            say(f'{policy:6s} seed {s:3d}: return {ret:12.1f} over {n:3d} wingbeats, '
                f'success {ok}')
        return 0

    return guarded('gym_example.py', body)


if __name__ == '__main__':
    raise SystemExit(main())
