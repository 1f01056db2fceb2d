"""Robustness Monte Carlo (issue 11, item 4): per-insect plant configurations in one batch, the
perturbation draws, the model draw, the scoring, and the plant-config files the graph reads.

Expectations: a mixed batch equals each insect flown alone (the same physics per insect), draws
stay in their stated ranges and are pure in the seed, zero ranges give the nominal insect, the
model draws have the quoted standard errors, the hover band and the step metrics on synthetic
series whose answer is known.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from mfi_control.closed_loop import fly_insects
from mfi_control.errors import ControlConfigError
from mfi_control.fit_report import SHIPPED_MODEL
from mfi_control.lqr import LqrController
from mfi_control.model_file import IdentifiedModel, load_model
from mfi_control.robustness import (
    HOVER_BAND_RAD,
    Maneuver,
    PerturbationRanges,
    draw_perturbation,
    perturbed_model,
    perturbed_scenario,
    plant_config,
    score_run,
    sensor_config,
)
from mfi_sensors.suite import SensorSuiteConfig
from mfi_sim.errors import PlantConfigError
from mfi_sim.params import (
    PlantConfig,
    load_plant_config,
    plant_config_as_mapping,
    plant_config_from_mapping,
)
from mfi_sim.plant import BatchPlant

pytestmark = pytest.mark.core

ROOT = Path(__file__).resolve().parents[2]
ZERO = PerturbationRanges(mass=0, inertia=0, wing_size=0, thorax=0, com_offset_m=0,
                          sensor_gain=0, noise_factor=1.0, model=False)


def test_a_mixed_batch_flies_each_insect_as_if_alone():
    configs = [plant_config(draw_perturbation(s)) for s in (1, 2, 3)]
    cmds = np.array([[0.2, 0.1, -0.1], [0.0, -0.3, 0.2], [-0.1, 0.0, 0.0]])
    mixed = BatchPlant(configs[0], 3, insect_configs=configs)
    mixed.reset(thorax='steady')
    alone = [BatchPlant(c, 1) for c in configs]
    for a in alone:
        a.reset(thorax='steady')
    for _ in range(3):
        wb = mixed.step_wingbeat(cmds)
        for i, a in enumerate(alone):
            w1 = a.step_wingbeat(cmds[i])
            np.testing.assert_array_equal(wb.R[i], w1.R[0])
            np.testing.assert_array_equal(wb.thorax_input_uNm[i], w1.thorax_input_uNm[0])
    # The insects really differ (else the test above proves nothing).
    assert not np.allclose(wb.mean_omega_rad_s[0], wb.mean_omega_rad_s[1])
    other = replace(configs[1], numerics=replace(configs[1].numerics, steps_per_wingbeat=200))
    with pytest.raises(PlantConfigError, match='numerics'):
        BatchPlant(configs[0], 2, insect_configs=[configs[0], other])
    with pytest.raises(PlantConfigError, match='insect_configs'):
        BatchPlant(configs[0], 2, insect_configs=configs)


def test_draws_are_pure_within_their_ranges_and_zero_ranges_give_the_nominal_insect():
    r = PerturbationRanges()
    ps = [draw_perturbation(s, r) for s in range(200)]
    assert draw_perturbation(7, r).as_dict() == ps[7].as_dict()  # pure in the seed
    for key, half in (('mass', 0.2), ('wing_length', 0.1), ('chord', 0.1), ('M0', 0.15),
                      ('B0', 0.15), ('K0', 0.15)):
        v = np.array([getattr(p, key) for p in ps])
        assert np.all(np.abs(v - 1) <= half) and np.ptp(v) > 1.5 * half  # fills its range
    inertia = np.array([p.inertia for p in ps])
    assert np.all(np.abs(inertia - 1) <= 0.2)
    com = np.array([p.com_offset_m for p in ps])
    assert np.all(np.abs(com) <= 1e-4) and np.all(com[:, 1] == 0)
    gains = np.array([list(p.sensor_scale_error.values()) for p in ps])
    assert np.all(np.abs(gains) <= 0.1)
    nominal = draw_perturbation(3, ZERO)
    assert plant_config(nominal) == PlantConfig()
    assert sensor_config(nominal) == SensorSuiteConfig(seed=3)
    doubled = sensor_config(draw_perturbation(3, replace(ZERO, noise_factor=2.0)))
    assert doubled.compass.noise.std == 2 * SensorSuiteConfig().compass.noise.std


def test_model_draws_have_the_quoted_standard_errors():
    A, B = np.eye(6), np.zeros((6, 3))
    A[:3, 3:] = np.eye(3) / 150
    B[3:] = np.eye(3)
    se_A, se_B = np.zeros((6, 6)), np.zeros((6, 3))
    se_A[3:, 3:] = 0.01
    se_B[3:] = 0.5
    nominal = IdentifiedModel(A=A, B=B, wingbeat_period_s=1 / 150, fit_statistics={
        'uncertainty': {'A_se_bootstrap': se_A.tolist(), 'B_se_bootstrap': se_B.tolist()}})
    draws = [perturbed_model(draw_perturbation(s), nominal) for s in range(400)]
    Bs = np.stack([d.B for d in draws])
    np.testing.assert_array_equal(Bs[:, :3], 0.0)  # fixed entries stay
    # 400 draws: the sample std is within 4 standard errors (sqrt(1/(2*400)) = 3.5%) of 0.5,
    # the mean within 4 standard errors (0.5 / sqrt(400)) of the nominal.
    assert np.all(np.abs(Bs[:, 3:].std(axis=0) / 0.5 - 1) < 4 * 0.035)
    assert np.all(np.abs(Bs[:, 3:].mean(axis=0) - B[3:]) < 4 * 0.5 / 20)
    assert perturbed_model(draw_perturbation(0, ZERO), nominal) is nominal
    with pytest.raises(ControlConfigError, match='uncertainty'):
        perturbed_model(draw_perturbation(0), replace(nominal, fit_statistics={}))


def test_score_of_known_series():
    m = Maneuver.from_scenario(ROOT / 'scenarios' / 'yaw_90.yaml')
    K = 100
    truth = np.zeros((K, 6))
    truth[:, 2] = np.pi / 2 * np.exp(-np.arange(K) / 10)  # in the 5% band from k = 30
    s = score_run(truth, np.full(K, 5.0), m)
    assert s['success'] and s['settling_time_wingbeats'] == 30 and s['overshoot_percent'] == 0
    assert not score_run(truth, np.full(K, 10.5), m)['success']  # over the limit
    hover = Maneuver.from_scenario(ROOT / 'scenarios' / 'hover_noise.yaml')
    wobble = np.zeros((K, 6))
    wobble[:20, 0] = 2 * HOVER_BAND_RAD
    assert score_run(wobble, np.ones(K), hover)['settling_time_wingbeats'] == 20
    wobble[-1, 1] = 2 * HOVER_BAND_RAD
    assert not score_run(wobble, np.ones(K), hover)['settled']


def test_plant_config_files_round_trip_and_refuse_unknown_keys(tmp_path):
    c = plant_config(draw_perturbation(5))
    path = tmp_path / 'plant.yaml'
    path.write_text(yaml.safe_dump(plant_config_as_mapping(c)))
    assert load_plant_config(path) == c
    with pytest.raises(PlantConfigError, match=r"unknown field.*'wing_span'"):
        plant_config_from_mapping({'aero': {'wing_span': 1.0}})
    with pytest.raises(PlantConfigError, match="unknown section 'wings'"):
        plant_config_from_mapping({'wings': {}})


def test_perturbed_insects_fly_in_one_batch_and_the_refly_files_hold_them(tmp_path):
    if 'uncertainty' not in load_model(SHIPPED_MODEL).fit_statistics:
        pytest.fail('the shipped model has no fit_statistics.uncertainty (item 3)')
    m = Maneuver.from_scenario(ROOT / 'scenarios' / 'yaw_90.yaml')
    nominal = load_model(SHIPPED_MODEL)
    perts = [draw_perturbation(s) for s in (0, 1)]
    ctrls = []
    for p in perts:
        c, _ = LqrController.from_model(perturbed_model(p, nominal))
        c.set_setpoint([0.0] * 6)
        ctrls.append(c)
    K = 5
    res = fly_insects(ctrls, m.initial, K, [sensor_config(p) for p in perts], m.omega0,
                      [plant_config(p) for p in perts], keep_thorax=False)
    assert res.truth.shape == (2, K, 6) and res.thorax_input_uNm is None
    assert np.all(res.peak_thorax_uNm <= 10.0 + 1e-9)
    scenario, model = perturbed_scenario(m, 1, SHIPPED_MODEL, tmp_path)
    cfg = yaml.safe_load(scenario.read_text())
    assert cfg['run']['seed'] == 1
    assert load_plant_config(cfg['nodes']['plant']['parameters']['plant_config']) == \
        plant_config(perts[1])
    np.testing.assert_array_equal(load_model(model).B, perturbed_model(perts[1], nominal).B)
    noise = cfg['nodes']['ocelli']['parameters']
    assert noise['noise.scale_error'] == perts[1].sensor_scale_error['ocelli']
