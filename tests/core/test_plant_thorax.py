"""Thorax (Eq. 9): shipped calibration, Eq. 10, Fig. 5b bound, settling, inputs in the plant."""

import numpy as np
import pytest
from scipy import optimize

from mfi_common.timing import WINGBEAT_FREQUENCY_HZ
from mfi_sim import thorax
from mfi_sim.kinematics import corner_parameters, desired_motion
from mfi_sim.params import ThoraxParams
from mfi_sim.plant import BatchPlant, KinematicCommand, Plant

pytestmark = pytest.mark.core

SHIPPED = thorax.load_calibration()


def test_shipped_parameters_meet_every_constraint():
    rep = thorax.evaluate(SHIPPED)
    np.testing.assert_allclose(rep.eq10_amplitude_uNm, [5.64, 6.48], atol=0.01)
    np.testing.assert_allclose(rep.eq10_phase_rad, [2.67, 2.47], atol=0.01)
    assert rep.corner_peak_uNm <= 10.0
    assert rep.settling_seed_wingbeats <= 3.0
    assert rep.settling_corners_wingbeats <= 3.0
    assert min(rep.min_eig_M0, rep.min_eig_B0, rep.min_eig_K0) > 0.0
    assert np.all(
        np.real(np.linalg.eigvals(thorax.state_matrix(SHIPPED))) < 0.0
    )  # both modes stable
    assert rep.satisfied()


