"""Upside down (issue 11, item 5): the ocelli satisfy the paper's Proposition 1 on the sphere,
the compass reads minus the yaw when inverted, the inverted-hover linearisation against the
closed form of a decoupled loop, and the recovery the linearisation predicts on the plant."""

from __future__ import annotations

import numpy as np
import pytest

from mfi_control.fit_report import SHIPPED_MODEL
from mfi_control.inverted import (
    compass_when_inverted,
    inverted_linearisation,
    proposition1_check,
    recovery_times,
)
from mfi_control.model_file import IdentifiedModel, load_model

pytestmark = pytest.mark.core

T = 1.0 / 150.0


def test_ocelli_satisfy_proposition_1_above_and_below_the_horizon():
    c = proposition1_check(n=1000, seed=2)
    assert 0 < c['k_min'] < c['k_o'] < c['k_max']  # the proposition's ordering
    assert c['inside_above_horizon'] == 1.0 and c['inside_below_horizon'] == 1.0
    # Prop. 1 bounds y1 by k_max r32 = k_max sin(180 - roll): 1 deg off inverted reads <= 1.3 deg.
    assert 0 < c['ocelli_roll_deg'][0] <= np.degrees(c['k_max'] / c['k_o'] * np.radians(1.0))


def test_compass_reads_minus_the_yaw_when_inverted():
    c = compass_when_inverted()
    np.testing.assert_allclose(c['roll_180_yaw_read_deg'], -np.array(c['roll_0_yaw_read_deg']))
    assert np.all(np.sign(c['roll_0_yaw_read_deg']) == np.sign(c['true_yaw_deg']))


def test_inverted_linearisation_matches_the_decoupled_closed_form():
    A = np.eye(6)
    A[:3, 3:] = T * np.eye(3)
    B = np.zeros((6, 3))
    B[3:] = np.diag([30.0, 5.0, 20.0])
    lin = inverted_linearisation(IdentifiedModel(A=A, B=B, wingbeat_period_s=T))
    K = lin['K']
    expected = []
    # Decoupled axes: x+ = [[1, s T], [-s' b k_p, 1 - b k_d]] with the kinematic sign s and the
    # sensor sign s' of each axis when inverted (roll: +1, -1; pitch: -1, +1; yaw: -1, -1).
    for i, (s, s_sensor) in enumerate(((1, -1), (-1, 1), (-1, -1))):
        b, kp, kd = B[3 + i, i], K[i, i], K[i, 3 + i]
        expected += list(np.linalg.eigvals(np.array([[1.0, s * T],
                                                     [-s_sensor * b * kp, 1 - b * kd]])))
    np.testing.assert_allclose(np.sort_complex(lin['inverted_poles']), np.sort_complex(expected),
                               atol=1e-9)
    assert lin['inverted_max_abs'] > 1  # roll and pitch leave the inverted hover
    assert {m['angle'] for m in lin['unstable_modes']} == {'roll', 'pitch'}


def test_smaller_rate_gains_recover_faster_from_179_degrees_as_predicted():
    model = load_model(SHIPPED_MODEL)
    lin = inverted_linearisation(model)['by_rate_gain_scale']
    assert lin[0.25]['escape_wingbeats_1deg_to_90deg'] < lin[1.0]['escape_wingbeats_1deg_to_90deg']
    plain = recovery_times(model, [179.0], 200)
    quarter = recovery_times(model, [179.0], 200, rate_gain_scale=0.25)
    assert plain['settling_wingbeats'][0] is None  # the plain loop: not in 200 (docs/control.md)
    assert quarter['settling_wingbeats'][0] is not None and quarter['settling_wingbeats'][0] < 150
