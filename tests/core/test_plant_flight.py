"""6-DOF plant (flight.dof = '6dof'): blade strips, closed forms, invariances, batch = single,
convergence in the step."""

import numpy as np
import pytest

from mfi_common.rotation import matrix_from_euler
from mfi_sim import aero
from mfi_sim.errors import PlantConfigError
from mfi_sim.params import (
    STANDARD_GRAVITY_M_S2,
    AeroParams,
    BodyParams,
    FlightParams,
    NumericsParams,
    PlantConfig,
    plant_config_from_mapping,
)
from mfi_sim.plant import BatchPlant, KinematicCommand, Plant

pytestmark = pytest.mark.core

NO_AERO = AeroParams(translational=False, rotational=False, added_mass=False)
J_ASYM = ((4.2e-10, 0.3e-10, 0.0), (0.3e-10, 6.9e-10, 0.1e-10), (0.0, 0.1e-10, 3.1e-10))


def flight(**kw) -> PlantConfig:
    parts = {k: kw.pop(k) for k in ('aero', 'body', 'numerics') if k in kw}
    return PlantConfig(flight=FlightParams(dof='6dof', **kw), **parts)


@pytest.mark.parametrize('strips', [2, 3, 5, 12])
def test_strip_loads_at_zero_body_velocity_equal_the_planform_loads(strips):
    """At rest (no body velocity, rate or wind) the strip quadrature reproduces aero.wing_load
    (the planform moments) to rounding, for random wing states, both sides, any hinge."""
    a = AeroParams()
    C = aero.planform_constants(a)
    SR, SW = aero.strip_quadrature(a, strips)
    rng = np.random.default_rng(strips)
    for _ in range(200):
        side = rng.choice([-1.0, 1.0])
        args = (side, *rng.uniform(-1.6, 1.6, 2), *rng.uniform(-1500, 1500, 2),
                *rng.uniform(-2e6, 2e6, 2), *rng.uniform(-3e-3, 3e-3, 3))
        ref = np.array(aero.wing_load(*args, C))
        got = np.array(aero.wing_load_6dof(*args, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, C, SR, SW))
        assert np.max(np.abs(got - ref)) <= 1e-12 * np.max(np.abs(ref))


def test_element_polynomials_equal_libm():
    """The 6-DOF element's polynomial sin/cos and angle of attack equal libm's to a few ulps
    over random arguments (both inside and beyond the polynomial range)."""
    import math

    rng = np.random.default_rng(4)
    for x in rng.uniform(-3.0, 3.0, 2000):
        s, c = aero._sincos(x)
        assert abs(s - math.sin(x)) < 4e-15 and abs(c - math.cos(x)) < 4e-15
    ys = rng.uniform(0, 1, 2000) * rng.choice([1e-9, 1e-3, 1.0, 1e3], 2000)
    for y, x in zip(ys, rng.uniform(0, 1, 2000), strict=True):
        assert abs(aero.angle_of_attack(y, x) - math.atan2(y, x)) < 4e-15
    assert aero.angle_of_attack(0.0, 0.0) == 0.0


def test_strip_weights_integrate_the_chord_powers():
    """The three weight rows integrate c^m r^j exactly (Gauss on c: j <= 2K-1; interpolatory
    on c^2, c^3: j <= K-1), against the planform's span integrals."""
    a = AeroParams()
    K = 4
    r, W = aero.strip_quadrature(a, K)
    for m, jmax in ((1, 2 * K - 1), (2, K - 1), (3, K - 1)):
        for j in range(jmax + 1):
            assert W[m - 1] @ r**j == pytest.approx(aero.span_integral(a, m, j), rel=1e-12)


def test_free_fall_without_aerodynamics_is_the_closed_form():
    """All force terms off, gravity on: x(t) = x0 + v0 t - g t^2 / 2 e_z at every sample, and
    the body turns torque-free (symmetric J: constant rate)."""
    p = Plant(flight(aero=NO_AERO))
    x0, v0, w0 = np.array([0.1, -0.2, 0.5]), np.array([0.3, 0.1, 1.0]), np.array([2.0, -1.0, 3.0])
    p.reset(R0=matrix_from_euler(0.2, 0.1, -0.3), omega0_rad_s=w0, thorax='steady',
            position_m=x0, velocity_m_s=v0)
    g = np.array([0.0, 0.0, -STANDARD_GRAVITY_M_S2])
    for _ in range(30):
        wb = p.step_wingbeat(KinematicCommand(0.4, -0.3, 0.2, frequency_hz=130.0))
        t = wb.t_s[:, None]
        np.testing.assert_allclose(wb.position_m, x0 + v0 * t + 0.5 * g * t**2, rtol=0, atol=1e-13)
        np.testing.assert_allclose(wb.velocity_m_s, v0 + g * t, rtol=0, atol=1e-13)
        np.testing.assert_allclose(wb.mean_position_m, wb.position_m.mean(axis=0), atol=1e-15)
    assert np.all(wb.force_body_N == 0.0) and np.all(wb.torque_body_Nm == 0.0)


