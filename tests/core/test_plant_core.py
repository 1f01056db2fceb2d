"""Plant API: validation, state copy/replay, batch = single, convergence in the step."""

import math

import numpy as np
import pytest

from mfi_common.command import CommandError
from mfi_common.timing import WINGBEAT_FREQUENCY_HZ
from mfi_sim.errors import PlantConfigError
from mfi_sim.params import AeroParams, BodyParams, NumericsParams, PlantConfig, ThoraxParams
from mfi_sim.plant import BatchPlant, KinematicCommand, Plant

pytestmark = pytest.mark.core


@pytest.mark.parametrize(
    ('make', 'field'),
    [
        (
            lambda: BodyParams(inertia_kg_m2=((1e-10, 0, 0), (0, -1e-10, 0), (0, 0, 1e-10))),
            'body.inertia_kg_m2',
        ),
        (
            lambda: BodyParams(
                inertia_kg_m2=((1e-10, 5e-10, 0), (5e-10, 1e-10, 0), (0, 0, 1e-10))
            ),
            'body.inertia_kg_m2',
        ),
        (lambda: BodyParams(mass_kg=float('nan')), 'body.mass_kg'),
        (lambda: ThoraxParams(M0_mg_mm2=((-1.0, 0.0), (0.0, 1.0))), 'thorax.M0_mg_mm2'),
        (lambda: ThoraxParams(B0_mg_mm2_ms=((1.0, 0.0), (0.0, -0.1))), 'thorax.B0_mg_mm2_ms'),
        (lambda: NumericsParams(steps_per_wingbeat=99), 'numerics.steps_per_wingbeat'),
        (lambda: AeroParams(air_density_kg_m3=float('nan')), 'aero.air_density_kg_m3'),
    ],
)
def test_bad_configuration_names_the_field(make, field):
    with pytest.raises(PlantConfigError, match=field.replace('.', r'\.')):
        make()
    assert issubclass(PlantConfigError, ValueError)


def test_bad_batch_commands_raise():
    """The batch plant validates commands by the core's one rule and never clips them."""
    b = BatchPlant(n_insects=2)
    with pytest.raises(CommandError, match=r'commands\[0\]\.alpha_r'):
        b.step_wingbeat(np.array([[0, 0, np.nan], [0, 0, 0]]))
    with pytest.raises(CommandError, match=r'commands\[1\]\.gamma = 1\.5'):
        b.step_wingbeat(np.array([[0, 0, 0], [1.5, 0, 0]]))
    with pytest.raises(CommandError, match='frequency_hz'):
        b.step_wingbeat(np.zeros((2, 3)), np.array([WINGBEAT_FREQUENCY_HZ, 0.0]))
    with pytest.raises(PlantConfigError, match=r'shape \(2, 3\)'):
        b.step_wingbeat(np.zeros((3, 3)))
    with pytest.raises(PlantConfigError, match='R0'):
        b.reset(R0=np.full((3, 3), np.nan))
    assert b.state.index == 0  # nothing was flown


def test_plant_takes_only_the_core_command():
    with pytest.raises(PlantConfigError, match='KinematicCommand'):
        Plant().step_wingbeat((0.0, 0.0, 0.0))


def test_state_copy_restore_replays_exactly_and_index_counts():
    rng = np.random.default_rng(5)
    plant = Plant()
    plant.reset(omega0_rad_s=np.array([1.0, -2.0, 0.5]))
    cmds = [
        KinematicCommand(*rng.uniform(-1, 1, 3), frequency_hz=rng.uniform(140, 160))
        for _ in range(6)
    ]
    for c in cmds[:3]:
        plant.step_wingbeat(c)
    saved = plant.state.copy()
    a = [plant.step_wingbeat(c) for c in cmds[3:]]
    plant.state = saved
    b = [plant.step_wingbeat(c) for c in cmds[3:]]
    assert [w.index for w in a] == [3, 4, 5] == [w.index for w in b]
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x.R, y.R)
        np.testing.assert_array_equal(x.thorax_input_uNm, y.thorax_input_uNm)
        np.testing.assert_array_equal(x.t_s, y.t_s)


def test_reset_puts_thorax_to_rest_unless_told():
    plant = Plant()
    for _ in range(2):
        plant.step_wingbeat(KinematicCommand())
    plant.reset(thorax='keep')
    assert np.any(plant.state.wing_angle_rad != 0.0)
    assert plant.state.index == 0
    plant.reset()
    assert np.all(plant.state.wing_angle_rad == 0.0) and np.all(plant.state.wing_rate_rad_s == 0.0)


