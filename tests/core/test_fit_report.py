"""The fit and report behind scripts/identify.py (mfi_control.fit_report), ROS-free: the batch
campaign's model against the plant's physics, and refusals that write nothing."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
from experiment_bags import write_experiment_bag

from mfi_control.bag_dataset import BagDatasetError, load_bags
from mfi_control.errors import InsufficientDataError
from mfi_control.experiments import PlanConfig
from mfi_control.fit_report import FitRequest, campaign_batch, fit_bags, summary_lines
from mfi_control.model_file import load_model
from mfi_control.validation import VALIDATION_EXPERIMENTS

pytestmark = pytest.mark.core

PERIOD_S = 1.0 / 150.0
#: Body inertia [kg m^2] and the plant's emergent wingbeat-mean torque per unit input [N m]
#: (docs/plant.md, Figs. 6/7 table; rows roll, pitch, yaw; columns gamma, alpha_l, alpha_r).
J_DIAG = np.array([4.2e-10, 6.9e-10, 4.2e-10])
TORQUE_MAP_NM = 1e-6 * np.array([[-2.080, -0.516, 0.506], [0.002, -0.324, -0.322],
                                 [0.161, 1.399, -1.418]])
#: Noise-free campaign small enough for a core test: 16 x 20 wingbeats, 304 triples, 25 per
#: parameter of the delayed-input fit.
PLAN = PlanConfig(n_experiments=16)


def strict_json(text: str) -> dict:
    return json.loads(text, parse_constant=lambda c: pytest.fail(f'non-JSON constant {c}'))


def test_batch_campaign_identifies_the_plants_torque_map_and_writes_the_report(tmp_path):
    out = tmp_path / 'model.yaml'
    summary = campaign_batch(FitRequest(out=out, noiseless=True), PLAN, progress=False)
    model = load_model(out)
    # Structured fit: angle rows exactly [I, T I]; B22 = T J^-1 C, the physics of docs/plant.md.
    np.testing.assert_array_equal(model.A[:3], np.hstack([np.eye(3), PERIOD_S * np.eye(3)]))
    b22 = PERIOD_S * TORQUE_MAP_NM / J_DIAG[:, None]
    assert np.max(np.abs(model.B[3:] - b22)) < 0.05 * np.max(np.abs(b22))
    report = out.with_suffix('.report')
    on_disk = strict_json((report / 'identify.json').read_text())
    assert on_disk['model_fit'] == summary['model_fit'] == 'structured'
    val = on_disk['validation']
    n_val = VALIDATION_EXPERIMENTS
    assert len(val['experiments']) == n_val and {'sensors', 'truth'} <= set(val)
    for src in ('sensors', 'truth'):  # Fig. 8 over the default held-out 50-wingbeat experiments
        entry = val[src]
        assert entry['n_experiments'] == n_val and entry['n_wingbeats'] == 50
        assert not entry['nrmse_undefined']
        for k in entry['median']:
            assert 0 < entry['median'][k] <= entry['p90'][k] <= entry['worst'][k]
        assert set(entry['median_with_input_lag_term']) == set(entry['median'])
    unc = on_disk['uncertainty']  # the structure fixes the angle rows: standard error 0
    assert np.all(np.array(unc['A_se'])[:3] == 0) and np.all(np.array(unc['B_se'])[3:] > 0)
    for png in ('validation_fig8.png', 'validation_fig8_truth.png'):
        assert (report / png).stat().st_size > 0
    assert model.provenance['source'] == 'batch' and model.provenance['noiseless_sensors']
    text = '\n'.join(summary_lines(summary))
    assert 'model (structured fit, from batch) written to' in text
    assert f'validation median nRMSE (truth, {n_val} experiments)' in text


def _bags(tmp_path, n: int, drift_deg: float = 0.0, excite: bool = True) -> list:
    rng = np.random.default_rng(1)
    out = []
    for i in range(n):
        K = 20
        y = rng.normal(scale=0.01, size=(K, 6))
        y[:, 1] += np.radians(drift_deg) * np.arange(K)
        u = rng.uniform(-0.1, 0.1, size=(K + 1, 3)) if excite else np.zeros((K + 1, 3))
        out.append(write_experiment_bag(tmp_path / f'bag_{i}', y, u))
    return out


def test_fit_on_bags_without_a_usable_segment_says_why_and_writes_nothing(tmp_path):
    out = tmp_path / 'm.yaml'
    pitching = _bags(tmp_path / 'a', 2, drift_deg=12.0)  # past 20 deg at wingbeat 2
    with pytest.raises(InsufficientDataError) as err:
        fit_bags(pitching, FitRequest(out=out))
    msg = str(err.value)
    assert str(pitching[0]) in msg and '20 wingbeats' in msg and 'near-hover gate: |pitch|' in msg
    quiet = _bags(tmp_path / 'b', 1, excite=False)
    with pytest.raises(InsufficientDataError, match=r'bag_0: 20 wingbeats, excitation absent'):
        fit_bags(quiet, FitRequest(out=out))
    assert not out.exists() and not out.with_suffix('.report').exists()


def test_a_bag_given_twice_is_refused_by_path_and_as_a_copy(tmp_path):
    (bag,) = _bags(tmp_path, 1)
    with pytest.raises(BagDatasetError, match='bag given twice') as err:
        fit_bags([bag, tmp_path / '.' / bag.name], FitRequest(out=tmp_path / 'm.yaml'))
    assert str(bag) in str(err.value) and '\n' not in str(err.value)
    copy = shutil.copytree(bag, tmp_path / 'copy')
    with pytest.raises(BagDatasetError, match='the same recording as'):
        load_bags([bag, copy])
    assert not (tmp_path / 'm.yaml').exists()


def test_seed_sweep_checks_every_interval_kind_against_the_campaigns_spread(tmp_path):
    from mfi_control.fit_report import seed_sweep, seeds_lines

    plan = PlanConfig(n_experiments=16)
    request = FitRequest(out=tmp_path / 'm.yaml', validation_experiments=3)
    seeds = [0, 100, 200]  # 16 + 3 experiments each: independent campaigns
    summary = seed_sweep(seeds, tmp_path, request, plan, progress=False)
    assert not summary['campaigns_share_seeds']
    models = [load_model(tmp_path / f'model_seed{s}.yaml') for s in seeds]
    estimates = np.array([m.B[3:] for m in models])
    for kind, key in (('cluster', 'B_se_cluster'), ('ols', 'B_se'),
                      ('bootstrap', 'B_se_bootstrap')):
        ses = np.array([m.fit_statistics['uncertainty'][key] for m in models])[:, 3:]
        # Independently from the model files: spread of the estimates over the RMS se.
        ratio = estimates.std(axis=0, ddof=1) / np.sqrt(np.mean(ses**2, axis=0))
        got = summary['interval_agreement'][f'B.{kind}']['spread_over_se']
        assert got['median'] == pytest.approx(float(np.median(ratio)), rel=1e-12)
        assert got['max'] == pytest.approx(float(ratio.max()), rel=1e-12)
    assert models[0].fit_statistics['uncertainty']['primary'] == 'cluster'
    text = '\n'.join(seeds_lines(summary))
    assert 'A.cluster (primary)' in text and 'B.ols:' in text and 'spread of the estimates' in text
