"""Quasi-steady blade-element aerodynamics of one wing (physics notes, "Quasi-steady
aerodynamics").

Geometry (body frame B = stroke-plane frame, x forward, y left, z up; stroke plane = body x-y
plane)
for wing side s (+1 left, -1 right), stroke phi, rotation varphi::

    span   e_r = ( sin phi,  s cos phi, 0)      (phi > 0 sweeps the wing forward)
    stroke e_t = ( cos phi, -s sin phi, 0)      (= d e_r / d phi; a blade element moves along e_t)
    chord  e_c = -cos(varphi) e_z + sin(varphi) e_t   (leading edge -> trailing edge)
    normal e_n =  cos(varphi) e_t + sin(varphi) e_z   (= d e_c / d varphi)

varphi = 0 holds the wing vertical with the leading edge up, so the geometric angle of attack is
alpha = |pi/2 - |varphi|| (45 deg at mid-stroke of Eq. 10, 90 deg at reversal). The element at span
r moves with r phi' e_t; body rotation is neglected in the wing velocity (|w| ~ 1-10 rad/s against
phi' ~ 1000 rad/s), so every force separates into a function of the wing state times a planform
moment computed once (``planform_constants``).

Forces (rho air density, integrals over the span from the hinge):

* translational (Dickinson, Lehmann, Sane 1999): lift 1/2 rho C_L phi'^2 int(c r^2) along
  -sign(phi' sin varphi cos varphi) e_z, drag -1/2 rho C_D phi'|phi'| int(c r^2) e_t, applied at
  span
  int(c r^3)/int(c r^2) and at the chordwise centre of pressure 0.82 alpha/pi + 0.05 (from the
  leading edge);
* rotational (Sane and Dickinson 2002): -C_rot rho |phi'| varphi' int(c^2 r) e_n with
  C_rot = pi (3/4 - x0); positive pitch-up rotation (towards 90 deg) adds force along the normal
  force;
* added mass (Sane and Dickinson 2001): -rho pi/4 [(phi'' cos varphi - phi' varphi' sin varphi)
  int(c^2 r) + (1/2 - x0) varphi'' int(c^3)] e_n, the normal acceleration of the mid-chord line,
  applied
  at the mid-chord.

Units: SI (angles rad, rates rad/s, forces N, torques N m, positions m).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numpy.typing import NDArray

from .dynamics import FASTMATH
from .params import AeroParams

# Dickinson, Lehmann and Sane (1999) Robofly fits, alpha in degrees (physics notes):
# C_L = 0.225 + 1.58 sin(2.13 alpha - 7.2), C_D = 1.92 - 1.55 cos(2.04 alpha - 9.82).
CL0, CL1, CL_K, CL_PHASE_RAD = 0.225, 1.58, 2.13, math.radians(7.2)
CD0, CD1, CD_K, CD_PHASE_RAD = 1.92, 1.55, 2.04, math.radians(9.82)
# Chordwise centre of pressure as a fraction of chord from the leading edge, 0.82 |alpha|/pi + 0.05
# (physics notes, Dickinson et al. 1999), alpha in rad.
CP_SLOPE, CP_OFFSET = 0.82, 0.05

# Layout of the constants vector shared with the numba kernel.
(
    I_RHO,
    I_K_TR,
    I_R_TR,
    I_C_TR,
    I_K_ROT,
    I_R_ROT,
    I_C_ROT,
    I_K_AM2,
    I_R_AM2,
    I_C_AM2,
    I_X0,
    I_C_ROTCOEF,
    I_SW_TR,
    I_SW_ROT,
    I_SW_AM,
) = range(15)
N_AERO_CONSTANTS = 15


def beta_shape(r1: float, r2: float) -> tuple[float, float]:
    """Exponents (p, q) of the planform c(x) ~ x^(p-1) (1-x)^(q-1), x = r/R, from r1 and r2.

    The beta-distribution moments give r1 = p/(p+q) and r2^2 = p (p+1) / ((p+q)(p+q+1)).
    """
    s = (r1 - r2**2) / (r2**2 - r1**2)
    return r1 * s, (1.0 - r1) * s


def span_integral(aero: AeroParams, k: int, m: int) -> float:
    """``int_0^R c(r)^k r^m dr`` [m^(k+m+1)], by algebraic-weight quadrature (exact endpoint
    powers)."""
    from scipy import integrate  # here, not at import: a node that loads the kernel needs no scipy

    p, q = beta_shape(aero.r1, aero.r2)
    R = aero.wing_length_m
    norm = math.gamma(p) * math.gamma(q) / math.gamma(p + q)
    val, _ = integrate.quad(
        lambda x: x**m, 0.0, 1.0, weight='alg', wvar=(k * (p - 1.0), k * (q - 1.0))
    )
    return (aero.mean_chord_m / norm) ** k * R ** (m + 1) * val


def nondimensional_radii(aero: AeroParams) -> tuple[float, float, float]:
    """(r1, r2, r3) of the planform: r_k^k = int(c r^k) / (S R^k)."""
    S = span_integral(aero, 1, 0)
    R = aero.wing_length_m
    return tuple((span_integral(aero, 1, k) / (S * R**k)) ** (1.0 / k) for k in (1, 2, 3))


def planform_constants(aero: AeroParams) -> NDArray[np.float64]:
    """Constants vector for :func:`wing_load` (layout ``I_*`` of this module)."""
    c = np.zeros(N_AERO_CONSTANTS)
    i = {
        (k, m): span_integral(aero, k, m)
        for k, m in ((1, 2), (1, 3), (2, 2), (2, 1), (3, 1), (3, 0), (4, 0))
    }
    x0 = aero.rotation_axis_chord_fraction
    c[I_RHO] = aero.air_density_kg_m3
    c[I_K_TR] = i[1, 2]
    c[I_R_TR] = i[1, 3] / i[1, 2]
    c[I_C_TR] = i[2, 2] / i[1, 2]
    c[I_K_ROT] = i[2, 1]
    c[I_R_ROT] = i[2, 2] / i[2, 1]
    c[I_C_ROT] = i[3, 1] / i[2, 1]
    c[I_K_AM2] = i[3, 0]
    c[I_R_AM2] = i[3, 1] / i[3, 0]
    c[I_C_AM2] = i[4, 0] / i[3, 0]
    c[I_X0] = x0
    c[I_C_ROTCOEF] = math.pi * (0.75 - x0)
    c[I_SW_TR] = 1.0 if aero.translational else 0.0
    c[I_SW_ROT] = 1.0 if aero.rotational else 0.0
    c[I_SW_AM] = 1.0 if aero.added_mass else 0.0
    return c


@nb.njit(cache=True, inline='always', fastmath=FASTMATH)
def _sign(x: float) -> float:
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@nb.njit(cache=True, fastmath=FASTMATH)
def wing_load(side, phi, vphi, dphi, dvphi, ddphi, ddvphi, hx, hy, hz, C):
    """Aerodynamic force and torque of one wing on the body, body frame.

    Parameters
    ----------
    side : +1.0 left wing, -1.0 right wing.
    phi, vphi : stroke and rotation angles [rad].
    dphi, dvphi : their rates [rad/s]; ddphi, ddvphi : accelerations [rad/s^2].
    hx, hy, hz : hinge position relative to the CoM [m; body frame].
    C : constants from :func:`planform_constants`.

    Returns
    -------
    (Fx, Fy, Fz, Tx, Ty, Tz) : force [N] and torque about the CoM [N m], body frame.

    Every force j lies in the (e_t, e_z) plane and acts at h + r_j e_r + d_j e_c (span r_j,
    chordwise offset d_j from the pitch axis). So the torque is h x F + e_r x A + e_c x B with
    A = sum r_j f_j and B = sum d_j f_j, and in the wing's triad (e_r x e_t = -s e_z,
    e_r x e_z = s e_t, e_t x e_z = -s e_r) the two last terms reduce to
    -s (sin varphi B_z + cos varphi B_t) e_r + s A_z e_t - s A_t e_z.
    """
    sp, cp = math.sin(phi), math.cos(phi)
    sv, cv = math.sin(vphi), math.cos(vphi)
    rho = C[I_RHO]
    x0 = C[I_X0]
    alpha = abs(0.5 * math.pi - abs(vphi))
    xcp = CP_SLOPE * alpha / math.pi + CP_OFFSET  # centre of pressure, fraction of chord
    # Each force's magnitude: translational drag (along e_t) and lift (e_z); the normal forces
    # (e_n): rotational, and added mass in two parts at two spans.
    drag = lift = f_rot = f_am1 = f_am2 = 0.0
    if C[I_SW_TR] != 0.0:
        cl = CL0 + CL1 * math.sin(CL_K * alpha - CL_PHASE_RAD)
        cd = CD0 - CD1 * math.cos(CD_K * alpha - CD_PHASE_RAD)
        q = 0.5 * rho * C[I_K_TR] * dphi * abs(dphi)
        lift = -cl * abs(q) * _sign(dphi * sv * cv)
        drag = -cd * q
    if C[I_SW_ROT] != 0.0:
        f_rot = -C[I_C_ROTCOEF] * rho * abs(dphi) * dvphi * C[I_K_ROT]
    if C[I_SW_AM] != 0.0:
        k = -0.25 * math.pi * rho
        f_am1 = k * (ddphi * cv - dphi * dvphi * sv) * C[I_K_ROT]
        f_am2 = k * (0.5 - x0) * ddvphi * C[I_K_AM2]
    # Spans r_j and chordwise offsets d_j: translational and rotational at the centre of
    # pressure (of the c r^2 and c^2 r weighted sections); added mass at the mid-chord (of the
    # c^2 r and c^3 weighted sections).
    fn = f_rot + f_am1 + f_am2
    rn = C[I_R_ROT] * (f_rot + f_am1) + C[I_R_AM2] * f_am2
    dn = (xcp - x0) * C[I_C_ROT] * f_rot + (0.5 - x0) * (C[I_C_ROT] * f_am1 + C[I_C_AM2] * f_am2)
    d_tr = (xcp - x0) * C[I_C_TR]
    f_t = drag + fn * cv
    f_z = lift + fn * sv
    a_t = C[I_R_TR] * drag + rn * cv
    a_z = C[I_R_TR] * lift + rn * sv
    b_t = d_tr * drag + dn * cv
    b_z = d_tr * lift + dn * sv
    g = sv * b_z + cv * b_t
    Fx = f_t * cp
    Fy = -side * f_t * sp
    Fz = f_z
    # e_r x A + e_c x B in body components (e_r = (sp, s cp, 0), e_t = (cp, -s sp, 0)).
    Tx = side * (a_z * cp - g * sp) + (hy * Fz - hz * Fy)
    Ty = -(g * cp + a_z * sp) + (hz * Fx - hx * Fz)
    Tz = -side * a_t + (hx * Fy - hy * Fx)
    return Fx, Fy, Fz, Tx, Ty, Tz


def wing_loads(
    side: float,
    q: NDArray,
    qd_rad_s: NDArray,
    qdd_rad_s2: NDArray,
    hinge_m: NDArray,
    aero: AeroParams,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Vectorised front end of :func:`wing_load` for analysis and tests.

    ``q``, ``qd_rad_s``, ``qdd_rad_s2`` shape (m, 2) as (phi, varphi); returns force [N] and torque
    [N m], each shape (m, 3).
    """
    C = planform_constants(aero)
    q, qd, qdd = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (q, qd_rad_s, qdd_rad_s2))
    out = np.array(
        [
            wing_load(side, *q[i], *qd[i], *qdd[i], *np.asarray(hinge_m, dtype=float), C)
            for i in range(q.shape[0])
        ]
    )
    return out[:, :3], out[:, 3:]
