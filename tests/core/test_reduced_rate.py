"""Controlling every N wingbeats (issue 15, item 1): the lifted model against closed forms and
against stepping the per-wingbeat model, the lifted cost against the summed per-wingbeat cost, the
lifted LQR against python-control and its cost-to-go, N = 1 equal to today's law, the held
command, the period estimates, the option's validation, and a batch flight at N = 4."""

from pathlib import Path

import control
import numpy as np
import pytest
import yaml
from paper import PAPER_Q, PAPER_R, SHIPPED_MODEL

from mfi_common.rotation import wrap_angle
from mfi_control.closed_loop import fly_closed_loop
from mfi_control.errors import ControlConfigError
from mfi_control.lqr import ControllerConfig, LqrController, design_lqr
from mfi_control.model_file import load_model
from mfi_control.reduced_rate import (
    MAX_COMMAND_PERIOD_WINGBEATS,
    PeriodEstimator,
    design_lifted_lqr,
    law_arithmetic,
    lift_model,
    lifted_weights,
)
from mfi_control.robustness import Maneuver

pytestmark = pytest.mark.core

ROOT = Path(__file__).resolve().parents[2]
PERIODS = (1, 2, 4, 8)


@pytest.fixture(scope='module')
def model():
    return load_model(SHIPPED_MODEL)


def random_system(rng, n=6, m=3):
    A = np.eye(n) + 0.05 * rng.standard_normal((n, n))
    return A, rng.standard_normal((n, m))


def test_scalar_and_diagonal_lifting_match_the_geometric_series():
    for a, b, N in ((0.9, 2.0, 5), (1.0, 0.5, 4), (1.1, -1.0, 3)):
        AN, BN = lift_model([[a]], [[b]], N)
        geometric = N * b if a == 1.0 else b * (1.0 - a**N) / (1.0 - a)
        np.testing.assert_allclose(AN, [[a**N]], rtol=1e-14)
        np.testing.assert_allclose(BN, [[geometric]], rtol=1e-13)
    d = np.array([0.5, 0.99, 1.02])
    AN, BN = lift_model(np.diag(d), np.eye(3), 7)
    np.testing.assert_allclose(AN, np.diag(d**7), rtol=1e-13)
    np.testing.assert_allclose(BN, np.diag((1 - d**7) / (1 - d)), rtol=1e-12)


@pytest.mark.parametrize('N', PERIODS)
def test_lifting_equals_n_steps_of_the_model_with_the_input_held(N):
    rng = np.random.default_rng(N)
    A, B = random_system(rng)
    AN, BN = lift_model(A, B, N)
    for _ in range(5):
        x0, v = rng.standard_normal(6), rng.standard_normal(3)
        x = x0.copy()
        for _ in range(N):
            x = A @ x + B @ v
        np.testing.assert_allclose(AN @ x0 + BN @ v, x, rtol=1e-11, atol=1e-12)


@pytest.mark.parametrize('N', PERIODS)
def test_lifted_cost_equals_the_summed_per_wingbeat_cost(N):
    rng = np.random.default_rng(10 + N)
    A, B = random_system(rng)
    QN, SN, RN = lifted_weights(A, B, N, PAPER_Q, PAPER_R)
    for _ in range(20):
        x0, v = rng.standard_normal(6), rng.standard_normal(3)
        x, summed = x0.copy(), 0.0
        for _ in range(N):
            summed += x @ PAPER_Q @ x + v @ PAPER_R @ v
            x = A @ x + B @ v
        lifted = x0 @ QN @ x0 + 2.0 * x0 @ SN @ v + v @ RN @ v
        np.testing.assert_allclose(lifted, summed, rtol=1e-11)


