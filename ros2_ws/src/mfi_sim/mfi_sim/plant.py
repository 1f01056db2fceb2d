"""The plant: one insect (:class:`Plant`) or N insects stepped together (:class:`BatchPlant`).

Per fine step (``steps_per_wingbeat`` per wingbeat, fixed ``dt = 1 / (f n)``):

1. Thorax (Eq. 9, per wing, mg mm ms units) integrated by RK4 from the feed-forward inputs
   ``u = sat(T0^-1 (M0 q_d'' + B0 q_d' + K0 q_d))`` of the Eq. 11 motion ``q_d`` (closed form in
   the wingbeat phase: ``kinematics.motion_tensor``, the one definition, passed to the kernel as
   an array), saturated at +-``input_limit_uNm`` (the actuator limit, not a clip of the command).
   The wing's *actual* motion is what the thorax integration gives.
2. Aerodynamics (``aero.wing_load``) from the actual wing state at each sample (step end), with
   the wing acceleration from Eq. 9 and that sample's input.
   The coupling is one-way, wing motion -> body: the thorax matrices were calibrated as the whole
   wing-thorax system (B0 contains the aerodynamic damping of the wing), so the aerodynamic hinge
   torque is not fed back, and Eq. 10 holds for the simulated wing as calibrated.
3. Body (Eq. 1) by RKMK4 (``dynamics.rkmk4_step``), the torque linear over the step between the
   two samples (trapezoidal in the torque; the rest of the step is fourth order). The torque is
   periodic in the wingbeat, so its wingbeat integral by this rule is spectrally accurate; an
   aerodynamic evaluation at the midpoint would double the cost for no gain measurable in the
   wingbeat means (docs/plant.md).

One numba kernel (:func:`wingbeat_kernel`) implements one wingbeat for N insects; :class:`Plant`
calls it with N = 1, so single and batch paths share one model definition. Kinematic parameters
and frequency are held for the wingbeat; ``g(t)`` uses that wingbeat's frequency.
"""

from __future__ import annotations

import contextlib
import copy
import hashlib
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numba as nb
import numpy as np
from numpy.typing import ArrayLike, NDArray

from mfi_common.command import KinematicCommand, check_frequency, check_parameters
from mfi_common.rotation import matrix_from_euler
from mfi_common.timing import WINGBEAT_FREQUENCY_HZ

from . import aero as _aero
from . import dynamics as _dynamics
from .dynamics import FASTMATH, reorthonormalise, rkmk4_step
from .errors import PlantConfigError
from .kinematics import desired_motion, g_basis, motion_tensor
from .params import PlantConfig, wind_velocity

__all__ = [
    'BatchPlant',
    'KinematicCommand',
    'Plant',
    'PlantConfig',
    'PlantState',
    'WingbeatResult',
    'initial_rotation',
]

# Thorax constants vector layout (thorax units): M0, B0, K0, T0, T0^-1, M0^-1 (row-major 2x2 each),
# then the input limit [uNm].
_TH_M, _TH_B, _TH_K, _TH_T, _TH_TINV, _TH_MINV, _TH_UMAX = 0, 4, 8, 12, 16, 20, 24
# Unit conversions between thorax units (ms) and SI (s).
MS_PER_S = 1e3
TWO_PI = 2.0 * math.pi


@nb.njit(cache=True, inline='always', fastmath=FASTMATH)
def _wrap_pi(a):
    return a - TWO_PI * math.floor((a + math.pi) / TWO_PI)


#: Largest |tan| of a per-sample turn summed by the series of :func:`_turn_angle` (else atan2):
#: the first omitted term, z^11 / 11, is then below 1e-18 |z|, under half an ulp of the result.
#: 0.02 rad per fine step is 300 rad/s at 150 Hz and 100 steps, far above any body rate here.
TURN_SERIES_MAX = 0.02


@nb.njit(cache=True, inline='always', fastmath=FASTMATH)
def _turn_angle(x, y, px, py):
    """The angle in (-pi, pi] from the direction (px, py) to (x, y) [rad].

    That is atan2(cross, dot); a small turn (every fine step of a wingbeat, nearly always) takes
    the odd series of atan to z^9, exact to rounding, at a fraction of atan2's cost.
    """
    s = px * y - py * x
    c = px * x + py * y
    if c > 0.0 and abs(s) <= TURN_SERIES_MAX * c:
        z = s / c
        z2 = z * z
        return z * (1.0 - z2 * (1.0 / 3.0 - z2 * (0.2 - z2 * (1.0 / 7.0 - z2 / 9.0))))
    return math.atan2(s, c)


@nb.njit(cache=True, inline='always', fastmath=FASTMATH)
def _accel(TH, q0, q1, v0, v1, u0, u1):
    """Thorax q'' = M0^-1 (T0 u - B0 q' - K0 q) [rad/ms^2]."""
    f0 = (TH[_TH_T] * u0 + TH[_TH_T + 1] * u1) - (TH[_TH_B] * v0 + TH[_TH_B + 1] * v1)
    f0 -= TH[_TH_K] * q0 + TH[_TH_K + 1] * q1
    f1 = (TH[_TH_T + 2] * u0 + TH[_TH_T + 3] * u1) - (TH[_TH_B + 2] * v0 + TH[_TH_B + 3] * v1)
    f1 -= TH[_TH_K + 2] * q0 + TH[_TH_K + 3] * q1
    return (
        TH[_TH_MINV] * f0 + TH[_TH_MINV + 1] * f1,
        TH[_TH_MINV + 2] * f0 + TH[_TH_MINV + 3] * f1,
    )


@nb.njit(cache=True, inline='always', fastmath=FASTMATH)
def _inputs(G, wing, basis, j, umax):
    """Saturated feed-forward inputs (u1, u2) [uNm] of one wing at basis row j."""
    a = 0.0
    b = 0.0
    for m in range(5):
        a += G[wing, 0, m] * basis[j, m]
        b += G[wing, 1, m] * basis[j, m]
    return min(umax, max(-umax, a)), min(umax, max(-umax, b))


