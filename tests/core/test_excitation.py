"""Excitation schedules: purity in k, distributions, holds, bounds, validation."""

import numpy as np
import pytest

from mfi_control.errors import ControlConfigError
from mfi_control.excitation import (
    SQUARE_PERIOD_BLOCKS,
    DeterministicSchedule,
    ExcitationConfig,
    InitialConditionConfig,
    RandomExcitation,
    sample_initial_conditions,
)

pytestmark = pytest.mark.core


@pytest.mark.parametrize('dist', ['uniform', 'gaussian', 'prbs', 'square'])
def test_command_for_is_pure_and_matches_commands(dist):
    cfg = ExcitationConfig(distribution=dist, amplitude=(0.3, 0.5, 0.7), hold_wingbeats=4, seed=9)
    ex = RandomExcitation(cfg, stream=2)
    arr = ex.commands(40)
    ks = np.random.default_rng(0).permutation(40)
    for k in ks:  # any order gives the same command
        np.testing.assert_array_equal(ex.command_for(int(k)), arr[k])
    again = RandomExcitation(cfg, stream=2).commands(40)
    np.testing.assert_array_equal(arr, again)
    assert np.all(np.abs(arr) <= 1.0)
    # Held for hold_wingbeats: rows inside a block are equal.
    blocks = arr.reshape(10, 4, 3)
    np.testing.assert_array_equal(blocks, np.repeat(blocks[:, :1], 4, axis=1))


def test_distributions_have_the_configured_amplitude():
    n = 4000
    uni = RandomExcitation(ExcitationConfig('uniform', (0.6,) * 3, 1, seed=1)).commands(n)
    np.testing.assert_allclose(np.std(uni, axis=0), 0.6 / np.sqrt(3), rtol=0.06)
    assert np.max(np.abs(uni)) <= 0.6
    prbs = RandomExcitation(ExcitationConfig('prbs', (0.4,) * 3, 1, seed=1)).commands(n)
    np.testing.assert_allclose(np.abs(prbs), 0.4)
    np.testing.assert_allclose(np.mean(prbs > 0, axis=0), 0.5, atol=0.04)
    gau = RandomExcitation(ExcitationConfig('gaussian', (0.2,) * 3, 1, seed=1)).commands(n)
    np.testing.assert_allclose(np.std(gau, axis=0), 0.2, rtol=0.06)


def test_streams_differ():
    cfg = ExcitationConfig(seed=3)
    a = RandomExcitation(cfg, 0).commands(30)
    b = RandomExcitation(cfg, 1).commands(30)
    assert not np.allclose(a, b)


def test_deterministic_schedule_holds_until_next_breakpoint():
    s = DeterministicSchedule([(5, (1.0, 0.0, 0.0)), (10, (0.0, -0.5, 0.5))])
    assert s.command_for(0) == (0.0, 0.0, 0.0)
    assert s.command_for(5) == (1.0, 0.0, 0.0)
    assert s.command_for(9) == (1.0, 0.0, 0.0)
    assert s.command_for(1000) == (0.0, -0.5, 0.5)
    assert s.commands(12).shape == (12, 3)


def test_initial_conditions_within_box():
    cfg = InitialConditionConfig(angle_amplitude_rad=0.2, rate_amplitude_rad_s=3.0)
    ic = sample_initial_conditions(cfg, 500, seed=4)
    assert ic.euler_rad.shape == (500, 3)
    assert np.all(np.abs(ic.euler_rad) <= 0.2)
    assert np.all(np.abs(ic.omega_rad_s) <= 3.0)
    assert np.max(np.abs(ic.euler_rad)) > 0.19  # fills the box


@pytest.mark.parametrize(
    ('kwargs', 'field'),
    [
        ({'distribution': 'pink'}, 'distribution'),
        ({'amplitude': (0.5, 1.5, 0.5)}, 'amplitude'),
        ({'hold_wingbeats': 0}, 'hold_wingbeats'),
        ({'offset': 2.0}, 'offset'),
        ({'seed': -1}, 'seed'),
    ],
)
def test_bad_config_names_field(kwargs, field):
    with pytest.raises(ControlConfigError, match=field):
        ExcitationConfig(**kwargs)


def test_bad_schedule_entries():
    with pytest.raises(ControlConfigError, match='increase strictly'):
        DeterministicSchedule([(5, (0, 0, 0)), (5, (0, 0, 0))])
    with pytest.raises(ControlConfigError, match=r'\[-1, 1\]'):
        DeterministicSchedule([(0, (0, 2.0, 0))])


def test_square_blocks_follow_the_sign_wave_so_the_rate_swings_back():
    # One period of the wave written out: +1 for the first quarter, -1 for the half, +1 after.
    quarter = SQUARE_PERIOD_BLOCKS // 4
    wave = np.array([1.0] * quarter + [-1.0] * 2 * quarter + [1.0] * quarter)
    a = np.array([0.1, 0.2, 0.3])
    cfg = ExcitationConfig('square', tuple(a), 1, seed=5)
    signs = []
    for stream in range(40):
        u = RandomExcitation(cfg, stream).commands(2 * SQUARE_PERIOD_BLOCKS)
        s = np.sign(u[0])  # the experiment's sign per input
        np.testing.assert_array_equal(np.sign(u), np.outer(np.tile(wave, 2), s))
        assert np.all(np.abs(u) >= 0.5 * a) and np.all(np.abs(u) <= 1.5 * a)
        # The running sum of the block signs (the rate they integrate to, in units of one
        # block's gain) stays within a quarter period and is back at zero after each period.
        run = np.cumsum(np.sign(u) * s, axis=0)
        assert np.max(np.abs(run)) == quarter and np.all(run[SQUARE_PERIOD_BLOCKS - 1] == 0)
        signs.append(s)
    assert 0.3 < np.mean(np.array(signs) > 0) < 0.7  # both signs drawn
