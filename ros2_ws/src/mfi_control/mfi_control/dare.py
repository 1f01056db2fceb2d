"""The discrete algebraic Riccati equation, in numpy for the LQR design of mfi_control.lqr.

    X = A'XA - (A'XB + S)(R + B'XB)^-1 (B'XA + S') + Q

:func:`solve_dare` returns its stabilizing solution by the structure-preserving doubling
algorithm (SDA: B. D. O. Anderson, 1978; E. K.-W. Chu, H.-Y. Fan, W.-W. Lin, C.-S. Wang,
Int. J. Control 77, 2004; reviewed in F. Poloni, "Iterative and doubling algorithms for
Riccati-type matrix equations", arXiv:2005.08903): with the cross term folded in
(A_0 = A - B R^-1 S', H_0 = Q - S R^-1 S', G_0 = B R^-1 B'),

    W = I + G_k H_k
    A_k+1 = A_k W^-1 A_k,  G_k+1 = G_k + A_k W^-1 G_k A_k',  H_k+1 = H_k + A_k' H_k W^-1 A_k

H_k converges quadratically to X (its error falls like rho(A - BK)^(2^(k+1))), without inverting
A. The doubling needs (Q, A) detectable as well as (A, B) stabilizable; where it cannot give a
stabilizing solution (e.g. an unstable mode that Q does not weight), scipy.linalg's Schur method
answers instead, so every input gets scipy's answer.

Why not scipy.linalg.solve_discrete_are always (what ``control.dlqr`` calls without slycot):
importing scipy.linalg costs ~0.3 s of CPU, paid at every controller node's start on the
start-up's critical 2 cores (issue 12, docs/performance.md); the solution is the same to rounding
(tests/core/test_dare.py checks it against scipy over random systems).
"""

from __future__ import annotations

import numpy as np

__all__ = ['MAX_DOUBLINGS', 'RELATIVE_TOLERANCE', 'doubling', 'solve_dare']

#: Convergence test of the doubling [-]: the step of H below this times its norm (1-norm),
#: ~500 machine epsilons; H's error after the step is about the step squared.
RELATIVE_TOLERANCE = 1e-13
#: Doublings before giving up [-]: 2^60 steps of the Riccati recursion; a closed loop that needs
#: more has a pole within ~1e-17 of the unit circle, i.e. no stabilizing solution in doubles.
MAX_DOUBLINGS = 60


def solve_dare(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, *,
               s: np.ndarray | None = None) -> np.ndarray:
    """The stabilizing solution X (n, n) of the DARE for A (n, n), B (n, m), Q (n, n) symmetric
    positive semidefinite, R (m, m) symmetric positive definite and the cross weight s (n, m)
    (None: zero), as scipy.linalg.solve_discrete_are(A, B, Q, R, s=s) gives it: by doubling
    (:func:`doubling`), or scipy's where the doubling finds none.

    Raises
    ------
    numpy.linalg.LinAlgError, ValueError
        Neither finds one (scipy's errors: (A, B) not stabilizable, a mode on the unit circle).
    """
    try:
        return doubling(A, B, Q, R, s=s)
    except (ValueError, np.linalg.LinAlgError):
        from scipy.linalg import solve_discrete_are  # ~0.3 s, only for such an input

        return np.asarray(solve_discrete_are(A, B, Q, R, s=s), dtype=float)


def doubling(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray, *,
             s: np.ndarray | None = None) -> np.ndarray:
    """The DARE's stabilizing solution by the SDA (module docstring).

    Raises
    ------
    numpy.linalg.LinAlgError
        R or a doubling step's I + G H is singular.
    ValueError
        No stabilizing solution found: the doubling does not converge, or its limit does not
        stabilize A - BK ((A, B) not stabilizable; or (Q, A) not detectable, which the doubling
        needs, e.g. Q = 0 with A unstable).
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    Q = np.asarray(Q, dtype=float)
    R = np.asarray(R, dtype=float)
    n = A.shape[0]
    Rinv_Bt = np.linalg.solve(R, B.T)
    if s is None:
        Ak, Hk = A.copy(), Q.copy()
    else:
        s = np.asarray(s, dtype=float)
        Rinv_st = np.linalg.solve(R, s.T)
        Ak, Hk = A - B @ Rinv_st, Q - s @ Rinv_st
    Gk = B @ Rinv_Bt
    Gk, Hk = 0.5 * (Gk + Gk.T), 0.5 * (Hk + Hk.T)
    eye = np.eye(n)
    with np.errstate(over='ignore', invalid='ignore'):  # a divergence is caught below
        for _ in range(MAX_DOUBLINGS):
            W = eye + Gk @ Hk
            V = np.linalg.solve(W, np.hstack((Ak, Gk)))  # W^-1 A_k, W^-1 G_k
            WA, WG = V[:, :n], V[:, n:]
            H_next = Hk + Ak.T @ Hk @ WA
            G_next = Gk + Ak @ WG @ Ak.T
            Ak = Ak @ WA
            H_next, Gk = 0.5 * (H_next + H_next.T), 0.5 * (G_next + G_next.T)
            if not np.all(np.isfinite(H_next)):
                raise ValueError('no stabilizing solution: the doubling diverged')
            step = np.linalg.norm(H_next - Hk, 1)
            Hk = H_next
            if step <= RELATIVE_TOLERANCE * max(np.linalg.norm(Hk, 1), np.finfo(float).tiny):
                break
        else:
            raise ValueError(f'no stabilizing solution: the doubling did not converge in '
                             f'{MAX_DOUBLINGS} steps')
    return _stabilizing(Hk, A, B, R, s)


def _stabilizing(X: np.ndarray, A: np.ndarray, B: np.ndarray, R: np.ndarray,
                 s: np.ndarray | None) -> np.ndarray:
    """X, once A - BK with K = (R + B'XB)^-1 (B'XA + S') is checked to have every pole inside
    the unit circle (the stabilizing solution is unique); ValueError otherwise."""
    rhs = B.T @ X @ A if s is None else B.T @ X @ A + s.T
    K = np.linalg.solve(R + B.T @ X @ B, rhs)
    radius = float(np.max(np.abs(np.linalg.eigvals(A - B @ K))))
    if not radius < 1.0:
        raise ValueError(f'no stabilizing solution: the doubling\'s limit leaves a closed-loop '
                         f'pole at |z| = {radius:.6f}')
    return X