@nb.njit(cache=True, fastmath=FASTMATH)
def input_gains(G, gamma, alpha_l, alpha_r, om, EQ11, TH):
    """Fill G (2, 2, 5): unsaturated inputs u = G[wing] @ (cos, sin, g, g', g'') of Eq. 11.

    ``EQ11`` is the Eq. 11 map :func:`mfi_sim.kinematics.motion_tensor` (4, 2, 3, 2, 5), ``om``
    the angular frequency in rad/ms: the desired angles and their time derivatives are linear in
    the phase basis, so is the inverse dynamics ``T0^-1 (M0 q'' + B0 q' + K0 q)``.
    """
    P = np.empty((6, 5))
    for wing in range(2):
        # rows: (q_phi, q_varphi, qd_phi, qd_varphi, qdd_phi, qdd_varphi) on the basis
        for k in range(3):
            scale = 1.0 if k == 0 else (om if k == 1 else om * om)
            for a in range(2):
                for m in range(5):
                    P[2 * k + a, m] = scale * (
                        EQ11[0, wing, k, a, m] + gamma * EQ11[1, wing, k, a, m]
                        + alpha_l * EQ11[2, wing, k, a, m] + alpha_r * EQ11[3, wing, k, a, m]
                    )
        for m in range(5):
            f0 = TH[_TH_M] * P[4, m] + TH[_TH_M + 1] * P[5, m]
            f0 += TH[_TH_B] * P[2, m] + TH[_TH_B + 1] * P[3, m]
            f0 += TH[_TH_K] * P[0, m] + TH[_TH_K + 1] * P[1, m]
            f1 = TH[_TH_M + 2] * P[4, m] + TH[_TH_M + 3] * P[5, m]
            f1 += TH[_TH_B + 2] * P[2, m] + TH[_TH_B + 3] * P[3, m]
            f1 += TH[_TH_K + 2] * P[0, m] + TH[_TH_K + 3] * P[1, m]
            G[wing, 0, m] = TH[_TH_TINV] * f0 + TH[_TH_TINV + 1] * f1
            G[wing, 1, m] = TH[_TH_TINV + 2] * f0 + TH[_TH_TINV + 3] * f1


# The blade-element and body models inlined into the kernel: the same Python definitions
# (aero.wing_load, dynamics.rkmk4_step) compiled in place, so no call passes arrays (numba's
# reference counting of array arguments and slices cost about a fifth of the kernel's time).
_wing_load_inline = nb.njit(inline='always', fastmath=FASTMATH)(_aero.wing_load.py_func)
_rkmk4_inline = nb.njit(inline='always', fastmath=FASTMATH)(rkmk4_step.py_func)


#: Mirror y -> -y of the body's x-z plane applied to a force (a vector) and to a torque (a
#: pseudo-vector): the right wing is the mirror image of a left wing in the same state.
_MIRROR_LOAD = (1.0, -1.0, 1.0, -1.0, 1.0, -1.0)


@nb.njit(cache=True, inline='always', fastmath=FASTMATH)
def _wing_loads_both(xs, acc, AC, hinge, out):
    """Sum of both wings' force and torque (SI) into out (6,), from thorax state xs (2, 4).

    The right wing is computed as the mirror image of a left wing (side +1) at the mirrored
    hinge, by the same instructions: a left-right symmetric state gives loads symmetric to the
    last bit (zero roll and yaw torque exactly), which one code path per side would not, as the
    compiler orders the sums of each path its own way.
    """
    for m in range(6):
        out[m] = 0.0
    for wing in range(2):
        mirror = 1.0 if wing == 0 else -1.0
        r = _wing_load_inline(
            1.0,
            xs[wing, 0],
            xs[wing, 1],
            xs[wing, 2] * MS_PER_S,
            xs[wing, 3] * MS_PER_S,
            acc[wing, 0] * MS_PER_S * MS_PER_S,
            acc[wing, 1] * MS_PER_S * MS_PER_S,
            hinge[wing, 0],
            mirror * hinge[wing, 1],
            hinge[wing, 2],
            AC,
        )
        for m in range(6):
            out[m] += r[m] if wing == 0 else _MIRROR_LOAD[m] * r[m]


@nb.njit(cache=True, inline='always', fastmath=FASTMATH)
def _rk4_thorax(TH, h, q0, q1, v0, v1, ua0, ua1, ub0, ub1, uc0, uc1):
    """One classical RK4 step of Eq. 9 (inputs ua at t, ub at t + h/2, uc at t + h)."""
    a10, a11 = _accel(TH, q0, q1, v0, v1, ua0, ua1)
    hh = 0.5 * h
    q20, q21 = q0 + hh * v0, q1 + hh * v1
    v20, v21 = v0 + hh * a10, v1 + hh * a11
    a20, a21 = _accel(TH, q20, q21, v20, v21, ub0, ub1)
    q30, q31 = q0 + hh * v20, q1 + hh * v21
    v30, v31 = v0 + hh * a20, v1 + hh * a21
    a30, a31 = _accel(TH, q30, q31, v30, v31, ub0, ub1)
    q40, q41 = q0 + h * v30, q1 + h * v31
    v40, v41 = v0 + h * a30, v1 + h * a31
    a40, a41 = _accel(TH, q40, q41, v40, v41, uc0, uc1)
    s6 = h / 6.0
    return (
        q0 + s6 * (v0 + 2.0 * v20 + 2.0 * v30 + v40),
        q1 + s6 * (v1 + 2.0 * v21 + 2.0 * v31 + v41),
        v0 + s6 * (a10 + 2.0 * a20 + 2.0 * a30 + a40),
        v1 + s6 * (a11 + 2.0 * a21 + 2.0 * a31 + a41),
    )


