"""Identification core: recovers a known LTI model, structure metrics, validation, bad input."""

import numpy as np
import pytest

from mfi_common.timing import wingbeat_period_s
from mfi_control.errors import (
    IndexGapError,
    InsufficientDataError,
    NonFiniteDataError,
    RankDeficientError,
)
from mfi_control.identification import (
    Segment,
    fit_structured,
    fit_unconstrained,
    identify,
    plot_validation,
    predict_open_loop,
    structure_closeness,
    validate_open_loop,
)
from mfi_control.model_file import IdentifiedModel, load_model, save_model

pytestmark = pytest.mark.core

T = wingbeat_period_s()  # wingbeat period [s] at the nominal frequency


def paper_structured_model() -> tuple[np.ndarray, np.ndarray]:
    """The paper's structure with a decoupled B22 (values of the order identified)."""
    A = np.eye(6)
    A[:3, 3:] = T * np.eye(3)
    A[3:, 3:] = np.diag([0.95, 0.97, 0.94])
    A[3:, :3] = np.diag([-0.5, -0.3, 0.0])
    B = np.zeros((6, 3))
    B[3:, :] = [[12.0, 0.0, 0.0], [0.0, 4.0, 4.0], [0.0, 6.0, -6.0]]
    return A, B


def simulate(A, B, rng, n_seg=20, K=40, noise=0.0):
    segs = []
    for i in range(n_seg):
        u = rng.uniform(-0.3, 0.3, (K, 3))
        x = np.empty((K, 6))
        x[0] = np.concatenate([rng.uniform(-0.1, 0.1, 3), rng.uniform(-2, 2, 3)])
        for k in range(K - 1):
            x[k + 1] = A @ x[k] + B @ u[k]
        y = x + noise * rng.standard_normal(x.shape) * np.array([1e-3] * 3 + [1e-1] * 3)
        segs.append(Segment(y=y, u=u, index=np.arange(K) + 100 * i, name=f's{i}'))
    return segs


def test_noise_free_fit_recovers_the_model_exactly():
    A, B = paper_structured_model()
    segs = simulate(A, B, np.random.default_rng(1))
    fit = fit_unconstrained(segs)
    np.testing.assert_allclose(fit.A, A, atol=1e-9)
    np.testing.assert_allclose(fit.B, B, atol=1e-9)
    assert np.all(fit.residual_rms < 1e-10)
    closeness = structure_closeness(fit.A, fit.B, T)
    assert closeness.a12_vs_t_identity < 1e-6
    assert closeness.b_upper_vs_zero < 1e-9
    assert closeness.b22_off_pattern < 1e-9
    # A22 = diag(0.95, 0.97, 0.94): ||A22 - I||_F / sqrt(3)
    np.testing.assert_allclose(
        closeness.a22_vs_identity, np.linalg.norm([0.05, 0.03, 0.06]) / np.sqrt(3), rtol=1e-6
    )


def test_structured_fit_has_the_paper_structure_and_matches_rate_rows():
    A, B = paper_structured_model()
    segs = simulate(A, B, np.random.default_rng(2), noise=1.0)
    fit = fit_structured(segs, T)
    np.testing.assert_array_equal(fit.A[:3, :3], np.eye(3))
    np.testing.assert_array_equal(fit.A[:3, 3:], T * np.eye(3))
    np.testing.assert_array_equal(fit.B[:3], 0.0)
    np.testing.assert_allclose(fit.B[3:], B[3:], atol=0.05 * np.abs(B).max())
    np.testing.assert_allclose(fit.A[3:, 3:], A[3:, 3:], atol=0.02)


