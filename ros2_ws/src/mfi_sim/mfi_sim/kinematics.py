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
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

# Eq. 11 coefficients of g(theta) [dimensionless; paper, Sec. V].
G_HALF = 0.3
G_THREE_HALF = 0.1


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


def wing_coefficients(
    gamma: ArrayLike, alpha_l: ArrayLike, alpha_r: ArrayLike
) -> NDArray[np.float64]:
    """g-term coefficients per wing ``[[gamma/2, alpha_l], [-gamma/2, alpha_r]]``, shape (..., 2,
    2)."""
    ga = np.asarray(gamma, dtype=float)
    al = np.asarray(alpha_l, dtype=float)
    ar = np.asarray(alpha_r, dtype=float)
    ga, al, ar = np.broadcast_arrays(ga, al, ar)
    out = np.empty((*ga.shape, 2, 2))
    out[..., 0, 0] = 0.5 * ga
    out[..., 0, 1] = al
    out[..., 1, 0] = -0.5 * ga
    out[..., 1, 1] = ar
    return out


def desired_angles(
    basis: NDArray[np.float64], coefficients: NDArray[np.float64],
    stroke_amplitude_rad: float, rotation_amplitude_rad: float,
) -> NDArray[np.float64]:
    """Eq. 11 angles from a precomputed :func:`g_basis` (m, 5) and :func:`wing_coefficients`.

    Returns ``q`` (m, 2, 2) ``[sample, wing, (phi, varphi)]`` [rad]; the plant node calls it every
    wingbeat on a basis it computed once.
    """
    c, s, g = (basis[:, i, None] for i in range(3))
    q = np.empty((basis.shape[0], 2, 2))
    q[:, :, 0] = stroke_amplitude_rad * (c + coefficients[None, :, 0] * g)
    q[:, :, 1] = rotation_amplitude_rad * (s + coefficients[None, :, 1] * g)
    return q


def desired_motion(
    theta: ArrayLike,
    omega: float,
    gamma: float,
    alpha_l: float,
    alpha_r: float,
    stroke_amplitude_rad: float = np.pi / 3.0,
    rotation_amplitude_rad: float = np.pi / 4.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Eq. 11 angles and their time derivatives.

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
    k = wing_coefficients(gamma, alpha_l, alpha_r)
    c, s, _, dg, ddg = (b[:, i, None] for i in range(5))
    a_s, a_r = stroke_amplitude_rad, rotation_amplitude_rad
    q = desired_angles(b, k, a_s, a_r)
    qd = np.empty_like(q)
    qdd = np.empty_like(q)
    qd[:, :, 0] = omega * a_s * (-s + k[None, :, 0] * dg)
    qdd[:, :, 0] = omega**2 * a_s * (-c + k[None, :, 0] * ddg)
    qd[:, :, 1] = omega * a_r * (c + k[None, :, 1] * dg)
    qdd[:, :, 1] = omega**2 * a_r * (-s + k[None, :, 1] * ddg)
    return q, qd, qdd


def corner_parameters() -> NDArray[np.float64]:
    """All eight corners ``(gamma, alpha_l, alpha_r)`` in {-1, 1}^3, shape (8, 3)."""
    s = np.array([-1.0, 1.0])
    return np.array(np.meshgrid(s, s, s, indexing='ij')).reshape(3, -1).T