@nb.njit(cache=True, fastmath=FASTMATH)
def thorax_step_matrix(TH, h, P):
    """Fill P (4, 10): the RK4 step of Eq. 9 as one linear map, ``x+ = P @ (x, u_a, u_b, u_c)``.

    Eq. 9 is linear and time-invariant, so the RK4 step is linear in the state x (4,) and the three
    input samples (2,) each; column j of P is the step applied to the j-th unit vector (exactly the
    RK4 step, up to rounding).
    """
    for j in range(10):
        z = np.zeros(10)
        z[j] = 1.0
        r = _rk4_thorax(TH, h, z[0], z[1], z[2], z[3], z[4], z[5], z[6], z[7], z[8], z[9])
        for m in range(4):
            P[m, j] = r[m]


@nb.njit(cache=True, inline='always', fastmath=FASTMATH)
def thorax_start(TH, G, basis, umax, X0, xs, u_prev, acc):
    """Both wings' thorax at the wingbeat start: state xs (2, 4) from X0 (2, 4), the inputs of
    sample 0 into u_prev (2, 2) [uNm] and the accelerations into acc (2, 2) (thorax units)."""
    for wing in range(2):
        for m in range(4):
            xs[wing, m] = X0[wing, m]
        u_prev[wing, 0], u_prev[wing, 1] = _inputs(G, wing, basis, 0, umax)
        acc[wing, 0], acc[wing, 1] = _accel(
            TH, xs[wing, 0], xs[wing, 1], xs[wing, 2], xs[wing, 3],
            u_prev[wing, 0], u_prev[wing, 1],
        )  # fmt: skip


@nb.njit(cache=True, inline='always', fastmath=FASTMATH)
def thorax_advance(TH, P, G, basis, umax, i, xs, u_prev, acc):
    """Both wings' thorax over fine step i (RK4 as the linear map P of
    :func:`thorax_step_matrix`, inputs at the step's start, middle and end), in place: xs,
    u_prev (the inputs at the step's end) and acc. One definition for both plant kernels."""
    jm = 2 * i + 1
    j1 = 2 * i + 2
    for wing in range(2):
        ub0, ub1 = _inputs(G, wing, basis, jm, umax)
        uc0, uc1 = _inputs(G, wing, basis, j1, umax)
        ua0, ua1 = u_prev[wing, 0], u_prev[wing, 1]
        q0, q1, v0, v1 = xs[wing, 0], xs[wing, 1], xs[wing, 2], xs[wing, 3]
        for m in range(4):
            xs[wing, m] = (
                (P[m, 0] * q0 + P[m, 1] * q1) + (P[m, 2] * v0 + P[m, 3] * v1)
                + (P[m, 4] * ua0 + P[m, 5] * ua1) + (P[m, 6] * ub0 + P[m, 7] * ub1)
                + (P[m, 8] * uc0 + P[m, 9] * uc1)
            )  # fmt: skip
        acc[wing, 0], acc[wing, 1] = _accel(
            TH, xs[wing, 0], xs[wing, 1], xs[wing, 2], xs[wing, 3], uc0, uc1
        )
        u_prev[wing, 0], u_prev[wing, 1] = uc0, uc1


@nb.njit(cache=True, inline='always', fastmath=FASTMATH)
def euler_unwrapped(Rk, first, eul):
    """Z-Y-X Euler angles of Rk, unwrapped along a wingbeat's samples, in place.

    eul (9,): the angles (roll, pitch, yaw) [rad], then the last sample's (cos-like, sin-like)
    direction of each. Roll from (R22, R21), pitch from (sqrt(R00^2 + R10^2), -R20) (= -asin R20
    on SO(3)), yaw from (R00, R10); at the first sample by atan2, after it each angle advances by
    the turn of its direction (one series, no atan2). One definition for both plant kernels.
    """
    r_x, r_y = Rk[2, 2], Rk[2, 1]
    y_x, y_y = Rk[0, 0], Rk[1, 0]
    p_x, p_y = math.sqrt(y_x * y_x + y_y * y_y), -Rk[2, 0]
    if first:
        eul[0] = math.atan2(r_y, r_x)
        eul[1] = math.atan2(p_y, p_x)
        eul[2] = math.atan2(y_y, y_x)
    else:
        eul[0] += _turn_angle(r_x, r_y, eul[3], eul[4])
        eul[1] += _turn_angle(p_x, p_y, eul[5], eul[6])
        eul[2] += _turn_angle(y_x, y_y, eul[7], eul[8])
    eul[3], eul[4], eul[5], eul[6], eul[7], eul[8] = r_x, r_y, p_x, p_y, y_x, y_y


@nb.njit(cache=True, inline='always', fastmath=FASTMATH)
def wingbeat_setup(TH, cmd_k, n, EQ11, G, P):
    """One insect's wingbeat constants from its command cmd_k (gamma, alpha_l, alpha_r,
    frequency [Hz]) and n fine steps: the Eq. 11 input gains into G (2, 2, 5) and the thorax
    step map into P (4, 10); returns the fine step [ms]. One definition for both kernels."""
    f = cmd_k[3]
    om = TWO_PI * f / MS_PER_S  # rad/ms
    h_ms = MS_PER_S / (f * n)
    input_gains(G, cmd_k[0], cmd_k[1], cmd_k[2], om, EQ11, TH)
    thorax_step_matrix(TH, h_ms, P)
    return h_ms


