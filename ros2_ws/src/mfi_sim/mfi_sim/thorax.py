"""Linear thorax model (paper Eq. 9), its steady-state inputs (Eq. 10) and its calibration.

Units of this module: mass mg, length mm, time ms. Then a torque of 1 uNm is exactly
1 mg mm^2 / ms^2, angles are rad, ``M0`` is in mg mm^2, ``B0`` in mg mm^2/ms, ``K0`` in
mg mm^2/ms^2 (= uNm/rad) and ``T0`` is dimensionless. Per wing::

    M0 q'' + B0 q' + K0 q = T0 u,     q = (phi, varphi) [rad],  u = (u1, u2) [uNm]

Calibration: Eq. 10 fixes four real numbers (two complex input phasors). For given M0, B0, K0 the
transmission T0 follows exactly from them (``solve_transmission``), so Eq. 10 holds by construction
and a numerical search over symmetric positive definite M0, B0, K0 (Cholesky factors) trades the
remaining freedom for the Fig. 5b bound (every Eq. 11 corner within +-10 uNm) and fast settling
(within 3 wingbeats from rest). The physics notes show that the diagonal model with the standard
differential transmission breaks the bound (about 11.4 uNm); ``calibrate`` solves it properly.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from mfi_common.rotation import wrap_angle
from mfi_common.timing import WINGBEAT_FREQUENCY_HZ

from .kinematics import (
    ROTATION_AMPLITUDE_RAD,
    STROKE_AMPLITUDE_RAD,
    corner_parameters,
    desired_motion,
)
from .params import INPUT_LIMIT_UNM

# Wingbeat frequency of the paper [Hz] and in thorax units [rad/ms] (Eq. 10: w = 2 pi 150 rad/s).
F_PAPER_HZ = WINGBEAT_FREQUENCY_HZ
W_PAPER_RAD_MS = 2.0 * np.pi * F_PAPER_HZ * 1e-3
# Eq. 10 seed kinematics phi = pi/4 cos wt, varphi = pi/4 sin wt as phasors (x(t) = Re(X e^{jwt})).
SEED_AMPLITUDE_RAD = np.pi / 4.0
SEED_Q = np.array([SEED_AMPLITUDE_RAD, -1j * SEED_AMPLITUDE_RAD])
# Eq. 10 inputs u_i = a_i sin(wt - p_i) [uNm, rad] (paper, Sec. IV).
EQ10_AMPLITUDE_UNM = np.array([5.64, 6.48])
EQ10_PHASE_RAD = np.array([2.67, 2.47])
# Steady motion within 3 wingbeats from rest (paper: "2-3 wingbeats"); "steady" = error below 5%
# of the amplitude (the usual 5% settling band).
SETTLING_WINGBEATS_MAX = 3.0
SETTLING_BAND = 0.05
# Differential-transmission ratio n = 2 of the MFI thorax [lit, physics notes]:
# T0 = [[1, 1], [1/(2n), -1/(2n)]], the reference the search starts from.
DIFFERENTIAL_RATIO = 2.0

DATA_FILE = Path(__file__).with_name('data') / 'thorax_calibration.json'


@dataclass(frozen=True)
class ThoraxMatrices:
    """Eq. 9 matrices of one wing (thorax units, see module docstring), each shape (2, 2)."""

    M0: NDArray[np.float64]
    B0: NDArray[np.float64]
    K0: NDArray[np.float64]
    T0: NDArray[np.float64]


def phasor_from_sine(amplitude: NDArray, phase_rad: NDArray) -> NDArray[np.complex128]:
    """Phasor ``X`` of ``a sin(wt - p) = Re(X e^{jwt})``: ``X = a exp(-j (p + pi/2))``."""
    return np.asarray(amplitude) * np.exp(-1j * (np.asarray(phase_rad) + np.pi / 2.0))


def sine_from_phasor(X: NDArray) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Inverse of :func:`phasor_from_sine`: ``(a, p)`` with ``p`` wrapped to (-pi, pi]."""
    X = np.asarray(X)
    p = wrap_angle(-(np.angle(X) + np.pi / 2.0))
    return np.abs(X), p


EQ10_U = phasor_from_sine(EQ10_AMPLITUDE_UNM, EQ10_PHASE_RAD)


def impedance(M0: NDArray, B0: NDArray, K0: NDArray, w: float) -> NDArray[np.complex128]:
    """``Z(jw) = K0 - w^2 M0 + j w B0`` [uNm/rad], shape (2, 2); ``w`` in rad/ms."""
    return K0 - w**2 * M0 + 1j * w * B0


