"""Frozen parameter dataclasses of the plant, validated at construction.

Units are SI unless a field name says otherwise; the thorax uses mg, mm, ms (see ``thorax.py``).
Every invalid value raises :class:`~mfi_sim.errors.PlantConfigError` naming the field and the
range.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mfi_common.timing import WINGBEAT_FREQUENCY_HZ

from .errors import PlantConfigError
from .kinematics import ROTATION_AMPLITUDE_RAD, STROKE_AMPLITUDE_RAD

Matrix3 = tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]
Matrix2 = tuple[tuple[float, float], tuple[float, float]]

THORAX_DATA_FILE = Path(__file__).with_name('data') / 'thorax_calibration.json'
# Hover trim of the hinge x, written by ``python -m mfi_sim.trim --write`` (see trim.py).
BODY_TRIM_FILE = Path(__file__).with_name('data') / 'body_trim.json'
# Hinge position from the physics notes (Drosophila proportions) [m]; x is replaced by the trim.
NOTES_HINGE_LEFT_M = (-0.66e-3, 1.58e-3, 2.64e-3)
# Smallest number of fine steps per wingbeat allowed by issue 3 (item 6).
MIN_STEPS_PER_WINGBEAT = 100
#: Thorax actuator limit |u_i| <= 10 uNm (paper, Sec. IV and Fig. 5b).
INPUT_LIMIT_UNM = 10.0


def _finite(name: str, value: object) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(a)):
        raise PlantConfigError(f'{name} must be finite (no NaN or inf), got {value!r}')
    return a


def _positive(name: str, value: float) -> None:
    _finite(name, value)
    if not value > 0.0:
        raise PlantConfigError(f'{name} must be > 0, got {value!r}')


def _spd(name: str, value: object, n: int) -> np.ndarray:
    a = _finite(name, value)
    if a.shape != (n, n):
        raise PlantConfigError(f'{name} must have shape ({n}, {n}), got {a.shape}')
    if not np.allclose(a, a.T, rtol=1e-12, atol=0.0):
        raise PlantConfigError(f'{name} must be symmetric, got {a.tolist()}')
    if np.min(np.linalg.eigvalsh(a)) <= 0.0:
        raise PlantConfigError(
            f'{name} must be positive definite (all eigenvalues > 0), got {a.tolist()}'
        )
    return a


def _load_thorax_defaults() -> dict[str, Matrix2]:
    data = json.loads(THORAX_DATA_FILE.read_text())
    return {
        k: tuple(tuple(float(x) for x in row) for row in data[k]) for k in ('M0', 'B0', 'K0', 'T0')
    }


_THORAX = _load_thorax_defaults()


def _trimmed_hinge() -> tuple[float, float, float]:
    if not BODY_TRIM_FILE.exists():  # before the first `python -m mfi_sim.trim --write`
        return NOTES_HINGE_LEFT_M
    x = float(json.loads(BODY_TRIM_FILE.read_text())['hinge_x_m'])
    return (x, NOTES_HINGE_LEFT_M[1], NOTES_HINGE_LEFT_M[2])


@dataclass(frozen=True)
class BodyParams:
    """Rigid body (paper Sec. II; physics notes "Body").

    Attributes
    ----------
    mass_kg : body mass [kg]; 100 mg (paper). The weight the lift is compared with; in 6-DOF
        (``flight.dof``) the mass of Newton's law.
    inertia_kg_m2 : body inertia J about the CoM in body axes [kg m^2], 3x3 symmetric positive
        definite; default diag(4.2, 6.9, 4.2)e-10 (physics notes: 11 x 4 x 4 mm ellipsoid at 45 deg
        body angle, in stroke-plane axes).
    hinge_left_m : left wing hinge relative to the CoM, body frame [m]; y, z = 1.58, 2.64 mm
        (physics notes, Drosophila proportions), x from the hover trim (trim.py,
        data/body_trim.json; the notes' -0.66 mm leaves a pitch torque larger than the pitch
        authority). The right hinge is its mirror image (y -> -y).
    """

    mass_kg: float = 100e-6
    inertia_kg_m2: Matrix3 = ((4.2e-10, 0.0, 0.0), (0.0, 6.9e-10, 0.0), (0.0, 0.0, 4.2e-10))
    hinge_left_m: tuple[float, float, float] = _trimmed_hinge()

    def __post_init__(self) -> None:
        _positive('body.mass_kg', self.mass_kg)
        _spd('body.inertia_kg_m2', self.inertia_kg_m2, 3)
        h = _finite('body.hinge_left_m', self.hinge_left_m)
        if h.shape != (3,):
            raise PlantConfigError(f'body.hinge_left_m must have 3 entries, got shape {h.shape}')


@dataclass(frozen=True)
class ThoraxParams:
    """Eq. 9 matrices per wing in mg, mm, ms units (both wings identical).

    Defaults come from ``data/thorax_calibration.json``, written by
    ``mfi_sim.thorax.calibrate`` (provenance in that file and in docs/plant.md).

    Attributes
    ----------
    M0_mg_mm2 : inertia [mg mm^2], symmetric positive definite.
    B0_mg_mm2_ms : damping [mg mm^2/ms], symmetric positive definite.
    K0_uNm_rad : stiffness [uNm/rad = mg mm^2/ms^2], symmetric positive definite.
    T0 : transmission, actuator torques to generalised torques [dimensionless], invertible.
    input_limit_uNm : actuator saturation [uNm]; 10 uNm (paper, Sec. IV).
    """

    M0_mg_mm2: Matrix2 = _THORAX['M0']
    B0_mg_mm2_ms: Matrix2 = _THORAX['B0']
    K0_uNm_rad: Matrix2 = _THORAX['K0']
    T0: Matrix2 = _THORAX['T0']
    input_limit_uNm: float = INPUT_LIMIT_UNM  # noqa: N815 (unit suffix, docs/architecture.md)

    def __post_init__(self) -> None:
        _spd('thorax.M0_mg_mm2', self.M0_mg_mm2, 2)
        _spd('thorax.B0_mg_mm2_ms', self.B0_mg_mm2_ms, 2)
        _spd('thorax.K0_uNm_rad', self.K0_uNm_rad, 2)
        T = _finite('thorax.T0', self.T0)
        if T.shape != (2, 2) or abs(np.linalg.det(T)) < 1e-12:
            raise PlantConfigError(f'thorax.T0 must be an invertible 2x2 matrix, got {T.tolist()}')
        _positive('thorax.input_limit_uNm', self.input_limit_uNm)


@dataclass(frozen=True)
class KinematicsParams:
    """Eq. 11 amplitudes.

    Attributes
    ----------
    stroke_amplitude_rad : pi/3 (paper, Eq. 11).
    rotation_amplitude_rad : pi/4 (paper, Eq. 11).
    nominal_frequency_hz : frequency used by ``reset(thorax='steady')`` [Hz]; 150 Hz (paper).
    """

    stroke_amplitude_rad: float = STROKE_AMPLITUDE_RAD
    rotation_amplitude_rad: float = ROTATION_AMPLITUDE_RAD
    nominal_frequency_hz: float = WINGBEAT_FREQUENCY_HZ

    def __post_init__(self) -> None:
        _positive('kinematics.stroke_amplitude_rad', self.stroke_amplitude_rad)
        _positive('kinematics.rotation_amplitude_rad', self.rotation_amplitude_rad)
        _positive('kinematics.nominal_frequency_hz', self.nominal_frequency_hz)


@dataclass(frozen=True)
class AeroParams:
    """Quasi-steady blade-element aerodynamics (physics notes, "Quasi-steady aerodynamics").

    Attributes
    ----------
    air_density_kg_m3 : 1.2 kg/m^3 (physics notes).
    wing_length_m : R = 11 mm (physics notes, MFI wing).
    mean_chord_m : 3.08 mm (physics notes, Drosophila-like planform scaled to R).
    r1, r2 : non-dimensional first and second radii of area moments, 0.537 and 0.585 (physics
        notes); they fix a beta-function planform whose r3 comes out 0.621 (notes: 0.623).
    rotation_axis_chord_fraction : x0, rotation axis from the leading edge as a fraction of chord;
        0.25 (physics notes, C_rot = pi (3/4 - x0)).
    translational, rotational, added_mass : switch each force term on or off.
    """

    air_density_kg_m3: float = 1.2
    wing_length_m: float = 11e-3
    mean_chord_m: float = 3.08e-3
    r1: float = 0.537
    r2: float = 0.585
    rotation_axis_chord_fraction: float = 0.25
    translational: bool = True
    rotational: bool = True
    added_mass: bool = True

    def __post_init__(self) -> None:
        _positive('aero.air_density_kg_m3', self.air_density_kg_m3)
        _positive('aero.wing_length_m', self.wing_length_m)
        _positive('aero.mean_chord_m', self.mean_chord_m)
        _finite('aero.r1', self.r1)
        _finite('aero.r2', self.r2)
        if not 0.0 < self.r1 < 1.0:
            raise PlantConfigError(f'aero.r1 must be in (0, 1), got {self.r1!r}')
        # A planform with positive chord needs r1^2 < r2^2 < r1 (beta-distribution moments).
        if not self.r1 < self.r2 < math.sqrt(self.r1):
            raise PlantConfigError(
                f'aero.r2 must be in (r1, sqrt(r1)) = ({self.r1}, {math.sqrt(self.r1):.4f}), '
                f'got {self.r2!r}'
            )
        _finite('aero.rotation_axis_chord_fraction', self.rotation_axis_chord_fraction)
        if not 0.0 <= self.rotation_axis_chord_fraction <= 1.0:
            raise PlantConfigError(
                'aero.rotation_axis_chord_fraction must be in [0, 1], '
                f'got {self.rotation_axis_chord_fraction!r}'
            )


@dataclass(frozen=True)
class NumericsParams:
    """Fixed-step integration.

    Attributes
    ----------
    steps_per_wingbeat : fine steps per wingbeat, >= 100 (issue 3); default 100: halving the step
        changes wingbeat-mean torques by far less than 0.5% (test and docs/plant.md), so the
        smallest allowed count is accurate and the cheapest.
    """

    steps_per_wingbeat: int = 100

    def __post_init__(self) -> None:
        n = self.steps_per_wingbeat
        if isinstance(n, bool) or not isinstance(n, int | np.integer):
            raise PlantConfigError(f'numerics.steps_per_wingbeat must be an integer, got {n!r}')
        if n < MIN_STEPS_PER_WINGBEAT:
            raise PlantConfigError(
                f'numerics.steps_per_wingbeat must be >= {MIN_STEPS_PER_WINGBEAT}, got {n}'
            )


#: Standard gravity [m/s^2] (CGPM 1901, exact by definition).
STANDARD_GRAVITY_M_S2 = 9.80665
#: The plant's degrees of freedom: the paper's attitude-only plant, or free flight.
DOF_MODES = ('attitude', '6dof')
#: Blade strips per wing in 6-DOF (accuracy against a fine reference in docs/plant.md). Two
#: already reproduce the planform moments exactly at zero body velocity (aero.strip_quadrature);
#: four are the fastest (one 4-wide AVX2 vector of the strip loop: 30,000 wingbeats/s against
#: 22,000 for three) and within 0.2% of 32 strips.
DEFAULT_BLADE_STRIPS = 4
#: Fewest blade strips allowed.
MIN_BLADE_STRIPS = 2
#: Most blade strips allowed (the interpolatory weights stay well conditioned up to here).
MAX_BLADE_STRIPS = 32


def _vector3(name: str, value: object) -> None:
    a = _finite(name, value)
    if a.shape != (3,):
        raise PlantConfigError(f'{name} must have 3 entries, got shape {a.shape}')


@dataclass(frozen=True)
class FlightParams:
    """Degrees of freedom, gravity and wind (6-DOF free flight; docs/plant.md).

    Attributes
    ----------
    dof : 'attitude' (default: the paper's plant, the body rotates about a fixed CoM, the loads
        see no body motion) or '6dof' (Newton's law for the CoM with gravity, and the body's
        velocity relative to the air and its rate in every blade element's velocity).
    gravity_m_s2 : |g| [m/s^2], along -z of the fixed frame (REP 103, z up); 6dof only.
    wind_m_s : constant wind velocity [m/s, fixed frame].
    wind_step_m_s, wind_step_time_s : a wind step [m/s, fixed frame] added from that time [s] on
        (default: none, at t = inf).
    gust_m_s, gust_start_s, gust_duration_s : a 1-cosine gust, peak [m/s, fixed frame], added as
        gust (1 - cos(2 pi (t - start) / duration)) / 2 for start <= t <= start + duration.
        The wind is evaluated once per wingbeat, at its start time, and held for the wingbeat
        (the plant steps wingbeat by wingbeat; a gust shorter than a few wingbeats is not
        resolved).
    blade_strips : strips per wing of the 6-DOF blade-element quadrature (2..32).
    """

    dof: str = 'attitude'
    gravity_m_s2: float = STANDARD_GRAVITY_M_S2
    wind_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    wind_step_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    wind_step_time_s: float = math.inf
    gust_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gust_start_s: float = 0.0
    gust_duration_s: float = 1.0
    blade_strips: int = DEFAULT_BLADE_STRIPS

    def __post_init__(self) -> None:
        if self.dof not in DOF_MODES:
            raise PlantConfigError(
                f'flight.dof must be one of {list(DOF_MODES)}, got {self.dof!r}')
        _finite('flight.gravity_m_s2', self.gravity_m_s2)
        if self.gravity_m_s2 < 0.0:
            raise PlantConfigError(f'flight.gravity_m_s2 must be >= 0, got {self.gravity_m_s2!r}')
        for name in ('wind_m_s', 'wind_step_m_s', 'gust_m_s'):
            _vector3(f'flight.{name}', getattr(self, name))
        if math.isnan(float(self.wind_step_time_s)):
            raise PlantConfigError('flight.wind_step_time_s must be a time [s] or inf, got nan')
        _finite('flight.gust_start_s', self.gust_start_s)
        _positive('flight.gust_duration_s', self.gust_duration_s)
        if self.dof == 'attitude':
            for name in ('wind_m_s', 'wind_step_m_s', 'gust_m_s'):
                if np.any(np.asarray(getattr(self, name), dtype=float) != 0.0):
                    raise PlantConfigError(
                        f"flight.{name} = {getattr(self, name)}: wind acts only with flight.dof "
                        "'6dof' (the attitude plant's loads see no air motion)")
        n = self.blade_strips
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or not (
                MIN_BLADE_STRIPS <= n <= MAX_BLADE_STRIPS):
            raise PlantConfigError(
                f'flight.blade_strips must be an integer in [{MIN_BLADE_STRIPS}, '
                f'{MAX_BLADE_STRIPS}], got {n!r}')

    def wind_table(self) -> np.ndarray:
        """This profile as one row of :func:`wind_velocity`'s table (12,)."""
        return np.array([*self.wind_m_s, *self.wind_step_m_s, self.wind_step_time_s,
                         *self.gust_m_s, self.gust_start_s, self.gust_duration_s], dtype=float)

    def wind_at(self, t_s: float) -> np.ndarray:
        """Wind velocity [m/s, fixed frame] at time t_s [s] (constant + step + gust)."""
        return wind_velocity(np.array([t_s]), self.wind_table()[None, :])[0]


def wind_velocity(t_s: np.ndarray, table: np.ndarray) -> np.ndarray:
    """Wind [m/s, fixed frame] (N, 3) at times t_s (N,) of N profiles (table (N, 12) of
    :meth:`FlightParams.wind_table`): constant + step (from its time on) + 1-cosine gust."""
    w = table[:, 0:3] + (t_s >= table[:, 6])[:, None] * table[:, 3:6]
    x = (t_s - table[:, 10]) / table[:, 11]
    bump = np.where((x >= 0.0) & (x <= 1.0), 0.5 * (1.0 - np.cos(2.0 * math.pi * x)), 0.0)
    return w + bump[:, None] * table[:, 7:10]


@dataclass(frozen=True)
class PlantConfig:
    """Everything the plant needs."""

    body: BodyParams = field(default_factory=BodyParams)
    thorax: ThoraxParams = field(default_factory=ThoraxParams)
    kinematics: KinematicsParams = field(default_factory=KinematicsParams)
    aero: AeroParams = field(default_factory=AeroParams)
    numerics: NumericsParams = field(default_factory=NumericsParams)
    flight: FlightParams = field(default_factory=FlightParams)


_SECTIONS = {'body': BodyParams, 'thorax': ThoraxParams, 'kinematics': KinematicsParams,
             'aero': AeroParams, 'numerics': NumericsParams, 'flight': FlightParams}


def _as_tuples(value: object) -> object:
    """Lists (YAML, JSON) to the nested tuples of the frozen dataclasses."""
    if isinstance(value, list | tuple):
        return tuple(_as_tuples(v) for v in value)
    return value


def plant_config_from_mapping(data: dict, base: PlantConfig | None = None) -> PlantConfig:
    """A PlantConfig with the entries of ``data`` ({section: {field: value}}, sections of
    :class:`PlantConfig`) replacing those of ``base`` (default: the defaults).

    An unknown section or field raises PlantConfigError naming it and what is allowed (nothing is
    silently ignored); values are validated as the dataclasses validate them.
    """
    from dataclasses import fields, replace

    base = base if base is not None else PlantConfig()
    if not isinstance(data, dict):
        raise PlantConfigError(f'plant config: expected a mapping of sections, got {data!r}')
    out = {}
    for name, entries in data.items():
        if name not in _SECTIONS:
            raise PlantConfigError(
                f'plant config: unknown section {name!r}; allowed: {sorted(_SECTIONS)}')
        allowed = {f.name for f in fields(_SECTIONS[name])}
        if not isinstance(entries, dict) or not set(entries) <= allowed:
            bad = entries if not isinstance(entries, dict) else sorted(set(entries) - allowed)
            raise PlantConfigError(
                f'plant config: {name}: unknown field(s) {bad}; allowed: {sorted(allowed)}')
        out[name] = replace(getattr(base, name), **{k: _as_tuples(v) for k, v in entries.items()})
    return replace(base, **out)


def plant_config_as_mapping(config: PlantConfig) -> dict:
    """YAML-safe {section: {field: value}} of a PlantConfig (the inverse of
    :func:`plant_config_from_mapping`)."""
    from dataclasses import asdict

    def lists(v: object) -> object:
        return [lists(x) for x in v] if isinstance(v, list | tuple) else v

    return {k: {f: lists(v) for f, v in sec.items()} for k, sec in asdict(config).items()}


def load_plant_config(path: str | Path) -> PlantConfig:
    """The PlantConfig of a YAML file of overrides (see :func:`plant_config_from_mapping`)."""
    import yaml

    p = Path(path)
    try:
        data = yaml.safe_load(p.read_text())
    except (OSError, yaml.YAMLError) as err:
        raise PlantConfigError(f'plant config {p}: cannot read it ({err})') from err
    return plant_config_from_mapping(data or {})
