"""Issue 6 through the node graph: a short identification campaign recorded to bags, and the bag
path against the in-process batch path for the same plan (same seeds, initial conditions, inputs).

One small campaign (4 experiments x 25 wingbeats with sensor noise, 2 graphs in parallel, composed,
each flying 2 experiments as flights with a plant reset between) is flown once per module and
shared by the tests.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from mfi_bringup.campaign_graph import fly_graph, load_experiment_bags
from mfi_control.bag_dataset import load_bags, load_flights
from mfi_control.errors import InsufficientDataError
from mfi_control.experiments import PlanConfig, fly_batch, plan_experiments, plan_segments
from mfi_control.fit_report import FitRequest, fit_bags
from mfi_control.identification import IdentificationConfig, identify

pytestmark = pytest.mark.graph

# Small campaign: 4 x 25 wingbeats = 96 triples; the fit's rule of 10 triples per parameter
# (12 with the input-lag term) is relaxed to 5 for this size, the gate is off so both paths keep
# every wingbeat.
PLAN = PlanConfig(n_experiments=4, n_wingbeats=25, seed=11, max_angle_rad=np.inf)
JOBS = 2
SMALL = IdentificationConfig(min_triples_per_parameter=5)


@pytest.fixture(scope='module')
def campaign(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp('identify_graph')
    exps = plan_experiments(PLAN)
    bags = fly_graph(exps, run_dir, jobs=JOBS)
    return exps, bags


def test_graph_campaign_records_one_bag_per_graph_and_one_flight_per_experiment(campaign):
    exps, bags = campaign
    assert len(bags) == JOBS
    assert [len(load_flights(b)) for b in bags] == [len(exps) // JOBS] * JOBS
    records = [r.truncated(PLAN.n_wingbeats) for r in load_bags(bags, require_truth=True)]
    assert len(records) == len(exps)
    for exp, rec in zip(exps, records, strict=True):
        assert rec.y.shape == (PLAN.n_wingbeats, 6)
        np.testing.assert_array_equal(rec.index, np.arange(PLAN.n_wingbeats))
        # The excitation node flew exactly the planned, seeded inputs, wingbeat k <- command k.
        np.testing.assert_allclose(rec.flown, exp.commands(PLAN.n_wingbeats), atol=0)
        # The plant started at the planned state: first-wingbeat angles within a wingbeat's drift.
        assert np.all(np.abs(rec.truth[0, :3] - exp.euler_rad) < 0.05)


def test_bag_path_and_batch_path_give_the_same_model(campaign):
    exps, bags = campaign
    from_bags = load_experiment_bags(bags, exps)
    from_batch = fly_batch(exps)
    for a, b in zip(from_bags, from_batch, strict=True):
        # Same plant kernel, sensor cores and noise draws (each flight's sensors restart from
        # its experiment's seed, as each batch experiment's suite does): equal to round-off.
        np.testing.assert_allclose(a.y, b.y, rtol=0, atol=1e-9)
        np.testing.assert_array_equal(a.flown, b.flown)
    rb = identify(plan_segments(from_bags, PLAN), PLAN.period_s, SMALL, True)
    rc = identify(plan_segments(from_batch, PLAN), PLAN.period_s, SMALL, True)
    for fa, fb in ((rb.unconstrained, rc.unconstrained), (rb.structured, rc.structured)):
        np.testing.assert_allclose(fa.A, fb.A, atol=1e-6)
        np.testing.assert_allclose(fa.B, fb.B, atol=1e-5 * np.abs(fb.B).max())


def test_fit_on_the_bags_writes_a_loadable_model_and_nothing_when_refused(campaign, tmp_path):
    from mfi_control.model_file import load_model

    exps, bags = campaign
    plan = replace(PLAN, n_experiments=len(exps))
    out = tmp_path / 'model.yaml'
    # Too few triples for the default rule of 10 per parameter: refused, nothing written.
    with pytest.raises(InsufficientDataError, match='too few samples'):
        fit_bags(bags, FitRequest(out=out), plan)
    assert not out.exists() and not out.with_suffix('.report').exists()
    s = fit_bags(bags, FitRequest(out=out, identification=SMALL), plan, validation_bags=[bags[0]])
    model = load_model(out)
    assert model.provenance['bags'] and model.provenance['source'] == 'bags'
    assert {'sensors', 'truth'} <= set(s['validation'])
    # Every flight of the validation bag is a validation experiment.
    assert s['validation']['truth']['n_experiments'] == len(load_flights(bags[0])) == 2
    assert 'uncertainty' in s
    assert (Path(s['report_dir']) / 'validation_fig8.png').stat().st_size > 0
