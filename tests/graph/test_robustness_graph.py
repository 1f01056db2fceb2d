"""A perturbed insect of the robustness Monte Carlo (issue 11, item 4) re-flown through the node
graph from the files mfi_control.robustness writes (plant_config, sensor seed, noise and gains,
the drawn model) matches the batch flight.

Both paths run the same physics per insect (BatchPlant with per-insect configurations equals each
insect flown alone, tests/core/test_robustness.py), the same sensor noise streams (the nodes spawn
the suite's generators from run.seed) and the same LQR on the same model file (YAML floats round-
trip exactly), in lockstep; the tolerance, 1e-6 rad on every wingbeat-mean angle, allows only
float round-off accumulated over the flight, far below the 5% settling band (0.08 rad).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from mfi_bringup.maneuver_flight import fly
from mfi_control.fit_report import SHIPPED_MODEL
from mfi_control.maneuver_report import load_record
from mfi_control.model_file import load_model
from mfi_control.robustness import (
    Maneuver,
    PerturbationRanges,
    fly_maneuver,
    perturbed_scenario,
)

pytestmark = pytest.mark.graph

ROOT = Path(__file__).resolve().parents[2]
N_WINGBEATS = 40
SEED = 3
ANGLE_TOL_RAD = 1e-6


def test_a_perturbed_insect_re_flown_through_the_graph_matches_the_batch(tmp_path):
    m = replace(Maneuver.from_scenario(ROOT / 'scenarios' / 'yaw_90.yaml'),
                n_wingbeats=N_WINGBEATS)
    _, batch = fly_maneuver(m, [SEED], load_model(SHIPPED_MODEL))
    scenario, model = perturbed_scenario(m, SEED, SHIPPED_MODEL, tmp_path / 'files')
    metrics = fly(scenario, tmp_path / 'run', model, [f'run.num_wingbeats={N_WINGBEATS}'],
                  log=lambda *a: None)
    rec = load_record(metrics['bag'])
    assert rec.n_wingbeats == N_WINGBEATS
    err = np.abs(rec.truth[:, :3] - batch.truth[0, :, :3])
    assert np.max(err) < ANGLE_TOL_RAD, np.max(err)
    np.testing.assert_allclose(rec.y, batch.y[0], atol=ANGLE_TOL_RAD)
    # The perturbation is real: the nominal insect flies differently.
    none = PerturbationRanges(mass=0, inertia=0, wing_size=0, thorax=0, com_offset_m=0,
                              sensor_gain=0, noise_factor=1.0, model=False)
    _, nominal = fly_maneuver(m, [SEED], load_model(SHIPPED_MODEL), none)
    assert np.max(np.abs(nominal.truth[0, :, :3] - batch.truth[0, :, :3])) > 100 * ANGLE_TOL_RAD


def test_integral_action_re_flown_through_the_graph_matches_the_batch(tmp_path):
    # The controller node's integral_q_diag parameter (written into the scenario by
    # Maneuver.with_integral) flies the same law as the batch controller.
    from mfi_control.lqr import INTEGRAL_ON_Q_DIAG

    plain = replace(Maneuver.from_scenario(ROOT / 'scenarios' / 'hover_noise.yaml'),
                    n_wingbeats=N_WINGBEATS)
    m = plain.with_integral(INTEGRAL_ON_Q_DIAG)
    _, batch = fly_maneuver(m, [SEED], load_model(SHIPPED_MODEL))
    scenario, model = perturbed_scenario(m, SEED, SHIPPED_MODEL, tmp_path / 'files')
    metrics = fly(scenario, tmp_path / 'run', model, [f'run.num_wingbeats={N_WINGBEATS}'],
                  log=lambda *a: None)
    rec = load_record(metrics['bag'])
    err = np.abs(rec.truth[:, :3] - batch.truth[0, :, :3])
    assert np.max(err) < ANGLE_TOL_RAD, np.max(err)
    np.testing.assert_allclose(rec.command, batch.u[0], atol=ANGLE_TOL_RAD)
    # The integral action is on in both: the plain law flies this insect differently.
    _, off = fly_maneuver(plain, [SEED], load_model(SHIPPED_MODEL))
    assert np.max(np.abs(off.u[0] - batch.u[0])) > 100 * ANGLE_TOL_RAD
