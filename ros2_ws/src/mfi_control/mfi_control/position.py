"""Cascaded position control (ROS-free): an outer LQR, designed on the identified translational
model closed around the identified attitude loop, gives the roll/pitch setpoints of the attitude
LQR (mfi_control.lqr: the inner loop, its u added to the hover trim) and the wingbeat frequency
(the lift input); yaw is held at the reference's.

Law, once per wingbeat k (mocap and sensors of wingbeat k in, command of wingbeat k + 1 out), in
the heading frame (the fixed frame turned by the reference yaw):

    feed-forward: tilt_ff = G^-1 (a_ref,xy - c_xy - D_xy v_ref),
                  df_ff = (a_ref,z - D_z v_ref - C_z,tilt tilt_ff) / b
    e = [i - 0, p - p_ref, v - v_ref, y - (tilt_ff, yaw_ref, 0, 0, 0), df - df_ff]   (16)
    [roll_sp, pitch_sp, ddf] = [tilt_ff, 0] - K e                    (K: 3 x 16, dlqr)
    f = f0 + ((g + b (df + ddf)) / (cos roll_sp cos pitch_sp) - g) / b
    u = clip(u_trim + LQR_att(y, [roll_sp, pitch_sp, yaw_ref, 0, 0, 0]))

G (tilt map), c (offset), D (drag), b (lift slope), f0 (hover frequency), u_trim: the identified
translational model (mfi_control.position_model); i: the integral of p - p_ref; df: the
frequency offset flown in wingbeat k. The tilt setpoint is clipped to ``max_tilt_rad`` (keeping
its direction), f to the usable range and to within ``max_frequency_step_hz`` of wingbeat k's
(the thorax inputs stay continuous at the boundary); an axis whose demand is clipped stops
integrating (anti-windup).

Design (:func:`cascade_model`, :func:`design_cascade`): the 16-state linearisation at hover,
one step per wingbeat at f0: integral, position, velocity per axis, the attitude state under its
own LQR (A - B K_att, the setpoint entering through B K_att), and df with the frequency change
ddf as the input; Q on (integral, position, velocity) per axis, R on (roll_sp, pitch_sp, ddf).
The spectral radius of its closed loop is the stability of the whole cascade on the identified
models (tests/core/test_position_control.py).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from mfi_common.command import saturate
from mfi_common.rotation import wrap_angle

from .errors import ControlConfigError, ControllerInputError, SetpointError
from .lqr import LqrController, design_lqr
from .position_model import GRAVITY_M_S2, TranslationalModel, heading_frame
from .trajectory import Reference, Trajectory

__all__ = [
    'DEFAULT_FREQUENCY_RANGE_HZ',
    'DEFAULT_MAX_TILT_RAD',
    'DEFAULT_Q_HORIZONTAL',
    'DEFAULT_Q_VERTICAL',
    'DEFAULT_R_OUTER',
    'INNER_Q_DIAG',
    'Dither',
    'OuterLoopConfig',
    'PositionCommand',
    'PositionController',
    'PositionFilter',
    'cascade_model',
    'design_cascade',
]

#: Outer LQR weights on (integral [m s], position [m], velocity [m/s]) of x, y and of z, and on
#: the inputs (roll_sp [rad], pitch_sp [rad], df [Hz]). Chosen on the batch closed loop
#: (docs/control.md): the 5 cm altitude step settles in ~95 wingbeats with 3.5% overshoot (the
#: velocity weight 100 damps it: 23% at 20), the hover holds 0.5 mm RMS.
DEFAULT_Q_HORIZONTAL = (200.0, 400.0, 20.0)
DEFAULT_Q_VERTICAL = (400.0, 800.0, 100.0)
DEFAULT_R_OUTER = (1.0, 1.0, 1e-2)
#: Largest tilt setpoint [rad] (17.2 deg): inside the attitude model's near-hover range (the
#: identification gate is 20 deg); 2.9 m/s^2 of horizontal acceleration, room for the 10 deg a
#: 0.5 m/s wind needs against the flapping drag (3.5/s in x, 1.8/s in y, docs/control.md).
DEFAULT_MAX_TILT_RAD = 0.3
#: Inner attitude LQR weights of the position controller: the paper's Q with 10x on roll and
#: pitch (R unchanged). The paper's weights leave the attitude loop's slowest poles at |z| =
#: 0.964 (28 wingbeats), too slow under the outer loop: the circle diverged with them and
#: tracks within 4 mm with these (docs/control.md, measured on the batch loop).
INNER_Q_DIAG = (100.0, 200.0, 20.0, 1.0, 1.0, 1.0)
#: Usable lift range [Hz]: physics_notes "Toward 6-DOF": the worst Eq. 11 corner input stays
#: below 10 uNm from below 110 Hz to about 155 Hz (7.3 uNm at hover, 124 Hz).
DEFAULT_FREQUENCY_RANGE_HZ = (110.0, 150.0)
#: Largest frequency change from one wingbeat to the next [Hz]: Eq. 11's inputs jump at a
#: boundary where the frequency changes (the rates scale with f): 0.45 uNm for +1 Hz against
#: 0.35 uNm of one fine step at constant frequency (docs/plant.md), inside the continuity check's
#: 1.5x margin (mfi_control.metrics.CONTINUITY_MARGIN); 1 Hz per wingbeat is 0.16 m/s^2 of lift
#: per wingbeat, 20 m/s^2 per second.
DEFAULT_MAX_FREQUENCY_STEP_HZ = 1.0
#: Relative mismatch allowed between the attitude model's frequency and the hover frequency
#: (the torque authority scales about with f^2: 2% is 4% of B).
DEFAULT_ATTITUDE_FREQUENCY_RTOL = 0.02
_AXES = 3
#: States of the cascade design (:func:`cascade_model`).
N_CASCADE = 16


def cascade_model(model: TranslationalModel, A_att: np.ndarray, B_att: np.ndarray,
                  K_att: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(M, N): the linearised cascade at hover (heading frame, one step = one wingbeat at the
    hover frequency), x(k+1) = M x(k) + N w(k).

    State x = [i (3), p (3), v (3), x_att (6), df]: the integral of the position [m s], position
    [m], velocity [m/s], the attitude state [rad, rad/s] of Eq. 12 and the frequency offset from
    hover flown in the current wingbeat [Hz]; input w = [roll_sp, pitch_sp, ddf]: the attitude
    LQR's setpoint [rad] and the frequency change to the next wingbeat [Hz] (so the design
    weighs the rate of the lift input, which the thorax's continuity bounds). The attitude loop is
    closed (u = -K_att (x_att - [roll_sp, pitch_sp, 0, 0, 0, 0])); the acceleration of a wingbeat
    is the identified C phi at the wingbeat's attitude, velocity, inputs and frequency.
    """
    T = 1.0 / model.hover_frequency_hz
    C = model.coefficients
    n = N_CASCADE
    M, N = np.zeros((n, n)), np.zeros((n, 3))
    eye = np.eye(3)
    M[0:3, 0:3], M[0:3, 3:6] = eye, T * eye
    M[3:6, 3:6], M[3:6, 6:9] = eye, T * eye
    M[6:9, 6:9] = eye + T * model.drag_per_s
    M[6:9, 9:11] = T * C[:, 2:4]          # roll, pitch columns of the acceleration map
    b = model.lift_slope_m_s2_per_hz
    M[8, 15] = N[8, 2] = T * b        # next wingbeat's frequency: df + ddf
    M[15, 15] = N[15, 2] = 1.0
    Acl = A_att - B_att @ K_att
    M[9:15, 9:15] = Acl
    E = np.zeros((6, 3))
    E[0, 0] = E[1, 1] = 1.0
    N[9:15] = B_att @ K_att @ E
    # The attitude loop's inputs du = -K_att (x_att - E w) also move the mean force.
    Cu = model.input_gain
    M[6:9, 9:15] -= T * Cu @ K_att
    N[6:9] += T * Cu @ K_att @ E
    return M, N