def test_gravity_off_and_no_loads_conserve_momentum_and_energy():
    J = np.array(J_ASYM)
    p = Plant(flight(aero=NO_AERO, gravity_m_s2=0.0, body=BodyParams(inertia_kg_m2=J_ASYM)))
    v0, w0 = np.array([0.2, -0.4, 0.1]), np.array([20.0, -5.0, 12.0])
    p.reset(omega0_rad_s=w0, velocity_m_s=v0, thorax='steady')
    for _ in range(300):
        p.step_wingbeat(KinematicCommand(), record=False)
    s = p.state
    np.testing.assert_array_equal(s.velocity_m_s, v0)  # no force: momentum exactly
    np.testing.assert_allclose(s.position_m, v0 * s.t_s, rtol=1e-12)
    E0, E1 = 0.5 * w0 @ J @ w0, 0.5 * s.omega_rad_s @ J @ s.omega_rad_s
    assert abs(E1 - E0) / E0 < 1e-9
    np.testing.assert_allclose(s.R @ J @ s.omega_rad_s, J @ w0, rtol=1e-8)


def test_a_body_carried_by_a_constant_wind_feels_still_air():
    """Galilean invariance: wind W with the body moving at W gives the loads, attitude and
    relative motion of still air with the body at rest (position offset W t)."""
    W = np.array([0.5, -0.3, 0.2])
    runs = []
    for wind, v0 in ((W, W), (np.zeros(3), np.zeros(3))):
        p = Plant(flight(wind_m_s=tuple(wind)))
        p.reset(R0=matrix_from_euler(0.1, -0.2, 0.4), omega0_rad_s=[3.0, -2.0, 1.0],
                thorax='steady', velocity_m_s=v0)
        runs.append([p.step_wingbeat(KinematicCommand(0.3, 0.5, -0.2)) for _ in range(5)])
    for a, b in zip(*runs, strict=True):
        scale = np.max(np.abs(b.force_body_N))
        np.testing.assert_allclose(a.force_body_N, b.force_body_N, rtol=0, atol=1e-10 * scale)
        np.testing.assert_allclose(a.R, b.R, rtol=0, atol=1e-10)
        np.testing.assert_allclose(a.velocity_m_s - W, b.velocity_m_s, rtol=0, atol=1e-12)
        np.testing.assert_allclose(a.position_m - W * a.t_s[:, None], b.position_m, atol=1e-12)


def test_batch_equals_single_in_6dof():
    rng = np.random.default_rng(11)
    cfgs = [flight(wind_m_s=tuple(rng.uniform(-0.5, 0.5, 3)),
                   body=BodyParams(mass_kg=m)) for m in (90e-6, 100e-6, 110e-6)]
    U = rng.uniform(-1, 1, (3, 3))
    f = np.array([124.0, 140.0, 110.0])
    w0, v0, x0 = rng.normal(size=(3, 3)), rng.normal(size=(3, 3)) * 0.3, rng.normal(size=(3, 3))
    b = BatchPlant(cfgs[0], 3, insect_configs=cfgs)
    b.reset(None, w0, 'steady', x0, v0)
    wbb = [b.step_wingbeat(U, f) for _ in range(3)]
    for i in range(3):
        p = Plant(cfgs[i])
        p.reset(None, w0[i], 'steady', x0[i], v0[i])
        wbs = [p.step_wingbeat(KinematicCommand(*U[i], frequency_hz=f[i])) for _ in range(3)]
        for name in ('R', 'position_m', 'velocity_m_s', 'force_body_N', 'mean_position_m'):
            np.testing.assert_allclose(getattr(wbs[-1], name), getattr(wbb[-1], name)[i],
                                       rtol=1e-14, atol=1e-18, err_msg=name)


def _end_state(aero_params: AeroParams, n: int) -> np.ndarray:
    b = BatchPlant(flight(aero=aero_params, wind_m_s=(0.3, -0.2, 0.1),
                          numerics=NumericsParams(steps_per_wingbeat=n)), 1)
    b.reset(matrix_from_euler(0.3, -0.2, 0.5), [5.0, -8.0, 3.0], 'steady',
            velocity_m_s=[0.5, 0.2, -0.3])
    for _ in range(2):
        b.step_wingbeat([0.3, -0.5, 0.2], 140.0, record=False)
    s = b.state
    # position in mm, rate in 100 rad/s: every component of order 1
    return np.concatenate([s.position_m.ravel() * 1e3, s.velocity_m_s.ravel(),
                           s.omega_rad_s.ravel() * 1e-2, s.R.ravel()])


