"""The experiment plan and its gates (mfi_control.experiments), and the one open-loop validation
prediction (mfi_control.identification): closed forms, and why a record gives no segment."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mfi_control.errors import InsufficientDataError
from mfi_control.experiments import (
    ExperimentRecord,
    PlanConfig,
    cut_record,
    plan_experiments,
    plan_segments,
)
from mfi_control.fit_report import FitRequest, held_out
from mfi_control.identification import Segment, predict_open_loop, validate_open_loop
from mfi_control.validation import VALIDATION_EXPERIMENTS, validation_plan

pytestmark = pytest.mark.core

T = 1.0 / 150.0


def record(y: np.ndarray, flown: np.ndarray, name: str = 'bag_a') -> ExperimentRecord:
    return ExperimentRecord(name=name, index=np.arange(y.shape[0]), y=y, flown=flown)


def excited(K: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-0.1, 0.1, size=(K, 3))


def test_plan_is_pure_and_validation_is_a_fresh_ungated_experiment():
    plan = PlanConfig(n_experiments=4, seed=3)
    a, b = plan_experiments(plan), plan_experiments(plan)
    assert a == b
    assert [e.sensor_seed for e in a] == [3, 4, 5, 6]
    assert len({e.excitation.seed for e in a}) == 4
    v, *rest = plan_experiments(validation_plan(plan), offset=plan.n_experiments)
    assert v.index == 4 and v.n_wingbeats == 50 and v.sensor_seed == 7
    assert len(rest) == VALIDATION_EXPERIMENTS - 1 and VALIDATION_EXPERIMENTS >= 20  # issue 11
    assert v.excitation.distribution == 'square' and PlanConfig().n_experiments == 256
    former = held_out(plan, FitRequest(out='m.yaml', validation_distribution='uniform'))
    assert former[0].excitation.distribution == 'uniform' and former[0].sensor_seed == 7
    assert {e.sensor_seed for e in (v, *rest)}.isdisjoint(e.sensor_seed for e in a)
    assert v.excitation.lead_in_wingbeats == 1 and v.commands(1)[0].tolist() == [0.0, 0.0, 0.0]
    assert validation_plan(plan).max_angle_rad == np.inf
    json.dumps(plan.as_dict())


def test_gate_keeps_the_wingbeats_before_the_first_angle_beyond_it():
    K = 20
    y = np.zeros((K, 6))
    y[:, 1] = np.radians(np.linspace(0.0, 38.0, K))  # 2 deg per wingbeat: 20 deg passed at k = 11
    cut = cut_record(record(y, excited(K)), max_angle_rad=np.radians(20.0))
    assert cut.segment is not None and cut.segment.y.shape[0] == 11 and cut.why == ''


def test_a_record_too_short_under_the_gate_says_which_angle_where_and_how_much():
    K = 20
    y = np.zeros((K, 6))
    y[3:, 0] = -np.radians(25.0)  # roll beyond 20 deg from wingbeat 3
    cut = cut_record(record(y, excited(K)), max_angle_rad=np.radians(20.0),
                     min_segment_wingbeats=5)
    assert cut.segment is None
    for part in ('bag_a', '20 wingbeats', 'near-hover gate', '|roll| 25.0 deg > 20.0 deg',
                 'wingbeat 3', '3 kept', 'min_segment_wingbeats 5'):
        assert part in cut.why


def test_constant_commands_are_excitation_absent_even_near_hover():
    K = 20
    cut = cut_record(record(np.zeros((K, 6)), np.full((K, 3), 0.2)))
    assert cut.segment is None and 'excitation absent' in cut.why and '0.2' in cut.why


def test_no_usable_segment_names_every_record_and_its_gate():
    K = 20
    y = np.zeros((K, 6))
    y[1:, 2] = 1.0  # yaw 57 deg from wingbeat 1
    recs = [record(y, excited(K), 'bag_far'),
            record(np.zeros((K, 6)), np.zeros((K, 3)), 'bag_off')]
    plan = PlanConfig(n_experiments=2)
    with pytest.raises(InsufficientDataError) as err:
        plan_segments(recs, plan)
    msg = str(err.value)
    assert '\n' not in msg and 'no usable segment in 2 record(s)' in msg
    assert 'bag_far: 20 wingbeats, near-hover gate: |yaw| 57.3 deg' in msg
    assert 'bag_off: 20 wingbeats, excitation absent' in msg
    # One usable record is enough: the other is dropped, not an error.
    assert len(plan_segments([recs[0], record(np.zeros((K, 6)), excited(K))], plan)) == 1


def test_prediction_with_the_delayed_input_term_matches_the_closed_form():
    # Scalar-like integrator on w_x: x+ = x + b u(k) + c u(k-1), u(-1) = u(0).
    A, B, Bp = np.eye(6), np.zeros((6, 3)), np.zeros((6, 3))
    B[3, 0], Bp[3, 0] = 2.0, 0.5
    u = np.zeros((4, 3))
    u[:, 0] = [1.0, -1.0, 3.0, 0.0]
    x = predict_open_loop(A, B, np.zeros(6), u, Bp)
    expected = np.cumsum([0.0, 2 * 1 + 0.5 * 1, 2 * -1 + 0.5 * 1, 2 * 3 + 0.5 * -1])
    np.testing.assert_allclose(x[:, 3], expected)
    np.testing.assert_allclose(predict_open_loop(A, B + Bp, np.zeros(6), u[:1].repeat(4, 0)),
                               predict_open_loop(A, B, np.zeros(6), u[:1].repeat(4, 0), Bp))


def test_a_constant_measured_state_has_a_documented_nrmse_never_nan():
    # Pure integrator in roll from a rate; pitch and yaw stay exactly 0 (zero range).
    K = 10
    A = np.eye(6)
    A[:3, 3:] = T * np.eye(3)
    y = np.zeros((K, 6))
    y[:, 3] = 1.0
    y[:, 0] = T * np.arange(K)
    seg = Segment(y=y, u=np.zeros((K, 3)))
    exact = validate_open_loop(A, np.zeros((6, 3)), seg)
    assert not np.any(np.isnan(exact.nrmse))
    np.testing.assert_array_equal(exact.nrmse[[1, 2, 4, 5]], 0.0)  # constant and matched: 0
    B = np.zeros((6, 3))
    B[4, 1] = 1.0  # a pitch-rate input the data never saw: pitch and w_y predicted wrong
    u = np.zeros((K, 3))
    u[:, 1] = 0.1
    missed = validate_open_loop(A, B, Segment(y=y, u=u))
    assert np.isinf(missed.nrmse[1]) and np.isinf(missed.nrmse[4])  # constant, missed: inf
    assert not missed.angles_within_target
    d = missed.as_dict()
    assert d['nrmse']['pitch'] is None and d['nrmse_undefined'] == ['pitch', 'w_y']
    json.loads(json.dumps(d), parse_constant=lambda c: pytest.fail(f'non-JSON {c}'))