def design_cascade(model: TranslationalModel, A_att: np.ndarray, B_att: np.ndarray,
                   K_att: np.ndarray, q_horizontal: Sequence[float] = DEFAULT_Q_HORIZONTAL,
                   q_vertical: Sequence[float] = DEFAULT_Q_VERTICAL,
                   r: Sequence[float] = DEFAULT_R_OUTER):
    """The outer LQR on :func:`cascade_model`: weights (integral, position, velocity) per axis and
    ``r`` on (roll_sp, pitch_sp, ddf); the attitude states and df unweighted (the inner loop's
    job; the lift input is weighed through its rate). Returns the
    :class:`~mfi_control.lqr.LqrDesign` (K: 3 x 16, poles of the whole cascade)."""
    M, N = cascade_model(model, A_att, B_att, K_att)
    q = np.zeros(N_CASCADE)
    for ax in range(_AXES):
        w = np.asarray(q_vertical if ax == 2 else q_horizontal, dtype=float)
        q[[ax, 3 + ax, 6 + ax]] = w
    return design_lqr(M, N, q, np.asarray(r, dtype=float))


@dataclass(frozen=True)
class Dither:
    """Seeded excitation for the translational identification, added to the cascade's outputs:
    a frequency offset uniform in +-``frequency_hz`` [Hz] and roll/pitch setpoint offsets uniform
    in +-``tilt_rad`` [rad], each drawn anew every ``hold_wingbeats`` wingbeats (independent of
    the noise, so the closed loop does not bias the least squares). All zero: no dither."""

    frequency_hz: float = 0.0
    tilt_rad: float = 0.0
    hold_wingbeats: int = 10
    seed: int = 0

    def __post_init__(self) -> None:
        if not (self.frequency_hz >= 0 and self.tilt_rad >= 0 and self.hold_wingbeats >= 1):
            raise ControlConfigError(f'dither: amplitudes >= 0 and hold >= 1 needed, found {self}')

    def offsets(self, n_wingbeats: int) -> np.ndarray:
        """(n, 3) (df [Hz], droll, dpitch [rad]) of wingbeats 0 .. n-1 (pure in the seed)."""
        rng = np.random.default_rng(self.seed)
        n_holds = -(-int(n_wingbeats) // self.hold_wingbeats)
        draws = rng.uniform(-1.0, 1.0, (n_holds, 3)) * [self.frequency_hz, self.tilt_rad,
                                                        self.tilt_rad]
        return np.repeat(draws, self.hold_wingbeats, axis=0)[:n_wingbeats]

    @property
    def active(self) -> bool:
        return self.frequency_hz > 0 or self.tilt_rad > 0


#: Dither offsets precomputed per block (a flight longer than this draws the next block).
_DITHER_BLOCK = 100_000


@dataclass(frozen=True)
class OuterLoopConfig:
    """Options of :class:`PositionController` (see the module docstring)."""

    q_horizontal: tuple[float, float, float] = DEFAULT_Q_HORIZONTAL
    q_vertical: tuple[float, float, float] = DEFAULT_Q_VERTICAL
    r: tuple[float, float, float] = DEFAULT_R_OUTER
    max_tilt_rad: float = DEFAULT_MAX_TILT_RAD
    frequency_range_hz: tuple[float, float] = DEFAULT_FREQUENCY_RANGE_HZ
    gravity_m_s2: float = GRAVITY_M_S2
    attitude_frequency_rtol: float = DEFAULT_ATTITUDE_FREQUENCY_RTOL
    max_frequency_step_hz: float = DEFAULT_MAX_FREQUENCY_STEP_HZ
    dither: Dither = field(default_factory=Dither)

    def __post_init__(self) -> None:
        lo, hi = self.frequency_range_hz
        if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
            raise ControlConfigError(f'frequency_range_hz: need 0 < low < high, found '
                                     f'{self.frequency_range_hz!r}')
        if not (0.0 < self.max_tilt_rad < np.pi / 2):
            raise ControlConfigError(f'max_tilt_rad: must be in (0, pi/2), found '
                                     f'{self.max_tilt_rad!r}')
        r = np.asarray(self.r, dtype=float)
        if r.shape != (3,) or not (np.all(np.isfinite(r)) and np.all(r > 0)):
            raise ControlConfigError(f'r: expected 3 weights > 0 (roll_sp, pitch_sp, df), found '
                                     f'{self.r!r}')


class PositionFilter:
    """Kalman filter of the CoM position and velocity from the motion-capture samples, driven by
    the identified acceleration (the same three axes, each [p, v], one shared covariance).

    The state lives at the time of the last fused sample (the mocap latency keeps it behind the
    wingbeat's end); :meth:`predict` carries a copy to the control time. Between samples the
    acceleration is the model's at the last measured attitude and frequency
    (:meth:`set_acceleration`), with a white acceleration error of ``accel_noise_m_s2`` rms
    (model error, the attitude sensors' noise); each sample updates with ``position_noise_m``
    rms. A non-finite or out-of-order sample is rejected and counted.
    """

    def __init__(self, position_noise_m: float = 1e-4, accel_noise_m_s2: float = 0.3) -> None:
        for key, v in (('position_noise_m', position_noise_m),
                       ('accel_noise_m_s2', accel_noise_m_s2)):
            if not (np.isfinite(v) and v > 0):
                raise ControlConfigError(f'{key}: must be > 0, found {v!r}')
        self.r = float(position_noise_m) ** 2
        self.q = float(accel_noise_m_s2) ** 2
        self.x = np.zeros((2, 3))          # rows p, v; columns x, y, z
        self.P = np.diag([1.0, 1.0])       # until the first sample: uninformative
        self.t_s: float | None = None
        self.acceleration = np.zeros(3)
        self.rejected = 0
        self.fused = 0

    @property
    def valid(self) -> bool:
        return self.t_s is not None

    def reset(self, position_m, velocity_m_s, t_s: float, sigma_m: float = 1e-3) -> None:
        """Start from a known state (the first sample, or a known initial state)."""
        self.x = np.stack([np.asarray(position_m, float), np.asarray(velocity_m_s, float)])
        self.P = np.diag([sigma_m ** 2, (sigma_m / 1e-2) ** 2])
        self.t_s = float(t_s)

    def set_acceleration(self, a_m_s2) -> None:
        a = np.asarray(a_m_s2, float).reshape(3)
        if np.all(np.isfinite(a)):
            self.acceleration = a

    def _propagate(self, x, P, dt: float):
        F = np.array([[1.0, dt], [0.0, 1.0]])
        g = np.array([0.5 * dt * dt, dt])
        x = F @ x + np.outer(g, self.acceleration)
        P = F @ P @ F.T + self.q * np.outer(g, g)
        return x, P

    def add(self, times_s, positions_m) -> None:
        """Fuse samples (m,) [s] and (m, 3) [m, fixed frame], in time order."""
        t = np.asarray(times_s, dtype=float).reshape(-1)
        p = np.asarray(positions_m, dtype=float).reshape(-1, 3)
        if p.shape[0] != t.shape[0]:
            raise ControllerInputError(f'mocap: {t.shape[0]} times but {p.shape[0]} positions')
        for ti, zi in zip(t, p, strict=True):
            if not (np.isfinite(ti) and np.all(np.isfinite(zi))) or (
                    self.t_s is not None and ti <= self.t_s):
                self.rejected += 1
                continue
            if self.t_s is None:
                self.reset(zi, np.zeros(3), ti, np.sqrt(self.r))
                self.fused += 1
                continue
            x, P = self._propagate(self.x, self.P, ti - self.t_s)
            S = P[0, 0] + self.r
            k = P[:, 0] / S
            self.x = x + np.outer(k, zi - x[0])
            self.P = P - np.outer(k, P[0])
            self.t_s = float(ti)
            self.fused += 1

    def predict(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """(position [m], velocity [m/s]) at ``t_s`` (>= the last sample's time); the state
        itself stays at the last sample. ControllerInputError before the first sample."""
        if self.t_s is None:
            raise ControllerInputError('mocap: no sample yet')
        x, _ = self._propagate(self.x, self.P, max(0.0, t_s - self.t_s))
        return x[0].copy(), x[1].copy()


@dataclass(frozen=True)
class PositionCommand:
    """Output of one :meth:`PositionController.step`."""

    inputs: np.ndarray            # (gamma, alpha_l, alpha_r) [-]
    frequency_hz: float           # lift input [Hz]
    attitude_setpoint_rad: np.ndarray  # (roll, pitch, yaw) given to the attitude LQR [rad]
    acceleration_m_s2: np.ndarray  # a_des [m/s^2, fixed frame]
    reference: Reference


class PositionController:
    """The cascade of the module docstring.

    Parameters
    ----------
    model : the identified translational model
    attitude_model : the identified attitude model (A, B of Eq. 12) the inner LQR was designed on
    attitude : the attitude LQR (its ``config.frequency_hz`` = the attitude model's frequency,
        near ``model``'s hover frequency)
    trajectory : the reference (replaceable: :meth:`set_trajectory`, :meth:`set_reference`)
    config : OuterLoopConfig
    """

    def __init__(self, model: TranslationalModel, attitude_model, attitude: LqrController,
                 trajectory: Trajectory | None = None, config: OuterLoopConfig | None = None
                 ) -> None:
        self.model = model
        self.attitude = attitude
        self.config = config or OuterLoopConfig()
        f0 = model.hover_frequency_hz
        lo, hi = self.config.frequency_range_hz
        if not lo < f0 < hi:
            raise ControlConfigError(f'hover frequency {f0:.2f} Hz of the translational model '
                                     f'outside the usable range [{lo}, {hi}] Hz')
        f_att = 1.0 / attitude_model.wingbeat_period_s
        if abs(f_att - f0) > self.config.attitude_frequency_rtol * f0:
            raise ControlConfigError(
                f'attitude model identified at {f_att:.2f} Hz, hover at {f0:.2f} Hz: more than '
                f'{100 * self.config.attitude_frequency_rtol:g}% apart (identify the attitude '
                'model at the hover frequency, or raise attitude_frequency_rtol)')
        self.design = design_cascade(model, attitude_model.A, attitude_model.B, attitude.K,
                                     self.config.q_horizontal, self.config.q_vertical,
                                     self.config.r)
        self.K = self.design.K
        self.trajectory = trajectory or Trajectory()
        self._override: Reference | None = None
        self.integral = np.zeros(_AXES)
        self.last_frequency_hz = f0
        self._law_frequency_hz = f0
        self._df = 0.0
        self.steps = 0
        self._dither = (self.config.dither.offsets(_DITHER_BLOCK) if self.config.dither.active
                        else None)

    def set_trajectory(self, trajectory: Trajectory) -> None:
        self.trajectory, self._override = trajectory, None

    def set_reference(self, position_m, velocity_m_s, acceleration_m_s2, yaw_rad: float) -> None:
        """Hold this reference (a setpoint message) instead of the trajectory; SetpointError on
        non-finite values (the last valid one is kept)."""
        vals = [np.asarray(v, float).reshape(3) for v in (position_m, velocity_m_s,
                                                          acceleration_m_s2)]
        if not (all(np.all(np.isfinite(v)) for v in vals) and np.isfinite(yaw_rad)):
            raise SetpointError('position setpoint: non-finite entries')
        self._override = Reference(*vals, float(yaw_rad))

    def reference(self, t_s: float) -> Reference:
        return self._override if self._override is not None else self.trajectory.at(t_s)

    def _inputs(self, y, setpoint_rad: np.ndarray, ocelli_intensity) -> np.ndarray:
        """The attitude LQR about the hover trim: clip(trim + LQR(y, setpoint)) to [-1, 1]."""
        du = self.attitude.step(y, [*setpoint_rad, 0.0, 0.0, 0.0],
                                ocelli_intensity=ocelli_intensity)
        return saturate(np.asarray(self.model.trim_inputs) + du, self.attitude.config.input_limit)

    def hold_level(self, t_s: float, y: Sequence[float],
                   ocelli_intensity: Sequence[float] | None = None) -> PositionCommand:
        """No position yet (before the first mocap sample): level at the reference yaw, hover
        frequency."""
        ref = self.reference(t_s)
        sp = np.array([0.0, 0.0, ref.yaw_rad])
        u = self._inputs(np.asarray(y, float), sp, ocelli_intensity)
        step = self.config.max_frequency_step_hz
        f = float(np.clip(self.model.hover_frequency_hz, self.last_frequency_hz - step,
                          self.last_frequency_hz + step))
        self.last_frequency_hz = self._law_frequency_hz = f
        return PositionCommand(u, f, sp, np.zeros(3), ref)

    def acceleration(self, attitude_rad: Sequence[float], frequency_hz: float,
                     velocity_m_s: np.ndarray, inputs: Sequence[float]) -> np.ndarray:
        """The model's acceleration [m/s^2, fixed frame] at this attitude (roll, pitch, yaw),
        frequency, velocity and kinematic inputs (the filter's prediction input)."""
        roll, pitch, yaw = (float(a) for a in attitude_rad[:3])
        v_h = heading_frame(velocity_m_s, yaw)
        a_h = self.model.coefficients @ np.array([1.0, frequency_hz, roll, pitch, *v_h,
                                                  *np.asarray(inputs, float)])
        return heading_frame(a_h, -yaw)

    def step(self, t_s: float, y: Sequence[float], position_m: np.ndarray,
             velocity_m_s: np.ndarray, period_s: float,
             ocelli_intensity: Sequence[float] | None = None) -> PositionCommand:
        """One wingbeat: the state at sim time ``t_s`` (the end of the wingbeat just flown, of
        length ``period_s``), the attitude measurement y (6,), the CoM estimate."""
        p = np.asarray(position_m, float).reshape(3)
        v = np.asarray(velocity_m_s, float).reshape(3)
        y = np.asarray(y, float).reshape(6)
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(v)) and np.all(np.isfinite(y))
                and period_s > 0):
            raise ControllerInputError('position controller: non-finite estimate or reading')
        ref = self.reference(t_s)
        cfg, m = self.config, self.model
        C, D, b = m.coefficients, m.drag_per_s, m.lift_slope_m_s2_per_hz
        yaw = float(ref.yaw_rad)
        integral = self.integral + (p - ref.position_m) * period_s
        # Feed-forward: the attitude and lift offset that give the reference acceleration.
        a_ref = heading_frame(ref.acceleration_m_s2, yaw)
        v_ref = heading_frame(ref.velocity_m_s, yaw)
        tilt_ff = np.linalg.solve(m.tilt_gain, a_ref[:2] - m.horizontal_offset_m_s2(
            m.hover_frequency_hz) - D[:2] @ v_ref)
        df_ff = (a_ref[2] - D[2] @ v_ref - C[2, 2:4] @ tilt_ff) / b
        x_ref_att = np.array([tilt_ff[0], tilt_ff[1], yaw, 0.0, 0.0, 0.0])
        e_att = y - x_ref_att
        e_att[2] = wrap_angle(e_att[2])
        e = np.concatenate([heading_frame(integral, yaw),
                            heading_frame(p - ref.position_m, yaw),
                            heading_frame(v - ref.velocity_m_s, yaw), e_att,
                            [self._df - df_ff]])
        w = np.array([*tilt_ff, 0.0]) - self.K @ e
        tilt = w[:2]
        size = float(np.hypot(*tilt))
        clipped_xy = size > cfg.max_tilt_rad
        if clipped_xy:
            tilt = tilt * (cfg.max_tilt_rad / size)
        g = cfg.gravity_m_s2
        cos_tilt = np.cos(tilt[0]) * np.cos(tilt[1])
        lift = (g + b * (self._df + w[2])) / cos_tilt  # lift along body z
        f = m.hover_frequency_hz + (lift - g) / b
        f_lo, f_hi = cfg.frequency_range_hz
        step = cfg.max_frequency_step_hz
        # the law's own frequency slews from its last (the dither rides on top, not inside)
        lo, hi = max(f_lo, self._law_frequency_hz - step), min(f_hi, self._law_frequency_hz + step)
        clipped_z = not lo <= f <= hi
        f = float(np.clip(f, lo, hi))
        self._law_frequency_hz = f
        keep = np.array([not clipped_xy, not clipped_xy, not clipped_z])
        self.integral = np.where(keep, integral, self.integral)
        # the design's df: the frequency flown, without the tilt's lift correction
        self._df = ((g + b * (f - m.hover_frequency_hz)) * cos_tilt - g) / b
        sp = np.array([tilt[0], tilt[1], yaw])
        if self._dither is not None:
            d = self._dither[self.steps % _DITHER_BLOCK]
            # continuous thorax inputs: the flown frequency slews at most `step` per wingbeat
            f = float(np.clip(f + d[0], max(f_lo, self.last_frequency_hz - step),
                              min(f_hi, self.last_frequency_hz + step)))
            sp[:2] += d[1:]
        self.steps += 1
        u = self._inputs(y, sp, ocelli_intensity)
        self.last_frequency_hz = f
        a_cmd = heading_frame(np.array([*(m.tilt_gain @ sp[:2]), b * (f - m.hover_frequency_hz)]),
                              -yaw)
        return PositionCommand(u, f, sp, a_cmd, ref)
