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


def _beta(a: float, b: float) -> float:
    """The Beta function B(a, b) = Gamma(a) Gamma(b) / Gamma(a + b), a, b > 0."""
    return math.exp(math.lgamma(a) + math.lgamma(b) - math.lgamma(a + b))


def span_integral(aero: AeroParams, k: int, m: int) -> float:
    """``int_0^R c(r)^k r^m dr`` [m^(k+m+1)], in closed form: with x = r/R and
    c = c_mean x^(p-1) (1-x)^(q-1) / B(p, q), the integral is a Beta function,
    ``int_0^1 x^(m + k(p-1)) (1-x)^(k(q-1)) dx = B(m + k(p-1) + 1, k(q-1) + 1)`` (it was
    scipy's algebraic-weight quadrature of the same integral: importing scipy.integrate took
    0.4-0.6 s of CPU at every plant's start, issue 12)."""
    p, q = beta_shape(aero.r1, aero.r2)
    R = aero.wing_length_m
    val = _beta(m + k * (p - 1.0) + 1.0, k * (q - 1.0) + 1.0)
    return (aero.mean_chord_m / _beta(p, q)) ** k * R ** (m + 1) * val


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


# --- 6-DOF: the blade element with the body's motion in the wing velocity -----------------------
#
# In free flight (``flight.dof = '6dof'``) each blade element at span r moves through the air with
#
#     U(r) = v_b + w x (h + r e_r) + r phi' e_t        (body frame; v_b = R^T (v - wind))
#
# so the loads no longer separate into planform moments: the span integrals are quadratures over
# strips. Only U's components in the section plane (e_t, e_z) count (spanwise flow is neglected,
# as in every quasi-steady blade-element model). With the chord c = (sin varphi, -cos varphi) in
# (t, z) the angle of attack is alpha = atan2(|c x U|, |c . U|) (= |pi/2 - |varphi|| at
# U = r phi' e_t), the drag -1/2 rho C_D c |U| U, the lift -sign((c . U)(c x U)) 1/2 rho C_L c |U|
# (-U_z, U_t) (perpendicular to U, on the side of the flat plate's normal force component), the
# rotational force -C_rot rho |U| varphi' c^2 along e_n; all at the centre of pressure of the
# element's own alpha. Added mass is the wing's own acceleration as in the attitude model (the
# body's acceleration, ~g against phi'' r ~ 1e4 m/s^2, is neglected).
#
# Quadrature: K Gauss-Jacobi nodes for the weight c(r) (exact for polynomials of degree 2K - 1
# times c), and on the same nodes the interpolatory weights for c^2 and c^3 (exact to degree
# K - 1). At zero body velocity the integrands are polynomials of degree <= 3 (c weight) and <= 2
# (c^2, c^3 weights), so K >= 3 reproduces :func:`wing_load` to rounding.


def _gauss_jacobi_unit(k: int, a: float, b: float) -> tuple[NDArray, NDArray]:
    """Nodes and weights on [0, 1] for the weight x^a (1 - x)^b (a, b > -1, a + b != -1).

    Golub-Welsch: the nodes are the eigenvalues of the Jacobi matrix of the monic Jacobi
    polynomials for (1 - t)^b (1 + t)^a on [-1, 1], the weights mu0 v_0^2 from its eigenvectors
    (mu0 = int of the weight = 2^(a+b+1) B(a+1, b+1)); x = (1 + t) / 2. As scipy.special's
    roots_jacobi (to ~1e-15 for the few nodes used here), without importing scipy.special
    (0.3 s of CPU at every plant's start, issue 12).
    """
    n = np.arange(k, dtype=float)
    s = 2.0 * n + a + b  # alpha = b, beta = a in the usual (1 - t)^alpha (1 + t)^beta
    with np.errstate(invalid='ignore', divide='ignore'):
        diag = np.where(n == 0, (a - b) / (a + b + 2.0), (a * a - b * b) / (s * (s + 2.0)))
    m = n[1:]
    sm = s[1:]
    off = np.sqrt(4.0 * m * (m + a) * (m + b) * (m + a + b) / (sm**2 * (sm + 1.0) * (sm - 1.0)))
    t, v = np.linalg.eigh(np.diag(diag) + np.diag(off, 1) + np.diag(off, -1))
    mu0 = 2.0 ** (a + b + 1.0) * _beta(a + 1.0, b + 1.0)
    return 0.5 * (1.0 + t), mu0 * v[0] ** 2 * 2.0 ** (-(a + b + 1.0))


