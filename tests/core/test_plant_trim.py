"""Hover trim: with the shipped hinge position the symmetric command makes no mean torque, the
routine reproduces the shipped value, and the untrimmed notes' hinge would need more pitch torque
than Eq. 11 can give (the reason for the trim)."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from mfi_sim.params import BODY_TRIM_FILE, NOTES_HINGE_LEFT_M, BodyParams, PlantConfig
from mfi_sim.trim import hover_rate_offset, mean_hover_torque, trim_hinge_x

pytestmark = pytest.mark.core


def _pitch_authority_nm(config: PlantConfig) -> float:
    """Mean pitch torque change for alpha_l = alpha_r = 1 against the symmetric command."""
    from mfi_sim.plant import KinematicCommand, Plant
    out = []
    for a in (0.0, 1.0):
        plant = Plant(config)
        plant.reset(thorax='steady')
        for _ in range(3):
            plant.reset(thorax='keep')
            wb = plant.step_wingbeat(KinematicCommand(alpha_l=a, alpha_r=a), record=False)
        out.append(wb.mean_torque_body_Nm[1])
    return abs(out[1] - out[0])


def test_default_hinge_trims_hover() -> None:
    config = PlantConfig()
    tau = mean_hover_torque(config)
    authority = _pitch_authority_nm(config)
    # Left-right symmetry zeroes roll and yaw; the trim zeroes pitch, to round-off of the affine
    # solve (far below one part in 1e6 of the authority).
    np.testing.assert_allclose(tau, 0.0, atol=1e-6 * authority)


def test_routine_reproduces_shipped_trim() -> None:
    shipped = json.loads(BODY_TRIM_FILE.read_text())['hinge_x_m']
    untrimmed = replace(PlantConfig(), body=BodyParams(hinge_left_m=NOTES_HINGE_LEFT_M))
    assert trim_hinge_x(untrimmed) == pytest.approx(shipped, abs=1e-9)


def test_untrimmed_hinge_exceeds_pitch_authority() -> None:
    untrimmed = replace(PlantConfig(), body=BodyParams(hinge_left_m=NOTES_HINGE_LEFT_M))
    assert abs(mean_hover_torque(untrimmed)[1]) > _pitch_authority_nm(untrimmed)


def test_hover_orbit_has_zero_mean_rate_and_repeats() -> None:
    """Started on the orbit, the symmetric command keeps the wingbeat-mean rate at zero and the
    boundary state periodic (no drift over many wingbeats), while a start from rest drifts."""
    from mfi_sim.plant import KinematicCommand, Plant
    offset = hover_rate_offset()
    # Pitch only, by left-right symmetry.
    assert abs(offset[1]) > 1.0 and offset[0] == 0.0 and offset[2] == 0.0
    plant = Plant()
    plant.reset(omega0_rad_s=offset, thorax='steady')
    first = plant.step_wingbeat(KinematicCommand())
    for _ in range(50):
        wb = plant.step_wingbeat(KinematicCommand())
    np.testing.assert_allclose(wb.mean_omega_rad_s, 0.0, atol=1e-5)
    np.testing.assert_allclose(wb.mean_euler_rad, first.mean_euler_rad, atol=1e-5)
    np.testing.assert_allclose(wb.omega_rad_s[-1], offset, atol=1e-5)  # back on the orbit
    rest = Plant()
    rest.reset(thorax='steady')
    for _ in range(50):
        drift = rest.step_wingbeat(KinematicCommand())
    # From rest at the boundary the mean rate is the whole offset, and nothing damps it.
    np.testing.assert_allclose(drift.mean_omega_rad_s[1], -offset[1], rtol=1e-3)


def test_free_flight_hover_trim_is_rederived_and_holds() -> None:
    """The shipped 6-DOF hover command is what trim_hover finds now, and at it the mean lift
    equals the weight and the mean torques vanish (to far below the pitch authority)."""
    from mfi_sim.params import FlightParams
    from mfi_sim.trim import hover_loads, load_hover_trim, trim_hover

    config = PlantConfig(flight=FlightParams(dof='6dof'))
    shipped = load_hover_trim()
    cmd, figures = trim_hover(config)
    assert cmd.frequency_hz == pytest.approx(shipped.frequency_hz, rel=1e-9)
    assert cmd.alpha_l == pytest.approx(shipped.alpha_l, abs=1e-9)
    assert shipped.gamma == 0.0 and shipped.alpha_l == shipped.alpha_r
    F, T = hover_loads(config, shipped)
    weight = config.body.mass_kg * config.flight.gravity_m_s2
    assert F[2] == pytest.approx(weight, rel=1e-9)
    authority = abs(figures['pitch_torque_per_alpha_Nm'])
    np.testing.assert_allclose(T, 0.0, atol=1e-7 * authority)
    # Lift grows with frequency (Fig. 6), and the hover lies inside the thorax-feasible band.
    assert figures['lift_per_hz_N'] > 0.0 and 110.0 < shipped.frequency_hz < 150.0
