"""The translational model of the position controller and its least-squares identification
(ROS-free).

Model (wingbeat-mean, heading frame: the fixed frame turned by the yaw, so x points where the
insect heads; REP 103, z up)::

    a_h(k) = C @ phi(k),   phi = [1, f, roll, pitch, v_h,x, v_h,y, v_h,z, gamma, alpha_l, alpha_r]

a_h(k): the wingbeat-mean acceleration of wingbeat k [m/s^2] ((v_end(k) - v_end(k-1)) / T_k),
f: the wingbeat frequency flown (the lift input) [Hz], roll/pitch: the attitude of wingbeat k
[rad] (the calibrated sensors, what the inner loop holds, or the truth), v_h: the wingbeat-mean
velocity [m/s], (gamma, alpha_l, alpha_r): the kinematic inputs flown in wingbeat k (they move
the mean force as well as the torque: a symmetric alpha tilts the stroke-averaged force forward).
C is 3 x 10. Gravity sits in the z intercept; the z row's f column is the lift
slope (physics_notes.md "Toward 6-DOF": 17.93 uN/Hz / 100 mg = 0.179 m/s^2/Hz); the small-angle
tilt map of R = Rz(yaw) Ry(pitch) Rx(roll) with lift on body +z is a_x = +g pitch,
a_y = -g roll (body z in the heading frame is (sin pitch cos roll, -sin roll, cos pitch cos roll));
the velocity columns are the flapping counter-force (drag). Leaving the input columns out
biases the rest (the attitude loop's inputs correlate with the attitude; docs/control.md).
:func:`nominal_model` is that first-principles map (no drag), the prior the first
identification campaign flies with.

:func:`fit_translational` is ordinary least squares per output row, with the attitude
identification's input checks (mfi_control.identification): finite data, enough samples per
parameter, the column-scaled condition number below MAX_CONDITION_NUMBER (a regressor never
excited, e.g. the frequency held, is named).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from .errors import (
    InsufficientDataError,
    ModelFileError,
    NonFiniteDataError,
    RankDeficientError,
    ShapeError,
)
from .identification import MAX_CONDITION_NUMBER, MIN_TRIPLES_PER_PARAMETER

__all__ = [
    'BODY_MASS_KG',
    'GRAVITY_M_S2',
    'NOMINAL_LIFT_INTERCEPT_N',
    'NOMINAL_LIFT_SLOPE_N_PER_HZ',
    'OUTPUT_NAMES',
    'REGRESSOR_NAMES',
    'TranslationRecord',
    'TranslationalModel',
    'fit_translational',
    'heading_frame',
    'nominal_model',
    'regression',
]

#: Standard gravity [m/s^2] (CGPM, exact; the plant's flight.gravity_m_s2 default).
GRAVITY_M_S2 = 9.80665
#: Body mass [kg] (physics_notes: 100 mg), for the nominal lift map only.
BODY_MASS_KG = 100e-6
#: Nominal mean lift F = intercept + slope f (physics_notes.md "Toward 6-DOF", over 120-160 Hz).
NOMINAL_LIFT_INTERCEPT_N = -1.250e-3
NOMINAL_LIFT_SLOPE_N_PER_HZ = 17.93e-6

REGRESSOR_NAMES = ('one', 'frequency_hz', 'roll', 'pitch', 'v_x', 'v_y', 'v_z', 'gamma',
                   'alpha_l', 'alpha_r')
OUTPUT_NAMES = ('a_x', 'a_y', 'a_z')
_N_REG = len(REGRESSOR_NAMES)
_F, _ROLL, _PITCH, _V, _U = 1, 2, 3, slice(4, 7), slice(7, 10)


def heading_frame(vectors: np.ndarray, yaw_rad: np.ndarray | float) -> np.ndarray:
    """(..., 3) fixed-frame vectors expressed in the heading frame: Rz(-yaw) v."""
    v = np.asarray(vectors, dtype=float)
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    out = np.empty(np.broadcast_shapes(v.shape, (*np.shape(c), 3)))
    out[..., 0] = c * v[..., 0] + s * v[..., 1]
    out[..., 1] = -s * v[..., 0] + c * v[..., 1]
    out[..., 2] = v[..., 2]
    return out


@dataclass(frozen=True)
class TranslationalModel:
    """a_h = C phi (module docstring). ``coefficients`` C: (3, 10), rows OUTPUT_NAMES, columns
    REGRESSOR_NAMES (units: m/s^2 per regressor unit). ``trim_inputs``: the hover operating
    point (gamma, alpha_l, alpha_r) of the 6-DOF model (mfi_sim.trim.load_hover_trim: zero mean
    torques at hover); the attitude model of the same file is identified about it, so the
    position controller adds it to the attitude LQR's output."""

    coefficients: np.ndarray
    provenance: dict = field(default_factory=dict)
    fit_statistics: dict = field(default_factory=dict)
    trim_inputs: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        C = np.asarray(self.coefficients, dtype=float)
        if C.shape != (3, _N_REG):
            raise ModelFileError(f'translational.coefficients: expected (3, {_N_REG}), found '
                                 f'{C.shape}')
        if not np.all(np.isfinite(C)):
            raise ModelFileError('translational.coefficients: non-finite entries')
        if not C[2, _F] > 0.0:
            raise ModelFileError(f'translational.coefficients: the lift slope (a_z per Hz) must '
                                 f'be > 0, found {C[2, _F]!r}')
        G = C[:2, _ROLL:_PITCH + 1]
        if abs(np.linalg.det(G)) < 1e-6 * GRAVITY_M_S2 ** 2:
            raise ModelFileError(f'translational.coefficients: the tilt map {G.tolist()} is '
                                 'singular (roll and pitch do not steer both horizontal axes)')
        trim = np.asarray(self.trim_inputs, dtype=float).reshape(-1)
        if trim.shape != (3,) or not np.all(np.isfinite(trim)) or np.any(np.abs(trim) > 1.0):
            raise ModelFileError(f'translational.trim_inputs: expected 3 values in [-1, 1], '
                                 f'found {self.trim_inputs!r}')
        object.__setattr__(self, 'coefficients', C)
        object.__setattr__(self, 'trim_inputs', tuple(float(t) for t in trim))

    @property
    def lift_slope_m_s2_per_hz(self) -> float:
        """da_z/df [m/s^2/Hz]."""
        return float(self.coefficients[2, _F])

    @property
    def hover_frequency_hz(self) -> float:
        """Frequency at which a_z = 0 level, at rest, at the trim inputs [Hz]."""
        C = self.coefficients
        return float(-(C[2, 0] + C[2, _U] @ np.asarray(self.trim_inputs)) / C[2, _F])

    @property
    def input_gain(self) -> np.ndarray:
        """(3, 3) da/d(gamma, alpha_l, alpha_r) [m/s^2]."""
        return self.coefficients[:, _U].copy()

    @property
    def tilt_gain(self) -> np.ndarray:
        """(2, 2) d(a_x, a_y)/d(roll, pitch) [m/s^2/rad] (nominal [[0, g], [-g, 0]])."""
        return self.coefficients[:2, _ROLL:_PITCH + 1].copy()

    @property
    def drag_per_s(self) -> np.ndarray:
        """(3, 3) da/dv [1/s] (the flapping counter-force; negative diagonal = damping)."""
        return self.coefficients[:, _V].copy()

    def horizontal_offset_m_s2(self, frequency_hz: float) -> np.ndarray:
        """(2,) a_x, a_y at level attitude, at rest, at the trim inputs and ``frequency_hz``
        [m/s^2]."""
        C = self.coefficients
        return C[:2, 0] + C[:2, _F] * frequency_hz + C[:2, _U] @ np.asarray(self.trim_inputs)

    def predict(self, phi: np.ndarray) -> np.ndarray:
        """(K, 3) a_h for regressor rows phi (K, 10)."""
        return np.asarray(phi, float) @ self.coefficients.T

    def to_dict(self) -> dict:
        from .model_file import _to_builtin

        return {
            'frame': 'heading',
            'regressor_names': list(REGRESSOR_NAMES),
            'output_names': list(OUTPUT_NAMES),
            'coefficients': self.coefficients.tolist(),
            'hover_frequency_hz': self.hover_frequency_hz,
            'trim_inputs': list(self.trim_inputs),
            'provenance': _to_builtin(self.provenance),
            'fit_statistics': _to_builtin(self.fit_statistics),
        }

    @classmethod
    def from_dict(cls, data: Mapping, source: str = 'translational') -> TranslationalModel:
        if not isinstance(data, Mapping):
            raise ModelFileError(f'{source}: expected a mapping')
        for key, expected in (('regressor_names', REGRESSOR_NAMES),
                              ('output_names', OUTPUT_NAMES)):
            if tuple(data.get(key) or ()) != expected:
                raise ModelFileError(f'{source}.{key}: must be {list(expected)}, found '
                                     f'{data.get(key)!r}')
        if data.get('frame') != 'heading':
            raise ModelFileError(f"{source}.frame: must be 'heading', found {data.get('frame')!r}")
        try:
            C = np.asarray(data.get('coefficients'), dtype=float)
        except (TypeError, ValueError) as exc:
            raise ModelFileError(f'{source}.coefficients: not numeric ({exc})') from exc
        return cls(C, dict(data.get('provenance') or {}), dict(data.get('fit_statistics') or {}),
                   tuple(data.get('trim_inputs') or (0.0, 0.0, 0.0)))