@nb.njit(cache=True, fastmath=FASTMATH)
def wingbeat_kernel(
    R, W, X, cmd, basis, TH, EQ11, AC, hinge, J, Jinv, record,
    R_out, W_out, U_out, Q_out, tau_out, F_out, means,
):  # fmt: skip
    """Advance N insects by one wingbeat each, in place.

    Parameters
    ----------
    R : (N, 3, 3) body-to-fixed rotation; W : (N, 3) body rate [rad/s];
    X : (N, 2, 4) thorax state per wing (phi, varphi [rad], phi', varphi' [rad/ms]).
    cmd : (N, 4) (gamma, alpha_l, alpha_r, frequency [Hz]).
    basis : (2 n + 1, 5) phase basis at the half steps; TH (N, 25) thorax constants per insect;
    EQ11 the Eq. 11 map (4, 2, 3, 2, 5) of :func:`mfi_sim.kinematics.motion_tensor`; AC (N, .)
    aero constants per insect; hinge (N, 2, 3) [m]; J, Jinv (N, 3, 3).
    record : if False the per-sample outputs are not written (they may be 1-sample dummies).
    R_out (N, n, 3, 3), W_out (N, n, 3), U_out (N, n, 2, 2) [uNm], Q_out (N, n, 2, 2) [rad],
    tau_out (N, n, 3) [N m], F_out (N, n, 3) [N] : samples after each fine step.
    means : (N, 12) wingbeat means of (Euler [rad], omega [rad/s], torque [N m], force [N]).

    The wing motion and loads do not depend on the body (one-way coupling), so each insect's
    wingbeat runs in two passes: thorax and aerodynamics for all samples (loads kept), then the
    body over the samples. The operations are those of one interleaved pass.
    """
    N = R.shape[0]
    n = (basis.shape[0] - 1) // 2
    TH_all, AC_all, hinge_all, J_all, Jinv_all = TH, AC, hinge, J, Jinv
    G = np.empty((2, 2, 5))
    P = np.empty((4, 10))
    xs = np.empty((2, 4))
    acc = np.empty((2, 2))
    ld = np.empty(6)
    L = np.empty((n + 1, 3))  # body torque at the samples (index 0: wingbeat start)
    tau0 = np.empty(3)
    taum = np.empty(3)
    tau1 = np.empty(3)
    E = np.empty((3, 3))
    Rtmp = np.empty((3, 3))
    Rk = np.empty((3, 3))
    wk = np.empty(3)
    u_prev = np.empty((2, 2))
    eul = np.zeros(9)  # unwrapped Euler angles [rad] and the last directions (euler_unwrapped)
    for k in range(N):
        TH, AC, hinge = TH_all[k], AC_all[k], hinge_all[k]  # this insect's constants
        J, Jinv = J_all[k], Jinv_all[k]
        umax = TH[_TH_UMAX]
        h_s = wingbeat_setup(TH, cmd[k], n, EQ11, G, P) / MS_PER_S
        # --- pass 1: thorax (RK4 as the linear map P) and aerodynamics at the samples ---
        thorax_start(TH, G, basis, umax, X[k], xs, u_prev, acc)
        _wing_loads_both(xs, acc, AC, hinge, ld)
        for m in range(3):
            L[0, m] = ld[3 + m]
        s_t0 = s_t1 = s_t2 = 0.0
        s_f0 = s_f1 = s_f2 = 0.0
        for i in range(n):
            thorax_advance(TH, P, G, basis, umax, i, xs, u_prev, acc)
            _wing_loads_both(xs, acc, AC, hinge, ld)
            for m in range(3):
                L[i + 1, m] = ld[3 + m]
            s_t0 += ld[3]
            s_t1 += ld[4]
            s_t2 += ld[5]
            s_f0 += ld[0]
            s_f1 += ld[1]
            s_f2 += ld[2]
            if record:
                for a in range(3):
                    tau_out[k, i, a] = ld[3 + a]
                    F_out[k, i, a] = ld[a]
                for wing in range(2):
                    for m in range(2):
                        U_out[k, i, wing, m] = u_prev[wing, m]
                        Q_out[k, i, wing, m] = xs[wing, m]
        # --- pass 2: body (RKMK4, torque linear over each step) and Euler angles ---
        for i in range(3):
            wk[i] = W[k, i]
            for j in range(3):
                Rk[i, j] = R[k, i, j]
        s_e0 = s_e1 = s_e2 = 0.0
        s_w0 = s_w1 = s_w2 = 0.0
        for i in range(n):
            for m in range(3):
                tau0[m] = L[i, m]
                tau1[m] = L[i + 1, m]
                taum[m] = 0.5 * (L[i, m] + L[i + 1, m])
            _rkmk4_inline(Rk, wk, tau0, taum, tau1, J, Jinv, h_s, E, Rtmp)
            euler_unwrapped(Rk, i == 0, eul)
            s_e0 += eul[0]
            s_e1 += eul[1]
            s_e2 += eul[2]
            s_w0 += wk[0]
            s_w1 += wk[1]
            s_w2 += wk[2]
            if record:
                for a in range(3):
                    W_out[k, i, a] = wk[a]
                    for b in range(3):
                        R_out[k, i, a, b] = Rk[a, b]
        reorthonormalise(Rk, Rtmp)
        for i in range(3):
            W[k, i] = wk[i]
            for j in range(3):
                R[k, i, j] = Rk[i, j]
        for wing in range(2):
            for m in range(4):
                X[k, wing, m] = xs[wing, m]
        inv = 1.0 / n
        means[k, 0] = _wrap_pi(s_e0 * inv)
        means[k, 1] = _wrap_pi(s_e1 * inv)
        means[k, 2] = _wrap_pi(s_e2 * inv)
        means[k, 3] = s_w0 * inv
        means[k, 4] = s_w1 * inv
        means[k, 5] = s_w2 * inv
        means[k, 6] = s_t0 * inv
        means[k, 7] = s_t1 * inv
        means[k, 8] = s_t2 * inv
        means[k, 9] = s_f0 * inv
        means[k, 10] = s_f1 * inv
        means[k, 11] = s_f2 * inv


#: Modules compiled into the kernel besides this one (aero.wing_load and the dynamics inlined).
KERNEL_SOURCES = (Path(__file__), Path(_aero.__file__), Path(_dynamics.__file__))


