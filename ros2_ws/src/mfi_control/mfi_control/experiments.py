"""The identification experiment plan, shared by the graph path (bags) and the batch path.

* :class:`PlanConfig` and :func:`plan_experiments`: N short open-loop experiments near hover, each
  an :class:`ExperimentSpec` (initial state, seeded inputs, sensor seed); the held-out
  validation experiments are a plan too (mfi_control.validation.validation_plan).
* :class:`ExperimentRecord`: what one experiment produced per wingbeat (from a bag,
  mfi_control.bag_dataset, or from :func:`fly_batch`).
* :func:`cut_record` / :func:`plan_segments`: the plan's discard and gates (near-hover angle,
  excitation present) turn records into the Segments the fit uses, and say why a record gave none.
* :func:`fly_batch`: the plan flown in-process on ``mfi_sim.plant.BatchPlant`` with one
  ``mfi_sensors.suite.SensorSuite`` per experiment; the same plan through the node graph gives the
  same records (tests/graph/test_identify_graph.py).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from mfi_common.timing import WINGBEAT_FREQUENCY_HZ

from .errors import ControlConfigError, InsufficientDataError
from .excitation import (
    ExcitationConfig,
    InitialConditionConfig,
    RandomExcitation,
    sample_initial_conditions,
)
from .identification import Segment
from .model_file import N_INPUTS, N_STATES

__all__ = [
    'Cut',
    'ExperimentRecord',
    'ExperimentSpec',
    'PlanConfig',
    'cut_record',
    'fly_batch',
    'plan_experiments',
    'plan_segments',
    'plant_config',
]

#: Plant modes of a plan (mfi_sim.params.DOF_MODES).
DOF_MODES = ('attitude', '6dof')
#: Records that fail the gates named in one error message; the rest are counted.
_NAMED_REJECTIONS = 5
_ANGLE_NAMES = ('roll', 'pitch', 'yaw')


@dataclass(frozen=True)
class ExperimentSpec:
    """One experiment of a plan.

    Attributes
    ----------
    index : int
        Experiment number (names its run folder and its segment).
    euler_rad : tuple of 3 float
        Initial (roll, pitch, yaw) [rad], Z-Y-X: the plant node's initial.roll/pitch/yaw.
    omega_rad_s : tuple of 3 float
        Initial wingbeat-mean body rate [rad/s; body]: the plant node's initial.angular_velocity
        (the node starts on the hover orbit, adding :func:`mfi_sim.trim.hover_rate_offset`; the
        batch path adds the same offset).
    excitation : ExcitationConfig
        Inputs of this experiment (its own seed; stream 0, as the excitation node draws).
    sensor_seed : int
        Seed of the three sensor nodes (run.seed of the graph), as ``SensorSuite`` spawns it.
    n_wingbeats : int
        Wingbeats recorded.
    """

    index: int
    euler_rad: tuple[float, float, float]
    omega_rad_s: tuple[float, float, float]
    excitation: ExcitationConfig
    sensor_seed: int
    n_wingbeats: int

    def commands(self, n: int | None = None) -> np.ndarray:
        """Commands of wingbeats 0 .. n-1 (default n_wingbeats + 1: the last is sent, not
        flown)."""
        n = self.n_wingbeats + 1 if n is None else n
        return RandomExcitation(self.excitation).commands(n)


@dataclass(frozen=True)
class PlanConfig:
    """A campaign of short open-loop experiments near hover (both paths).

    Parameters
    ----------
    n_experiments : int
        Number of experiments (>= 1). Default 256: at 128 the A21 entries of the yaw-rate row
        scatter by +-0.04 between campaigns (their standard error ~0.02), which put the yaw
        error of one campaign in five above the validation targets (docs/identification.md).
    n_wingbeats : int
        Wingbeats per experiment (>= 3). Default 20: open loop the plant is neutrally stable in
        rate (no aerodynamic damping of body rotation, docs/plant.md), so the angles random-walk
        under random inputs; 20 wingbeats at the default excitation keep them within about 15 deg
        (the near-hover range of Eq. 12) in most experiments (docs/identification.md).
    excitation : ExcitationConfig
        Distribution, amplitude, hold and base seed; experiment i uses seed
        ``excitation.seed + i``. Default: uniform in the torque basis, amplitude
        (0.03, 0.15, 0.02) for (roll, pitch, yaw), held 3 wingbeats. The amplitudes are the
        identified B22 gains inverted to about 1 rad/s of rate change per wingbeat on each axis
        (docs/identification.md), 30x the haltere noise (2 deg/s); the hold exceeds the thorax
        settling of 1.3-1.4 wingbeats (docs/plant.md).
    initial : InitialConditionConfig
        Half-widths of the initial angles and wingbeat-mean rates. Default 10 deg and 0.5 rad/s
        (0.5 rad/s drifts 1.9 deg over 20 wingbeats).
    seed : int
        Seed of the initial conditions (``sample_initial_conditions``) and base of the sensor seeds
        (experiment i: ``seed + i``).
    frequency_hz : float
        Wingbeat frequency [Hz] (paper: 150).
    discard_wingbeats : int
        Leading wingbeats left out of the fit (>= 0). Default 0: the plant node starts with the
        wings on their steady motion (initial.thorax: steady), so there is no start-up transient.
    max_angle_rad : float
        Near-hover gate (> 0, inf: none): a record ends before the first wingbeat whose measured
        |roll|, |pitch| or |yaw| exceeds this. Default 0.35 rad (20 deg): sin(a) and a differ by
        2%, and the Euler kinematics' cross terms stay below a third of a rate.
    min_segment_wingbeats : int
        Gated records shorter than this are dropped (>= 2). Default 5.
    dof : str
        Plant mode flown by the batch path: 'attitude' (default, the paper's plant) or '6dof'
        (free flight: the attitude model at the hover frequency, for the position controller).
        The plant's thorax steady state and hover orbit are those of ``frequency_hz``.
    """

    n_experiments: int = 256
    n_wingbeats: int = 20
    excitation: ExcitationConfig = field(
        default_factory=lambda: ExcitationConfig(
            distribution='uniform', amplitude=(0.03, 0.15, 0.02), hold_wingbeats=3, basis='torque'
        )
    )
    initial: InitialConditionConfig = field(
        default_factory=lambda: InitialConditionConfig(rate_amplitude_rad_s=0.5)
    )
    seed: int = 0
    frequency_hz: float = WINGBEAT_FREQUENCY_HZ
    discard_wingbeats: int = 0
    max_angle_rad: float = 0.35
    min_segment_wingbeats: int = 5
    dof: str = 'attitude'

    def __post_init__(self) -> None:
        for key, low in (('n_experiments', 1), ('n_wingbeats', 3), ('seed', 0),
                         ('min_segment_wingbeats', 2)):
            value = getattr(self, key)
            if int(value) != value or value < low:
                raise ControlConfigError(f'{key}: must be an integer >= {low}, found {value!r}')
        if self.discard_wingbeats < 0 or self.discard_wingbeats > self.n_wingbeats - 2:
            raise ControlConfigError(
                f'discard_wingbeats: must be in [0, n_wingbeats - 2 = {self.n_wingbeats - 2}], '
                f'found {self.discard_wingbeats}'
            )
        if not self.max_angle_rad > 0:
            raise ControlConfigError(
                f'max_angle_rad: must be > 0 (inf: no gate), found {self.max_angle_rad!r}')
        if not (np.isfinite(self.frequency_hz) and self.frequency_hz > 0):
            raise ControlConfigError(f'frequency_hz: must be > 0, found {self.frequency_hz!r}')
        if self.dof not in DOF_MODES:
            raise ControlConfigError(f'dof: expected one of {DOF_MODES}, found {self.dof!r}')

    @property
    def period_s(self) -> float:
        """Wingbeat period T [s]."""
        return 1.0 / self.frequency_hz

    def as_dict(self) -> dict:
        """YAML-safe mapping (model file provenance)."""
        d = asdict(self)
        d['excitation']['amplitude'] = list(self.excitation.amplitude)
        d['excitation']['offset'] = list(self.excitation.offset)
        d['max_angle_rad'] = float(self.max_angle_rad)
        return d


def plan_experiments(config: PlanConfig, offset: int = 0) -> list[ExperimentSpec]:
    """The experiments of a campaign (pure in ``config`` and ``offset``).

    ``offset`` shifts the experiment numbers, seeds and initial-condition draw (a fresh,
    never-fitted experiment for validation: ``offset = n_experiments``).
    """
    ic = sample_initial_conditions(config.initial, config.n_experiments, seed=config.seed + offset)
    return [
        ExperimentSpec(
            index=offset + i,
            euler_rad=tuple(float(v) for v in ic.euler_rad[i]),
            omega_rad_s=tuple(float(v) for v in ic.omega_rad_s[i]),
            excitation=replace(config.excitation, seed=config.excitation.seed + offset + i),
            sensor_seed=config.seed + offset + i,
            n_wingbeats=config.n_wingbeats,
        )
        for i in range(config.n_experiments)
    ]


@dataclass
class ExperimentRecord:
    """What one experiment produced, per wingbeat k = 0 .. K-1 (both paths).

    Attributes
    ----------
    name : str (the bag path, or 'experiment i')
    index : (K,) int, wingbeat indices
    y : (K, 6) measurement of wingbeat k [rad, rad/s]
    flown : (K, 3) command flown in wingbeat k
    next_command : (3,) or None, command k = K (sent after the last readings, not flown)
    truth : (K, 6) or None, wingbeat-mean state
    """

    name: str
    index: np.ndarray
    y: np.ndarray
    flown: np.ndarray
    next_command: np.ndarray | None = None
    truth: np.ndarray | None = None

    def truncated(self, n: int) -> ExperimentRecord:
        """The first n wingbeats (command n becomes ``next_command``); ControlConfigError if
        shorter."""
        K = self.y.shape[0]
        if n > K:
            raise ControlConfigError(f'{self.name}: {K} wingbeats recorded, {n} needed')
        if n == K:
            return self
        return ExperimentRecord(name=self.name, index=self.index[:n], y=self.y[:n],
                                flown=self.flown[:n], next_command=self.flown[n],
                                truth=None if self.truth is None else self.truth[:n])

    def u_next(self) -> np.ndarray:
        """(K, 3) u[k] = command k + 1 (the loop's pairing); the last row repeats the last flown
        command when command K was not recorded (it is never used by a fit)."""
        last = self.flown[-1] if self.next_command is None else self.next_command
        return np.vstack([self.flown[1:], np.asarray(last, dtype=float).reshape(1, N_INPUTS)])

    def measured(self, use_truth: bool = False) -> np.ndarray:
        """(K, 6) the sensors' y, or the truth (ControlConfigError if it was not recorded)."""
        if not use_truth:
            return self.y
        if self.truth is None:
            raise ControlConfigError(f'{self.name}: no truth recorded (the truth topic is needed)')
        return self.truth

    def segment(self, use_truth: bool = False) -> Segment:
        """The whole record as a Segment (no gate: the validation experiment of Fig. 8)."""
        return Segment(y=self.measured(use_truth), u=self.u_next(), index=self.index,
                       name=self.name)


@dataclass(frozen=True)
class Cut:
    """What the gates kept of one record: ``segment``, or None and ``why`` (one phrase)."""

    segment: Segment | None
    why: str = ''


def cut_record(
    record: ExperimentRecord,
    discard_wingbeats: int = 0,
    max_angle_rad: float = np.inf,
    min_segment_wingbeats: int = 2,
    use_truth: bool = False,
) -> Cut:
    """Cut a record into the Segment the fit uses, or say why it gives none.

    After the ``discard_wingbeats`` leading wingbeats: a record whose commands never change has
    no excitation (nothing to identify B from); the near-hover gate ends the record before the
    first wingbeat whose |angle| (of the measurement used) exceeds ``max_angle_rad``; what is
    left must hold ``min_segment_wingbeats``.
    """
    d = int(discard_wingbeats)
    y, u, idx = record.measured(use_truth)[d:], record.u_next()[d:], record.index[d:]
    head = f'{record.name}: {record.y.shape[0]} wingbeats'
    if not np.any(np.ptp(record.flown[d:], axis=0) > 0):
        return Cut(None, f'{head}, excitation absent (the commands never change: '
                         f'{np.round(record.flown[d], 4).tolist()} throughout)')
    beyond = np.argwhere(np.abs(y[:, :3]) > max_angle_rad)
    end = int(beyond[0, 0]) if beyond.size else y.shape[0]
    if end >= min_segment_wingbeats:
        return Cut(Segment(y=y[:end], u=u[:end], index=idx[:end], name=record.name))
    if beyond.size:
        k, j = (int(v) for v in beyond[0])
        return Cut(None, f'{head}, near-hover gate: |{_ANGLE_NAMES[j]}| '
                         f'{np.degrees(abs(y[k, j])):.1f} deg > {np.degrees(max_angle_rad):.1f} '
                         f'deg at wingbeat {int(idx[k])}, {end} kept, min_segment_wingbeats '
                         f'{min_segment_wingbeats}')
    return Cut(None, f'{head} ({d} discarded), fewer than min_segment_wingbeats '
                     f'{min_segment_wingbeats}')


def plan_segments(
    records: Sequence[ExperimentRecord], config: PlanConfig, use_truth: bool = False
) -> list[Segment]:
    """Segments of a campaign's records with the plan's discard and gates.

    Raises InsufficientDataError naming each record and its gate when no record gives one.
    """
    cuts = [cut_record(r, config.discard_wingbeats, config.max_angle_rad,
                       config.min_segment_wingbeats, use_truth) for r in records]
    segments = [c.segment for c in cuts if c.segment is not None]
    if records and not segments:
        why = [c.why for c in cuts]
        more = len(why) - _NAMED_REJECTIONS
        raise InsufficientDataError(
            f'no usable segment in {len(records)} record(s): ' + '; '.join(why[:_NAMED_REJECTIONS])
            + (f'; and {more} more' if more > 0 else ''))
    return segments


def plant_config(dof: str = 'attitude', frequency_hz: float = WINGBEAT_FREQUENCY_HZ) -> object:
    """The default plant in ``dof`` mode with its thorax steady state (and so its hover orbit)
    at ``frequency_hz``; the default PlantConfig() itself for the paper's plant at 150 Hz."""
    from mfi_sim.params import FlightParams, PlantConfig

    c = PlantConfig()
    if dof == 'attitude' and frequency_hz == c.kinematics.nominal_frequency_hz:
        return c
    return replace(c, kinematics=replace(c.kinematics, nominal_frequency_hz=float(frequency_hz)),
                   flight=FlightParams(dof=dof))


def fly_batch(
    experiments: Sequence[ExperimentSpec],
    noiseless: bool = False,
    frequency_hz: float = WINGBEAT_FREQUENCY_HZ,
    progress: Callable[[int], None] | None = None,
    dof: str = 'attitude',
) -> list[ExperimentRecord]:
    """Fly a plan in-process: one BatchPlant for all experiments, one SensorSuite per experiment.

    Mirrors the graph: the plant starts with the steady thorax (initial.thorax: steady) at the
    experiment's initial state; each experiment's sensors are seeded with its sensor seed and also
    measure the pre-flight hold (wingbeat -1: the initial state held still), as the sensor nodes
    do, so with noise on the draws of wingbeat k match the nodes' draws exactly.

    Parameters
    ----------
    experiments : sequence of ExperimentSpec (same n_wingbeats)
    noiseless : bool
        Zero sensor noise (``SensorSuiteConfig().noiseless()``).
    frequency_hz : float
    progress : callable (wingbeats done), optional
        Called after each wingbeat with 1.
    dof : plant mode (:func:`plant_config`; '6dof' starts every experiment at the origin, at
        rest)
    """
    from mfi_common.rotation import matrix_from_euler
    from mfi_sensors.suite import SensorSuite, SensorSuiteConfig
    from mfi_sim.plant import BatchPlant
    from mfi_sim.trim import hover_rate_offset

    exps = list(experiments)
    if not exps:
        raise ControlConfigError('experiments: empty plan')
    K = exps[0].n_wingbeats
    if any(e.n_wingbeats != K for e in exps):
        raise ControlConfigError(
            'experiments: every experiment of a batch must have the same n_wingbeats')
    N = len(exps)
    R0 = np.stack([matrix_from_euler(*e.euler_rad) for e in exps])
    # Start on the hover orbit with the planned wingbeat-mean rate, as the plant node does.
    config = plant_config(dof, frequency_hz)
    w0 = np.array([e.omega_rad_s for e in exps], dtype=float) + hover_rate_offset(config)
    cmds = np.stack([e.commands(K + 1) for e in exps])  # (N, K + 1, 3)
    n = config.numerics.steps_per_wingbeat
    suites = []
    for i, e in enumerate(exps):
        base = SensorSuiteConfig(seed=int(e.sensor_seed))
        suite = SensorSuite(base.noiseless() if noiseless else base)
        suite.measure(np.broadcast_to(R0[i], (n, 3, 3)), np.broadcast_to(w0[i], (n, 3)))  # hold
        suites.append(suite)
    plant = BatchPlant(config, N)
    plant.reset(R0, w0, thorax='steady')
    ys = np.empty((N, K, N_STATES))
    truth = np.empty((N, K, N_STATES))
    wb = None
    for k in range(K):
        wb = plant.step_wingbeat(cmds[:, k], frequency_hz, out=wb)  # measured at once: reuse
        for i, suite in enumerate(suites):
            ys[i, k] = suite.measure(wb.R[i], wb.omega_rad_s[i]).y
        truth[:, k, :3] = wb.mean_euler_rad
        truth[:, k, 3:] = wb.mean_omega_rad_s
        if progress is not None:
            progress(1)
    return [
        ExperimentRecord(name=f'experiment {e.index}', index=np.arange(K), y=ys[i],
                         flown=cmds[i, :K], next_command=cmds[i, K], truth=truth[i])
        for i, e in enumerate(exps)
    ]