def steady_inputs(th: ThoraxMatrices, Q: NDArray, w: float) -> NDArray[np.complex128]:
    """Steady input phasors ``U = T0^-1 Z(jw) Q`` [uNm] for wing-angle phasors ``Q`` [rad]."""
    return np.linalg.solve(th.T0, impedance(th.M0, th.B0, th.K0, w) @ Q)


def solve_transmission(
    M0: NDArray, B0: NDArray, K0: NDArray, w: float = W_PAPER_RAD_MS
) -> NDArray[np.float64]:
    """The unique real ``T0`` with ``T0 U = Z(jw) Q`` for the Eq. 10 seed ``Q`` and inputs ``U``.

    Real and imaginary parts give ``T0 [Re U, Im U] = [Re ZQ, Im ZQ]``; ``[Re U, Im U]`` is
    invertible because u1 and u2 are not in phase (0.2 rad apart).
    """
    ZQ = impedance(M0, B0, K0, w) @ SEED_Q
    lhs = np.column_stack([ZQ.real, ZQ.imag])
    Um = np.column_stack([EQ10_U.real, EQ10_U.imag])
    return lhs @ np.linalg.inv(Um)


def feedforward_inputs(
    th: ThoraxMatrices, q: NDArray, qd: NDArray, qdd: NDArray
) -> NDArray[np.float64]:
    """Inverse dynamics ``u = T0^-1 (M0 q'' + B0 q' + K0 q)`` [uNm] (unsaturated), shape (..., 2).

    ``q`` [rad], ``qd`` [rad/ms], ``qdd`` [rad/ms^2], each shape (..., 2).
    """
    gen = qdd @ th.M0.T + qd @ th.B0.T + q @ th.K0.T
    return gen @ np.linalg.inv(th.T0).T


def corner_peak_input(th: ThoraxMatrices, w: float = W_PAPER_RAD_MS, n_phase: int = 720) -> float:
    """Largest ``|u_i|`` [uNm] over one wingbeat for every Eq. 11 corner and both wings."""
    theta = np.linspace(0.0, 2.0 * np.pi, n_phase, endpoint=False)
    peak = 0.0
    for ga, al, ar in corner_parameters():
        q, qd, qdd = desired_motion(theta, w, ga, al, ar)
        peak = max(peak, float(np.max(np.abs(feedforward_inputs(th, q, qd, qdd)))))
    return peak


def state_matrix(th: ThoraxMatrices) -> NDArray[np.float64]:
    """First-order matrix of ``x = (q, q')``: ``x' = A x`` [1/ms], shape (4, 4)."""
    Minv = np.linalg.inv(th.M0)
    return np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ th.K0, -Minv @ th.B0]])


