"""The 6-DOF wingbeat kernel (``flight.dof = '6dof'``): the body translates and its motion
enters the aerodynamics (docs/plant.md, "6-DOF").

Per insect and wingbeat, two passes as in the attitude kernel (:mod:`mfi_sim.plant`):

1. Thorax (Eq. 9, RK4 as one linear map) at every sample; the wing state and acceleration are
   kept per sample. The wing motion is still one-way: the thorax does not feel the body.
2. Body: rotation (Eq. 1, RKMK4) and translation, ``m dv/dt = R F_body + m g`` with
   ``g = (0, 0, -|g|)`` in the fixed frame, and the loads from
   :func:`mfi_sim.aero.wing_load_6dof` with the body's velocity relative to the air
   ``R^T (v - wind)`` and its rate. The loads now depend on the body state, so each step is one
   PEC step at one load evaluation per sample: Predict the step-end body rate and air velocity
   by an Euler step with the start loads, Evaluate the loads there, Correct by the attitude
   kernel's step (RKMK4, torque linear over the step) and the exact integral of a force linear
   over the step in the fixed frame (trapezoidal velocity, Simpson-like position). The step-end
   loads are those of the predicted state (they are the next step's start loads). Second order
   in the step (tested by step halving).

The wind is one vector per insect and wingbeat (evaluated at the wingbeat's start).
"""

from __future__ import annotations

from pathlib import Path

import numba as nb
import numpy as np

from . import aero as _aero
from .dynamics import FASTMATH, _euler_rate, reorthonormalise
from .plant import (
    _MIRROR_LOAD,
    _TH_UMAX,
    KERNEL_SOURCES,
    MS_PER_S,
    _rkmk4_inline,
    _wrap_pi,
    euler_unwrapped,
    flush_stale_kernel_cache,
    thorax_advance,
    thorax_start,
    wingbeat_setup,
)

_wing_load_6dof_inline = nb.njit(inline='always', fastmath=FASTMATH)(_aero.wing_load_6dof.py_func)
#: Columns of the kernel's means: Euler, omega, torque, force (as the attitude kernel), then the
#: position [m] and velocity [m/s] (fixed frame).
N_MEANS = 18


@nb.njit(cache=True, inline='always', fastmath=FASTMATH)
def _loads6(WS, i, AC, hinge, SR, SW, vx, vy, vz, wx, wy, wz, out):
    """Both wings' force and torque (SI, body frame) into out (6,) at sample i of WS.

    The right wing is the mirror image of a left wing (as :func:`mfi_sim.plant._wing_loads_both`)
    with the body's velocity (a vector: y flips) and rate (a pseudo-vector: x, z flip) mirrored.
    """
    for m in range(6):
        out[m] = 0.0
    for wing in range(2):
        mirror = 1.0 if wing == 0 else -1.0
        r = _wing_load_6dof_inline(
            1.0,
            WS[i, wing, 0],
            WS[i, wing, 1],
            WS[i, wing, 2] * MS_PER_S,
            WS[i, wing, 3] * MS_PER_S,
            WS[i, wing, 4] * MS_PER_S * MS_PER_S,
            WS[i, wing, 5] * MS_PER_S * MS_PER_S,
            hinge[wing, 0],
            mirror * hinge[wing, 1],
            hinge[wing, 2],
            vx, mirror * vy, vz,
            mirror * wx, wy, mirror * wz,
            AC, SR, SW,
        )  # fmt: skip
        for m in range(6):
            out[m] += r[m] if wing == 0 else _MIRROR_LOAD[m] * r[m]


@nb.njit(cache=True, inline='always', fastmath=FASTMATH)
def _air_velocity_body(R, vx, vy, vz, wind):
    """R^T (v - wind): the CoM's velocity relative to the air, body frame [m/s]."""
    ax, ay, az = vx - wind[0], vy - wind[1], vz - wind[2]
    return (
        R[0, 0] * ax + R[1, 0] * ay + R[2, 0] * az,
        R[0, 1] * ax + R[1, 1] * ay + R[2, 1] * az,
        R[0, 2] * ax + R[1, 2] * ay + R[2, 2] * az,
    )



