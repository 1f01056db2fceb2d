"""The vectorised MFI environment (mfi_gym.MfiVectorEnv): shapes, seeding, the property that
environment i is the single environment seeded seed + i (through autoresets), the NEXT_STEP
autoreset, and the per-environment noise streams against the suite's generators."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mfi_gym
from mfi_gym.envs import MfiEnv
from mfi_gym.streams import EnvStreams, seed_streams
from mfi_sensors.noise import sensor_generator

pytestmark = pytest.mark.core


@pytest.mark.parametrize(('env_id', 'n_obs', 'n_act'), [('MfiAttitude-v0', 13, 3),
                                                        ('MfiHover-v0', 20, 4)])
def test_reset_and_step_shapes(env_id: str, n_obs: int, n_act: int) -> None:
    N = 5
    env = gym.make_vec(env_id, num_envs=N)
    obs, info = env.reset(seed=0)
    assert obs.shape == (N, n_obs) and env.observation_space.shape == (N, n_obs)
    assert env.action_space.shape == (N, n_act) and env.single_action_space.shape == (n_act,)
    assert info['truth'].shape == (N, 6)
    obs, reward, term, trunc, info = env.step(env.action_space.sample())
    assert obs.shape == (N, n_obs) and reward.shape == term.shape == trunc.shape == (N,)
    assert reward.dtype == np.float64 and term.dtype == trunc.dtype == np.bool_
    assert np.all(np.isfinite(obs)) and np.all(reward <= 0.0)


def _rollout(env, seed: int, actions: np.ndarray) -> list[np.ndarray]:
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for a in actions:
        obs, reward, term, trunc, _ = env.step(a)
        out += [obs, reward, term, trunc]
    return out


def test_same_seed_same_trajectory_other_seed_another() -> None:
    actions = np.random.default_rng(1).uniform(-0.3, 0.3, (15, 4, 3))
    a = _rollout(gym.make_vec('MfiAttitude-v0', num_envs=4), 7, actions)
    b = _rollout(gym.make_vec('MfiAttitude-v0', num_envs=4), 7, actions)
    c = _rollout(gym.make_vec('MfiAttitude-v0', num_envs=4), 8, actions)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    assert not np.allclose(a[0], c[0])


@pytest.mark.parametrize('seed', [0, 123])
def test_each_vector_env_is_the_single_env_of_its_seed(seed: int) -> None:
    """Property over random actions, through autoresets (5-wingbeat episodes, and a tilt limit
    that random actions reach): row i of the vector env is MfiEnv reset with seed + i, then
    reset without a seed after every episode (the vector env's NEXT_STEP step returns that
    reset's observation, reward 0)."""
    N, K = 3, 17
    opts = {'episode_wingbeats': 5, 'tilt_limit_rad': 1.0, 'initial_rate_range_rad_s': 2.0}
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1.0, 1.0, (K, N, 3))
    vec = gym.make_vec('MfiAttitude-v0', num_envs=N, **opts)
    vobs, _ = vec.reset(seed=seed)
    V = [(vobs, None, None, None)]
    for a in actions:
        V.append(vec.step(a)[:4])
    for i in range(N):
        env = MfiEnv(**opts)
        obs, _ = env.reset(seed=seed + i)
        np.testing.assert_allclose(V[0][0][i], obs, rtol=1e-12, atol=1e-12)
        done = False
        for k, a in enumerate(actions):
            vo, vr, vt, vtr = (x[i] for x in V[k + 1])
            if done:  # the vector env resets this row now
                obs, _ = env.reset()
                assert vr == 0.0 and not vt and not vtr
                done = False
            else:
                obs, r, t, tr, _ = env.step(a[i])
                assert (vt, vtr) == (t, tr)
                assert vr == pytest.approx(r, rel=1e-12, abs=1e-9)
                done = t or tr
            np.testing.assert_allclose(vo, obs, rtol=1e-12, atol=1e-12)


def test_autoreset_next_step_returns_a_fresh_episode() -> None:
    env = gym.make_vec('MfiAttitude-v0', num_envs=2, episode_wingbeats=3)
    assert env.metadata['autoreset_mode'] == gym.vector.AutoresetMode.NEXT_STEP
    env.reset(seed=5)
    zero = np.zeros((2, 3))
    for _ in range(2):
        _, _, term, trunc, info = env.step(zero)
        assert not (term | trunc).any()
    _, _, term, trunc, info = env.step(zero)
    assert trunc.all() and not term.any() and (info['episode_step'] == 3).all()
    first = info['euler0_rad']
    _, reward, term, trunc, info = env.step(np.ones((2, 3)))  # ignored: the reset step
    assert (reward == 0.0).all() and not (term | trunc).any()
    assert (info['episode_step'] == 0).all() and not np.allclose(info['euler0_rad'], first)
    np.testing.assert_allclose(info['truth'][:, :3], info['euler0_rad'])
    _, _, _, _, info = env.step(zero)
    assert (info['episode_step'] == 1).all()