def nominal_model(gravity_m_s2: float = GRAVITY_M_S2, mass_kg: float = BODY_MASS_KG,
                  trim_inputs: Sequence[float] = (0.0, 0.0, 0.0)) -> TranslationalModel:
    """The first-principles map (module docstring): lift map of physics_notes, small-angle tilt,
    no drag. The prior a first identification campaign flies with."""
    C = np.zeros((3, _N_REG))
    C[2, 0] = NOMINAL_LIFT_INTERCEPT_N / mass_kg - gravity_m_s2
    C[2, _F] = NOMINAL_LIFT_SLOPE_N_PER_HZ / mass_kg
    C[0, _PITCH] = gravity_m_s2
    C[1, _ROLL] = -gravity_m_s2
    return TranslationalModel(C, provenance={'source': 'nominal (physics_notes lift map, '
                                                       'small-angle tilt, no drag)'},
                              trim_inputs=tuple(trim_inputs))


@dataclass(frozen=True)
class TranslationRecord:
    """Per-wingbeat data of one flight for the fit, k = 0 .. K-1.

    Attributes
    ----------
    name : source (bag path or 'batch i')
    frequency_hz : (K,) frequency flown in wingbeat k [Hz]
    attitude_rad : (K, 3) roll, pitch, yaw of wingbeat k [rad] (sensors or truth)
    velocity_end_m_s : (K, 3) velocity at the end of wingbeat k [m/s, fixed frame]
    mean_velocity_m_s : (K, 3) wingbeat-mean velocity [m/s, fixed frame]
    inputs : (K, 3) (gamma, alpha_l, alpha_r) flown in wingbeat k [-]
    """

    name: str
    frequency_hz: np.ndarray
    attitude_rad: np.ndarray
    velocity_end_m_s: np.ndarray
    mean_velocity_m_s: np.ndarray
    inputs: np.ndarray

    def __post_init__(self) -> None:
        K = np.asarray(self.frequency_hz).shape[0] if np.ndim(self.frequency_hz) == 1 else -1
        for key, shape in (('frequency_hz', (K,)), ('attitude_rad', (K, 3)),
                           ('velocity_end_m_s', (K, 3)), ('mean_velocity_m_s', (K, 3)),
                           ('inputs', (K, 3))):
            arr = np.asarray(getattr(self, key), dtype=float)
            if K < 0 or arr.shape != shape:
                raise ShapeError(f'{self.name}: {key} has shape {arr.shape}, expected {shape}')
            if not np.all(np.isfinite(arr)):
                raise NonFiniteDataError(f'{self.name}: {key} has non-finite entries')
            object.__setattr__(self, key, arr)