@nb.njit(cache=True, inline='always', fastmath=FASTMATH)
def _keep_wing_sample(WS, j, xs, acc):
    """Sample j of both wings' state and acceleration into WS (n + 1, 2, 6), for pass 2."""
    for wing in range(2):
        for m in range(4):
            WS[j, wing, m] = xs[wing, m]
        WS[j, wing, 4] = acc[wing, 0]
        WS[j, wing, 5] = acc[wing, 1]

@nb.njit(cache=True, fastmath=FASTMATH)
def flight_kernel(
    R, W, X, Pos, Vel, cmd, basis, TH, EQ11, AC, hinge, J, Jinv, mass, grav, wind, SR, SW,
    record, R_out, W_out, U_out, Q_out, tau_out, F_out, P_out, V_out, means,
):  # fmt: skip
    """Advance N insects by one wingbeat each in 6 DOF, in place.

    As :func:`mfi_sim.plant.wingbeat_kernel`, plus: Pos, Vel (N, 3) CoM position [m] and
    velocity [m/s] (fixed frame); mass (N,) [kg]; grav (N, 3) gravity [m/s^2, fixed frame];
    wind (N, 3) [m/s, fixed frame] for this wingbeat; SR (N, K), SW (N, 3, K) blade strips
    (:func:`mfi_sim.aero.strip_quadrature`); P_out, V_out (N, n, 3) samples; means (N, 18).
    """
    N = R.shape[0]
    n = (basis.shape[0] - 1) // 2
    TH_all, AC_all, hinge_all, J_all, Jinv_all = TH, AC, hinge, J, Jinv
    G = np.empty((2, 2, 5))
    P = np.empty((4, 10))
    xs = np.empty((2, 4))
    u_prev = np.empty((2, 2))
    acc = np.empty((2, 2))
    eul = np.zeros(9)  # unwrapped Euler angles and directions (plant.euler_unwrapped)
    WS = np.empty((n + 1, 2, 6))  # wing state and acceleration per sample (thorax units)
    ld = np.empty(6)
    ld1 = np.empty(6)
    tau0 = np.empty(3)
    taum = np.empty(3)
    tau1 = np.empty(3)
    E = np.empty((3, 3))
    Rtmp = np.empty((3, 3))
    Rk = np.empty((3, 3))
    wk = np.empty(3)
    s = np.empty(N_MEANS)  # running sums of the means
    for k in range(N):
        TH, AC, hinge = TH_all[k], AC_all[k], hinge_all[k]
        J, Jinv = J_all[k], Jinv_all[k]
        SRk, SWk = SR[k], SW[k]
        umax = TH[_TH_UMAX]
        h = wingbeat_setup(TH, cmd[k], n, EQ11, G, P) / MS_PER_S
        # --- pass 1: thorax at the samples (state and acceleration kept) ---
        thorax_start(TH, G, basis, umax, X[k], xs, u_prev, acc)
        _keep_wing_sample(WS, 0, xs, acc)
        for i in range(n):
            thorax_advance(TH, P, G, basis, umax, i, xs, u_prev, acc)
            _keep_wing_sample(WS, i + 1, xs, acc)
            if record:
                for wing in range(2):
                    for m in range(2):
                        U_out[k, i, wing, m] = u_prev[wing, m]
                        Q_out[k, i, wing, m] = xs[wing, m]
        # --- pass 2: body (rotation and translation), loads from the body state (PEC) ---
        for i in range(3):
            wk[i] = W[k, i]
            for j in range(3):
                Rk[i, j] = R[k, i, j]
        px, py, pz = Pos[k, 0], Pos[k, 1], Pos[k, 2]
        vx, vy, vz = Vel[k, 0], Vel[k, 1], Vel[k, 2]
        gx, gy, gz = grav[k, 0], grav[k, 1], grav[k, 2]
        inv_m = 1.0 / mass[k]
        wind_k = wind[k]
        bx, by, bz = _air_velocity_body(Rk, vx, vy, vz, wind_k)
        _loads6(WS, 0, AC, hinge, SRk, SWk, bx, by, bz, wk[0], wk[1], wk[2], ld)
        # the start force in the fixed frame [N]
        f0x = Rk[0, 0] * ld[0] + Rk[0, 1] * ld[1] + Rk[0, 2] * ld[2]
        f0y = Rk[1, 0] * ld[0] + Rk[1, 1] * ld[1] + Rk[1, 2] * ld[2]
        f0z = Rk[2, 0] * ld[0] + Rk[2, 1] * ld[1] + Rk[2, 2] * ld[2]
        for m in range(N_MEANS):
            s[m] = 0.0
        for i in range(n):
            # predict: Euler step of the rate and velocity with the start loads
            a0, a1, a2 = _euler_rate(wk[0], wk[1], wk[2], ld[3], ld[4], ld[5], J, Jinv)
            qx, qy, qz = wk[0] + h * a0, wk[1] + h * a1, wk[2] + h * a2
            ux, uy, uz = _air_velocity_body(
                Rk, vx + h * (f0x * inv_m + gx), vy + h * (f0y * inv_m + gy),
                vz + h * (f0z * inv_m + gz), wind_k)  # fmt: skip
            # R^T at the step end ~ (I - h [w]x) R^T
            bx = ux - h * (wk[1] * uz - wk[2] * uy)
            by = uy - h * (wk[2] * ux - wk[0] * uz)
            bz = uz - h * (wk[0] * uy - wk[1] * ux)
            # evaluate
            _loads6(WS, i + 1, AC, hinge, SRk, SWk, bx, by, bz, qx, qy, qz, ld1)
            # correct
            for m in range(3):
                tau0[m] = ld[3 + m]
                tau1[m] = ld1[3 + m]
                taum[m] = 0.5 * (ld[3 + m] + ld1[3 + m])
            _rkmk4_inline(Rk, wk, tau0, taum, tau1, J, Jinv, h, E, Rtmp)
            f1x = Rk[0, 0] * ld1[0] + Rk[0, 1] * ld1[1] + Rk[0, 2] * ld1[2]
            f1y = Rk[1, 0] * ld1[0] + Rk[1, 1] * ld1[1] + Rk[1, 2] * ld1[2]
            f1z = Rk[2, 0] * ld1[0] + Rk[2, 1] * ld1[1] + Rk[2, 2] * ld1[2]
            hh = h * h
            px += h * vx + hh * (0.5 * gx + (f0x / 3.0 + f1x / 6.0) * inv_m)
            py += h * vy + hh * (0.5 * gy + (f0y / 3.0 + f1y / 6.0) * inv_m)
            pz += h * vz + hh * (0.5 * gz + (f0z / 3.0 + f1z / 6.0) * inv_m)
            vx += h * (gx + 0.5 * (f0x + f1x) * inv_m)
            vy += h * (gy + 0.5 * (f0y + f1y) * inv_m)
            vz += h * (gz + 0.5 * (f0z + f1z) * inv_m)
            f0x, f0y, f0z = f1x, f1y, f1z
            for m in range(6):
                ld[m] = ld1[m]
            euler_unwrapped(Rk, i == 0, eul)  # as the attitude kernel
            s[0] += eul[0]
            s[1] += eul[1]
            s[2] += eul[2]
            for m in range(3):
                s[3 + m] += wk[m]
                s[6 + m] += ld[3 + m]
                s[9 + m] += ld[m]
            s[12] += px
            s[13] += py
            s[14] += pz
            s[15] += vx
            s[16] += vy
            s[17] += vz
            if record:
                for a in range(3):
                    tau_out[k, i, a] = ld[3 + a]
                    F_out[k, i, a] = ld[a]
                    W_out[k, i, a] = wk[a]
                    for b in range(3):
                        R_out[k, i, a, b] = Rk[a, b]
                P_out[k, i, 0], P_out[k, i, 1], P_out[k, i, 2] = px, py, pz
                V_out[k, i, 0], V_out[k, i, 1], V_out[k, i, 2] = vx, vy, vz
        reorthonormalise(Rk, Rtmp)
        for i in range(3):
            W[k, i] = wk[i]
            for j in range(3):
                R[k, i, j] = Rk[i, j]
        Pos[k, 0], Pos[k, 1], Pos[k, 2] = px, py, pz
        Vel[k, 0], Vel[k, 1], Vel[k, 2] = vx, vy, vz
        for wing in range(2):
            for m in range(4):
                X[k, wing, m] = xs[wing, m]
        inv = 1.0 / n
        for m in range(N_MEANS):
            means[k, m] = s[m] * inv
        for m in range(3):
            means[k, m] = _wrap_pi(means[k, m])