def test_delayed_input_fit_recovers_a_model_with_input_overlap():
    # Wingbeat means: x(k+1) = A x(k) + B0 u(k) + B1 u(k-1); the lagged fit finds A, B0 + B1.
    A, B = paper_structured_model()
    B0, B1 = 0.6 * B, 0.4 * B
    rng = np.random.default_rng(3)
    segs = []
    for _ in range(20):
        u = rng.uniform(-0.3, 0.3, (40, 3))
        x = np.zeros((40, 6))
        x[0, 3:] = rng.uniform(-2, 2, 3)
        x[1] = A @ x[0] + B0 @ u[0]
        for k in range(1, 39):
            x[k + 1] = A @ x[k] + B0 @ u[k] + B1 @ u[k - 1]
        segs.append(Segment(y=x[1:], u=u[1:]))
    fit = fit_unconstrained(segs, input_lag=True)
    np.testing.assert_allclose(fit.A, A, atol=1e-8)
    np.testing.assert_allclose(fit.B, B, atol=1e-8)
    np.testing.assert_allclose(fit.B_prev, B1, atol=1e-8)
    plain = fit_unconstrained(segs)
    assert np.max(np.abs(plain.A - A)) > 1e-3  # the bias the lag removes


def test_segments_are_not_regressed_across_boundaries():
    A, B = paper_structured_model()
    segs = simulate(A, B, np.random.default_rng(4), n_seg=12)
    # Concatenating two segments into one would create a false triple at the junction.
    fit = fit_unconstrained(segs)
    assert np.all(fit.residual_rms < 1e-10)
    assert fit.n_triples == sum(s.y.shape[0] - 1 for s in segs)


def test_validation_is_exact_for_the_true_model_and_writes_png(tmp_path):
    A, B = paper_structured_model()
    (seg,) = simulate(A, B, np.random.default_rng(5), n_seg=1, K=50)
    val = validate_open_loop(A, B, seg)
    assert np.all(val.nrmse < 1e-12)
    assert val.angles_within_target
    wrong = validate_open_loop(A, 1.5 * B, seg)
    assert not np.all(wrong.nrmse[3:] < 1e-3)
    png = plot_validation(val, tmp_path / 'val.png')
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_predict_open_loop_first_row_is_x0():
    A, B = paper_structured_model()
    x0 = np.arange(6.0)
    pred = predict_open_loop(A, B, x0, np.zeros((3, 3)))
    np.testing.assert_allclose(pred[1], A @ x0)


def test_bad_input_errors_name_the_problem():
    rng = np.random.default_rng(6)
    y = rng.standard_normal((30, 6))
    u = rng.standard_normal((30, 3))
    with pytest.raises(InsufficientDataError, match='too few samples'):
        fit_unconstrained([Segment(y=y, u=u)])
    idx = np.arange(30)
    idx[10:] += 1
    with pytest.raises(IndexGapError, match='gap in the wingbeat index at row 10'):
        Segment(y=y, u=u, index=idx)
    y_nan = y.copy()
    y_nan[4, 2] = np.nan
    with pytest.raises(NonFiniteDataError, match=r'y\.yaw at row 4'):
        Segment(y=y_nan, u=u)
    big_y = rng.standard_normal((400, 6))
    big_u = rng.standard_normal((400, 3))
    big_u[:, 2] = big_u[:, 1]  # alpha_r copies alpha_l: collinear inputs
    with pytest.raises(RankDeficientError, match='alpha'):
        fit_unconstrained([Segment(y=big_y, u=big_u)])
    big_u[:, 2] = 0.0
    with pytest.raises(RankDeficientError, match=r'u\.alpha_r'):
        fit_unconstrained([Segment(y=big_y, u=big_u)])


def test_identify_report_round_trips_through_the_model_file(tmp_path):
    A, B = paper_structured_model()
    segs = simulate(A, B, np.random.default_rng(7), noise=1.0)
    rep = identify(segs, T)
    model = IdentifiedModel(
        A=rep.unconstrained.A,
        B=rep.unconstrained.B,
        wingbeat_period_s=T,
        provenance={'source': 'test', 'seed': 7},
        fit_statistics=rep.statistics(),
    )
    path = save_model(tmp_path / 'm.yaml', model)
    back = load_model(path)
    np.testing.assert_array_equal(back.A, model.A)
    np.testing.assert_array_equal(back.B, model.B)
    assert back.fit_statistics['unconstrained']['n_triples'] == rep.unconstrained.n_triples