def regression(records: Sequence[TranslationRecord]) -> tuple[np.ndarray, np.ndarray]:
    """(phi (M, 10), a_h (M, 3)) of wingbeats 1 .. K-1 of every record (a needs v_end(k - 1))."""
    rows, accs = [], []
    for r in records:
        T = 1.0 / r.frequency_hz[1:]
        a = (r.velocity_end_m_s[1:] - r.velocity_end_m_s[:-1]) / T[:, None]
        yaw = r.attitude_rad[1:, 2]
        phi = np.empty((a.shape[0], _N_REG))
        phi[:, 0] = 1.0
        phi[:, _F] = r.frequency_hz[1:]
        phi[:, _ROLL] = r.attitude_rad[1:, 0]
        phi[:, _PITCH] = r.attitude_rad[1:, 1]
        phi[:, _V] = heading_frame(r.mean_velocity_m_s[1:], yaw)
        phi[:, _U] = r.inputs[1:]
        rows.append(phi)
        accs.append(heading_frame(a, yaw))
    if not rows:
        raise InsufficientDataError('no translation records')
    return np.vstack(rows), np.vstack(accs)


def fit_translational(records: Sequence[TranslationRecord],
                      max_condition_number: float = MAX_CONDITION_NUMBER,
                      provenance: dict | None = None,
                      trim_inputs: Sequence[float] = (0.0, 0.0, 0.0)) -> TranslationalModel:
    """Least squares a_h = C phi over the records (module docstring); the model with its fit
    statistics (residual RMS per output, R^2, condition number, sample count)."""
    phi, a = regression(records)
    need = MIN_TRIPLES_PER_PARAMETER * _N_REG
    if phi.shape[0] < need:
        raise InsufficientDataError(f'too few wingbeats for the translational fit: '
                                    f'{phi.shape[0]}, need {need} ({MIN_TRIPLES_PER_PARAMETER} '
                                    f'per parameter x {_N_REG})')
    spread = np.std(phi[:, 1:], axis=0)
    flat = [REGRESSOR_NAMES[1 + i] for i in np.flatnonzero(spread == 0.0)]
    if flat:
        raise RankDeficientError(f'translational fit: regressor(s) {flat} never vary (not '
                                 'excited: vary the frequency and the attitude)')
    scale = np.sqrt(np.mean(phi ** 2, axis=0))
    cond = float(np.linalg.cond(phi / scale))
    if not cond < max_condition_number:
        raise RankDeficientError(f'translational fit: condition number {cond:.3g} >= '
                                 f'{max_condition_number:g} (regressors nearly collinear)')
    theta, *_ = np.linalg.lstsq(phi, a, rcond=None)
    C = theta.T
    resid = a - phi @ theta
    var = np.var(a, axis=0)
    stats = {
        'n_samples': int(phi.shape[0]),
        'n_records': len(records),
        'condition_number_scaled': cond,
        'residual_rms_m_s2': dict(zip(OUTPUT_NAMES, np.sqrt(np.mean(resid ** 2, 0)).tolist(),
                                      strict=True)),
        'r_squared': dict(zip(OUTPUT_NAMES, (1.0 - np.var(resid, 0) / np.where(var > 0, var, 1))
                              .tolist(), strict=True)),
        'frequency_range_hz': [float(phi[:, _F].min()), float(phi[:, _F].max())],
    }
    try:
        return TranslationalModel(C, dict(provenance or {}), stats, tuple(trim_inputs))
    except ModelFileError as exc:
        raise RankDeficientError(f'translational fit gives no usable model: {exc}') from exc