def flush_stale_kernel_cache(dispatchers, sources=KERNEL_SOURCES,
                             stamp_name: str = 'plant.kernel_sources.sha256') -> bool:
    """Drop the on-disk numba cache of `dispatchers` if any of `sources` changed; True if so.

    numba keys a cached function on its own file only, but the kernel compiles aero.py and
    dynamics.py in: an edit there (a researcher trying another lift fit) would otherwise run the
    old physics from the cache. The sources' digest is kept next to the cache.
    """
    digest = hashlib.sha256(b''.join(Path(f).read_bytes() for f in sources)).hexdigest()
    caches = [d._cache for d in dispatchers if getattr(d, '_cache', None) is not None]
    if not caches:
        return False
    stamp = Path(caches[0]._cache_path) / stamp_name
    try:
        if stamp.read_text() == digest:
            return False
    except OSError:
        pass
    for cache in caches:
        cache.flush()
    with contextlib.suppress(OSError):  # a read-only install keeps working, just uncached
        stamp.write_text(digest)
    return True


flush_stale_kernel_cache([wingbeat_kernel])


def initial_rotation(
    roll: float = 0.0, pitch: float = 0.0, yaw: float = 0.0
) -> NDArray[np.float64]:
    """Body-to-fixed rotation ``Rz(yaw) Ry(pitch) Rx(roll)`` for ``reset`` (angles in rad)."""
    return matrix_from_euler(roll, pitch, yaw)


@dataclass
class PlantState:
    """Complete dynamic state (copy with :meth:`copy`; restore with ``plant.state = s``).

    Shapes have an optional leading insect axis (BatchPlant).

    Attributes
    ----------
    R : (..., 3, 3) body-to-fixed rotation.
    omega_rad_s : (..., 3) body rate [rad/s; body frame].
    wing_angle_rad : (..., 2, 2) thorax angles [wing, (phi, varphi)].
    wing_rate_rad_s : (..., 2, 2) their rates [rad/s].
    t_s : (...) time at the current wingbeat boundary [s].
    index : number of wingbeats done (the next result gets this index).
    position_m : (..., 3) CoM position [m; fixed frame, REP 103, z up] (None: zero).
    velocity_m_s : (..., 3) CoM velocity [m/s; fixed frame] (None: zero; zero in attitude mode).
    """

    R: NDArray[np.float64]
    omega_rad_s: NDArray[np.float64]
    wing_angle_rad: NDArray[np.float64]
    wing_rate_rad_s: NDArray[np.float64]
    t_s: NDArray[np.float64]
    index: int = 0
    position_m: NDArray[np.float64] | None = None
    velocity_m_s: NDArray[np.float64] | None = None

    def copy(self) -> PlantState:
        """Deep copy."""
        return copy.deepcopy(self)


@dataclass
class WingbeatResult:
    """Samples and means of one wingbeat (leading insect axis N for BatchPlant).

    Samples are the states after each fine step, t_i = t_k + (i + 1) dt (docs/architecture.md).

    Attributes
    ----------
    index : wingbeat index k (0 for the first after reset).
    t_s : (..., n) sample times [s].
    R : (..., n, 3, 3); omega_rad_s : (..., n, 3) [rad/s; body].
    thorax_input_uNm : (..., n, 2, 2) [wing (0 left, 1 right), actuator (u1, u2)], saturated.
    wing_angle_rad : (..., n, 2, 2) [wing, (phi, varphi)], actual (integrated) motion.
    torque_body_Nm, force_body_N : (..., n, 3) aerodynamic torque about the CoM and force, body
    frame.
    mean_euler_rad (..., 3), mean_omega_rad_s (..., 3), mean_torque_body_Nm (..., 3),
    mean_force_body_N (..., 3) : means over the n samples (Euler: see
    :func:`mfi_common.rotation.mean_euler_angles`).
    position_m, velocity_m_s : (..., n, 3) CoM position [m] and velocity [m/s], fixed frame
    (attitude mode: the held initial position, zero velocity).
    mean_position_m, mean_velocity_m_s : (..., 3) their means over the n samples.
    """

    index: int
    t_s: NDArray[np.float64] | None
    R: NDArray[np.float64] | None
    omega_rad_s: NDArray[np.float64] | None
    thorax_input_uNm: NDArray[np.float64] | None  # noqa: N815 (unit suffix, docs/architecture.md)
    wing_angle_rad: NDArray[np.float64] | None
    torque_body_Nm: NDArray[np.float64] | None  # noqa: N815 (unit suffix, docs/architecture.md)
    force_body_N: NDArray[np.float64] | None  # noqa: N815 (unit suffix, docs/architecture.md)
    mean_euler_rad: NDArray[np.float64]
    mean_omega_rad_s: NDArray[np.float64]
    mean_torque_body_Nm: NDArray[np.float64]  # noqa: N815 (unit suffix, docs/architecture.md)
    mean_force_body_N: NDArray[np.float64]  # noqa: N815 (unit suffix, docs/architecture.md)
    position_m: NDArray[np.float64] | None = None
    velocity_m_s: NDArray[np.float64] | None = None
    mean_position_m: NDArray[np.float64] | None = None
    mean_velocity_m_s: NDArray[np.float64] | None = None


#: WingbeatResult's per-insect fields (all but the index), in the order Plant unpacks them.
RESULT_FIELDS = (
    't_s', 'R', 'omega_rad_s', 'thorax_input_uNm', 'wing_angle_rad', 'torque_body_Nm',
    'force_body_N', 'mean_euler_rad', 'mean_omega_rad_s', 'mean_torque_body_Nm',
    'mean_force_body_N', 'position_m', 'velocity_m_s', 'mean_position_m', 'mean_velocity_m_s',
)


def _check_rotation(name: str, R: NDArray) -> None:
    if not np.all(np.isfinite(R)):
        raise PlantConfigError(f'{name} must be finite (no NaN or inf)')
    err = np.max(np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)))
    det = np.linalg.det(R)
    if err > 1e-6 or np.any(det <= 0.0):
        raise PlantConfigError(
            f'{name} must be a rotation matrix (|R^T R - I| <= 1e-6, det = +1), '
            f'got error {err:.3g}'
        )


