"""Controlling every N wingbeats (the paper's future work, Sec. VIII): the lifted model, the LQR
that is the sampled-data equivalent of the paper's per-wingbeat cost, and the estimate of the
state at a command boundary from the N readings of a period (issue 15, item 1).

Lifting. The identified model (Eq. 12) is x(k+1) = A x(k) + B u(k), one step per wingbeat (u(k)
is the command computed from the reading of wingbeat k, flown in wingbeat k + 1). With the
command held for N wingbeats, u(k) = ... = u(k+N-1) = v, the state after i held steps is

    x(k+i) = A^i x(k) + G_i v,   G_i = sum_{l<i} A^l B   (G_0 = 0),

so the N-wingbeat model is  x(k+N) = A_N x(k) + B_N v,  A_N = A^N,  B_N = G_N.

Cost. The paper's cost (Eq. 13) sums x'Qx + u'Ru over every wingbeat. Over one period it is

    sum_{i<N} x(k+i)'Q x(k+i) + v'R v = x'Q_N x + 2 x'S_N v + v'R_N v,
    Q_N = sum_{i<N} A^i' Q A^i,   S_N = sum_{i<N} A^i' Q G_i,   R_N = N R + sum_{i<N} G_i' Q G_i,

exactly (no approximation: the inter-sample states are those of the per-wingbeat model). The LQR
of (A_N, B_N, Q_N, R_N, S_N) (DARE with the cross term, ``mfi_control.dare.solve_dare(...,
s=S_N)``, K_N = (R_N + B_N'P B_N)^-1 (B_N'P A_N + S_N')) therefore minimises the paper's
per-wingbeat cost over all inputs held N wingbeats: it is the sampled-data equivalent, not a
redesign with new weights. For N = 1: Q_1 = Q, S_1 = 0, R_1 = R, the paper's design (the
controller uses :func:`mfi_control.lqr.design_lqr` itself there, so N = 1 is today's gain bit for
bit).

Readings of a period. The law needs x at the boundary, the reading of the period's last wingbeat
(k + N - 1 in the lifted model's time). Two estimates (:data:`PERIOD_ESTIMATES`):

* 'last': that reading alone (no arithmetic between boundaries);
* 'propagated_mean': every reading r_m of the period (m = 0 .. c-1, c <= N) propagated to the
  boundary with the model and the held input, x_hat = (1/c) sum_m (A^(c-1-m) r_m + G_(c-1-m) v),
  computed incrementally, s <- A s + r per wingbeat and x_hat = (s + H_c v) / c with
  H_c = sum_{j<c} G_j. White reading noise averages down, model error is added.

docs/control.md ("Controlling every N wingbeats") measures both on the three maneuvers; 'last' is
the default (see there for why).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mfi_common.rotation import wrap_angle

from .errors import ControlConfigError
from .lqr import LqrDesign, _check_model, _weight, design_lqr
from .model_file import N_INPUTS, N_STATES, STATE_NAMES

__all__ = [
    'MAX_COMMAND_PERIOD_WINGBEATS',
    'PERIOD_ESTIMATES',
    'PeriodEstimator',
    'check_period',
    'design_lifted_lqr',
    'law_arithmetic',
    'lift_model',
    'lifted_weights',
]

#: Longest command period [wingbeats]: 64 wingbeats are 0.43 s at 150 Hz, beyond the paper's
#: settling times (50 and 75 wingbeats), so a longer hold cannot regulate those maneuvers at all.
MAX_COMMAND_PERIOD_WINGBEATS = 64
#: How the readings of a period give the state at its boundary (module docstring).
PERIOD_ESTIMATES = ('last', 'propagated_mean')

_YAW = STATE_NAMES.index('yaw')


def check_period(n_wingbeats: object) -> int:
    """``n_wingbeats`` as an int in 1 .. MAX_COMMAND_PERIOD_WINGBEATS, else ControlConfigError."""
    if isinstance(n_wingbeats, bool) or not isinstance(n_wingbeats, (int, np.integer)) or not (
            1 <= n_wingbeats <= MAX_COMMAND_PERIOD_WINGBEATS):
        raise ControlConfigError(
            f'command_period_wingbeats: expected an integer in 1..{MAX_COMMAND_PERIOD_WINGBEATS},'
            f' found {n_wingbeats!r}')
    return int(n_wingbeats)


def _held_responses(A: np.ndarray, B: np.ndarray, n: int) -> tuple[list, list]:
    """[A^0 .. A^n] and [G_0 .. G_n], G_i = sum_{l<i} A^l B."""
    powers, G = [np.eye(A.shape[0])], [np.zeros_like(B)]
    for _ in range(n):
        G.append(G[-1] + powers[-1] @ B)
        powers.append(A @ powers[-1])
    return powers, G


def lift_model(A: np.ndarray, B: np.ndarray, n_wingbeats: int) -> tuple[np.ndarray, np.ndarray]:
    """(A_N, B_N) = (A^N, sum_{i<N} A^i B): N wingbeats with the input held (module docstring)."""
    A, B = _check_model(A, B)
    powers, G = _held_responses(A, B, check_period(n_wingbeats))
    return powers[-1], G[-1]


def lifted_weights(
    A: np.ndarray, B: np.ndarray, n_wingbeats: int,
    Q: Sequence[float] | np.ndarray | None = None,
    R: Sequence[float] | np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Q_N, S_N, R_N) of the per-wingbeat cost over one held period (module docstring).

    Q, R: as :func:`mfi_control.lqr.design_lqr` (default the paper's weights).
    """
    from .lqr import DEFAULT_Q_DIAG, DEFAULT_R_DIAG

    A, B = _check_model(A, B)
    n, m = B.shape
    Qm = _weight(Q, DEFAULT_Q_DIAG if n == N_STATES else np.ones(n), n, 'Q')
    Rm = _weight(R, DEFAULT_R_DIAG if m == N_INPUTS else np.ones(m), m, 'R')
    N = check_period(n_wingbeats)
    powers, G = _held_responses(A, B, N)
    QN = sum(P.T @ Qm @ P for P in powers[:N])
    SN = sum(P.T @ Qm @ g for P, g in zip(powers[:N], G[:N], strict=True))
    RN = N * Rm + sum(g.T @ Qm @ g for g in G[:N])
    return QN, SN, RN


