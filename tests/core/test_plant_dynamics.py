"""Attitude dynamics on SO(3): conventions, closed forms and conservation laws."""

import numpy as np
import pytest

from mfi_common import rotation
from mfi_common.rotation import mean_euler_angles
from mfi_common.timing import WINGBEAT_FREQUENCY_HZ
from mfi_sim.dynamics import propagate
from mfi_sim.params import AeroParams, BodyParams, PlantConfig
from mfi_sim.plant import BatchPlant, KinematicCommand, Plant, initial_rotation

pytestmark = pytest.mark.core

J = np.array([[4.2e-10, 0.3e-10, 0.0], [0.3e-10, 6.9e-10, 0.1e-10], [0.0, 0.1e-10, 3.1e-10]])


def test_euler_convention_matches_architecture():
    rng = np.random.default_rng(1)
    for _ in range(20):
        eta, th, psi = rng.uniform(-1.2, 1.2, 3)
        R = rotation.matrix_from_euler(eta, th, psi)
        np.testing.assert_allclose(
            R, rotation.rot_z(psi) @ rotation.rot_y(th) @ rotation.rot_x(eta)
        )
        assert R[2, 0] == pytest.approx(-np.sin(th))
        assert R[2, 1] == pytest.approx(np.cos(th) * np.sin(eta))
        assert R[0, 1] == pytest.approx(
            np.cos(psi) * np.sin(th) * np.sin(eta) - np.sin(psi) * np.cos(eta)
        )
        np.testing.assert_allclose(rotation.euler_from_matrix(R), [eta, th, psi], atol=1e-12)
    np.testing.assert_allclose(
        initial_rotation(0.1, 0.2, 0.3), rotation.matrix_from_euler(0.1, 0.2, 0.3)
    )


def test_hat_is_cross_product_and_vee_inverts():
    rng = np.random.default_rng(2)
    a, b = rng.normal(size=(2, 3))
    np.testing.assert_allclose(rotation.hat(a) @ b, np.cross(a, b))
    np.testing.assert_allclose(rotation.vee(rotation.hat(a)), a)


def test_constant_rate_gives_exponential_of_body_rate():
    # dR/dt = R [w]x with constant w (spherical J, no torque) -> R(t) = R0 exp(t [w]x).
    w = np.array([3.0, -2.0, 5.0])
    R0 = rotation.matrix_from_euler(0.3, -0.2, 1.0)
    Js = 5e-10 * np.eye(3)
    R, w1 = propagate(R0, w, Js, np.zeros(3), 1e-4, 1000)
    np.testing.assert_allclose(R, R0 @ rotation.expm_so3(0.1 * w), atol=1e-12)
    np.testing.assert_allclose(w1, w)


def test_torque_free_conserves_energy_and_angular_momentum():
    w0 = np.array([20.0, -5.0, 12.0])  # rad/s, asymmetric J: tumbling motion
    R0 = np.eye(3)
    R, w = propagate(R0, w0, J, np.zeros(3), 1.0 / 15000, 150000)  # 10 s, 1500 wingbeats
    E0, E1 = 0.5 * w0 @ J @ w0, 0.5 * w @ J @ w
    L0, L1 = R0 @ J @ w0, R @ J @ w
    assert abs(E1 - E0) / E0 < 1e-9
    assert np.linalg.norm(L1 - L0) / np.linalg.norm(L0) < 1e-9
    assert rotation.orthonormality_error(R) < 1e-12


def test_constant_torque_matches_reference_solution():
    from scipy.integrate import solve_ivp

    tau = np.array([1e-7, -2e-7, 0.5e-7])
    w0 = np.array([1.0, 2.0, -1.0])

    def rhs(t, y):
        R = y[:9].reshape(3, 3)
        w = y[9:]
        return np.concatenate(
            [(R @ rotation.hat(w)).ravel(), np.linalg.solve(J, tau - np.cross(w, J @ w))]
        )

    ref = solve_ivp(
        rhs, (0, 0.05), np.concatenate([np.eye(3).ravel(), w0]), rtol=1e-12, atol=1e-12
    )
    R, w = propagate(np.eye(3), w0, J, tau, 0.05 / 750, 750)
    np.testing.assert_allclose(w, ref.y[9:, -1], rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(R, ref.y[:9, -1].reshape(3, 3), atol=1e-8)


def test_rotation_stays_orthonormal_over_10000_wingbeats():
    # Aerodynamics off: with a constant mean torque and no aerodynamic damping the body would spin
    # up without bound over 67 s; a torque-free tumble with asymmetric J exercises every term.
    cfg = PlantConfig(
        body=BodyParams(inertia_kg_m2=tuple(map(tuple, J))),
        aero=AeroParams(translational=False, rotational=False, added_mass=False),
    )
    plant = Plant(cfg)
    plant.reset(omega0_rad_s=np.array([30.0, -20.0, 10.0]), thorax='steady')
    cmd = KinematicCommand(0.7, -0.4, 0.9)
    for _ in range(10000):
        wb = plant.step_wingbeat(cmd, record=False)
    assert wb.index == 9999
    assert rotation.orthonormality_error(plant.state.R) < 1e-9
    assert np.linalg.det(plant.state.R) == pytest.approx(1.0, abs=1e-9)
    w0 = np.array([30.0, -20.0, 10.0])
    L0 = J @ w0
    np.testing.assert_allclose(plant.state.R @ J @ plant.state.omega_rad_s, L0, rtol=1e-8)


def test_mean_euler_unwraps_yaw_across_pi():
    yaws = np.linspace(np.pi - 0.1, np.pi + 0.1, 11)
    Rs = np.array([rotation.matrix_from_euler(0.0, 0.0, y) for y in yaws])
    m = mean_euler_angles(Rs)
    assert abs(abs(m[2]) - np.pi) < 1e-9  # naive mean of wrapped angles would give ~0


@pytest.mark.parametrize('rate_rad_s', [5.0, 200.0, 2000.0])
def test_kernel_mean_euler_matches_the_sample_reference(rate_rad_s):
    """The kernel's running Euler means (series turns, atan2 for large ones) equal the reference
    (atan2/asin at every sample, unwrapped) on random states: slow, fast and very fast spins
    (the last mostly through atan2), including attitudes near pitch +-90 deg."""
    rng = np.random.default_rng(int(rate_rad_s))
    n = 24
    angles = rng.uniform(-np.pi, np.pi, (n, 3))
    angles[:, 1] = rng.uniform(-np.pi / 2, np.pi / 2, n)
    angles[:4, 1] = np.array([1, -1, 1, -1]) * (np.pi / 2 - 1e-3)  # near gimbal lock
    R0 = np.array([rotation.matrix_from_euler(*a) for a in angles])
    w0 = rng.normal(size=(n, 3))
    w0 *= rate_rad_s / np.linalg.norm(w0, axis=1, keepdims=True)
    batch = BatchPlant(PlantConfig(), n)
    batch.reset(R0, w0)
    for _ in range(3):
        wb = batch.step_wingbeat(rng.uniform(-1, 1, (n, 3)), WINGBEAT_FREQUENCY_HZ, record=True)
        expected = np.array([mean_euler_angles(R) for R in wb.R])
        diff = (wb.mean_euler_rad - expected + np.pi) % (2 * np.pi) - np.pi
        assert np.max(np.abs(diff)) < 1e-11
