"""Wing kinematics of Eq. 11 (paper, Sec. V) and their time derivatives.

Per wing the motion is written in the wingbeat phase ``theta = w t`` (``w = 2 pi f``), ``t``
measured
from the start of the current wingbeat::

    g(theta)  = 3/10 sin(theta/2) - 1/10 sin(3 theta/2)
    phi_l     = A_s (cos theta + gamma/2 g),   phi_r = A_s (cos theta - gamma/2 g)
    varphi_w  = A_r (sin theta + alpha_w g)    (w in {l, r})

with ``A_s = pi/3`` (stroke) and ``A_r = pi/4`` (rotation). g, g' and g'' vanish at theta = 0 and
theta = 2 pi, so position, rate and acceleration (hence the inverse-dynamics thorax inputs) are
continuous across wingbeats whatever (gamma, alpha_l, alpha_r) do between wingbeats, as long as the
frequency is unchanged (the rates scale with w, so a frequency change makes the inputs jump).

Both wings use the same sign conventions (mirror symmetric): stroke phi > 0 sweeps the wing forward
(towards body +x), rotation varphi = 0 holds the chord vertical (leading edge up); see
docs/plant.md.
Wing index 0 is the left wing, 1 the right wing; angle index 0 is phi, 1 is varphi.

The motion is linear in the phase basis (cos, sin, g, g', g'') and in (1, gamma, alpha_l,
alpha_r): :func:`motion_tensor` holds that linear map, written once, and everything evaluates it:
:func:`desired_motion` (thorax calibration, tests), :func:`desired_angles` (the plant node's
telemetry) and the plant kernel's feed-forward inputs (mfi_sim.plant, which takes the tensor as a
plain array).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

# Eq. 11 coefficients of g(theta) [dimensionless; paper, Sec. V].
G_HALF = 0.3
G_THREE_HALF = 0.1
#: Eq. 11 amplitudes [rad] (paper, Sec. V): stroke A_s = pi/3, rotation A_r = pi/4.
STROKE_AMPLITUDE_RAD = np.pi / 3.0
ROTATION_AMPLITUDE_RAD = np.pi / 4.0

#: Columns of the phase basis of :func:`g_basis`.
COS, SIN, G, DG, DDG = range(5)
N_BASIS = 5
#: Eq. 11 is linear in the terms p = (1, gamma, alpha_l, alpha_r) (:func:`command_terms`).
N_TERMS = 4
#: Orders of the motion: angle, first and second derivative.
N_ORDERS = 3


def g_basis(theta: ArrayLike) -> NDArray[np.float64]:
    """Phase basis ``(cos, sin, g, dg/dtheta, d2g/dtheta2)`` at ``theta`` [rad].

    Returns
    -------
    ndarray, shape (..., 5)
    """
    th = np.asarray(theta, dtype=float)
    h, t3 = 0.5 * th, 1.5 * th
    g = G_HALF * np.sin(h) - G_THREE_HALF * np.sin(t3)
    dg = 0.5 * G_HALF * np.cos(h) - 1.5 * G_THREE_HALF * np.cos(t3)
    ddg = -0.25 * G_HALF * np.sin(h) + 2.25 * G_THREE_HALF * np.sin(t3)
    return np.stack([np.cos(th), np.sin(th), g, dg, ddg], axis=-1)


@lru_cache(maxsize=8)
def motion_tensor(
    stroke_amplitude_rad: float = STROKE_AMPLITUDE_RAD,
    rotation_amplitude_rad: float = ROTATION_AMPLITUDE_RAD,
) -> NDArray[np.float64]:
    """Eq. 11 and its phase derivatives as one linear map: the single definition of the motion.

    ``E[j, w, k, a, m]`` is the coefficient of basis column m (:func:`g_basis`) in
    ``d^k/dtheta^k`` of angle a (0 phi, 1 varphi) of wing w (0 left, 1 right), per unit of term j
    of ``p = (1, gamma, alpha_l, alpha_r)``. Time derivatives are ``omega^k`` times the phase
    ones (theta = omega t). Shape (4, 2, 3, 2, 5), read-only (cached per amplitude pair).
    """
    E = np.zeros((N_TERMS, 2, N_ORDERS, 2, N_BASIS))
    for wing, side in ((0, 1.0), (1, -1.0)):
        # phi_w = A_s (cos + side gamma/2 g), varphi_w = A_r (sin + alpha_w g)
        E[0, wing, 0, 0, COS] = stroke_amplitude_rad
        E[1, wing, 0, 0, G] = 0.5 * side * stroke_amplitude_rad
        E[0, wing, 0, 1, SIN] = rotation_amplitude_rad
        E[2 + wing, wing, 0, 1, G] = rotation_amplitude_rad
    # d/dtheta of the basis: cos -> -sin, sin -> cos, g -> g', g' -> g'' (g'' never differentiated:
    # the angles hold no g' or g'' term).
    for k in range(1, N_ORDERS):
        prev = E[:, :, k - 1]
        E[:, :, k, :, SIN] -= prev[..., COS]
        E[:, :, k, :, COS] += prev[..., SIN]
        E[:, :, k, :, DG] += prev[..., G]
        E[:, :, k, :, DDG] += prev[..., DG]
    E.setflags(write=False)
    return E


def command_terms(gamma: float, alpha_l: float, alpha_r: float) -> NDArray[np.float64]:
    """The terms ``p = (1, gamma, alpha_l, alpha_r)`` that :func:`motion_tensor` is linear in."""
    return np.array([1.0, gamma, alpha_l, alpha_r])


def desired_angles(
    basis: NDArray[np.float64], params: tuple[float, float, float],
    stroke_amplitude_rad: float = STROKE_AMPLITUDE_RAD,
    rotation_amplitude_rad: float = ROTATION_AMPLITUDE_RAD,
) -> NDArray[np.float64]:
    """Eq. 11 angles on a precomputed :func:`g_basis` (m, 5) for ``params`` (gamma, alpha_l,
    alpha_r).

    Returns ``q`` (m, 2, 2) ``[sample, wing, (phi, varphi)]`` [rad]; the plant node calls it every
    wingbeat on a basis it computed once.
    """
    E = motion_tensor(float(stroke_amplitude_rad), float(rotation_amplitude_rad))
    C = np.tensordot(command_terms(*params), E[:, :, 0], axes=1)  # (wing, angle, basis)
    return (basis @ C.reshape(-1, N_BASIS).T).reshape(-1, 2, 2)


def desired_motion(
    theta: ArrayLike,
    omega: float,
    gamma: float,
    alpha_l: float,
    alpha_r: float,
    stroke_amplitude_rad: float = STROKE_AMPLITUDE_RAD,
    rotation_amplitude_rad: float = ROTATION_AMPLITUDE_RAD,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Eq. 11 angles and their time derivatives (from :func:`motion_tensor`).

    Parameters
    ----------
    theta : array_like, shape (m,)
        Wingbeat phase ``w t`` [rad].
    omega : float
        Angular wingbeat frequency ``w`` [rad per time unit]; derivatives come out per that unit.
    gamma, alpha_l, alpha_r : float
        Kinematic parameters of Eq. 11 [dimensionless].

    Returns
    -------
    q, qd, qdd : ndarray, shape (m, 2, 2)
        ``[sample, wing (0 left, 1 right), angle (phi, varphi)]`` in rad, rad/unit, rad/unit^2.
    """
    b = g_basis(np.atleast_1d(theta))
    E = motion_tensor(float(stroke_amplitude_rad), float(rotation_amplitude_rad))
    C = np.tensordot(command_terms(gamma, alpha_l, alpha_r), E, axes=1)  # (wing, k, angle, basis)
    out = np.einsum('mb,wkab->kmwa', b, C)
    return out[0], omega * out[1], omega**2 * out[2]


def corner_parameters() -> NDArray[np.float64]:
    """All eight corners ``(gamma, alpha_l, alpha_r)`` in {-1, 1}^3, shape (8, 3)."""
    s = np.array([-1.0, 1.0])
    return np.array(np.meshgrid(s, s, s, indexing='ij')).reshape(3, -1).T