def test_step_halving_shows_second_order_for_smooth_loads():
    """Rotational and added-mass forces (continuous in time): halving the step divides the
    change by about 4 (PEC, second order). The Dickinson lift jumps where its sign flips
    (C_L(0), C_L(90 deg) != 0): the full model converges at about first order there, with the
    changes still small (docs/plant.md)."""
    smooth = AeroParams(translational=False)
    x = [_end_state(smooth, n) for n in (100, 200, 400)]
    e1, e2 = np.max(np.abs(x[0] - x[1])), np.max(np.abs(x[1] - x[2]))
    assert 3.0 < e1 / e2 < 5.5
    full = [_end_state(AeroParams(), n) for n in (100, 200, 400)]
    d1, d2 = np.max(np.abs(full[0] - full[1])), np.max(np.abs(full[1] - full[2]))
    assert d2 < d1 < 1e-4


def test_attitude_mode_holds_the_centre_of_mass():
    p = Plant()
    x0 = np.array([0.1, 0.2, 0.3])
    p.reset(position_m=x0, thorax='steady')
    wb = p.step_wingbeat(KinematicCommand(0.5, 0.2, -0.1))
    assert np.all(wb.position_m == x0) and np.all(wb.velocity_m_s == 0.0)
    assert np.all(wb.mean_position_m == x0) and np.all(wb.mean_velocity_m_s == 0.0)
    np.testing.assert_array_equal(p.state.position_m, x0)
    with pytest.raises(PlantConfigError, match='velocity_m_s must be zero'):
        p.reset(velocity_m_s=[0.1, 0.0, 0.0])


def test_6dof_state_copy_restore_replays_exactly():
    p = Plant(flight(wind_step_m_s=(0.5, 0.0, 0.0), wind_step_time_s=0.02))
    p.reset(thorax='steady', velocity_m_s=[0.1, 0.0, 0.0])
    for _ in range(2):
        p.step_wingbeat(KinematicCommand())
    saved = p.state.copy()
    a = [p.step_wingbeat(KinematicCommand(0.2)) for _ in range(3)]
    p.state = saved
    b = [p.step_wingbeat(KinematicCommand(0.2)) for _ in range(3)]
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x.position_m, y.position_m)


def test_wind_profile_and_flight_validation():
    f = FlightParams(dof='6dof', wind_m_s=(1.0, 0.0, 0.0), wind_step_m_s=(0.0, 2.0, 0.0),
                     wind_step_time_s=1.0, gust_m_s=(0.0, 0.0, 4.0), gust_start_s=2.0,
                     gust_duration_s=2.0)
    np.testing.assert_allclose(f.wind_at(0.5), [1.0, 0.0, 0.0])
    np.testing.assert_allclose(f.wind_at(1.0), [1.0, 2.0, 0.0])
    np.testing.assert_allclose(f.wind_at(3.0), [1.0, 2.0, 4.0])  # gust peak at mid-duration
    np.testing.assert_allclose(f.wind_at(4.5), [1.0, 2.0, 0.0])
    with pytest.raises(PlantConfigError, match=r"flight\.dof must be one of \['attitude'"):
        FlightParams(dof='3dof')
    with pytest.raises(PlantConfigError, match=r'flight\.wind_m_s must have 3 entries'):
        FlightParams(dof='6dof', wind_m_s=(1.0, 2.0))
    with pytest.raises(PlantConfigError, match=r"wind acts only with flight\.dof '6dof'"):
        FlightParams(gust_m_s=(0.0, 0.5, 0.0))  # attitude mode: the wind would do nothing
    with pytest.raises(PlantConfigError, match=r"flight: unknown field\(s\) \['wnd'\]"):
        plant_config_from_mapping({'flight': {'wnd': [0, 0, 0]}})
    cfg = plant_config_from_mapping({'flight': {'dof': '6dof', 'wind_m_s': [0.5, 0, 0]}})
    assert cfg.flight.dof == '6dof' and cfg.flight.wind_m_s == (0.5, 0, 0)
    with pytest.raises(PlantConfigError, match=r'flight\.dof'):
        BatchPlant(PlantConfig(), 2, insect_configs=[PlantConfig(), flight()])


def test_hover_physics_lift_scales_with_frequency_squared_and_motion_is_damped():
    """Quasi-steady loads scale with the wing speed squared, and the feed-forward makes the
    wing motion's shape independent of the frequency: mean lift / f^2 is constant (to the
    thorax's tracking and the body's oscillation, < 1%). The body's motion is resisted: the
    flapping counter-torque damps every rate (c > 0, yaw the most) and the translational force
    opposes the velocity on every axis."""
    from mfi_sim.free_flight import drag_coefficients, lift_and_thorax, rate_damping

    rows = lift_and_thorax((110.0, 130.0, 150.0))
    k = [r['lift_N'] / r['frequency_hz'] ** 2 for r in rows]
    assert max(k) / min(k) < 1.01
    assert rows[-1]['peak_input_uNm'] < 10.0  # 150 Hz: every corner inside the thorax limit
    damping = rate_damping()
    assert all(d['damping_Nms'] > 0.0 for d in damping.values())
    assert damping['yaw']['time_constant_s'] < damping['roll']['time_constant_s']
    drag = drag_coefficients()
    assert all(c > 0.0 for axis in 'xyz' for c in drag[axis])