flush_stale_kernel_cache([flight_kernel], (Path(__file__), *KERNEL_SOURCES),
                         stamp_name='flight.kernel_sources.sha256')


#: Fine reference of :func:`strip_accuracy` (strips per wing).
REFERENCE_STRIPS = 32
#: Body speeds [m/s] and the largest body rate [rad/s] of :func:`strip_accuracy`'s states:
#: hover drift, a brisk manoeuvre and the issue's gust; rates of a fast turn.
ACCURACY_SPEEDS_M_S = (0.1, 0.3, 1.0)
ACCURACY_MAX_RATE_RAD_S = 20.0


def strip_accuracy(strips: int, n_states: int = 60, seed: int = 3) -> dict[str, float]:
    """Error of the ``strips``-strip loads against :data:`REFERENCE_STRIPS` strips.

    ``n_states`` random body states (speeds of ACCURACY_SPEEDS_M_S in random directions, rates
    up to ACCURACY_MAX_RATE_RAD_S) fly one wingbeat of the hover command (gravity off, so the
    states stay comparable). Returns the largest and median error of the wingbeat-mean force
    and torque relative to the part the body motion adds (reference loads minus those at rest),
    and the largest per-sample RMS error relative to the RMS load.
    """
    from .params import FlightParams, PlantConfig
    from .plant import BatchPlant
    from .trim import load_hover_trim

    rng = np.random.default_rng(seed)
    speeds = np.resize(np.repeat(ACCURACY_SPEEDS_M_S, -(-n_states // 3)), n_states)
    v = rng.normal(size=(n_states, 3))
    v *= (speeds / np.linalg.norm(v, axis=1))[:, None]
    w = rng.normal(size=(n_states, 3))
    w *= (rng.uniform(0.0, ACCURACY_MAX_RATE_RAD_S, n_states) / np.linalg.norm(w, axis=1))[:, None]
    cmd = load_hover_trim()

    def fly(k: int, vel: np.ndarray, rate: np.ndarray):
        b = BatchPlant(PlantConfig(flight=FlightParams(dof='6dof', blade_strips=k,
                                                       gravity_m_s2=0.0)), n_states)
        b.reset(None, rate, 'steady', None, vel)
        return b.step_wingbeat([cmd.gamma, cmd.alpha_l, cmd.alpha_r], cmd.frequency_hz)

    ref, rest, got = fly(REFERENCE_STRIPS, v, w), fly(REFERENCE_STRIPS, 0 * v, 0 * w), fly(
        strips, v, w)
    out = {}
    for name, key in (('force', 'force_body_N'), ('torque', 'torque_body_Nm')):
        a, r, z = getattr(got, key), getattr(ref, key), getattr(rest, key)
        rel = (np.linalg.norm(a.mean(1) - r.mean(1), axis=1)
               / np.linalg.norm(r.mean(1) - z.mean(1), axis=1))
        rms = np.sqrt(np.mean(np.sum((a - r) ** 2, axis=2), axis=1) / np.mean(
            np.sum(r**2, axis=2), axis=1))
        out[f'{name}_mean_max'] = float(rel.max())
        out[f'{name}_mean_median'] = float(np.median(rel))
        out[f'{name}_sample_rms_max'] = float(rms.max())
    return out