@pytest.mark.parametrize('N', (2, 4, 8))
def test_lifted_lqr_matches_python_control_and_its_cost_to_go(model, N):
    A, B = model.A, model.B
    d = design_lifted_lqr(A, B, N, PAPER_Q, PAPER_R)
    AN, BN = lift_model(A, B, N)
    QN, SN, RN = lifted_weights(A, B, N, PAPER_Q, PAPER_R)
    K, P, _ = control.dlqr(AN, BN, QN, RN, SN)
    np.testing.assert_allclose(d.K, K, rtol=1e-7, atol=1e-9)
    # The paper's per-wingbeat cost of the held law from x0, summed until it has decayed,
    # is x0' P x0 (the sampled-data equivalence, not only a lifted-cost identity).
    rng = np.random.default_rng(N)
    for _ in range(3):
        x0 = 0.05 * rng.standard_normal(6)
        x, cost = x0.copy(), 0.0
        for _ in range(4000 // N):
            v = -d.K @ x
            for _ in range(N):
                cost += x @ PAPER_Q @ x + v @ PAPER_R @ v
                x = A @ x + B @ v
        np.testing.assert_allclose(cost, x0 @ P @ x0, rtol=1e-6)


@pytest.mark.parametrize('N', PERIODS)
def test_lifted_closed_loop_is_stable_per_wingbeat(model, N):
    d = design_lifted_lqr(model.A, model.B, N)
    AN, BN = lift_model(model.A, model.B, N)
    rho = np.max(np.abs(np.linalg.eigvals(AN - BN @ d.K)))
    assert rho < 1.0
    # Stepping the per-wingbeat model with the held command: the state decays as rho^(k/N).
    x = np.array([0.1, -0.1, 0.5, 0.2, 0.0, -0.2])
    for _ in range(60):
        v = -d.K @ x
        for _ in range(N):
            x = model.A @ x + model.B @ v
    assert np.linalg.norm(x) < 2.0 * rho**60 * 1.0 + 1e-9


def test_period_one_is_todays_design_and_law_bit_for_bit(model):
    today = design_lqr(model.A, model.B)
    np.testing.assert_array_equal(design_lifted_lqr(model.A, model.B, 1).K, today.K)
    rng = np.random.default_rng(5)
    ys = rng.uniform(-0.6, 0.6, (200, 6))
    ys[::17, 2] = 3.0  # yaw errors beyond pi (wrapped) and saturated commands
    for mode in ('none', 'error_saturation'):
        ref, _ = LqrController.from_model(model, config=ControllerConfig(large_angle=mode))
        one, _ = LqrController.from_model(model, config=ControllerConfig(
            large_angle=mode, command_period_wingbeats=1, period_estimate='propagated_mean'))
        for k, y in enumerate(ys):
            # Today's law written out: u = clip(-K e), yaw wrapped (error_saturation aside).
            a, b = ref.step(y), one.step(y, wingbeat_index=k)
            np.testing.assert_array_equal(a, b)
            if mode == 'none':
                e = y.copy()
                e[2] = wrap_angle(e[2])
                np.testing.assert_array_equal(a, np.clip(-today.K @ e, -1.0, 1.0))


@pytest.mark.parametrize('N', (2, 4, 8))
def test_held_command_changes_only_at_boundaries(model, N):
    rng = np.random.default_rng(N)
    ys = rng.uniform(-0.2, 0.2, (6 * N + 3, 6))
    K = design_lifted_lqr(model.A, model.B, N).K
    counted, _ = LqrController.from_model(
        model, config=ControllerConfig(command_period_wingbeats=N))
    indexed, _ = LqrController.from_model(
        model, config=ControllerConfig(command_period_wingbeats=N))
    u_counted = np.array([counted.step(y) for y in ys])
    # The node passes the index of the wingbeat the command is for: the first is 1 here.
    u_indexed = np.array([indexed.step(y, wingbeat_index=k + 1) for k, y in enumerate(ys)])
    for k, y in enumerate(ys):
        if k % N == 0:  # a boundary: the law on the period's last reading ('last')
            np.testing.assert_allclose(u_counted[k], np.clip(-K @ y, -1, 1), rtol=1e-12)
        else:
            np.testing.assert_array_equal(u_counted[k], u_counted[k - 1])
    changes = np.flatnonzero(np.any(np.diff(u_indexed, axis=0) != 0, axis=1)) + 2
    assert set(changes) <= {i for i in range(1, ys.shape[0] + 1) if i % N == 0}
    np.testing.assert_allclose(u_indexed[0], np.clip(-K @ ys[0], -1, 1))  # the first call
    # A gap in the indices (a new flight): a command at once, then the boundaries again.
    after = indexed.step(ys[0], wingbeat_index=0)
    np.testing.assert_allclose(after, np.clip(-K @ ys[0], -1, 1), rtol=1e-12)


def test_propagated_mean_recovers_the_boundary_state_of_the_linear_model(model):
    N = 5
    est = PeriodEstimator(model.A, model.B, N, 'propagated_mean')
    rng = np.random.default_rng(1)
    x, v = rng.uniform(-0.3, 0.3, 6), rng.uniform(-1, 1, 3)
    x[2] = np.pi - 0.01  # the yaw crosses +-pi inside the period
    for m in range(N):
        if m:
            x = model.A @ x + model.B @ v
        y = x.copy()
        y[2] = wrap_angle(y[2])
        est.add(y)
    got = est.estimate(v)
    np.testing.assert_allclose(wrap_angle(got[2] - x[2]), 0.0, atol=1e-12)
    np.testing.assert_allclose(got[[0, 1, 3, 4, 5]], x[[0, 1, 3, 4, 5]], rtol=1e-10, atol=1e-12)
    # White reading noise averages down (the rates, which the model carries exactly).
    noisy = PeriodEstimator(model.A, model.B, 8, 'propagated_mean')
    last = PeriodEstimator(model.A, model.B, 8, 'last')
    err_mean, err_last = [], []
    for _ in range(200):
        for e in (noisy, last):
            e.reset()
        for _ in range(8):
            r = 0.01 * rng.standard_normal(6)
            noisy.add(r)
            last.add(r)
        err_mean.append(noisy.estimate(np.zeros(3))[3:])
        err_last.append(last.estimate(np.zeros(3))[3:])
    assert np.std(err_mean) < 0.6 * np.std(err_last)


def test_arithmetic_is_counted_from_the_shapes():
    last = [law_arithmetic(6, 3, N, 'last', 150.0) for N in PERIODS]
    assert [a['per_command'] for a in last] == [6 + 18] * 4
    np.testing.assert_allclose([a['per_s'] for a in last], [24 * 150 / N for N in PERIODS])
    pm = law_arithmetic(6, 3, 4, 'propagated_mean', 150.0)
    assert pm['per_period'] == 24 + 3 * (36 + 6) + 18 + 12
    assert law_arithmetic(6, 3, 1, 'propagated_mean', 150.0) == last[0]


@pytest.mark.parametrize('bad', [0, MAX_COMMAND_PERIOD_WINGBEATS + 1, True, 2.0, '4', -3])
def test_bad_command_period_is_refused_naming_the_range(bad):
    with pytest.raises(ControlConfigError, match=r'command_period_wingbeats.*1\.\.64'):
        ControllerConfig(command_period_wingbeats=bad)


def test_unsupported_combinations_are_refused(model):
    with pytest.raises(ControlConfigError, match='integral'):
        ControllerConfig(command_period_wingbeats=2, integral_q_diag=(1.0, 1.0, 0.0))
    with pytest.raises(ControlConfigError, match='period_estimate'):
        ControllerConfig(command_period_wingbeats=2, period_estimate='median')
    with pytest.raises(ControlConfigError, match='model'):
        LqrController(np.zeros((3, 6)), ControllerConfig(command_period_wingbeats=2))


def test_scenario_option_is_read_and_validated(tmp_path):
    cfg = yaml.safe_load((ROOT / 'scenarios' / 'yaw_90.yaml').read_text())
    cfg['nodes']['controller']['parameters']['command_period_wingbeats'] = 4
    path = tmp_path / 'yaw_90_n4.yaml'
    path.write_text(yaml.safe_dump(cfg))
    m = Maneuver.from_scenario(path)
    assert m.controller_config().command_period_wingbeats == 4
    cfg['nodes']['controller']['parameters']['command_period_wingbeats'] = 100
    path.write_text(yaml.safe_dump(cfg))
    with pytest.raises(ControlConfigError, match=f'{path}.*1\\.\\.64'):
        Maneuver.from_scenario(path)
    n8 = Maneuver.from_scenario(ROOT / 'scenarios' / 'yaw_90.yaml').with_command_period(8)
    assert n8.config['nodes']['controller']['parameters']['command_period_wingbeats'] == 8


def test_batch_flight_at_n4_holds_commands_and_settles_the_attitude(model):
    N, K = 4, 120
    ctl = []
    for _ in range(2):
        c, _ = LqrController.from_model(model, config=ControllerConfig(
            command_period_wingbeats=N))
        c.set_setpoint([0.0] * 6)
        ctl.append(c)
    r = fly_closed_loop(ctl, (0.15, -0.1, 0.4), K, sensor_seeds=(0, 1))
    for i in range(2):
        changed = np.flatnonzero(np.any(np.diff(r.u[i], axis=0) != 0, axis=1)) + 1
        assert changed.size > 5 and np.all(changed % N == 0)
        assert np.max(np.abs(wrap_angle(r.truth[i, -20:, :3]))) < np.radians(3.0)