def _thorax_constants(c: PlantConfig) -> NDArray[np.float64]:
    """The kernel's TH vector of one configuration (M0, B0, K0, T0, T0^-1, M0^-1, limit)."""
    M = np.array(c.thorax.M0_mg_mm2)
    T = np.array(c.thorax.T0)
    return np.concatenate([
        M.ravel(), np.array(c.thorax.B0_mg_mm2_ms).ravel(), np.array(c.thorax.K0_uNm_rad).ravel(),
        T.ravel(), np.linalg.inv(T).ravel(), np.linalg.inv(M).ravel(),
        [c.thorax.input_limit_uNm]])


class BatchPlant:
    """N insects stepped together by one kernel call per wingbeat.

    Parameters
    ----------
    config : PlantConfig
        Every insect's configuration, unless ``insect_configs`` is given.
    n_insects : int, >= 1
    insect_configs : sequence of N PlantConfig, optional
        One per insect (body, thorax, aero may differ: a robustness batch); the kinematics and
        numerics must be those of ``config`` (one phase basis and Eq. 11 map for all).
    """

    def __init__(self, config: PlantConfig | None = None, n_insects: int = 1,
                 insect_configs: Sequence[PlantConfig] | None = None) -> None:
        if isinstance(n_insects, bool) or not isinstance(n_insects, int | np.integer):
            raise PlantConfigError(f'n_insects must be an integer >= 1, got {n_insects!r}')
        if n_insects < 1:
            raise PlantConfigError(f'n_insects must be >= 1, got {n_insects}')
        self.config = config if config is not None else PlantConfig()
        if not isinstance(self.config, PlantConfig):
            raise PlantConfigError(
                f'config must be a PlantConfig, got {type(self.config).__name__}')
        self.n_insects = int(n_insects)
        c = self.config
        self.steps_per_wingbeat = c.numerics.steps_per_wingbeat
        n = self.steps_per_wingbeat
        self._basis = np.ascontiguousarray(g_basis(np.arange(2 * n + 1) * (np.pi / n)))
        N = self.n_insects
        configs = [c] * N if insect_configs is None else list(insect_configs)
        if len(configs) != N or not all(isinstance(x, PlantConfig) for x in configs):
            raise PlantConfigError(
                f'insect_configs: expected {N} PlantConfig (one per insect), got {len(configs)}')
        for x in configs:
            for part in ('kinematics', 'numerics'):
                if getattr(x, part) != getattr(c, part):
                    raise PlantConfigError(
                        f'insect_configs: every insect needs the {part} of config (one phase '
                        f'basis and Eq. 11 map per batch), got {getattr(x, part)}')
            for name in ('dof', 'blade_strips'):
                if getattr(x.flight, name) != getattr(c.flight, name):
                    raise PlantConfigError(
                        f'insect_configs: every insect needs the flight.{name} of config (one '
                        f'kernel per batch), got {getattr(x.flight, name)!r}')
        self.dof = c.flight.dof
        self.insect_configs = tuple(configs)
        self._TH = np.stack([_thorax_constants(x) for x in configs])
        k = c.kinematics
        self._EQ11 = np.array(motion_tensor(k.stroke_amplitude_rad, k.rotation_amplitude_rad))
        self._AC = np.stack([_aero.planform_constants(x.aero) for x in configs])
        h = np.array([x.body.hinge_left_m for x in configs], dtype=float)
        self._hinge = np.stack([h, h * np.array([1.0, -1.0, 1.0])], axis=1)
        self._J = np.array([x.body.inertia_kg_m2 for x in configs], dtype=float)
        self._Jinv = np.linalg.inv(self._J)
        self._mass = np.array([x.body.mass_kg for x in configs], dtype=float)
        self._grav = np.array([[0.0, 0.0, -x.flight.gravity_m_s2] for x in configs])
        self._wind_table = np.stack([x.flight.wind_table() for x in configs])
        strips = [_aero.strip_quadrature(x.aero, x.flight.blade_strips) for x in configs]
        self._SR = np.stack([r for r, _ in strips])
        self._SW = np.stack([w for _, w in strips])
        self._Pos = np.zeros((N, 3))
        self._Vel = np.zeros((N, 3))
        self._R = np.zeros((N, 3, 3))
        self._W = np.zeros((N, 3))
        self._X = np.zeros((N, 2, 4))
        self._t = np.zeros(N)
        self._index = 0
        self.reset()

    # --- state -------------------------------------------------------------------------------
    def reset(
        self,
        R0: ArrayLike | None = None,
        omega0_rad_s: ArrayLike | None = None,
        thorax: Literal['rest', 'keep', 'steady'] = 'rest',
        position_m: ArrayLike | None = None,
        velocity_m_s: ArrayLike | None = None,
    ) -> None:
        """Set attitude, rate, position, velocity and time 0, wingbeat index 0.

        Parameters
        ----------
        R0 : (N, 3, 3) or (3, 3) body-to-fixed rotation (default identity).
        omega0_rad_s : (N, 3) or (3,) body rate [rad/s] (default zero).
        thorax : 'rest' puts both wings at rest at q = 0 (default); 'keep' keeps the thorax state;
            'steady' puts each wing on the symmetric Eq. 11 motion at phase 0 for the nominal
            frequency (no start-up transient).
        position_m : (N, 3) or (3,) CoM position [m, fixed frame] (default zero).
        velocity_m_s : (N, 3) or (3,) CoM velocity [m/s, fixed frame] (default zero; must be
            zero in attitude mode, where the CoM does not move).
        """
        N = self.n_insects
        R = np.broadcast_to(np.eye(3) if R0 is None else np.asarray(R0, dtype=float), (N, 3, 3))
        W = np.broadcast_to(
            np.zeros(3) if omega0_rad_s is None else np.asarray(omega0_rad_s, dtype=float), (N, 3)
        )
        _check_rotation('R0', R)
        if not np.all(np.isfinite(W)):
            raise PlantConfigError('omega0_rad_s must be finite (no NaN or inf)')
        pos = self._vector('position_m', position_m)
        vel = self._vector('velocity_m_s', velocity_m_s)
        if thorax not in ('rest', 'keep', 'steady'):
            raise PlantConfigError(f"thorax must be 'rest', 'keep' or 'steady', got {thorax!r}")
        self._R[...] = R
        self._W[...] = W
        self._Pos[...] = pos
        self._Vel[...] = vel
        if thorax == 'rest':
            self._X[...] = 0.0
        elif thorax == 'steady':
            k = self.config.kinematics
            om = TWO_PI * k.nominal_frequency_hz / MS_PER_S  # rad/ms
            q, qd, _ = desired_motion(0.0, om, 0.0, 0.0, 0.0, k.stroke_amplitude_rad,
                                      k.rotation_amplitude_rad)
            self._X[...] = np.concatenate([q[0], qd[0]], axis=-1)
        self._t[...] = 0.0
        self._index = 0

    def _vector(self, name: str, value: ArrayLike | None) -> NDArray[np.float64]:
        """A per-insect 3-vector (N, 3) from None (zero), (3,) or (N, 3); velocity checked
        against the mode."""
        N = self.n_insects
        v = np.zeros(3) if value is None else np.asarray(value, dtype=float)
        if v.shape not in ((3,), (N, 3)):
            raise PlantConfigError(f'{name} must have shape (3,) or ({N}, 3), got {v.shape}')
        if not np.all(np.isfinite(v)):
            raise PlantConfigError(f'{name} must be finite (no NaN or inf)')
        if 'velocity' in name and self.dof == 'attitude' and np.any(v != 0.0):
            raise PlantConfigError(
                f"{name} must be zero in flight.dof 'attitude' (the CoM does not move); "
                "use flight.dof '6dof'")
        return np.broadcast_to(v, (N, 3))

    @property
    def state(self) -> PlantState:
        """A copy of the full state (leading insect axis)."""
        return PlantState(
            R=self._R.copy(),
            omega_rad_s=self._W.copy(),
            wing_angle_rad=self._X[:, :, :2].copy(),
            wing_rate_rad_s=self._X[:, :, 2:] * MS_PER_S,
            t_s=self._t.copy(),
            index=self._index,
            position_m=self._Pos.copy(),
            velocity_m_s=self._Vel.copy(),
        )

    @state.setter
    def state(self, s: PlantState) -> None:
        N = self.n_insects
        R = np.broadcast_to(np.asarray(s.R, dtype=float), (N, 3, 3))
        _check_rotation('state.R', R)
        arrays = {
            'state.omega_rad_s': (s.omega_rad_s, (N, 3)),
            'state.wing_angle_rad': (s.wing_angle_rad, (N, 2, 2)),
            'state.wing_rate_rad_s': (s.wing_rate_rad_s, (N, 2, 2)),
            'state.t_s': (s.t_s, (N,)),
        }
        vals = {}
        for name, (v, shape) in arrays.items():
            a = np.broadcast_to(np.asarray(v, dtype=float), shape)
            if not np.all(np.isfinite(a)):
                raise PlantConfigError(f'{name} must be finite (no NaN or inf)')
            vals[name] = a
        pos = self._vector('state.position_m', s.position_m)
        vel = self._vector('state.velocity_m_s', s.velocity_m_s)
        self._R[...] = R
        self._Pos[...] = pos
        self._Vel[...] = vel
        self._W[...] = vals['state.omega_rad_s']
        self._X[:, :, :2] = vals['state.wing_angle_rad']
        self._X[:, :, 2:] = vals['state.wing_rate_rad_s'] / MS_PER_S
        self._t[...] = vals['state.t_s']
        self._index = int(s.index)

    # --- stepping ----------------------------------------------------------------------------
    def _commands(self, commands: ArrayLike, frequency_hz: ArrayLike) -> NDArray[np.float64]:
        N = self.n_insects
        u = np.asarray(commands, dtype=float)
        if u.shape == (3,):
            u = np.broadcast_to(u, (N, 3))
        if u.shape != (N, 3):
            raise PlantConfigError(
                f'commands must have shape ({N}, 3) (gamma, alpha_l, alpha_r), got {u.shape}'
            )
        cmd = np.empty((N, 4))
        cmd[:, :3] = check_parameters(u)  # validated, never clipped (mfi_common.command)
        cmd[:, 3] = np.broadcast_to(check_frequency(frequency_hz), (N,))
        return cmd

    def step_wingbeat(
        self,
        commands: ArrayLike,
        frequency_hz: ArrayLike = WINGBEAT_FREQUENCY_HZ,
        record: bool = True,
        out: WingbeatResult | None = None,
    ) -> WingbeatResult:
        """Advance every insect by one wingbeat.

        Parameters
        ----------
        commands : (N, 3) or (3,) (gamma, alpha_l, alpha_r), each in [-1, 1]: an entry outside
            (or non-finite) raises CommandError (mfi_common.command), it is not clipped.
        frequency_hz : scalar or (N,) wingbeat frequency [Hz], > 0.
        record : False skips the per-sample arrays (fields None; means only), for speed.
        out : a previous result of this plant whose sample arrays are reused for this one (it
            is overwritten), for loops that consume each wingbeat at once (campaigns): no new
            memory per wingbeat.

        Returns
        -------
        WingbeatResult with a leading N axis.
        """
        cmd = self._commands(commands, frequency_hz)
        return self._step(cmd, record, out)

    def _sample_arrays(self, record: bool, out: WingbeatResult | None) -> tuple[NDArray, ...]:
        """(t, R, omega, U, Q, tau, F, position, velocity) sample arrays: out's if it fits, else
        new ones."""
        N, n = self.n_insects, self.steps_per_wingbeat
        if (record and out is not None and out.R is not None and out.R.shape == (N, n, 3, 3)
                and out.position_m is not None):
            return (out.t_s, out.R, out.omega_rad_s, out.thorax_input_uNm, out.wing_angle_rad,
                    out.torque_body_Nm, out.force_body_N, out.position_m, out.velocity_m_s)
        m = n if record else 1
        shapes = ((N, m, 3, 3), (N, m, 3), (N, m, 2, 2), (N, m, 2, 2), (N, m, 3), (N, m, 3),
                  (N, m, 3), (N, m, 3))
        if record:
            shapes = ((N, n), *shapes)
        # One block for all: a large batch's arrays then take few (huge) pages, where separate
        # ones cost more in page faults than the kernel's physics (numpy advises huge pages for
        # allocations of 4 MB and more).
        sizes = [math.prod(sh) for sh in shapes]
        block = np.empty(sum(sizes))
        ends = np.cumsum(sizes)
        arrays = [block[e - z:e].reshape(sh) for e, z, sh in zip(ends, sizes, shapes, strict=True)]
        return tuple(arrays) if record else (None, *arrays)

    def _step(self, cmd: NDArray, record: bool, out: WingbeatResult | None = None
              ) -> WingbeatResult:
        N, n = self.n_insects, self.steps_per_wingbeat
        t, R_out, W_out, U_out, Q_out, tau_out, F_out, P_out, V_out = self._sample_arrays(
            record, out)
        if self.dof == 'attitude':
            means = np.empty((N, 18))
            wingbeat_kernel(
                self._R, self._W, self._X, cmd, self._basis, self._TH, self._EQ11, self._AC,
                self._hinge, self._J, self._Jinv, record,
                R_out, W_out, U_out, Q_out, tau_out, F_out, means,
            )  # fmt: skip
            means[:, 12:15] = self._Pos  # the CoM is held
            means[:, 15:18] = 0.0
            if record:
                P_out[...] = self._Pos[:, None, :]
                V_out[...] = 0.0
        else:
            from .flight import N_MEANS, flight_kernel  # imports this module

            means = np.empty((N, N_MEANS))
            wind = wind_velocity(self._t, self._wind_table)  # held for the wingbeat
            flight_kernel(
                self._R, self._W, self._X, self._Pos, self._Vel, cmd, self._basis, self._TH,
                self._EQ11, self._AC, self._hinge, self._J, self._Jinv, self._mass, self._grav,
                wind, self._SR, self._SW, record,
                R_out, W_out, U_out, Q_out, tau_out, F_out, P_out, V_out, means,
            )  # fmt: skip
        dt = 1.0 / (cmd[:, 3] * n)
        if record:
            np.multiply(dt[:, None], np.arange(1, n + 1)[None, :], out=t)
            t += self._t[:, None]
        self._t = self._t + n * dt
        idx = self._index
        self._index += 1
        if not record:
            R_out = W_out = U_out = Q_out = tau_out = F_out = P_out = V_out = None
        return WingbeatResult(
            index=idx,
            t_s=t,
            R=R_out,
            omega_rad_s=W_out,
            thorax_input_uNm=U_out,
            wing_angle_rad=Q_out,
            torque_body_Nm=tau_out,
            force_body_N=F_out,
            mean_euler_rad=means[:, 0:3],
            mean_omega_rad_s=means[:, 3:6],
            mean_torque_body_Nm=means[:, 6:9],
            mean_force_body_N=means[:, 9:12],
            position_m=P_out,
            velocity_m_s=V_out,
            mean_position_m=means[:, 12:15],
            mean_velocity_m_s=means[:, 15:18],
        )


