"""The identified LTI model (Eq. 12) and its YAML file.

File layout (keys in this order)::

    format: mfi_lti_model
    format_version: 1
    wingbeat_period_s: 0.006666666666666667
    state_names: [roll, pitch, yaw, w_x, w_y, w_z]
    state_units: [rad, rad, rad, rad/s, rad/s, rad/s]
    input_names: [gamma, alpha_l, alpha_r]
    A: 6 rows of 6 floats
    B: 6 rows of 3 floats
    provenance: {source: batch | bags, config: {...}, seed: int, bags: [...], ...}
    fit_statistics: {...}   # as produced by identification.FitResult.statistics()
    translational: {...}    # optional (6-DOF): mfi_control.position_model.TranslationalModel

A file without ``translational`` (every attitude-only model) loads as before, with
``IdentifiedModel.translational`` None.

:func:`load_model` validates shapes (6x6, 6x3), finiteness, the state/input names and order of
docs/architecture.md, the period, and controllability of (A, B); each failure raises a
:class:`~mfi_control.errors.ModelFileError` (or :class:`~mfi_control.errors.UncontrollableError`)
naming the problem.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .errors import ModelFileError, ModelPeriodError, UncontrollableError

__all__ = [
    'CONTROLLABILITY_RTOL',
    'FORMAT_NAME',
    'FORMAT_VERSION',
    'INPUT_NAMES',
    'N_INPUTS',
    'N_STATES',
    'PERIOD_RTOL',
    'STATE_NAMES',
    'STATE_UNITS',
    'IdentifiedModel',
    'check_controllable',
    'load_model',
    'save_model',
]

# State and input order of Eq. 12 (docs/architecture.md).
STATE_NAMES = ('roll', 'pitch', 'yaw', 'w_x', 'w_y', 'w_z')
STATE_UNITS = ('rad', 'rad', 'rad', 'rad/s', 'rad/s', 'rad/s')
INPUT_NAMES = ('gamma', 'alpha_l', 'alpha_r')
N_STATES = len(STATE_NAMES)
N_INPUTS = len(INPUT_NAMES)

FORMAT_NAME = 'mfi_lti_model'
FORMAT_VERSION = 1

# Relative singular-value threshold of the controllability matrix below which (A, B) counts as
# uncontrollable. Near hover the angle rows are reached only through A12 = T I (T = 6.7 ms), so
# the smallest singular value sits about T below the largest; 1e-9 leaves seven decades of
# headroom above that while staying far above double-precision round-off (~1e-16 * 6).
CONTROLLABILITY_RTOL = 1e-9

# Accepted wingbeat period range [s]: 1 ms .. 1 s, i.e. 1 Hz .. 1 kHz, generously around the
# paper's 150 Hz (T = 6.67 ms); outside it the file is surely in the wrong unit.
_PERIOD_RANGE_S = (1e-3, 1.0)

#: Relative tolerance between a model's wingbeat_period_s and 1 / f of the frequency it is used at.
#: A period written as 1/f is exact to rounding (1e-16); one taken from integer-nanosecond stamps
#: is off by at most 0.5 ns, 5e-7 of the shortest accepted period (1 ms). A real mismatch is far
#: larger (149 against 150 Hz is 7e-3), and A12 = T I scales with it.
PERIOD_RTOL = 1e-6


def check_controllable(A: np.ndarray, B: np.ndarray, rtol: float = CONTROLLABILITY_RTOL) -> None:
    """Raise :class:`UncontrollableError` unless (A, B) is controllable.

    Uses the singular values of the controllability matrix [B, AB, ..., A^5 B], each block
    column scaled by its own norm so that the test does not depend on the time base.

    Parameters
    ----------
    A : ndarray, shape (n, n)
    B : ndarray, shape (n, m)
    rtol : float
        Relative threshold on the smallest singular value.
    """
    n = A.shape[0]
    blocks = []
    Ak_B = B
    for _ in range(n):
        norm = np.linalg.norm(Ak_B)
        blocks.append(Ak_B / norm if norm > 0 else Ak_B)
        Ak_B = A @ Ak_B
    ctrb = np.hstack(blocks)
    U, s, _ = np.linalg.svd(ctrb)
    if s[0] == 0.0:
        raise UncontrollableError('(A, B) is uncontrollable: B is zero')
    ratio = s / s[0]
    rank = int(np.sum(ratio > rtol))
    if rank < n:
        direction = U[:, -1]
        worst = (
            STATE_NAMES[int(np.argmax(np.abs(direction)))]
            if n == N_STATES
            else int(np.argmax(np.abs(direction)))
        )
        raise UncontrollableError(
            f'(A, B) is uncontrollable: controllability matrix rank {rank} < {n} '
            f'(smallest relative singular value {ratio[-1]:.3g} <= {rtol:g}); the uncontrollable '
            f'direction is dominated by state {worst!r}'
        )


def _matrix(value: Any, name: str, shape: tuple[int, int]) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ModelFileError(f'{name}: not a numeric matrix ({exc})') from exc
    if arr.shape != shape:
        raise ModelFileError(f'{name}: wrong shape, expected {shape} but found {arr.shape}')
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise ModelFileError(f'{name}: non-finite entry at {tuple(int(i) for i in bad)}')
    return arr


def _to_builtin(value: Any) -> Any:
    """Convert numpy scalars/arrays and tuples to YAML-safe builtins."""
    if isinstance(value, Mapping):
        return {str(k): _to_builtin(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return _to_builtin(value.tolist())
    if isinstance(value, list | tuple):
        return [_to_builtin(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    return value


@dataclass(frozen=True)
class IdentifiedModel:
    """Discrete LTI model x(k+1) = A x(k) + B u(k) of Eq. 12, one step = one wingbeat.

    Attributes
    ----------
    A : ndarray, shape (6, 6)
        State matrix, state order :data:`STATE_NAMES` (rad, rad/s).
    B : ndarray, shape (6, 3)
        Input matrix, input order :data:`INPUT_NAMES` (dimensionless inputs).
    wingbeat_period_s : float
        T [s] (paper: 1/150 Hz).
    provenance : dict
        Where the model came from (config, seed, bag paths or 'batch').
    fit_statistics : dict
        JSON/YAML-safe fit report.
    translational : TranslationalModel or None
        The identified translational model (mfi_control.position_model), or None.
    """

    A: np.ndarray
    B: np.ndarray
    wingbeat_period_s: float
    provenance: dict = field(default_factory=dict)
    fit_statistics: dict = field(default_factory=dict)
    translational: Any = None

    def __post_init__(self) -> None:
        object.__setattr__(self, 'A', _matrix(self.A, 'A', (N_STATES, N_STATES)))
        object.__setattr__(self, 'B', _matrix(self.B, 'B', (N_STATES, N_INPUTS)))
        T = self.wingbeat_period_s
        if not (
            isinstance(T, int | float)
            and math.isfinite(T)
            and _PERIOD_RANGE_S[0] <= T <= _PERIOD_RANGE_S[1]
        ):
            raise ModelFileError(
                f'wingbeat_period_s: must be a finite number in '
                f'[{_PERIOD_RANGE_S[0]}, {_PERIOD_RANGE_S[1]}] s, found {T!r}'
            )
        check_controllable(self.A, self.B)

    def check_period(self, frequency_hz: float) -> None:
        """Raise :class:`ModelPeriodError` unless the model's period is 1 / ``frequency_hz``
        (within :data:`PERIOD_RTOL`): one model step is one wingbeat at the frequency flown."""
        expected = 1.0 / float(frequency_hz)
        if not abs(self.wingbeat_period_s - expected) <= PERIOD_RTOL * expected:
            raise ModelPeriodError(
                f'wingbeat_period_s = {self.wingbeat_period_s!r} s, expected {expected!r} s '
                f'(1 / {float(frequency_hz):g} Hz, relative tolerance {PERIOD_RTOL:g}): identify '
                'the model at the frequency flown'
            )

    def to_dict(self) -> dict:
        """YAML-safe mapping in the file layout."""
        return {
            'format': FORMAT_NAME,
            'format_version': FORMAT_VERSION,
            'wingbeat_period_s': float(self.wingbeat_period_s),
            'state_names': list(STATE_NAMES),
            'state_units': list(STATE_UNITS),
            'input_names': list(INPUT_NAMES),
            'A': self.A.tolist(),
            'B': self.B.tolist(),
            'provenance': _to_builtin(self.provenance),
            'fit_statistics': _to_builtin(self.fit_statistics),
            **({} if self.translational is None
               else {'translational': self.translational.to_dict()}),
        }


def save_model(path: str | Path, model: IdentifiedModel) -> Path:
    """Write ``model`` to a YAML file (parent folders are created). Returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    command = (model.provenance or {}).get('command', 'scripts/identify.py campaign ...')
    header = (
        '# Identified discrete LTI model of Eq. 12 (one step = one wingbeat).\n'
        f'# Regenerate: {command} (provenance below)\n'
    )
    text = yaml.safe_dump(model.to_dict(), sort_keys=False, default_flow_style=None, width=200)
    path.write_text(header + text)
    return path