def design_lifted_lqr(
    A: np.ndarray, B: np.ndarray, n_wingbeats: int,
    Q: Sequence[float] | np.ndarray | None = None,
    R: Sequence[float] | np.ndarray | None = None,
) -> LqrDesign:
    """LQR of the N-wingbeat model under the lifted paper cost; N = 1 is ``design_lqr(A, B, Q,
    R)`` itself. The design's K acts on x at a boundary, its poles are those of A_N - B_N K (one
    step = N wingbeats), its Q, R are Q_N, R_N."""
    N = check_period(n_wingbeats)
    if N == 1:
        return design_lqr(A, B, Q, R)
    AN, BN = lift_model(A, B, N)
    QN, SN, RN = lifted_weights(A, B, N, Q, R)
    # Symmetrise: the sums are symmetric up to round-off, design_lqr checks symmetry.
    return design_lqr(AN, BN, 0.5 * (QN + QN.T), 0.5 * (RN + RN.T), cross=SN)


class PeriodEstimator:
    """The state at a command boundary from the readings of the period (module docstring).

    Parameters
    ----------
    A, B : the per-wingbeat model ((6, 6), (6, 3))
    n_wingbeats : command period N
    kind : one of :data:`PERIOD_ESTIMATES`
    """

    def __init__(self, A: np.ndarray, B: np.ndarray, n_wingbeats: int, kind: str) -> None:
        if kind not in PERIOD_ESTIMATES:
            raise ControlConfigError(
                f'period_estimate: expected one of {PERIOD_ESTIMATES}, found {kind!r}')
        A, B = _check_model(A, B)
        self.kind = kind
        self.n = check_period(n_wingbeats)
        self.A = A
        _, G = _held_responses(A, B, self.n)
        # H[c] = sum_{j<c} G_j: the held input's contribution to the sum of c propagated readings.
        self.H = [sum(G[:c], np.zeros_like(B)) for c in range(self.n + 1)]
        self.reset()

    def reset(self) -> None:
        """Forget the period's readings (a boundary, or a gap in the wingbeat indices)."""
        self.count = 0
        self.sum = np.zeros(self.A.shape[0])
        self.last = np.zeros(self.A.shape[0])

    def add(self, y: np.ndarray) -> None:
        """Take the next wingbeat's reading (6,) [rad, rad/s]."""
        y = y.copy()
        if self.kind == 'last':  # the reading itself, as at N = 1 (the law wraps the error)
            self.last = y
            self.count += 1
            return
        if self.count:  # yaw continuous across the period: the compass wraps at +-pi
            y[_YAW] = self.last[_YAW] + wrap_angle(y[_YAW] - self.last[_YAW])
        self.last = y
        if self.kind == 'propagated_mean':
            self.sum = self.A @ self.sum + y if self.count else y
        self.count += 1

    def estimate(self, held_u: np.ndarray) -> np.ndarray:
        """x at the boundary (the last reading's wingbeat), given the input held in the period."""
        if self.kind == 'last' or self.count <= 1:
            return self.last.copy()
        return (self.sum + self.H[self.count] @ held_u) / self.count


def law_arithmetic(n_states: int, n_inputs: int, n_wingbeats: int, estimate: str,
                   frequency_hz: float) -> dict:
    """Multiply-adds of the law as :class:`mfi_control.lqr.LqrController` implements it.

    Counted from the matrix shapes (one multiply-add per product term of a matrix-vector
    product, one per element-wise add or scale): per command, the error e = y - y_ref (n adds)
    and -K e (n m); 'propagated_mean' adds s <- A s + r in each of the N - 1 wingbeats between
    boundaries (n^2 + n, the yaw unwrap not counted), H_c v (n m), the sum and 1/c scale (2 n).
    Saturation, the wrap and the large-angle modes are comparisons, not counted.
    """
    N = check_period(n_wingbeats)
    per_command = n_states + n_states * n_inputs
    between = 0
    if estimate == 'propagated_mean' and N > 1:
        between = (N - 1) * (n_states * n_states + n_states)
        per_command += n_states * n_inputs + 2 * n_states
    per_period = per_command + between
    return {'per_command': per_command, 'per_period': per_period,
            'commands_per_s': frequency_hz / N, 'per_s': per_period * frequency_hz / N}
