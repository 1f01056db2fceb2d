"""Position references of the position controller (ROS-free): a point, a step, a circle.

A :class:`Trajectory` gives, at sim time t [s] from the start of the flight (wingbeat 0 starts at
t = 0), the reference CoM position [m], velocity [m/s] and acceleration [m/s^2] in the fixed frame
(REP 103: x north, y west, z up) and the heading (Z-Y-X yaw) [rad]. Closed forms:

* ``point``: p(t) = p0, v = a = 0;
* ``step``: p(t) = p0 for t < t_step, p0 + delta afterwards (v = a = 0: a setpoint step, the
  controller's own dynamics shape the response);
* ``circle``: a horizontal circle of radius r about the centre c = p0 - (r, 0, 0) at speed s,
  starting at p0 (angle 0, moving towards +y at positive speed) after ``start_s``:
  theta(t) = s (t - t0) / r, p = c + r (cos theta, sin theta, 0),
  v = s (-sin theta, cos theta, 0), a = -(s^2 / r) (cos theta, sin theta, 0). Before t0 it holds
  p0. The speed ramps from zero over ``ramp_s`` (theta = s tau^2 / (2 r ramp) during the ramp,
  tau = t - t0) so the reference acceleration is bounded at the start.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .errors import ControlConfigError

__all__ = ['TRAJECTORY_KINDS', 'Reference', 'Trajectory']

TRAJECTORY_KINDS = ('point', 'step', 'circle')


@dataclass(frozen=True)
class Reference:
    """One reference sample: position [m], velocity [m/s], acceleration [m/s^2] (fixed frame),
    yaw [rad]."""

    position_m: np.ndarray
    velocity_m_s: np.ndarray
    acceleration_m_s2: np.ndarray
    yaw_rad: float


def _vec3(value: Sequence[float], name: str) -> np.ndarray:
    v = np.asarray(value, dtype=float).reshape(-1)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ControlConfigError(f'{name}: expected 3 finite values [m], found {value!r}')
    return v


@dataclass(frozen=True)
class Trajectory:
    """A reference (see the module docstring).

    Parameters
    ----------
    kind : 'point' | 'step' | 'circle'
    position_m : p0, the start / hold point [m, fixed frame]
    yaw_rad : heading held [rad]
    step_m : step: delta [m, fixed frame]
    start_s : step: t_step; circle: t0 [s, sim time]
    radius_m : circle radius r [m] (> 0)
    speed_m_s : circle speed s [m/s] (sign: direction of travel)
    ramp_s : circle: time over which the speed rises linearly from 0 to s [s] (>= 0)
    """

    kind: str = 'point'
    position_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw_rad: float = 0.0
    step_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    start_s: float = 0.0
    radius_m: float = 0.1
    speed_m_s: float = 0.25
    ramp_s: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in TRAJECTORY_KINDS:
            raise ControlConfigError(f'kind: {self.kind!r}; allowed: {TRAJECTORY_KINDS}')
        _vec3(self.position_m, 'position_m')
        _vec3(self.step_m, 'step_m')
        for key in ('yaw_rad', 'start_s', 'speed_m_s'):
            if not np.isfinite(getattr(self, key)):
                raise ControlConfigError(f'{key}: must be finite, found {getattr(self, key)!r}')
        if not (np.isfinite(self.radius_m) and self.radius_m > 0.0):
            raise ControlConfigError(f'radius_m: must be > 0, found {self.radius_m!r}')
        if not (np.isfinite(self.ramp_s) and self.ramp_s >= 0.0):
            raise ControlConfigError(f'ramp_s: must be >= 0, found {self.ramp_s!r}')

    def at(self, t_s: float) -> Reference:
        """The reference at sim time ``t_s`` [s]."""
        p0 = np.asarray(self.position_m, dtype=float)
        zero = np.zeros(3)
        if self.kind == 'point' or (self.kind == 'step' and t_s < self.start_s):
            return Reference(p0.copy(), zero, zero.copy(), float(self.yaw_rad))
        if self.kind == 'step':
            return Reference(p0 + np.asarray(self.step_m, float), zero, zero.copy(),
                             float(self.yaw_rad))
        return self._circle(p0, t_s - self.start_s)

    def _circle(self, p0: np.ndarray, tau: float) -> Reference:
        r, s, ramp = float(self.radius_m), float(self.speed_m_s), float(self.ramp_s)
        centre = p0 - np.array([r, 0.0, 0.0])
        if tau <= 0.0:
            return Reference(p0.copy(), np.zeros(3), np.zeros(3), float(self.yaw_rad))
        if tau < ramp:  # speed s tau / ramp: theta = s tau^2 / (2 r ramp)
            speed, dspeed = s * tau / ramp, s / ramp
            theta = s * tau * tau / (2.0 * r * ramp)
        else:
            speed, dspeed = s, 0.0
            theta = s * (tau - ramp / 2.0) / r
        c, sn = np.cos(theta), np.sin(theta)
        pos = centre + r * np.array([c, sn, 0.0])
        tangent = np.array([-sn, c, 0.0])
        normal = -np.array([c, sn, 0.0])
        vel = speed * tangent
        acc = dspeed * tangent + (speed * speed / r) * normal
        return Reference(pos, vel, acc, float(self.yaw_rad))

    def sample(self, t_s: Sequence[float] | np.ndarray) -> np.ndarray:
        """(K, 3) reference positions at the times ``t_s`` [m]."""
        return np.array([self.at(float(t)).position_m for t in np.asarray(t_s, float)])