def test_samples_follow_the_time_contract():
    plant = Plant()
    wb = plant.step_wingbeat(KinematicCommand(frequency_hz=125.0))
    n = plant.steps_per_wingbeat
    np.testing.assert_allclose(wb.t_s, np.arange(1, n + 1) / (125.0 * n))
    assert wb.R.shape == (n, 3, 3) and wb.thorax_input_uNm.shape == (n, 2, 2)
    np.testing.assert_allclose(wb.mean_torque_body_Nm, wb.torque_body_Nm.mean(axis=0))
    np.testing.assert_allclose(wb.mean_omega_rad_s, wb.omega_rad_s.mean(axis=0))


def test_batch_equals_single():
    rng = np.random.default_rng(6)
    U = rng.uniform(-1, 1, (3, 3))
    f = WINGBEAT_FREQUENCY_HZ + np.array([0.0, -10.0, 10.0])
    R0 = np.array([np.eye(3)] * 3)
    w0 = rng.normal(size=(3, 3))
    b = BatchPlant(n_insects=3)
    b.reset(R0, w0)
    wbb = [b.step_wingbeat(U, f) for _ in range(2)]
    for i in range(3):
        p = Plant()
        p.reset(R0[i], w0[i])
        wbs = [p.step_wingbeat(KinematicCommand(*U[i], frequency_hz=f[i])) for _ in range(2)]
        np.testing.assert_allclose(wbs[-1].R, wbb[-1].R[i], rtol=0, atol=1e-14)
        np.testing.assert_allclose(
            wbs[-1].mean_torque_body_Nm, wbb[-1].mean_torque_body_Nm[i], atol=1e-20
        )


def test_reused_sample_arrays_give_the_same_results():
    """step_wingbeat(out=previous) writes into the previous result's arrays, and every field is
    bit-identical to a run with new arrays."""
    rng = np.random.default_rng(8)
    U = rng.uniform(-1, 1, (4, 5, 3))
    fresh, reused = BatchPlant(n_insects=5), BatchPlant(n_insects=5)
    prev = None
    for k in range(4):
        a = fresh.step_wingbeat(U[k], WINGBEAT_FREQUENCY_HZ)
        arrays = None if prev is None else (prev.R, prev.t_s, prev.force_body_N)
        prev = reused.step_wingbeat(U[k], WINGBEAT_FREQUENCY_HZ, out=prev)
        if arrays is not None:
            assert prev.R is arrays[0] and prev.t_s is arrays[1] and prev.force_body_N is arrays[2]
        for field in ('t_s', 'R', 'omega_rad_s', 'thorax_input_uNm', 'wing_angle_rad',
                      'torque_body_Nm', 'force_body_N', 'mean_euler_rad', 'mean_torque_body_Nm'):
            np.testing.assert_array_equal(getattr(prev, field), getattr(a, field), err_msg=field)


def test_halving_the_step_changes_mean_torques_by_less_than_half_a_percent():
    rng = np.random.default_rng(7)
    P = np.vstack([[1.0, 1.0, -1.0], [0.0, 0.0, 0.0], rng.uniform(-1, 1, (6, 3))])
    out = []
    for n in (100, 200):
        b = BatchPlant(PlantConfig(numerics=NumericsParams(steps_per_wingbeat=n)), len(P))
        b.reset(thorax='steady')
        for _ in range(3):
            wb = b.step_wingbeat(P, WINGBEAT_FREQUENCY_HZ, record=False)
        out.append((wb.mean_torque_body_Nm, wb.mean_force_body_N))
    (t1, f1), (t2, f2) = out
    # Relative to the torque magnitude of each command (a near-zero component has no scale).
    scale = np.maximum(np.linalg.norm(t2, axis=1), 0.1e-6)
    assert np.max(np.linalg.norm(t1 - t2, axis=1) / scale) < 0.005
    assert np.max(np.abs(f1[:, 2] - f2[:, 2]) / np.abs(f2[:, 2])) < 0.005
    assert math.isfinite(float(np.sum(t1)))


def test_kernel_cache_is_flushed_when_an_inlined_source_changes(tmp_path):
    """The on-disk kernel cache is dropped once when aero.py/dynamics.py-like sources change,
    not when they stay the same (numba alone only watches the kernel's own file)."""
    from mfi_sim.plant import flush_stale_kernel_cache

    class FakeCache:
        _cache_path = str(tmp_path)
        flushes = 0

        def flush(self):
            FakeCache.flushes += 1

    class FakeDispatcher:
        _cache = FakeCache()

    src = tmp_path / 'aero.py'
    src.write_text('CL0 = 0.225\n')
    assert flush_stale_kernel_cache([FakeDispatcher()], (src,))  # no digest yet
    assert not flush_stale_kernel_cache([FakeDispatcher()], (src,))
    src.write_text('CL0 = 0.300\n')
    assert flush_stale_kernel_cache([FakeDispatcher()], (src,))
    assert not flush_stale_kernel_cache([FakeDispatcher()], (src,))
    assert FakeCache.flushes == 2
