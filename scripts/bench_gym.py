"""Throughput of the vectorised Gymnasium environment: env-steps per second on one core.

Usage: ``python scripts/bench_gym.py [--envs 1000] [--steps 40] [--env MfiAttitude-v0]
[--actions random|zero] [--repeats 3]``
One env-step is one insect-wingbeat with its sensor readings, reward and termination
(mfi_gym.MfiVectorEnv: one plant kernel call and one vectorised sensor pass per step). Printed
per CPU second of this process (the one-core figure, robust to other load on the shared machine)
and per wall second, beside the plant alone (BatchPlant with per-sample arrays reused, the
samples the sensors need) on the same actions, and the ratio to the target. 'random' actions
tip insects over within ~18 wingbeats (the autoreset's cost included); 'zero' holds them.
"""

from __future__ import annotations

import os
import time

import _stack_env  # noqa: F401 (first: runs this script inside scripts/env.sh)

# One core: the plant kernel is serial; keep BLAS from spawning threads.
os.environ.setdefault('OMP_NUM_THREADS', '1')
os.environ.setdefault('NUMBA_NUM_THREADS', '1')

import gymnasium as gym
import numpy as np

import mfi_gym  # registers the ids (and names them for --env)
from mfi_control.cli import OneLineParser

#: Target of issue 15 item 2 [env-steps per CPU second, 1000 envs, one core].
TARGET_STEPS_S = 20_000


def _timed(step, actions) -> tuple[float, float]:
    """(CPU s, wall s) of step(a) over the actions."""
    t0, c0 = time.perf_counter(), time.process_time()
    for a in actions:
        step(a)
    return time.process_time() - c0, time.perf_counter() - t0


def run(n_envs: int = 1000, n_steps: int = 40, env_id: str = 'MfiAttitude-v0',
        actions: str = 'random', repeats: int = 3, seed: int = 0) -> dict:
    """Best of ``repeats`` runs of ``n_steps`` steps: env and plant-only steps per CPU and wall
    second, the episodes that ended, and the ratios."""
    env = gym.make_vec(env_id, num_envs=n_envs)
    rng = np.random.default_rng(seed)
    shape = (n_steps, *env.action_space.shape)
    A = rng.uniform(-1.0, 1.0, shape) if actions == 'random' else np.zeros(shape)
    env.reset(seed=seed)
    env.step(A[0])  # warm-up (JIT load)
    core = env.core
    plant = core.plant
    cmd = A[..., :3] * core.options.input_limit
    freq = np.full(n_envs, core.start.frequency_hz)
    wb = plant.step_wingbeat(cmd[0], freq)
    ended = 0

    def env_step(a):
        nonlocal ended
        _, _, term, trunc, _ = env.step(a)
        ended += int(np.count_nonzero(term | trunc))

    def plant_step(c):
        plant.step_wingbeat(c, freq, out=wb)

    best = {'env_cpu': np.inf, 'env_wall': np.inf, 'plant_cpu': np.inf, 'plant_wall': np.inf}
    for _ in range(repeats):
        env.reset(seed=seed)
        ce, we = _timed(env_step, A)
        cp, wp = _timed(plant_step, cmd)
        best = {k: min(best[k], v) for k, v in
                zip(best, (ce, we, cp, wp), strict=True)}
    done = n_envs * n_steps
    env.close()
    out = {k.replace('_cpu', '_cpu_steps_s').replace('_wall', '_wall_steps_s'): done / v
           for k, v in best.items()}
    out['episodes_ended_per_step'] = ended / (repeats * n_steps)
    out['env_over_plant'] = out['env_cpu_steps_s'] / out['plant_cpu_steps_s']
    out['ratio_to_target'] = out['env_cpu_steps_s'] / TARGET_STEPS_S
    return out


def main(argv: list[str] | None = None) -> int:
    ap = OneLineParser(description=__doc__)
    ap.add_argument('--envs', type=int, default=1000, help='vectorised environments')
    ap.add_argument('--steps', type=int, default=40, help='steps timed per repeat')
    ap.add_argument('--env', default='MfiAttitude-v0', choices=sorted(mfi_gym.ENV_IDS))
    ap.add_argument('--actions', default='random', choices=('random', 'zero'))
    ap.add_argument('--repeats', type=int, default=3, help='repeats (best one reported)')
    a = ap.parse_args(argv)
    r = run(a.envs, a.steps, a.env, a.actions, a.repeats)
    print(f'{a.env}, {a.envs} envs, {a.actions} actions, best of {a.repeats} x {a.steps} steps '
          f'(one core; {r["episodes_ended_per_step"]:.1f} episodes ended per step)')
    print(f'env  : {r["env_cpu_steps_s"]:9.0f} env-steps per CPU second '
          f'[{r["env_wall_steps_s"]:.0f} per wall second] = {r["ratio_to_target"]:.2f} x the '
          f'target {TARGET_STEPS_S}')
    print(f'plant: {r["plant_cpu_steps_s"]:9.0f} wingbeats per CPU second '
          f'[{r["plant_wall_steps_s"]:.0f} per wall second] (BatchPlant alone, samples kept)')
    print(f'env / plant: {r["env_over_plant"]:.2f} (the sensors, reward, termination and '
          'autoresets cost the rest)')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