def strip_quadrature(aero: AeroParams, k: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Blade strips of one wing: nodes r_j [m] (k,) and weights (3, k) such that
    ``sum_j W[m - 1, j] f(r_j) ~ int_0^R c(r)^m f(r) dr`` for m = 1, 2, 3.

    Row 0: Gauss-Jacobi for c(r); rows 1, 2: interpolatory weights for c^2, c^3 on those nodes.
    """
    p, q = beta_shape(aero.r1, aero.r2)
    R = aero.wing_length_m
    scale = aero.mean_chord_m * math.gamma(p + q) / (math.gamma(p) * math.gamma(q))
    x, w1 = _gauss_jacobi_unit(k, p - 1.0, q - 1.0)
    W = np.empty((3, k))
    W[0] = scale * R * w1
    for m in (2, 3):
        # Exact for the powers x^j, j in `powers` (k of them): interpolatory (0..k-1), except
        # that two strips take the powers the loads at rest need (c^2: x, x^2; c^3: x, 1).
        y, wy = _gauss_jacobi_unit(k + 2, m * (p - 1.0), m * (q - 1.0))
        if k >= 3:  # Lagrange basis of the nodes at the points y (stable for many nodes)
            lag = np.ones((k, y.size))
            for j in range(k):
                for i in range(k):
                    if i != j:
                        lag[j] *= (y - x[i]) / (x[j] - x[i])
            W[m - 1] = scale**m * R * (lag @ wy)
        else:
            powers = (1, 2) if m == 2 else (0, 1)
            moments = np.array([wy @ y**j for j in powers])
            W[m - 1] = scale**m * R * np.linalg.solve(np.array([x**j for j in powers]), moments)
    return R * x, W


# The 6-DOF element's sines and cosines as polynomials (Chebyshev interpolants in the power
# basis, built here at import from the one definition of each function): libm's sin costs about
# 25 ns on this machine, and the element needs C_L and C_D per strip. Each fit is checked on a
# dense grid to a few units of rounding (POLY_TOL) relative to its scale; they are evaluated in
# four interleaved Horner chains (in u^4), so the latency is a quarter of one chain's. The
# angle of attack likewise (libm's atan2: 35 ns): see :func:`angle_of_attack`.
#: Largest relative error of the polynomial fits [-] (a few ulps).
POLY_TOL = 1e-14
#: |x| up to which _sincos uses its polynomials [rad] (wing angles; larger ones take libm).
SINCOS_RANGE_RAD = 2.0


def _power_fit(f, lo: float, hi: float, deg: int) -> NDArray[np.float64]:
    """Coefficients (4, m) of the degree-`deg` Chebyshev interpolant of f on [lo, hi] in the
    variable u = (x - mid) / half, checked against f to POLY_TOL: row i holds the coefficients
    of u^i, u^(i + 4), ... (highest first) for :func:`_horner`."""
    from numpy.polynomial import chebyshev

    def g(u):
        return f(0.5 * (hi + lo) + 0.5 * (hi - lo) * u)

    c = chebyshev.cheb2poly(chebyshev.chebinterpolate(g, deg))
    u = np.linspace(-1.0, 1.0, 20001)
    ref = g(u)
    err = np.max(np.abs(np.polyval(c[::-1], u) - ref)) / np.max(np.abs(ref))
    if not err < POLY_TOL:
        raise RuntimeError(f'polynomial fit error {err:.3g} above {POLY_TOL}')
    m = (c.size + 3) // 4  # chain i holds the powers i, i + 4, ... (highest first)
    four = np.zeros(4 * m)
    four[:c.size] = c
    return np.ascontiguousarray(four.reshape(m, 4).T[:, ::-1])


def _sinc_sqrt(w):
    r = np.sqrt(w)
    return np.where(w > 0.0, np.sin(r) / np.where(r > 0.0, r, 1.0), 1.0)


#: alpha in [0, pi/2] -> u = (alpha - pi/4) / (pi/4) for the C_L and C_D polynomials.
_ALPHA_MID = 0.25 * math.pi
_ALPHA_INV_HALF = 4.0 / math.pi
#: Degree of the C_L and C_D polynomials (16 misses POLY_TOL for C_D).
COEFFICIENT_DEGREE = 18
_CL_POLY = _power_fit(lambda a: CL0 + CL1 * np.sin(CL_K * a - CL_PHASE_RAD), 0.0, math.pi / 2,
                      COEFFICIENT_DEGREE)
_CD_POLY = _power_fit(lambda a: CD0 - CD1 * np.cos(CD_K * a - CD_PHASE_RAD), 0.0, math.pi / 2,
                      COEFFICIENT_DEGREE)
#: sin x = x S(x^2), cos x = C(x^2) for |x| <= SINCOS_RANGE_RAD; in u of w = x^2.
_SC_W_HALF = 0.5 * SINCOS_RANGE_RAD**2
_SIN_POLY = _power_fit(_sinc_sqrt, 0.0, SINCOS_RANGE_RAD**2, 12)
_COS_POLY = _power_fit(lambda w: np.cos(np.sqrt(w)), 0.0, SINCOS_RANGE_RAD**2, 12)


def _atanc_sqrt(w):
    r = np.sqrt(w)
    return np.where(w > 0.0, np.arctan(r) / np.where(r > 0.0, r, 1.0), 1.0)


#: atan t = t P(t^2) for |t| <= 1; P in u = 2 t^2 - 1 (its singularity at t^2 = -1 allows
#: degree 18 for rounding accuracy).
_ATAN_POLY = _power_fit(_atanc_sqrt, 0.0, 1.0, 18)


@nb.njit(cache=True, inline='always', fastmath=FASTMATH)
def _horner(c, u):
    """The polynomial of :func:`_power_fit`'s coefficients c (4, m) at u."""
    u2 = u * u
    u4 = u2 * u2
    p0, p1, p2, p3 = c[0, 0], c[1, 0], c[2, 0], c[3, 0]
    for i in range(1, c.shape[1]):
        p0 = p0 * u4 + c[0, i]
        p1 = p1 * u4 + c[1, i]
        p2 = p2 * u4 + c[2, i]
        p3 = p3 * u4 + c[3, i]
    return (p0 + u * p1) + u2 * (p2 + u * p3)


@nb.njit(cache=True, inline='always', fastmath=FASTMATH)
def _sincos(x):
    """(sin x, cos x), by polynomials for |x| <= SINCOS_RANGE_RAD."""
    if abs(x) > SINCOS_RANGE_RAD:
        return math.sin(x), math.cos(x)
    u = (x * x - _SC_W_HALF) / _SC_W_HALF
    return x * _horner(_SIN_POLY, u), _horner(_COS_POLY, u)


@nb.njit(cache=True, inline='always', fastmath=FASTMATH)
def angle_of_attack(y, x):
    """atan2(y, x) in [0, pi/2] for y, x >= 0 (0 at 0, 0): pi/4 + atan((y - x) / (y + x)), one
    division, one polynomial, no branch."""
    d = y + x
    t = (y - x) / (d if d > 0.0 else 1.0)
    a = 0.25 * math.pi + t * _horner(_ATAN_POLY, 2.0 * t * t - 1.0)
    return a if d > 0.0 else 0.0


@nb.njit(cache=True, fastmath=FASTMATH)
def wing_load_6dof(
    side, phi, vphi, dphi, dvphi, ddphi, ddvphi, hx, hy, hz, vx, vy, vz, wx, wy, wz, C, SR, SW,
):  # fmt: skip
    """Aerodynamic force and torque of one wing on the body with the body's motion, body frame.

    As :func:`wing_load`, plus (vx, vy, vz) the CoM's velocity relative to the air [m/s] and
    (wx, wy, wz) the body rate [rad/s], both body frame; SR (K,) strip spans [m] and SW (3, K)
    weights from :func:`strip_quadrature`. Returns (Fx, Fy, Fz, Tx, Ty, Tz) [N, N m].
    The sines, cosines and force coefficients are the polynomials above (equal to libm's and
    the Dickinson fits to a few ulps).
    """
    sp, cp = _sincos(phi)
    sv, cv = _sincos(vphi)
    rho = C[I_RHO]
    x0 = C[I_X0]
    # U(r) in the section plane, linear in r: (a_t + r b_t, a_z + r b_z), using
    # (w x e_r) . e_t = -s w_z and (w x e_r) . e_z = s (w . e_t).
    ox = vx + (wy * hz - wz * hy)
    oy = vy + (wz * hx - wx * hz)
    oz = vz + (wx * hy - wy * hx)
    u_a_t = ox * cp - side * oy * sp
    u_a_z = oz
    u_b_t = dphi - side * wz
    u_b_z = side * (wx * cp - side * wy * sp)
    k_tr = 0.5 * rho if C[I_SW_TR] != 0.0 else 0.0
    k_rot = -C[I_C_ROTCOEF] * rho * dvphi if C[I_SW_ROT] != 0.0 else 0.0
    ft_t = ft_z = at_t = at_z = bt_t = bt_z = 0.0  # translational: force, span and chord moments
    fr = ar = br = 0.0  # rotational (along e_n)
    for j in range(SR.shape[0]):
        r = SR[j]
        ut = u_a_t + r * u_b_t
        uz = u_a_z + r * u_b_z
        us = math.sqrt(ut * ut + uz * uz)
        dot = sv * ut - cv * uz
        crs = sv * uz + cv * ut
        alpha = angle_of_attack(abs(crs), abs(dot))
        dcp = CP_SLOPE * alpha / math.pi + CP_OFFSET - x0  # centre of pressure from the axis
        ua = (alpha - _ALPHA_MID) * _ALPHA_INV_HALF
        cl = _horner(_CL_POLY, ua)
        cd = _horner(_CD_POLY, ua)
        pr = dot * crs
        sl = cl * ((1.0 if pr < 0.0 else 0.0) - (1.0 if pr > 0.0 else 0.0))  # -cl sign(pr)
        e_t = k_tr * us * (-cd * ut - sl * uz)
        e_z = k_tr * us * (-cd * uz + sl * ut)
        w1 = SW[0, j]
        w2 = SW[1, j]
        ft_t += w1 * e_t
        ft_z += w1 * e_z
        at_t += w1 * r * e_t
        at_z += w1 * r * e_z
        bt_t += w2 * dcp * e_t
        bt_z += w2 * dcp * e_z
        e_n = k_rot * us
        fr += w2 * e_n
        ar += w2 * r * e_n
        br += SW[2, j] * dcp * e_n
    f_am1 = f_am2 = 0.0
    if C[I_SW_AM] != 0.0:
        k = -0.25 * math.pi * rho
        f_am1 = k * (ddphi * cv - dphi * dvphi * sv) * C[I_K_ROT]
        f_am2 = k * (0.5 - x0) * ddvphi * C[I_K_AM2]
    fn = fr + f_am1 + f_am2
    rn = ar + C[I_R_ROT] * f_am1 + C[I_R_AM2] * f_am2
    dn = br + (0.5 - x0) * (C[I_C_ROT] * f_am1 + C[I_C_AM2] * f_am2)
    f_t = ft_t + fn * cv
    f_z = ft_z + fn * sv
    a_t = at_t + rn * cv
    a_z = at_z + rn * sv
    b_t = bt_t + dn * cv
    b_z = bt_z + dn * sv
    g = sv * b_z + cv * b_t
    Fx = f_t * cp
    Fy = -side * f_t * sp
    Fz = f_z
    Tx = side * (a_z * cp - g * sp) + (hy * Fz - hz * Fy)
    Ty = -(g * cp + a_z * sp) + (hz * Fx - hx * Fz)
    Tz = -side * a_t + (hx * Fy - hy * Fx)
    return Fx, Fy, Fz, Tx, Ty, Tz