def modes(th: ThoraxMatrices) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Natural frequencies [Hz] and damping ratios of the two modes (one per conjugate pair).

    Overdamped modes appear as real eigenvalues; each is reported with zeta >= 1.
    """
    ev = np.linalg.eigvals(state_matrix(th)) * 1e3  # 1/s
    ev = ev[np.argsort(-ev.imag)]
    wn = np.abs(ev)
    zeta = -ev.real / wn
    order = np.argsort(wn)
    return wn[order][::2] / (2 * np.pi), zeta[order][::2]


def settling_wingbeats(
    th: ThoraxMatrices,
    gamma: float = 0.0,
    alpha_l: float = 0.0,
    alpha_r: float = 0.0,
    w: float = W_PAPER_RAD_MS,
    seed: bool = True,
    horizon_wingbeats: float = 8.0,
    samples_per_wingbeat: int = 100,
) -> float:
    """Wingbeats after which a wing started from rest stays within 5% of its steady motion.

    The thorax is linear, so the error ``e = x - x_d`` obeys ``e' = A e`` with
    ``e(0) = -x_d(0)`` (rest minus the desired state at the start of the wingbeat). The error of
    each
    angle is normalised by its amplitude (pi/4 both for the Eq. 10 seed; pi/3 stroke, pi/4
    rotation for
    Eq. 11). ``seed=True`` uses the Eq. 10 kinematics, otherwise Eq. 11 with the given parameters
    (left wing).
    """
    if seed:
        x0 = np.array([SEED_AMPLITUDE_RAD, 0.0, 0.0, w * SEED_AMPLITUDE_RAD])
        amp = np.array([SEED_AMPLITUDE_RAD, SEED_AMPLITUDE_RAD])
    else:
        q, qd, _ = desired_motion(np.array([0.0]), w, gamma, alpha_l, alpha_r)
        x0 = np.concatenate([q[0, 0], qd[0, 0]])
        amp = np.array([STROKE_AMPLITUDE_RAD, ROTATION_AMPLITUDE_RAD])
    period = 2.0 * np.pi / w
    n_steps = round(horizon_wingbeats * samples_per_wingbeat)
    t = np.arange(1, n_steps + 1) * (period / samples_per_wingbeat)
    A = state_matrix(th)
    lam, V = np.linalg.eig(A)
    if np.linalg.cond(V) < 1e8:
        c = np.linalg.solve(V, -x0)
        e = ((V[:2, :] * c) @ np.exp(np.outer(lam, t))).real
    else:  # nearly defective: exact discretisation, stepped
        from scipy import linalg  # here: scipy only where it is used (start-up, issue 12)

        Phi = linalg.expm(A * (period / samples_per_wingbeat))
        e = np.empty((2, n_steps))
        x = -x0
        for k in range(n_steps):
            x = Phi @ x
            e[:, k] = x[:2]
    if not np.all(np.isfinite(e)):
        return float('inf')
    above = np.nonzero(np.max(np.abs(e) / amp[:, None], axis=0) > SETTLING_BAND)[0]
    if above.size == 0:
        return 0.0
    if above[-1] == n_steps - 1:
        return float('inf')
    return float(t[above[-1] + 1] / period)


def _spd_from(p: NDArray) -> NDArray[np.float64]:
    """SPD matrix from (log l11, l21, log l22) of its Cholesky factor."""
    L = np.array([[np.exp(p[0]), 0.0], [p[1], np.exp(p[2])]])
    return L @ L.T


def _spd_params(A: NDArray) -> NDArray[np.float64]:
    L = np.linalg.cholesky(A)
    return np.array([np.log(L[0, 0]), L[1, 0], np.log(L[1, 1])])


def matrices_from_params(p: NDArray) -> ThoraxMatrices:
    """Thorax matrices from the 9 search parameters; T0 solved so that Eq. 10 holds exactly."""
    M0, B0, K0 = _spd_from(p[0:3]), _spd_from(p[3:6]), _spd_from(p[6:9])
    return ThoraxMatrices(M0, B0, K0, solve_transmission(M0, B0, K0))


def params_from_matrices(th: ThoraxMatrices) -> NDArray[np.float64]:
    """Inverse of :func:`matrices_from_params` (T0 is implied)."""
    return np.concatenate([_spd_params(th.M0), _spd_params(th.B0), _spd_params(th.K0)])


def diagonal_reference(m11: float = 35.0, m22: float = 2.0) -> ThoraxMatrices:
    """The diagonal model of the physics notes (exact Eq. 10 with T0 of ratio n = 2).

    B11, B22, K11, K22 follow in closed form from Eq. 10 for the chosen inertias [mg mm^2].
    """
    n = DIFFERENTIAL_RATIO
    T0 = np.array([[1.0, 1.0], [1.0 / (2 * n), -1.0 / (2 * n)]])
    w = W_PAPER_RAD_MS
    F = T0 @ EQ10_U  # generalised forces, phasors
    # Z_ii Q_i = F_i -> Re/Im give K_ii - w^2 M_ii and w B_ii.
    z = F / SEED_Q
    K = z.real + w**2 * np.array([m11, m22])
    B = z.imag / w
    return ThoraxMatrices(np.diag([m11, m22]), np.diag(B), np.diag(K), T0)


@dataclass(frozen=True)
class CalibrationReport:
    """Figures of merit of a thorax model (thorax units)."""

    eq10_amplitude_uNm: NDArray[np.float64]  # noqa: N815 (unit suffix, docs/architecture.md)
    eq10_phase_rad: NDArray[np.float64]
    corner_peak_uNm: float  # noqa: N815 (unit suffix, docs/architecture.md)
    settling_seed_wingbeats: float
    settling_corners_wingbeats: float
    mode_frequency_hz: NDArray[np.float64]
    mode_damping: NDArray[np.float64]
    min_eig_M0: float  # noqa: N815 (unit suffix, docs/architecture.md)
    min_eig_B0: float  # noqa: N815 (unit suffix, docs/architecture.md)
    min_eig_K0: float  # noqa: N815 (unit suffix, docs/architecture.md)

    def satisfied(self, tol_amp_uNm: float = 0.01, tol_phase_rad: float = 0.01) -> bool:
        """All constraints of issue 3, item 2."""
        return bool(
            np.all(np.abs(self.eq10_amplitude_uNm - EQ10_AMPLITUDE_UNM) <= tol_amp_uNm)
            and np.all(np.abs(self.eq10_phase_rad - EQ10_PHASE_RAD) <= tol_phase_rad)
            and self.corner_peak_uNm <= INPUT_LIMIT_UNM
            and self.settling_seed_wingbeats <= SETTLING_WINGBEATS_MAX
            and self.settling_corners_wingbeats <= SETTLING_WINGBEATS_MAX
            and min(self.min_eig_M0, self.min_eig_B0, self.min_eig_K0) > 0.0
        )


def evaluate(th: ThoraxMatrices) -> CalibrationReport:
    """Compute every figure the calibration constrains."""
    a, p = sine_from_phasor(steady_inputs(th, SEED_Q, W_PAPER_RAD_MS))
    corners = max(
        settling_wingbeats(th, ga, al, ar, seed=False) for ga, al, ar in corner_parameters()
    )
    from scipy import linalg

    f, z = modes(th)
    return CalibrationReport(
        eq10_amplitude_uNm=a,
        eq10_phase_rad=p,
        corner_peak_uNm=corner_peak_input(th),
        settling_seed_wingbeats=settling_wingbeats(th),
        settling_corners_wingbeats=corners,
        mode_frequency_hz=f,
        mode_damping=z,
        min_eig_M0=float(np.min(linalg.eigvalsh(th.M0))),
        min_eig_B0=float(np.min(linalg.eigvalsh(th.B0))),
        min_eig_K0=float(np.min(linalg.eigvalsh(th.K0))),
    )


# --- calibration -----------------------------------------------------------------------------
# Design margins of the search (the acceptance limits are INPUT_LIMIT_UNM and
# SETTLING_WINGBEATS_MAX): 3% below the actuator limit (the notes' models reach about 9.7 uNm) and
# half a wingbeat of settling margin.
TARGET_PEAK_UNM = 9.7
TARGET_SETTLING_WINGBEATS = 2.5
# Measured flapping inertia of MFI thoraces, 20-41 mg mm^2 [lit, physics notes].
FLAP_INERTIA_RANGE_MG_MM2 = (20.0, 41.0)
# Penalty weights: constraint violations dominate the transmission-likeness term.
_W_PEAK, _W_SETTLE, _W_INERTIA = 50.0, 20.0, 1.0
# Search box around the diagonal reference, in Cholesky parameters (log-diagonals, off-diagonal).
_BOX = np.array([1.5, 3.0, 1.5] * 3)


def reference_transmission() -> NDArray[np.float64]:
    """Differential transmission ``[[1, 1], [1/(2n), -1/(2n)]]`` with n = 2 [lit]."""
    n = DIFFERENTIAL_RATIO
    return np.array([[1.0, 1.0], [1.0 / (2 * n), -1.0 / (2 * n)]])


def calibration_objective(p: NDArray, n_phase: int = 180) -> float:
    """Search objective: distance of T0 from the differential transmission + constraint penalties.

    Eq. 10 holds exactly for every ``p`` (T0 is solved); PD of M0, B0, K0 holds by the Cholesky
    parametrisation. The transmission term is ``sum log(T0_ij / Tref_ij)^2`` (infinite if a sign
    flips), so the search looks for the most transmission-like thorax that meets Fig. 5b and
    settles
    fast, with a flapping inertia in the measured range.
    """
    th = matrices_from_params(p)
    ratio = th.T0 / reference_transmission()
    if np.any(ratio <= 0.0):
        return 1e3 + float(np.sum(np.maximum(0.0, -ratio)))
    cost = float(np.sum(np.log(ratio) ** 2))
    peak = corner_peak_input(th, n_phase=n_phase)
    settle = max(
        settling_wingbeats(th),
        *(settling_wingbeats(th, *c, seed=False) for c in corner_parameters()[[0, 3, 5, 7]]),
    )
    if not np.isfinite(settle):
        return 1e3
    m11 = th.M0[0, 0]
    lo, hi = FLAP_INERTIA_RANGE_MG_MM2
    cost += _W_PEAK * max(0.0, peak - TARGET_PEAK_UNM)
    cost += _W_SETTLE * max(0.0, settle - TARGET_SETTLING_WINGBEATS)
    cost += _W_INERTIA * (max(0.0, lo - m11) + max(0.0, m11 - hi))
    return cost


def calibrate(
    seed: int = 1,
    maxiter: int = 150,
    popsize: int = 12,
    x0: NDArray | None = None,
    polish_evals: int = 3000,
) -> tuple[ThoraxMatrices, CalibrationReport, dict]:
    """Search coupled SPD M0, B0, K0 (T0 solved from Eq. 10) for the issue-3 constraints.

    Differential evolution over the Cholesky parameters in a box around the diagonal reference of
    the physics notes, then a Nelder-Mead polish. Takes about 2-4 min on one core with the
    defaults.

    Returns
    -------
    matrices, report, info : the model, its figures (:func:`evaluate`) and search metadata.
    """
    from scipy import optimize

    p_ref = params_from_matrices(diagonal_reference())
    start = p_ref if x0 is None else np.asarray(x0, dtype=float)
    # The box around the reference, widened to contain a given start point.
    lo = np.minimum(p_ref - _BOX, start - 0.1)
    hi = np.maximum(p_ref + _BOX, start + 0.1)
    bounds = list(zip(lo, hi, strict=True))
    de = optimize.differential_evolution(
        calibration_objective,
        bounds,
        seed=seed,
        maxiter=maxiter,
        popsize=popsize,
        tol=1e-10,
        polish=False,
        x0=start,
    )
    best = de.x
    if polish_evals > 0:
        nm = optimize.minimize(
            calibration_objective,
            de.x,
            method='Nelder-Mead',
            options={'maxfev': polish_evals, 'adaptive': True, 'xatol': 1e-9, 'fatol': 1e-10},
        )
        if nm.fun <= de.fun:
            best = nm.x
    th = matrices_from_params(best)
    info = {
        'objective': float(calibration_objective(best)),
        'seed': seed,
        'maxiter': maxiter,
        'popsize': popsize,
        'params': best.tolist(),
    }
    return th, evaluate(th), info


def save_calibration(
    th: ThoraxMatrices, report: CalibrationReport, info: dict, path: Path
) -> None:
    """Write the calibrated matrices with provenance and figures (JSON)."""
    data = {
        'description': 'Eq. 9 thorax matrices per wing, mg mm ms units (1 uNm = 1 mg mm^2/ms^2)',
        'units': {'M0': 'mg mm^2', 'B0': 'mg mm^2/ms', 'K0': 'uNm/rad', 'T0': '1'},
        'M0': th.M0.tolist(),
        'B0': th.B0.tolist(),
        'K0': th.K0.tolist(),
        'T0': th.T0.tolist(),
        'provenance': {
            'routine': 'mfi_sim.thorax.calibrate',
            'command': 'python -m mfi_sim.thorax --write',
            'method': 'differential evolution + Nelder-Mead over Cholesky factors of M0, B0, K0; '
            'T0 solved exactly from Eq. 10; objective calibration_objective',
            'search': info,
        },
        'figures': {
            'eq10_amplitude_uNm': report.eq10_amplitude_uNm.tolist(),
            'eq10_phase_rad': report.eq10_phase_rad.tolist(),
            'corner_peak_uNm': report.corner_peak_uNm,
            'settling_seed_wingbeats': report.settling_seed_wingbeats,
            'settling_corners_wingbeats': report.settling_corners_wingbeats,
            'mode_frequency_hz': report.mode_frequency_hz.tolist(),
            'mode_damping': report.mode_damping.tolist(),
        },
    }
    path.write_text(json.dumps(data, indent=2) + '\n')


def load_calibration(path: Path = DATA_FILE) -> ThoraxMatrices:
    """Read matrices written by :func:`save_calibration`."""
    d = json.loads(Path(path).read_text())
    return ThoraxMatrices(*(np.array(d[k], dtype=float) for k in ('M0', 'B0', 'K0', 'T0')))


def main(argv: list[str] | None = None) -> int:
    """``python -m mfi_sim.thorax [--write] [--seed N]``: run the calibration and report."""
    import argparse

    ap = argparse.ArgumentParser(description=main.__doc__)
    ap.add_argument('--write', action='store_true', help=f'write {DATA_FILE}')
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--maxiter', type=int, default=150)
    args = ap.parse_args(argv)
    th, rep, info = calibrate(seed=args.seed, maxiter=args.maxiter)
    print(rep)
    print('satisfied:', rep.satisfied())
    if args.write:
        save_calibration(th, rep, info, DATA_FILE)
        print('wrote', DATA_FILE)
    return 0 if rep.satisfied() else 1


if __name__ == '__main__':
    raise SystemExit(main())
