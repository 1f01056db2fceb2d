"""Rotation helpers on SO(3).

Conventions (docs/architecture.md): ``R`` maps body coordinates to fixed coordinates,
``v_A = R v_B``; kinematics ``dR/dt = R [w]x`` with ``[w]x`` the usual cross-product matrix (the
paper's Eq. 1 prints its transpose, which is not consistent with ``R`` in SO(3) mapping body to
fixed
coordinates). Euler angles are intrinsic Z-Y-X: ``R = Rz(yaw) Ry(pitch) Rx(roll)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import MfiCommonError


class AngleError(MfiCommonError):
    """An angle that is not a finite number [rad]."""


class RotationShapeError(MfiCommonError):
    """An array that is not a stack of 3x3 rotation matrices of the shape asked for."""


def hat(w: ArrayLike) -> NDArray[np.float64]:
    """Cross-product matrix ``[w]x`` with ``hat(w) @ v == cross(w, v)``.

    Parameters
    ----------
    w : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    w = np.asarray(w, dtype=float)
    out = np.zeros((*w.shape[:-1], 3, 3))
    out[..., 0, 1] = -w[..., 2]
    out[..., 0, 2] = w[..., 1]
    out[..., 1, 0] = w[..., 2]
    out[..., 1, 2] = -w[..., 0]
    out[..., 2, 0] = -w[..., 1]
    out[..., 2, 1] = w[..., 0]
    return out


def vee(W: ArrayLike) -> NDArray[np.float64]:
    """Inverse of :func:`hat` (uses the skew part of ``W``), shape (..., 3, 3) -> (..., 3)."""
    W = np.asarray(W, dtype=float)
    return 0.5 * np.stack(
        [W[..., 2, 1] - W[..., 1, 2], W[..., 0, 2] - W[..., 2, 0], W[..., 1, 0] - W[..., 0, 1]],
        axis=-1,
    )


def expm_so3(w: ArrayLike) -> NDArray[np.float64]:
    """Rodrigues' formula ``exp([w]x)``, shape (..., 3) -> (..., 3, 3)."""
    w = np.asarray(w, dtype=float)
    th = np.linalg.norm(w, axis=-1)[..., None, None]
    K = hat(w)
    small = th < 1e-8
    safe = np.where(small, 1.0, th)
    a = np.where(small, 1.0 - th**2 / 6.0, np.sin(safe) / safe)
    b = np.where(small, 0.5 - th**2 / 24.0, (1.0 - np.cos(safe)) / safe**2)
    return np.eye(3) + a * K + b * (K @ K)


#: Below this angle [rad] log_so3 uses the series of theta / (2 sin theta) ...
_LOG_SMALL_RAD = 1e-6
#: ... and within this of pi the axis from the symmetric part (the skew part vanishes at pi).
_LOG_NEAR_PI_RAD = 1e-3


def log_so3(R: ArrayLike) -> NDArray[np.float64]:
    """Rotation vector ``w`` with ``expm_so3(w) == R`` and ``|w| <= pi``, shape (..., 3, 3) ->
    (..., 3) (the inverse of :func:`expm_so3`; at exactly pi the sign of the axis is arbitrary)."""
    R = np.asarray(R, dtype=float)
    cos_th = np.clip((np.trace(R, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    th = np.arccos(cos_th)
    v = vee(R)  # sin(theta) * axis
    sin_th = np.sin(th)
    small = th < _LOG_SMALL_RAD
    scale = np.where(small, 0.5 + th**2 / 12.0, th / (2.0 * np.where(small, 1.0, sin_th)))
    w = 2.0 * scale[..., None] * v
    near_pi = th > np.pi - _LOG_NEAR_PI_RAD
    if np.any(near_pi):  # axis from sym(R) = cos(theta) I + (1 - cos(theta)) n n^T, sign from v
        Rn, c = R[near_pi], cos_th[near_pi][:, None, None]
        S = ((Rn + np.swapaxes(Rn, -1, -2)) / 2.0 - c * np.eye(3)) / (1.0 - c)
        col = np.argmax(np.diagonal(S, axis1=-2, axis2=-1), axis=-1)
        n = np.take_along_axis(S, col[:, None, None], axis=-1)[..., 0]
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        sign = np.where(np.sum(n * v[near_pi], axis=-1) < 0.0, -1.0, 1.0)
        w[near_pi] = (sign * th[near_pi])[:, None] * n
    return w


def rot_x(a: float) -> NDArray[np.float64]:
    """Rotation about x by ``a`` [rad]."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> NDArray[np.float64]:
    """Rotation about y by ``a`` [rad]."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> NDArray[np.float64]:
    """Rotation about z by ``a`` [rad]."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def matrix_from_euler(roll: float, pitch: float, yaw: float) -> NDArray[np.float64]:
    """``R = Rz(yaw) Ry(pitch) Rx(roll)`` (intrinsic Z-Y-X), angles in rad, shape (3, 3)."""
    for name, v in (('roll', roll), ('pitch', pitch), ('yaw', yaw)):
        if not np.isfinite(v):
            raise AngleError(f'{name} must be a finite angle in rad, got {v!r}')
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def euler_from_matrix(R: ArrayLike) -> NDArray[np.float64]:
    """Intrinsic Z-Y-X Euler angles ``(roll, pitch, yaw)`` [rad] of ``R``, shape (..., 3, 3) ->
    (..., 3).

    roll = atan2(r32, r33), pitch = -asin(r31), yaw = atan2(r21, r11); pitch in [-pi/2, pi/2].
    """
    R = np.asarray(R, dtype=float)
    roll = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    pitch = -np.arcsin(np.clip(R[..., 2, 0], -1.0, 1.0))
    yaw = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    return np.stack([roll, pitch, yaw], axis=-1)


def wrap_angle(a: ArrayLike) -> NDArray[np.float64] | float:
    """Angles [rad] wrapped to (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(a, dtype=float), 2.0 * np.pi)


def mean_euler_angles(R_samples: ArrayLike) -> NDArray[np.float64]:
    """Wingbeat-mean Euler angles (roll, pitch, yaw) [rad] of samples R (..., n, 3, 3).

    The Z-Y-X angles of every sample are unwrapped along the samples (so a yaw passing +-pi does
    not average to 0), averaged, and the mean is wrapped to (-pi, pi]. The plant kernel computes
    the same mean on the fly (``WingbeatResult.mean_euler_rad``; a test holds them equal). Near
    pitch = +-90 deg the Euler angles are singular and so is their mean.
    """
    R = np.asarray(R_samples, dtype=float)
    if R.ndim < 3 or R.shape[-2:] != (3, 3):
        raise RotationShapeError(f'R_samples must have shape (..., n, 3, 3), got {R.shape}')
    e = np.unwrap(euler_from_matrix(R), axis=-2)
    return wrap_angle(e.mean(axis=-2))


def orthonormality_error(R: ArrayLike) -> float:
    """Largest absolute entry of ``R^T R - I`` over all leading axes."""
    R = np.asarray(R, dtype=float)
    E = np.swapaxes(R, -1, -2) @ R - np.eye(3)
    return float(np.max(np.abs(E)))