def model_from_dict(data: Any, source: str = '<dict>') -> IdentifiedModel:
    """Validate a mapping in the file layout and build the model (see :func:`load_model`)."""
    if not isinstance(data, Mapping):
        raise ModelFileError(f'{source}: expected a mapping at the top level')
    if data.get('format') != FORMAT_NAME:
        raise ModelFileError(
            f'{source}: format must be {FORMAT_NAME!r}, found {data.get("format")!r}'
        )
    if data.get('format_version') != FORMAT_VERSION:
        raise ModelFileError(
            f'{source}: format_version must be {FORMAT_VERSION}, '
            f'found {data.get("format_version")!r}'
        )
    for key, expected in (('state_names', STATE_NAMES), ('input_names', INPUT_NAMES)):
        found = tuple(data.get(key) or ())
        if found != expected:
            raise ModelFileError(
                f'{source}: {key} must be {list(expected)} in this order, found {list(found)}'
            )
    for key in ('A', 'B', 'wingbeat_period_s'):
        if key not in data:
            raise ModelFileError(f'{source}: missing key {key!r}')
    translational = None
    if data.get('translational') is not None:
        from .position_model import TranslationalModel

        try:
            translational = TranslationalModel.from_dict(data['translational'])
        except ModelFileError as exc:
            raise ModelFileError(f'{source}: {exc}') from exc
    try:
        return IdentifiedModel(
            translational=translational,
            A=data['A'],
            B=data['B'],
            wingbeat_period_s=data['wingbeat_period_s'],
            provenance=dict(data.get('provenance') or {}),
            fit_statistics=dict(data.get('fit_statistics') or {}),
        )
    except ModelFileError as exc:
        raise type(exc)(f'{source}: {exc}') from exc


def load_model(path: str | Path) -> IdentifiedModel:
    """Read and validate a model file.

    Raises
    ------
    ModelFileError
        Unreadable file, wrong format, wrong names/order, wrong shape, non-finite entry or
        bad period.
    UncontrollableError
        (A, B) not controllable.
    """
    path = Path(path)
    try:
        # libyaml's safe loader where PyYAML has it: the same documents, ~10x faster on the
        # shipped model's provenance block (0.05 s of the controller's start in pure Python).
        data = yaml.load(path.read_text(), Loader=getattr(yaml, 'CSafeLoader', yaml.SafeLoader))
    except OSError as exc:
        raise ModelFileError(f'{path}: cannot read model file ({exc})') from exc
    except yaml.YAMLError as exc:
        raise ModelFileError(f'{path}: not valid YAML ({exc})') from exc
    return model_from_dict(data, source=str(path))
