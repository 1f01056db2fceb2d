"""mfi_control.dare: the DARE's stabilizing solution by doubling, against scipy's Schur-method
solver (an independent implementation), the scalar closed form and the Riccati equation itself;
where the doubling finds none it says so, and solve_dare gives scipy's answer; the LQR design of
a detectable model imports no scipy."""

from __future__ import annotations

import numpy as np
import pytest
from fresh_interpreter import packages_loaded
from scipy.linalg import solve_discrete_are

from mfi_control.dare import doubling, solve_dare

#: Agreement with scipy over random systems [relative, Frobenius]: both solvers are backward
#: stable; their solutions of the worst-conditioned draws (cond(X) ~ 1e5) differ by ~7e-11.
RANDOM_RTOL = 1e-9
#: Riccati residual bound of a solution [relative to |X|], same draws (worst seen ~4e-11).
RESIDUAL_RTOL = 1e-9
#: Agreement on a well-conditioned model [relative]: a few hundred ulps.
MODEL_RTOL = 1e-11
#: Agreement with a scalar closed form [relative].
SCALAR_RTOL = 1e-12


def _system(rng: np.random.Generator, cross: bool) -> tuple[np.ndarray, ...]:
    n = int(rng.integers(1, 17))
    m = int(rng.integers(1, min(n, 4) + 1))
    A = rng.normal(size=(n, n)) * rng.uniform(0.2, 1.5) / np.sqrt(n)  # stable and unstable
    B = rng.normal(size=(n, m))
    Q = np.diag(rng.uniform(0.01, 100.0, n))
    R = np.diag(rng.uniform(0.1, 10.0, m))
    s = None
    if cross:  # a cross weight that keeps [[Q, s], [s', R]] positive definite
        L = rng.normal(size=(n + m, n + m)) * 0.3
        W = np.block([[Q, np.zeros((n, m))], [np.zeros((m, n)), R]]) + L @ L.T
        Q, s, R = W[:n, :n], W[:n, n:], W[n:, n:]
    return A, B, Q, R, s


def _residual(X: np.ndarray, A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray,
              s: np.ndarray | None = None) -> float:
    cross = B.T @ X @ A if s is None else B.T @ X @ A + s.T
    K = np.linalg.solve(R + B.T @ X @ B, cross)
    return float(np.linalg.norm(A.T @ X @ A - cross.T @ K + Q - X) / np.linalg.norm(X))


@pytest.mark.parametrize('cross', [False, True])
@pytest.mark.parametrize('seed', range(5))
def test_doubling_equals_scipy_over_random_systems(seed: int, cross: bool) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(40):
        A, B, Q, R, s = _system(rng, cross)
        X = doubling(A, B, Q, R, s=s)  # the doubling itself, not the fallback
        ref = solve_discrete_are(A, B, Q, R, s=s)
        assert np.linalg.norm(X - ref) <= RANDOM_RTOL * np.linalg.norm(ref)
        assert _residual(X, A, B, Q, R, s) < RESIDUAL_RTOL
        np.testing.assert_array_equal(X, X.T)
        np.testing.assert_array_equal(solve_dare(A, B, Q, R, s=s), X)


@pytest.mark.parametrize(('a', 'b', 'q', 'r'), [(0.9, 0.1, 1.0, 1.0), (1.0, 0.5, 10.0, 2.0),
                                                (3.0, 1.0, 0.5, 0.1), (-1.2, 2.0, 1e-3, 5.0)])
def test_scalar_closed_form(a: float, b: float, q: float, r: float) -> None:
    # x = a^2 x - a^2 b^2 x^2 / (r + b^2 x) + q  <=>  b^2 x^2 + (r - a^2 r - q b^2) x - q r = 0
    p = r - a * a * r - q * b * b
    x = (-p + np.sqrt(p * p + 4.0 * b * b * q * r)) / (2.0 * b * b)
    X = doubling(np.array([[a]]), np.array([[b]]), np.array([[q]]), np.array([[r]]))
    assert X[0, 0] == pytest.approx(x, rel=SCALAR_RTOL)


def test_integrators_marginal_modes() -> None:
    # attitude angles integrating rates (eigenvalues exactly 1): the paper's model's structure
    A = np.eye(6)
    A[:3, 3:] = np.eye(3) / 150.0
    B = np.vstack((np.zeros((3, 3)), 0.1 * np.eye(3)))
    Q, R = np.diag([10.0, 20.0, 20.0, 1.0, 1.0, 1.0]), np.diag([1.0, 2.0, 5.0])
    ref = solve_discrete_are(A, B, Q, R)
    assert np.linalg.norm(doubling(A, B, Q, R) - ref) <= MODEL_RTOL * np.linalg.norm(ref)


def test_not_stabilizable_raises() -> None:
    A = np.diag([2.0, 0.5])  # the unstable mode is not reached by B
    B = np.array([[0.0], [1.0]])
    with pytest.raises(ValueError, match='no stabilizing solution'):
        doubling(A, B, np.eye(2), np.eye(1))
    with pytest.raises(np.linalg.LinAlgError):  # scipy's answer, too
        solve_dare(A, B, np.eye(2), np.eye(1))


def test_an_unweighted_unstable_mode_gets_scipys_answer() -> None:
    # Q = 0 with A unstable: the doubling needs (Q, A) detectable and stays at X = 0, which does
    # not stabilize; the stabilizing solution exists (q = 0 in the closed form: x = (a^2-1) r/b^2)
    a, b, r = 1.5, 1.0, 1.0
    args = (np.array([[a]]), np.array([[b]]), np.zeros((1, 1)), np.array([[r]]))
    with pytest.raises(ValueError, match='no stabilizing solution'):
        doubling(*args)
    assert solve_dare(*args)[0, 0] == pytest.approx((a * a - 1.0) * r / (b * b), rel=SCALAR_RTOL)


def test_lqr_design_imports_no_scipy() -> None:
    code = ('import numpy as np\n'
            'from mfi_control.lqr import design_lqr\n'
            'design_lqr(np.eye(6) * 0.99, np.vstack((np.zeros((3, 3)), np.eye(3))))')
    assert packages_loaded(code, 'scipy') == []