class Plant:
    """One insect. Same model and kernel as :class:`BatchPlant` (N = 1), results without the N
    axis.

    Examples
    --------
    >>> plant = Plant(PlantConfig())
    >>> plant.reset(R0=np.eye(3), omega0_rad_s=np.zeros(3))
    >>> wb = plant.step_wingbeat(KinematicCommand(gamma=0.5))
    """

    def __init__(self, config: PlantConfig | None = None) -> None:
        self._batch = BatchPlant(config, 1)
        self.config = self._batch.config
        self.steps_per_wingbeat = self._batch.steps_per_wingbeat

    def reset(
        self,
        R0: ArrayLike | None = None,
        omega0_rad_s: ArrayLike | None = None,
        thorax: Literal['rest', 'keep', 'steady'] = 'rest',
        position_m: ArrayLike | None = None,
        velocity_m_s: ArrayLike | None = None,
    ) -> None:
        """See :meth:`BatchPlant.reset` (R0 (3, 3), omega0_rad_s, position_m, velocity_m_s
        (3,))."""
        if R0 is not None and np.asarray(R0).shape != (3, 3):
            raise PlantConfigError(f'R0 must have shape (3, 3), got {np.asarray(R0).shape}')
        if omega0_rad_s is not None and np.asarray(omega0_rad_s).shape != (3,):
            raise PlantConfigError(
                f'omega0_rad_s must have shape (3,), got {np.asarray(omega0_rad_s).shape}'
            )
        for name, v in (('position_m', position_m), ('velocity_m_s', velocity_m_s)):
            if v is not None and np.asarray(v).shape != (3,):
                raise PlantConfigError(f'{name} must have shape (3,), got {np.asarray(v).shape}')
        self._batch.reset(R0, omega0_rad_s, thorax, position_m, velocity_m_s)

    @property
    def state(self) -> PlantState:
        """A copy of the full state (no leading axis)."""
        s = self._batch.state
        return PlantState(
            s.R[0],
            s.omega_rad_s[0],
            s.wing_angle_rad[0],
            s.wing_rate_rad_s[0],
            s.t_s[0].copy(),
            s.index,
            s.position_m[0],
            s.velocity_m_s[0],
        )

    @state.setter
    def state(self, s: PlantState) -> None:
        self._batch.state = s

    def step_wingbeat(self, cmd: KinematicCommand, record: bool = True) -> WingbeatResult:
        """Advance one wingbeat with the command held over it."""
        if not isinstance(cmd, KinematicCommand):
            raise PlantConfigError(f'cmd must be a KinematicCommand, got {type(cmd).__name__}')
        c = np.array([[cmd.gamma, cmd.alpha_l, cmd.alpha_r, cmd.frequency_hz]])
        r = self._batch._step(c, record)
        return WingbeatResult(
            index=r.index,
            **{
                name: (None if getattr(r, name) is None else getattr(r, name)[0])
                for name in RESULT_FIELDS
            },
        )  # fmt: skip
