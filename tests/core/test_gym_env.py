"""The single MFI environments (mfi_gym): gymnasium's checker, the reward against a hand
computation with the paper's weights, action scaling at the limits, the LQR policy against the
in-process closed loop it reproduces, and the option validation."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from paper import PAPER_Q_DIAG as PAPER_Q
from paper import PAPER_R_DIAG as PAPER_R

import mfi_gym
from mfi_common.rotation import matrix_from_euler
from mfi_control.closed_loop import fly_insects
from mfi_control.lqr import LqrController
from mfi_gym.baselines import LqrPolicy
from mfi_gym.core import ActionError
from mfi_gym.envs import MfiEnv
from mfi_sensors.suite import SensorSuiteConfig
from mfi_sim.params import PlantConfig
from mfi_sim.plant import BatchPlant
from mfi_sim.trim import hover_rate_offset

pytestmark = pytest.mark.core

#: The paper's weights (Sec. VII), written here independently of mfi_control.lqr.


# The readings are unbounded (rates, intensities): the checker's note on infinite bounds.
@pytest.mark.filterwarnings('ignore:.*A Box observation space m')
@pytest.mark.parametrize('env_id', list(mfi_gym.ENV_IDS))
def test_gymnasium_env_checker_passes(env_id: str) -> None:
    env = gym.make(env_id, episode_wingbeats=20)
    check_env(env.unwrapped, skip_render_check=True)
    assert isinstance(env.unwrapped, MfiEnv)


def test_registered_ids_build_our_single_and_vector_forms() -> None:
    assert isinstance(gym.make('MfiAttitude-v0').unwrapped, MfiEnv)
    v = gym.make_vec('MfiAttitude-v0', num_envs=3)
    assert isinstance(v, mfi_gym.MfiVectorEnv) and v.num_envs == 3
    h = gym.make('MfiHover-v0')
    assert h.action_space.shape == (4,)
    assert h.unwrapped.observation_names[-1] == 'frequency'


def test_reward_is_the_paper_quadratic_cost_of_the_wingbeat() -> None:
    env = MfiEnv(target_rad=(0.1, -0.05, 0.2))
    env.reset(seed=4)
    action = np.array([0.5, -0.25, 0.75])
    _, reward, term, trunc, info = env.step(action)
    assert not (term or trunc)
    e = info['truth'].copy()
    e[:3] -= np.array([0.1, -0.05, 0.2])
    expected = -(np.sum(PAPER_Q * e**2) + np.sum(PAPER_R * action**2))
    assert reward == pytest.approx(expected, rel=1e-12)


def test_termination_costs_the_remaining_wingbeats_at_the_tilt_limit() -> None:
    limit, steps = 0.2, 50
    env = MfiEnv(initial_angle_range_rad=0.0, tilt_limit_rad=limit, episode_wingbeats=steps)
    env.reset(seed=0)
    for k in range(1, steps + 1):  # noqa: B007 (k: the wingbeat it ended at)
        _, reward, term, trunc, info = env.step(np.array([1.0, 0.0, 0.0]))  # full roll torque
        if term:
            break
    assert term and not trunc and info['tilt_rad'] > limit
    e = info['truth']
    cost = np.sum(PAPER_Q * e**2) + PAPER_R[0]
    assert reward == pytest.approx(-cost - (steps - k) * 10.0 * limit**2, rel=1e-12)
    assert not info['success']


def _fly_plant(commands: np.ndarray, euler0) -> np.ndarray:
    """Wingbeat-mean attitudes of the plant flown directly (the env's start: hover orbit,
    steady thorax)."""
    cfg = PlantConfig()
    plant = BatchPlant(cfg, 1)
    plant.reset(matrix_from_euler(*euler0), hover_rate_offset(cfg), thorax='steady')
    return np.array([plant.step_wingbeat(c[None], record=False).mean_euler_rad[0]
                     for c in commands])


@pytest.mark.parametrize('limit', [1.0, 0.4])
def test_actions_at_the_limits_fly_the_controller_limit(limit: float) -> None:
    env = MfiEnv(input_limit=limit)
    _, info0 = env.reset(seed=2)
    actions = np.array([[1.0, -1.0, 1.0], [-1.0, 1.0, -1.0], [1.0, 1.0, 1.0]])
    truths, cmds = [], []
    for a in actions:
        _, _, _, _, info = env.step(a)
        truths.append(info['truth'][:3])
        cmds.append(info['command'])
    np.testing.assert_array_equal(cmds, limit * actions)
    np.testing.assert_allclose(truths, _fly_plant(limit * actions, info0['euler0_rad']),
                               rtol=0, atol=1e-12)


def test_actions_outside_the_box_raise() -> None:
    env = MfiEnv()
    env.reset(seed=0)
    with pytest.raises(ActionError, match=r'action\[0\]\[1\].*\[-1, 1\]'):
        env.step(np.array([0.0, 1.0 + 1e-9, 0.0]))
    with pytest.raises(ActionError, match='finite'):
        env.step(np.array([np.nan, 0.0, 0.0]))
    with pytest.raises(ActionError, match='shape'):
        env.step(np.zeros(4))


def test_hover_lift_action_moves_the_frequency_by_at_most_the_step() -> None:
    env = MfiEnv(task='hover', max_frequency_step_hz=1.0)
    _, info = env.reset(seed=0)
    f0 = info['frequency_hz']
    _, _, _, _, info = env.step(np.array([0.0, 0.0, 0.0, 1.0]))  # towards 150 Hz
    assert info['frequency_hz'] == pytest.approx(f0 + 1.0)
    _, _, _, _, info = env.step(np.array([0.0, 0.0, 0.0, -1.0]))  # towards 110 Hz
    assert info['frequency_hz'] == pytest.approx(f0)
    wide = MfiEnv(task='hover', max_frequency_step_hz=100.0)
    wide.reset(seed=0)
    for a, f in ((1.0, 150.0), (-1.0, 110.0), (0.0, 130.0)):
        _, _, _, _, info = wide.step(np.array([0.0, 0.0, 0.0, a]))
        assert info['frequency_hz'] == pytest.approx(f)


def test_lqr_policy_flies_the_closed_loop_of_the_controller() -> None:
    """The env with the LQR policy is fly_insects' loop (the node graph's, docs/control.md):
    same seeds -> the same readings and commands, wingbeat by wingbeat."""
    K = 40
    env = gym.make_vec('MfiAttitude-v0', num_envs=2, episode_wingbeats=K)
    policy = LqrPolicy(env)
    obs, info = env.reset(seed=11)
    ys, us = [obs[:, :6]], []
    starts = np.ones(2, dtype=bool)
    for _ in range(K):
        a = policy(obs, starts)
        starts[:] = False
        us.append(a)
        obs, _, term, _, _ = env.step(a)
        ys.append(obs[:, :6])
        assert not term.any()
    ref = fly_insects([LqrController(policy.K) for _ in range(2)], info['euler0_rad'], K,
                      [SensorSuiteConfig(seed=int(s)) for s in info['sensor_seed']])
    np.testing.assert_allclose(np.stack(us, 1), ref.u, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.stack(ys[1:], 1), ref.y, rtol=0, atol=1e-12)


BAD_OPTIONS = [
    ('episode_wingbeats', 0, r'episode_wingbeats: expected an integer in \[1, 1000000\]'),
    ('episode_wingbeats', 2.5, 'episode_wingbeats'),
    ('initial_angle_range_rad', -0.1, r'initial_angle_range_rad: must be in \[0, pi/2\)'),
    ('initial_angle_range_rad', math.pi / 2, 'initial_angle_range_rad'),
    ('initial_rate_range_rad_s', 60.0, r'initial_rate_range_rad_s: must be in \[0, 50.0\]'),
    ('target_rad', (0.0, 2.0, 0.0), r'target_rad\[1\]: must be in \[-pi/2, pi/2\]'),
    ('target_rad', (0.0, 0.0), 'target_rad: expected 3 numbers'),
    ('random_target', 1, 'random_target: expected True or False'),
    ('target_range_rad', 2.0, 'target_range_rad'),
    ('tilt_limit_rad', 0.0, r'tilt_limit_rad: must be in \(0, pi\]'),
    ('tilt_limit_rad', 0.3, 'initial_angle_range_rad: .* not below tilt_limit_rad'),
    ('observe_truth', 'yes', 'observe_truth'),
    ('sensor_noise', None, 'sensor_noise'),
    ('q_diag', (1.0, 1.0, 1.0), 'q_diag: expected 6 numbers'),
    ('q_diag', (1.0, -1.0, 1.0, 1.0, 1.0, 1.0), r'q_diag\[1\]: must be in \[0, inf\)'),
    ('r_diag', (1.0, float('nan'), 1.0), r'r_diag\[1\]'),
    ('input_limit', 1.5, r'input_limit: must be in \(0, 1.0\]'),
    ('input_limit', 0.0, 'input_limit'),
    ('success_tolerance_rad', -1.0, 'success_tolerance_rad'),
]


@pytest.mark.parametrize(('key', 'value', 'message'), BAD_OPTIONS)
def test_bad_options_raise_naming_the_key_and_range(key, value, message) -> None:
    with pytest.raises(mfi_gym.GymConfigError, match=message):
        gym.make('MfiAttitude-v0', **{key: value})


@pytest.mark.parametrize(('key', 'value', 'message'), [
    ('max_distance_m', 0.0, r'max_distance_m: must be in \(0, 10.0\]'),
    ('max_frequency_step_hz', -1.0, r'max_frequency_step_hz: must be in \(0, inf\)'),
    ('position_weight', -1.0, 'position_weight'),
])
def test_bad_hover_options_raise(key, value, message) -> None:
    with pytest.raises(mfi_gym.GymConfigError, match=message):
        MfiEnv(task='hover', **{key: value})


def test_unknown_and_misplaced_options_are_rejected() -> None:
    with pytest.raises(mfi_gym.GymConfigError,
                       match=r"unknown option 'tilt_limit'.*'tilt_limit_rad'"):
        gym.make('MfiAttitude-v0', tilt_limit=1.0)
    with pytest.raises(mfi_gym.GymConfigError, match='hover task'):
        gym.make('MfiAttitude-v0', max_distance_m=1.0)
    with pytest.raises(mfi_gym.GymConfigError, match='render_mode'):
        MfiEnv(render_mode='human')
    with pytest.raises(mfi_gym.GymConfigError, match="reset option 'euler0'"):
        MfiEnv().reset(seed=0, options={'euler0': (0, 0, 0)})
    with pytest.raises(mfi_gym.GymConfigError, match="'episode_wingbeats'"):
        gym.make_vec('MfiAttitude-v0', num_envs=2, max_episode_steps=10)
    with pytest.raises(mfi_gym.GymConfigError, match='num_envs'):
        gym.make_vec('MfiAttitude-v0', num_envs=0)


def test_reset_option_sets_the_initial_attitude_and_random_targets_stay_in_range() -> None:
    env = MfiEnv(random_target=True, target_range_rad=0.2)
    obs, info = env.reset(seed=1, options={'euler0_rad': (0.3, -0.2, 0.1)})
    np.testing.assert_allclose(info['euler0_rad'], (0.3, -0.2, 0.1))
    targets = [env.reset()[1]['target_rad'] for _ in range(20)]
    assert np.all(np.abs(targets) <= 0.2) and np.ptp(targets, axis=0).min() > 0.1
    names = env.observation_names
    np.testing.assert_array_equal(obs[[names.index(f'target.{a}') for a in
                                       ('roll', 'pitch', 'yaw')]], info['target_rad'])