def test_lqr_holds_every_env_and_success_is_reported_at_truncation() -> None:
    from mfi_gym.baselines import evaluate

    s = evaluate('MfiAttitude-v0', 'lqr', n_episodes=6, seed=3, episode_wingbeats=150)
    assert (s.lengths == 150).all() and s.success.all()
    r = evaluate('MfiAttitude-v0', 'random', n_episodes=6, seed=3, episode_wingbeats=150)
    assert np.median(r.returns) < np.median(s.returns)


def test_the_position_cascade_hovers_in_the_hover_task() -> None:
    """The position controller's law (CascadePolicy) holds the 6-DOF insect within the 10 cm
    box from random initial attitudes, to the success band, where random actions fall out."""
    from mfi_gym.baselines import evaluate

    s = evaluate('MfiHover-v0', 'lqr', n_episodes=4, seed=1, episode_wingbeats=150)
    assert (s.lengths == 150).all() and s.success.all()
    r = evaluate('MfiHover-v0', 'random', n_episodes=4, seed=1, episode_wingbeats=150)
    assert (r.lengths < 150).all() and np.median(r.returns) < np.median(s.returns)


def test_streams_give_each_env_its_suite_generator_across_blocks() -> None:
    seeds = [3, 99, 2**31]
    streams = {'ocelli': EnvStreams('ocelli', 3, 2, block=8),
               'halteres': EnvStreams('halteres', 3, 3, block=8)}
    for i, s in enumerate(seeds):
        seed_streams(streams, i, s)
    for name, c in (('ocelli', 2), ('halteres', 3)):
        got = np.stack([streams[name].standard_normal((3, c)) for _ in range(20)], axis=1)
        for i, s in enumerate(seeds):
            g = sensor_generator(s, name)
            want = np.stack([g.standard_normal((1, c))[0] for _ in range(20)])
            np.testing.assert_array_equal(got[i], want)
    with pytest.raises(ValueError, match='expected shape'):
        streams['ocelli'].standard_normal((2, 2))


def test_a_non_finite_state_terminates_that_env_only_and_it_resets(monkeypatch) -> None:
    """A row whose wingbeat came back non-finite (forced here) ends with the termination cost
    alone, a finite observation, and resets at the next step while the others fly on."""
    env = gym.make_vec('MfiAttitude-v0', num_envs=3, episode_wingbeats=20)
    env.reset(seed=0)
    plant = env.core.plant
    real = plant.step_wingbeat

    def broken(*args, **kwargs):
        wb = real(*args, **kwargs)
        wb.R[1, -1, 0, 0] = np.nan
        return wb

    monkeypatch.setattr(plant, 'step_wingbeat', broken)
    obs, reward, term, trunc, _ = env.step(np.zeros((3, 3)))
    assert term.tolist() == [False, True, False] and not trunc.any()
    assert np.all(np.isfinite(obs)) and reward[1] == pytest.approx(-19 * 10.0 * (np.pi / 2)**2)
    monkeypatch.setattr(plant, 'step_wingbeat', real)
    _, reward, term, _, info = env.step(np.zeros((3, 3)))
    assert info['episode_step'].tolist() == [2, 0, 2] and reward[1] == 0.0 and not term.any()


def test_bad_reset_options_raise() -> None:
    env = gym.make_vec('MfiAttitude-v0', num_envs=2)
    with pytest.raises(mfi_gym.GymConfigError, match=r'euler0_rad: expected \(3,\) or \(2, 3\)'):
        env.reset(seed=0, options={'euler0_rad': (0.0, np.nan, 0.0)})
    with pytest.raises(mfi_gym.GymConfigError, match='euler0_rad'):
        env.reset(seed=0, options={'euler0_rad': np.zeros((3, 3))})
    _, info = env.reset(seed=0, options={'euler0_rad': [[0.1, 0.0, 0.0], [0.0, -0.2, 0.0]]})
    np.testing.assert_allclose(info['euler0_rad'], [[0.1, 0.0, 0.0], [0.0, -0.2, 0.0]])