def test_eq10_steady_state_by_simulation():
    # Integrate Eq. 9 from the Eq. 10 inputs in the time domain and compare with the seed motion.
    from scipy.integrate import solve_ivp

    w = thorax.W_PAPER_RAD_MS
    a, p = thorax.EQ10_AMPLITUDE_UNM, thorax.EQ10_PHASE_RAD
    Minv = np.linalg.inv(SHIPPED.M0)

    def rhs(t, x):
        u = a * np.sin(w * t - p)
        return np.concatenate(
            [x[2:], Minv @ (SHIPPED.T0 @ u - SHIPPED.B0 @ x[2:] - SHIPPED.K0 @ x[:2])]
        )

    T = 2 * np.pi / w
    t_eval = np.linspace(8 * T, 9 * T, 50)
    sol = solve_ivp(rhs, (0, 9 * T), np.zeros(4), t_eval=t_eval, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(sol.y[0], np.pi / 4 * np.cos(w * t_eval), atol=1e-4)
    np.testing.assert_allclose(sol.y[1], np.pi / 4 * np.sin(w * t_eval), atol=1e-4)


def test_diagonal_model_of_the_notes_breaks_the_bound():
    ref = thorax.diagonal_reference()
    rep = thorax.evaluate(ref)
    np.testing.assert_allclose(rep.eq10_amplitude_uNm, [5.64, 6.48], atol=1e-9)
    assert rep.corner_peak_uNm == pytest.approx(11.4, abs=0.1)  # physics notes: about 11.4 uNm


def test_calibration_routine_reproduces_shipped_parameters():
    # T0 is implied by M0, B0, K0 and Eq. 10 ...
    np.testing.assert_allclose(
        thorax.solve_transmission(SHIPPED.M0, SHIPPED.B0, SHIPPED.K0), SHIPPED.T0, rtol=1e-9
    )
    # ... the shipped point is a local optimum of the calibration objective (a short polish from it
    # cannot improve it by more than 1e-3) and stays feasible.
    p0 = thorax.params_from_matrices(SHIPPED)
    f0 = thorax.calibration_objective(p0)
    res = optimize.minimize(
        thorax.calibration_objective, p0, method='Nelder-Mead', options={'maxfev': 120}
    )
    assert res.fun >= f0 - 1e-3
    assert thorax.evaluate(thorax.matrices_from_params(res.x)).satisfied()


def test_calibration_search_runs_and_finds_a_feasible_model():
    _, rep, info = thorax.calibrate(
        maxiter=3, popsize=5, x0=thorax.params_from_matrices(SHIPPED), polish_evals=0
    )
    assert rep.satisfied()
    assert (
        info['objective']
        <= thorax.calibration_objective(thorax.params_from_matrices(SHIPPED)) + 1e-12
    )


def test_plant_inputs_equal_inverse_dynamics_and_stay_within_limit():
    plant = Plant()
    th = ThoraxParams()
    for ga, al, ar in corner_parameters():
        wb = plant.step_wingbeat(KinematicCommand(ga, al, ar))
        n = wb.t_s.size
        theta = 2 * np.pi * np.arange(1, n + 1) / n
        q, qd, qdd = desired_motion(theta, thorax.W_PAPER_RAD_MS, ga, al, ar)
        u = thorax.feedforward_inputs(
            thorax.ThoraxMatrices(
                *(np.array(m) for m in (th.M0_mg_mm2, th.B0_mg_mm2_ms, th.K0_uNm_rad, th.T0))
            ),
            q,
            qd,
            qdd,
        )
        np.testing.assert_allclose(wb.thorax_input_uNm, u, atol=1e-9)
        assert np.max(np.abs(wb.thorax_input_uNm)) <= 10.0


def test_wings_reach_steady_motion_within_three_wingbeats_from_rest():
    plant = Plant()
    plant.reset()  # wings at rest
    cmd = KinematicCommand(1.0, 1.0, -1.0)
    wbs = [plant.step_wingbeat(cmd) for _ in range(4)]
    n = wbs[0].t_s.size
    theta = 2 * np.pi * np.arange(1, n + 1) / n
    q, _, _ = desired_motion(theta, thorax.W_PAPER_RAD_MS, 1.0, 1.0, -1.0)
    amp = np.array([np.pi / 3, np.pi / 4])
    err0 = np.max(np.abs(wbs[0].wing_angle_rad - q) / amp)
    err3 = np.max(np.abs(wbs[3].wing_angle_rad - q) / amp)
    assert err0 > 0.3  # a real start-up transient
    assert err3 < 0.05  # within the 5% band after 3 wingbeats


def test_inputs_continuous_when_parameters_jump_between_wingbeats():
    rng = np.random.default_rng(3)
    plant = Plant()
    plant.reset(thorax='steady')
    prev = None
    max_jump, max_step = 0.0, 0.0
    for _ in range(12):
        wb = plant.step_wingbeat(KinematicCommand(*rng.choice([-1.0, 1.0], 3)))
        u = wb.thorax_input_uNm
        max_step = max(max_step, float(np.max(np.abs(np.diff(u, axis=0)))))
        if prev is not None:
            max_jump = max(max_jump, float(np.max(np.abs(u[0] - prev[-1]))))
        prev = u
    # The jump across a boundary is no larger than an ordinary step inside a wingbeat.
    assert max_jump <= 1.05 * max_step
    assert max_step < 1.0  # uNm per fine step: smooth inputs


def test_frequency_is_part_of_the_command():
    b = BatchPlant(n_insects=2)
    b.reset(thorax='keep')
    wb = b.step_wingbeat(np.zeros((2, 3)), np.array([WINGBEAT_FREQUENCY_HZ, 120.0]))
    assert wb.t_s[0, -1] == pytest.approx(1 / WINGBEAT_FREQUENCY_HZ)
    assert wb.t_s[1, -1] == pytest.approx(1 / 120.0)
    # The stroke angle at the end of a wingbeat returns to phi(0) = pi/3 whatever the frequency.
    b.reset(thorax='steady')
    for _ in range(3):
        wb = b.step_wingbeat(np.zeros((2, 3)), np.array([WINGBEAT_FREQUENCY_HZ, 120.0]))
    np.testing.assert_allclose(wb.wing_angle_rad[:, -1, :, 0], np.pi / 3, atol=0.02)
