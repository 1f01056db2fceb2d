"""The batch (no-ROS) path: identification campaigns and closed-loop maneuvers in-process.

* :func:`run_campaign` flies N experiments at once on a ``BatchPlant`` (mfi_sim.plant) with the
  sensors in the loop (``SensorSuite`` batch form, mfi_sensors.suite), from random initial
  conditions near hover under random excitation (mfi_control.excitation), collects y and u per
  wingbeat, and identifies Eq. 12 (mfi_control.identification).
* :func:`simulate_closed_loop` flies one insect under an :class:`~mfi_control.lqr.LqrController`
  for maneuver checks (90 deg yaw step, upside-down recovery) without ROS.
* :class:`RigidBodySurrogate` is a small nonlinear rigid-body stand-in with the BatchPlant API,
  used
  by the core tests so this module is tested without the full plant (it is not the project's plant
  model; the plant lives in mfi_sim).

Plant and sensors are duck-typed: the plant needs ``reset(R0 (N,3,3), omega0 (N,3))`` and
``step_wingbeat(commands (N,3), frequency_hz, out=previous_result)`` (``out``: a result it may
reuse the arrays of, see mfi_sim.plant.BatchPlant) returning ``mean_euler_rad`` and
``mean_omega_rad_s`` (N, 3) (and optionally ``thorax_input_uNm`` (N, n, 2, 2)); the measurement is
any callable ``measure(wingbeat_result) -> y (N, 6)`` (see :func:`truth_measurement` and
:func:`sensor_measurement`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from mfi_common.timing import WINGBEAT_FREQUENCY_HZ

from .errors import ControlConfigError, ShapeError
from .excitation import (
    ExcitationConfig,
    InitialConditionConfig,
    RandomExcitation,
    sample_initial_conditions,
)
from .identification import (
    IdentificationConfig,
    IdentificationReport,
    Segment,
    ValidationResult,
    identify,
    validate_open_loop,
)
from .lqr import LqrController
from .model_file import N_INPUTS, N_STATES, IdentifiedModel

__all__ = [
    'DEFAULT_FREQUENCY_HZ',
    'MANEUVERS',
    'CampaignConfig',
    'CampaignResult',
    'ClosedLoopResult',
    'RigidBodySurrogate',
    'SurrogateConfig',
    'collect_experiments',
    'euler_to_matrix',
    'run_campaign',
    'run_maneuver',
    'sensor_measurement',
    'simulate_closed_loop',
    'truth_measurement',
]

# Wingbeat frequency [Hz] (paper Sec. VII: f = 150 Hz).
DEFAULT_FREQUENCY_HZ = WINGBEAT_FREQUENCY_HZ

Measurement = Callable[[object], np.ndarray]


def euler_to_matrix(euler_rad: np.ndarray) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll) for a batch, (N, 3) -> (N, 3, 3) (docs/architecture.md)."""
    e = np.asarray(euler_rad, dtype=float)
    cr, sr = np.cos(e[:, 0]), np.sin(e[:, 0])
    cp, sp = np.cos(e[:, 1]), np.sin(e[:, 1])
    cy, sy = np.cos(e[:, 2]), np.sin(e[:, 2])
    R = np.empty((e.shape[0], 3, 3))
    R[:, 0, 0] = cy * cp
    R[:, 0, 1] = cy * sp * sr - sy * cr
    R[:, 0, 2] = cy * sp * cr + sy * sr
    R[:, 1, 0] = sy * cp
    R[:, 1, 1] = sy * sp * sr + cy * cr
    R[:, 1, 2] = sy * sp * cr - cy * sr
    R[:, 2, 0] = -sp
    R[:, 2, 1] = cp * sr
    R[:, 2, 2] = cp * cr
    return R


def truth_measurement(wb: object) -> np.ndarray:
    """y = [mean Euler angles, mean body rate] of each insect, (N, 6); ground truth, no noise."""
    y = np.concatenate(
        [np.asarray(wb.mean_euler_rad, dtype=float), np.asarray(wb.mean_omega_rad_s, float)],
        axis=-1,
    )
    return y.reshape(-1, N_STATES)


def sensor_measurement(sensors: object) -> Measurement:
    """Wrap ``mfi_sensors.suite.SensorSuite`` into ``measure(wb) -> y (N, 6)``.

    Uses ``sensors.measure_batch(wb.R (N, n, 3, 3), wb.omega_rad_s (N, n, 3)).y``.
    """
    fn = getattr(sensors, 'measure_batch', None)
    if not callable(fn):
        raise ControlConfigError(
            f'sensors: {type(sensors).__name__} has no measure_batch(R, omega)')

    def measure(wb: object) -> np.ndarray:
        reading = fn(np.asarray(wb.R), np.asarray(wb.omega_rad_s))
        return np.asarray(reading.y, dtype=float).reshape(-1, N_STATES)

    return measure


# --------------------------------------------------------------------------- surrogate plant


@dataclass(frozen=True)
class SurrogateConfig:
    """Parameters of :class:`RigidBodySurrogate` (a test double, values from physics_notes.md).

    inertia_kg_m2 : body inertia diag (4.2, 6.9, 4.2)e-10 kg m^2 (notes: ellipsoid, 45 deg body).
    torque_authority_Nm : full-scale mean torque per axis, 1 uNm (notes: "about +-1 uNm per axis").
    damping_Nm_s : aerodynamic rate damping per axis; 1e-8 N m s gives J/c = 42-69 ms, 6-10
        wingbeats (assumed, flapping counter-torque of the order seen in flies).
    flap_torque_Nm : amplitude of the zero-mean periodic pitch torque at the wingbeat frequency
        (the "unavoidable periodic pitch torque" of Sec. VII), 2 uNm (assumed).
    steps_per_wingbeat : fine steps per wingbeat (>= 4; 20 keeps the surrogate cheap).
    """

    inertia_kg_m2: tuple[float, float, float] = (4.2e-10, 6.9e-10, 4.2e-10)
    torque_authority_Nm: float = 1e-6  # noqa: N815 (unit suffix)
    damping_Nm_s: float = 1e-8  # noqa: N815 (unit suffix)
    flap_torque_Nm: float = 2e-6  # noqa: N815 (unit suffix)
    steps_per_wingbeat: int = 20

    def __post_init__(self) -> None:
        if len(self.inertia_kg_m2) != 3 or min(self.inertia_kg_m2) <= 0:
            raise ControlConfigError('inertia_kg_m2: expected 3 positive values')
        if self.steps_per_wingbeat < 4:
            raise ControlConfigError(
                f'steps_per_wingbeat: must be >= 4, found {self.steps_per_wingbeat}')


# Torque map of the surrogate: roll from gamma, pitch from alpha_l + alpha_r, yaw from
# alpha_l - alpha_r (the decoupling pattern of Figs. 6-7), each row at most 1 in infinity norm.
_SURROGATE_MAP = np.array([[1.0, 0.0, 0.0], [0.0, 0.5, 0.5], [0.0, 0.5, -0.5]])


@dataclass
class _SurrogateResult:
    index: int
    mean_euler_rad: np.ndarray
    mean_omega_rad_s: np.ndarray
    R: np.ndarray
    omega_rad_s: np.ndarray
    thorax_input_uNm: np.ndarray | None = None  # noqa: N815 (unit suffix)


class RigidBodySurrogate:
    """Nonlinear rigid-body stand-in with the BatchPlant API (for tests without mfi_sim.plant).

    J dw/dt = tau(u) - c w + tau_flap(t) - w x J w, dR/dt = R [w]x (exact exponential map per fine
    step). Thorax inputs are not modelled (``thorax_input_uNm`` is None).
    """

    def __init__(self, config: SurrogateConfig | None = None, n_insects: int = 1) -> None:
        self.config = config if config is not None else SurrogateConfig()
        self.n_insects = int(n_insects)
        self._J = np.asarray(self.config.inertia_kg_m2)
        self.reset(np.tile(np.eye(3), (self.n_insects, 1, 1)), np.zeros((self.n_insects, 3)))

    def reset(self, R0: np.ndarray, omega0: np.ndarray) -> None:
        """Set the attitude (N, 3, 3) and body rate (N, 3) [rad/s]."""
        self.R = np.array(R0, dtype=float).reshape(self.n_insects, 3, 3)
        self.omega = np.array(omega0, dtype=float).reshape(self.n_insects, 3)
        self.k = 0

    def step_wingbeat(
        self, commands: np.ndarray, frequency_hz: float = DEFAULT_FREQUENCY_HZ,
        out: _SurrogateResult | None = None,
    ) -> _SurrogateResult:
        """Integrate one wingbeat under constant commands (N, 3) (``out`` is not reused here)."""
        from mfi_common.command import check_parameters
        from mfi_common.rotation import expm_so3, mean_euler_angles

        c = self.config
        u = check_parameters(np.asarray(commands, dtype=float).reshape(self.n_insects, 3))
        n = c.steps_per_wingbeat
        T = 1.0 / frequency_hz
        dt = T / n
        tau_u = c.torque_authority_Nm * (u @ _SURROGATE_MAP.T)
        Rs = np.empty((self.n_insects, n, 3, 3))
        ws = np.empty((self.n_insects, n, 3))
        for i in range(n):
            t_mid = (i + 0.5) * dt
            tau = tau_u - c.damping_Nm_s * self.omega
            tau[:, 1] += c.flap_torque_Nm * np.sin(2.0 * np.pi * frequency_hz * t_mid)
            Jw = self._J * self.omega
            self.omega = self.omega + dt * (tau - np.cross(self.omega, Jw)) / self._J
            self.R = self.R @ expm_so3(self.omega * dt)
            Rs[:, i] = self.R
            ws[:, i] = self.omega
        result = _SurrogateResult(
            index=self.k,
            mean_euler_rad=mean_euler_angles(Rs),
            mean_omega_rad_s=ws.mean(axis=1),
            R=Rs,
            omega_rad_s=ws,
        )
        self.k += 1
        return result


# --------------------------------------------------------------------------- campaign


class _ExperimentSettings:
    """What both experiment configurations share: the wingbeat period and a YAML-safe view."""

    frequency_hz: float
    excitation: ExcitationConfig
    max_angle_rad: float
    min_segment_wingbeats: int

    def _check_gate(self) -> None:
        """The near-hover gate both configurations apply to their records."""
        if not self.max_angle_rad > 0:
            raise ControlConfigError(
                f'max_angle_rad: must be > 0 (inf: no gate), found {self.max_angle_rad!r}'
            )
        if self.min_segment_wingbeats < 2:
            raise ControlConfigError(
                f'min_segment_wingbeats: must be >= 2, found {self.min_segment_wingbeats}'
            )

    @property
    def period_s(self) -> float:
        """Wingbeat period T [s]."""
        return 1.0 / self.frequency_hz

    def as_dict(self) -> dict:
        """YAML-safe mapping (for the model file's provenance)."""
        d = asdict(self)
        d['excitation']['amplitude'] = list(self.excitation.amplitude)
        d['excitation']['offset'] = list(self.excitation.offset)
        return d


@dataclass(frozen=True)
class CampaignConfig(_ExperimentSettings):
    """An identification campaign on the batch path.

    Parameters
    ----------
    n_experiments : int
        Experiments flown in parallel (>= 1). Default 64 (with 40 wingbeats: 2,560 triples, ~280
        per fitted parameter).
    n_wingbeats : int
        Recorded wingbeats per experiment (>= 3). Default 40: open loop the insect drifts away from
        hover within a few tens of wingbeats (no passive attitude stability), so experiments are
        kept short and many.
    discard_wingbeats : int
        Wingbeats flown before recording starts (>= 0). Default 3: the wings reach steady motion
        within 2-3 wingbeats from rest (paper Sec. IV).
    excitation : ExcitationConfig
    initial : InitialConditionConfig
    seed : int
        Seed of the initial conditions; the excitation uses ``excitation.seed`` with stream = index
        of the experiment.
    frequency_hz : float
        Wingbeat frequency [Hz] (default 150, paper).
    input_alignment : str
        'next' (default): u[k] is the command flown in wingbeat k + 1, the one a controller issues
        after y[k] (identification module's contract); 'same': the command flown in wingbeat k.
    max_angle_rad : float
        Near-hover gate: an experiment's record ends at the first wingbeat whose measured roll,
        pitch or yaw exceeds this (> 0). Default 0.35 rad (20 deg), where sin(a) and a differ by 2%
        and Euler rates equal body rates to about 6% (1 - cos 20 deg), so Eq. 12's linearisation
        near hover holds; open loop the insect leaves hover within tens of wingbeats.
    min_segment_wingbeats : int
        Gated records shorter than this are dropped (>= 2). Default 5 (4 triples).
    """

    n_experiments: int = 64
    n_wingbeats: int = 40
    discard_wingbeats: int = 3
    excitation: ExcitationConfig = field(default_factory=ExcitationConfig)
    initial: InitialConditionConfig = field(default_factory=InitialConditionConfig)
    seed: int = 0
    frequency_hz: float = DEFAULT_FREQUENCY_HZ
    input_alignment: str = 'next'
    max_angle_rad: float = 0.35
    min_segment_wingbeats: int = 5

    def __post_init__(self) -> None:
        self._check_gate()
        if self.n_experiments < 1:
            raise ControlConfigError(f'n_experiments: must be >= 1, found {self.n_experiments}')
        if self.n_wingbeats < 3:
            raise ControlConfigError(f'n_wingbeats: must be >= 3, found {self.n_wingbeats}')
        if self.discard_wingbeats < 0:
            raise ControlConfigError(
                f'discard_wingbeats: must be >= 0, found {self.discard_wingbeats}')
        if not (np.isfinite(self.frequency_hz) and self.frequency_hz > 0):
            raise ControlConfigError(f'frequency_hz: must be > 0, found {self.frequency_hz!r}')
        if self.input_alignment not in ('next', 'same'):
            raise ControlConfigError(
                f"input_alignment: expected 'next' or 'same', found {self.input_alignment!r}"
            )



def collect_experiments(
    plant: object,
    measure: Measurement,
    config: CampaignConfig,
    stream_offset: int = 0,
    progress: Callable[[int, int], None] | None = None,
) -> list[Segment]:
    """Fly ``config.n_experiments`` experiments in parallel on a batch plant; one Segment each.

    Each record is cut at the near-hover gate (``config.max_angle_rad``); records shorter than
    ``config.min_segment_wingbeats`` are dropped, so fewer than N segments may come back.

    Parameters
    ----------
    plant : BatchPlant-like with ``config.n_experiments`` insects
    measure : callable wb -> y (N, 6)
    config : CampaignConfig
    stream_offset : int
        Added to the experiment index for the excitation stream and to the seed of the initial
        conditions (fresh experiments for validation).
    progress : callable (done, total), optional
        Called after each wingbeat.
    """
    N = config.n_experiments
    ic = sample_initial_conditions(config.initial, N, seed=config.seed + stream_offset)
    schedules = [RandomExcitation(config.excitation, stream=stream_offset + i) for i in range(N)]
    n_total = config.discard_wingbeats + config.n_wingbeats + 1  # +1: u of the last transition
    cmds = np.stack([s.commands(n_total) for s in schedules], axis=0)  # (N, n_total, 3)
    plant.reset(euler_to_matrix(ic.euler_rad), ic.omega_rad_s)
    n_fly = config.discard_wingbeats + config.n_wingbeats
    ys = np.empty((N, config.n_wingbeats, N_STATES))
    wb = None
    for k in range(n_fly):
        # Each wingbeat is measured at once, so its sample arrays serve the next one.
        wb = plant.step_wingbeat(cmds[:, k, :], config.frequency_hz, out=wb)
        y = measure(wb)
        if y.shape != (N, N_STATES):
            raise ShapeError(f'measurement: expected ({N}, {N_STATES}), found {y.shape}')
        j = k - config.discard_wingbeats
        if j >= 0:
            ys[:, j] = y
        if progress is not None:
            progress(k + 1, n_fly)
    first = config.discard_wingbeats
    shift = 1 if config.input_alignment == 'next' else 0
    us = cmds[:, first + shift : first + shift + config.n_wingbeats, :]
    idx = np.arange(first, first + config.n_wingbeats)
    segments = []
    for i in range(N):
        beyond = np.flatnonzero(np.any(np.abs(ys[i, :, :3]) > config.max_angle_rad, axis=1))
        end = int(beyond[0]) if beyond.size else config.n_wingbeats
        if end >= config.min_segment_wingbeats:
            segments.append(
                Segment(
                    y=ys[i, :end],
                    u=us[i, :end],
                    index=idx[:end],
                    name=f'experiment {stream_offset + i}',
                )
            )
    return segments


@dataclass
class CampaignResult:
    """Output of :func:`run_campaign`."""

    segments: list[Segment]
    report: IdentificationReport
    model: IdentifiedModel
    validation: ValidationResult | None
    validation_structured: ValidationResult | None
    timings_s: dict


def run_campaign(
    plant: object,
    measure: Measurement,
    config: CampaignConfig | None = None,
    fit: str = 'unconstrained',
    validation_plant: object | None = None,
    validation_wingbeats: int = 50,
    validation_excitation: ExcitationConfig | None = None,
    validation_measure: Measurement | None = None,
    identification: IdentificationConfig | None = None,
    input_lag: bool = False,
    provenance: dict | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> CampaignResult:
    """Fly a campaign, identify (A, B), validate on a fresh experiment (Fig. 8).

    Parameters
    ----------
    plant : BatchPlant-like with ``config.n_experiments`` insects
    measure : callable wb -> y (N, 6)
    config : CampaignConfig, optional
    fit : {'unconstrained', 'structured'}
        Which fit becomes the model.
    validation_plant : BatchPlant-like with 1 insect, optional
        If given, a fresh experiment of ``validation_wingbeats`` is flown on it and predicted open
        loop by the model.
    validation_wingbeats : int
        Length of the validation experiment (default 50, Fig. 8).
    validation_excitation : ExcitationConfig, optional
        Excitation of the validation experiment (default: the campaign's).
    validation_measure : callable wb -> y (1, 6), optional
        Measurement of the validation insect (default ``measure``).
    identification : IdentificationConfig, optional
    input_lag : bool
        Delayed-input fit (identification.fit_unconstrained).
    provenance : dict, optional
        Extra provenance entries (e.g. plant config).
    progress : callable (done, total), optional
    """
    config = config if config is not None else CampaignConfig()
    if fit not in ('unconstrained', 'structured'):
        raise ControlConfigError(f"fit: expected 'unconstrained' or 'structured', found {fit!r}")
    t0 = time.perf_counter()
    segments = collect_experiments(plant, measure, config, progress=progress)
    t1 = time.perf_counter()
    report = identify(segments, config.period_s, identification, input_lag)
    t2 = time.perf_counter()
    chosen = report.unconstrained if fit == 'unconstrained' else report.structured
    validation = validation_s = None
    timings = {'simulate_s': t1 - t0, 'fit_s': t2 - t1}
    if validation_plant is not None:
        # The whole validation record is kept (no near-hover gate), as in Fig. 8.
        vcfg = replace(
            config,
            n_experiments=1,
            n_wingbeats=validation_wingbeats,
            max_angle_rad=np.inf,
            min_segment_wingbeats=2,
            excitation=validation_excitation or config.excitation,
        )
        # A stream beyond every campaign experiment: a fresh, never-fitted experiment.
        (vseg,) = collect_experiments(
            validation_plant,
            validation_measure or measure,
            vcfg,
            stream_offset=config.n_experiments + 1,
        )
        validation = validate_open_loop(report.unconstrained.A, report.unconstrained.B, vseg)
        validation_s = validate_open_loop(report.structured.A, report.structured.B, vseg)
        timings['validate_s'] = time.perf_counter() - t2
    stats = report.statistics()
    stats['model_fit'] = fit
    stats['timings_s'] = timings
    if validation is not None:
        stats['validation'] = {
            'unconstrained': validation.as_dict(),
            'structured': validation_s.as_dict(),
        }
    prov = {'source': 'batch', 'config': config.as_dict(), 'seed': config.seed, 'bags': []}
    prov.update(provenance or {})
    model = IdentifiedModel(
        A=chosen.A,
        B=chosen.B,
        wingbeat_period_s=config.period_s,
        provenance=prov,
        fit_statistics=stats,
    )
    return CampaignResult(
        segments=segments,
        report=report,
        model=model,
        validation=validation,
        validation_structured=validation_s,
        timings_s=timings,
    )


# --------------------------------------------------------------------------- closed loop


@dataclass
class ClosedLoopResult:
    """Per-wingbeat record of a closed-loop run (k = 0 .. K-1).

    Attributes
    ----------
    y : (K, 6) measurement of wingbeat k
    truth : (K, 6) ground-truth wingbeat means [mean Euler, mean rate]
    u : (K, 3) command flown in wingbeat k (u[0] is the initial command)
    thorax_input_uNm : (K, n, 2, 2) or None
    setpoint : (6,)
    """

    y: np.ndarray
    truth: np.ndarray
    u: np.ndarray
    thorax_input_uNm: np.ndarray | None  # noqa: N815 (unit suffix)
    setpoint: np.ndarray


def simulate_closed_loop(
    plant: object,
    measure: Measurement,
    controller: LqrController,
    R0: np.ndarray,
    omega0: np.ndarray,
    setpoint: Sequence[float],
    n_wingbeats: int,
    frequency_hz: float = DEFAULT_FREQUENCY_HZ,
    initial_command: Sequence[float] = (0.0, 0.0, 0.0),
) -> ClosedLoopResult:
    """Fly one insect under ``controller`` for ``n_wingbeats`` (no ROS).

    Loop, as the node graph does it: fly wingbeat k with u(k-1), measure y(k), compute
    u(k) = controller.step(y(k), setpoint), fly it in wingbeat k + 1.

    Parameters
    ----------
    plant : BatchPlant-like with 1 insect
    measure : callable wb -> y (1, 6)
    controller : LqrController
    R0 : (3, 3) initial attitude; omega0 : (3,) initial body rate [rad/s]
    setpoint : (6,) y_ref
    n_wingbeats : int (>= 1)
    frequency_hz : float
    initial_command : (3,) command of the first wingbeat
    """
    if n_wingbeats < 1:
        raise ControlConfigError(f'n_wingbeats: must be >= 1, found {n_wingbeats}')
    controller.set_setpoint(setpoint)
    plant.reset(np.asarray(R0, float).reshape(1, 3, 3), np.asarray(omega0, float).reshape(1, 3))
    u = np.asarray(initial_command, dtype=float).reshape(N_INPUTS)
    ys = np.empty((n_wingbeats, N_STATES))
    truth = np.empty((n_wingbeats, N_STATES))
    us = np.empty((n_wingbeats, N_INPUTS))
    thorax = []
    for k in range(n_wingbeats):
        us[k] = u
        wb = plant.step_wingbeat(u[None, :], frequency_hz)
        ys[k] = measure(wb)[0]
        truth[k] = truth_measurement(wb)[0]
        th = getattr(wb, 'thorax_input_uNm', None)
        if th is not None:
            thorax.append(np.asarray(th)[0])
        u = controller.step(ys[k])
    return ClosedLoopResult(
        y=ys,
        truth=truth,
        u=us,
        thorax_input_uNm=np.stack(thorax) if len(thorax) == n_wingbeats else None,
        setpoint=controller.setpoint,
    )


# --------------------------------------------------------------------------- maneuvers

# The paper's maneuvers (Sec. VII): name -> (initial Euler [rad], setpoint y_ref, stepped axis).
# The upside-down start is 180 deg of roll minus 1 mrad so the sign of the initial roll (the side
# the recovery starts towards) is defined rather than left to round-off.
_UPSIDE_DOWN_ROLL_RAD = np.pi - 1e-3
MANEUVERS = {
    'yaw_90': ((0.0, 0.0, 0.0), (0.0, 0.0, np.pi / 2, 0.0, 0.0, 0.0), 2),
    'upside_down': ((_UPSIDE_DOWN_ROLL_RAD, 0.0, 0.0), (0.0,) * 6, 0),
}


def run_maneuver(
    name: str,
    plant: object,
    measure: Measurement,
    controller: LqrController,
    n_wingbeats: int,
    frequency_hz: float = DEFAULT_FREQUENCY_HZ,
) -> tuple[dict, ClosedLoopResult]:
    """Fly one of :data:`MANEUVERS` and return (metrics report, record) (truth angles scored)."""
    from .metrics import maneuver_report

    if name not in MANEUVERS:
        raise ControlConfigError(f'name: expected one of {sorted(MANEUVERS)}, found {name!r}')
    euler0, setpoint, axis = MANEUVERS[name]
    R0 = euler_to_matrix(np.asarray([euler0]))[0]
    res = simulate_closed_loop(
        plant, measure, controller, R0, np.zeros(3), setpoint, n_wingbeats, frequency_hz
    )
    report = maneuver_report(
        res.truth[:, :3],
        setpoint[:3],
        axis,
        res.thorax_input_uNm,
        name=name,
        wingbeat_period_s=1.0 / frequency_hz,
    )
    report['peak_command'] = np.max(np.abs(res.u), axis=0).tolist()
    report['large_angle'] = controller.config.large_angle
    return report, res


# --------------------------------------------------------------------------- experiment plans
# The identification campaign shared by the graph path (scripts/identify.py, bags) and the batch
# path: the same plan (initial conditions, inputs, sensor seeds) flown either way gives the same
# records (tests/graph/test_identify_graph.py).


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
        Wingbeats flown (the plant node's num_wingbeats).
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
class PlanConfig(_ExperimentSettings):
    """A campaign of short open-loop experiments near hover (both paths).

    Parameters
    ----------
    n_experiments : int
        Number of experiments (>= 1).
    n_wingbeats : int
        Wingbeats per experiment (>= 3). Default 20: open loop the plant is neutrally stable in
        rate (no aerodynamic damping of body rotation, docs/plant.md), so the angles random-walk
        under random inputs; 20 wingbeats at the default excitation keep them within about 15 deg
        (the near-hover range of Eq. 12) in most experiments (docs/identification.md).
    excitation : ExcitationConfig
        Distribution, amplitude, hold and base seed; experiment i uses seed
        ``excitation.seed + i``.
        Default: uniform in the torque basis, amplitude (0.03, 0.15, 0.02) for (roll, pitch, yaw),
        held 3 wingbeats. The amplitudes are the identified B22 gains inverted to about 1 rad/s of
        rate change per wingbeat on each axis (27 rad/s per unit gamma, 4.6 per unit alpha sum, 39
        per unit alpha difference; docs/identification.md), 30x the haltere noise (2 deg/s); the
        hold exceeds the thorax settling of 1.3-1.4 wingbeats (docs/plant.md).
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
        Near-hover gate: a record ends before the first wingbeat whose measured |roll|, |pitch| or
        |yaw| exceeds this. Default 0.35 rad (20 deg): sin(a) and a differ by 2%, and the Euler
        kinematics' cross terms (e.g. pitch rate picking up yaw rate times sin(roll)) stay below
        a third of a rate.
    min_segment_wingbeats : int
        Gated records shorter than this are dropped (>= 2). Default 5.
    """

    n_experiments: int = 128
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
    frequency_hz: float = DEFAULT_FREQUENCY_HZ
    discard_wingbeats: int = 0
    max_angle_rad: float = 0.35
    min_segment_wingbeats: int = 5

    def __post_init__(self) -> None:
        if int(self.n_experiments) != self.n_experiments or self.n_experiments < 1:
            raise ControlConfigError(
                f'n_experiments: must be an integer >= 1, found {self.n_experiments}'
            )
        if int(self.n_wingbeats) != self.n_wingbeats or self.n_wingbeats < 3:
            raise ControlConfigError(
                f'n_wingbeats: must be an integer >= 3, found {self.n_wingbeats}')
        if self.discard_wingbeats < 0 or self.discard_wingbeats > self.n_wingbeats - 2:
            raise ControlConfigError(
                f'discard_wingbeats: must be in [0, n_wingbeats - 2 = {self.n_wingbeats - 2}], '
                f'found {self.discard_wingbeats}'
            )
        self._check_gate()
        if not (np.isfinite(self.frequency_hz) and self.frequency_hz > 0):
            raise ControlConfigError(f'frequency_hz: must be > 0, found {self.frequency_hz!r}')
        if int(self.seed) != self.seed or self.seed < 0:
            raise ControlConfigError(f'seed: must be an integer >= 0, found {self.seed!r}')

    def as_dict(self) -> dict:
        """YAML-safe mapping (model file provenance)."""
        d = super().as_dict()
        d['max_angle_rad'] = float(self.max_angle_rad)
        return d


def plan_experiments(config: PlanConfig, offset: int = 0) -> list[ExperimentSpec]:
    """The experiments of a campaign (pure in ``config`` and ``offset``).

    ``offset`` shifts the experiment numbers, seeds and initial-condition draw (a fresh,
    never-fitted experiment for validation: ``offset = n_experiments``).
    """
    n = config.n_experiments
    ic = sample_initial_conditions(config.initial, n, seed=config.seed + offset)
    out = []
    for i in range(n):
        j = offset + i
        out.append(
            ExperimentSpec(
                index=j,
                euler_rad=tuple(float(v) for v in ic.euler_rad[i]),
                omega_rad_s=tuple(float(v) for v in ic.omega_rad_s[i]),
                excitation=replace(config.excitation, seed=config.excitation.seed + j),
                sensor_seed=config.seed + j,
                n_wingbeats=config.n_wingbeats,
            )
        )
    return out


@dataclass
class ExperimentRecord:
    """What one experiment produced, per wingbeat k = 0 .. K-1 (both paths).

    Attributes
    ----------
    name : str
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
        return ExperimentRecord(
            name=self.name,
            index=self.index[:n],
            y=self.y[:n],
            flown=self.flown[:n],
            next_command=self.flown[n],
            truth=None if self.truth is None else self.truth[:n],
        )

    def u_next(self) -> np.ndarray:
        """(K, 3) u[k] = command k + 1 (the loop's pairing); the last row repeats the last flown
        command when command K was not recorded (it is never used by a fit)."""
        last = self.flown[-1] if self.next_command is None else self.next_command
        return np.vstack([self.flown[1:], np.asarray(last, dtype=float).reshape(1, N_INPUTS)])


def record_segment(
    record: ExperimentRecord,
    discard_wingbeats: int = 0,
    max_angle_rad: float = np.inf,
    min_segment_wingbeats: int = 2,
    use_truth: bool = False,
) -> Segment | None:
    """Cut a record into the Segment the fit uses (discard, near-hover gate); None if too short.

    The gate ends the record before the first wingbeat whose |angle| (of the measurement used)
    exceeds ``max_angle_rad``.
    """
    y = record.truth if use_truth else record.y
    if y is None:
        raise ControlConfigError(f'{record.name}: no truth recorded (needs {topics_truth()})')
    u = record.u_next()
    d = int(discard_wingbeats)
    y, u, idx = y[d:], u[d:], record.index[d:]
    beyond = np.flatnonzero(np.any(np.abs(y[:, :3]) > max_angle_rad, axis=1))
    end = int(beyond[0]) if beyond.size else y.shape[0]
    if end < min_segment_wingbeats:
        return None
    return Segment(y=y[:end], u=u[:end], index=idx[:end], name=record.name)


def topics_truth() -> str:
    """Name of the truth topic (for messages; ROS-free)."""
    return 'mfi/truth/state'


def plan_segments(
    records: Sequence[ExperimentRecord], config: PlanConfig, use_truth: bool = False
) -> list[Segment]:
    """Segments of a campaign's records with the plan's discard and gate."""
    segs = [
        record_segment(
            r,
            config.discard_wingbeats,
            config.max_angle_rad,
            config.min_segment_wingbeats,
            use_truth,
        )
        for r in records
    ]
    return [s for s in segs if s is not None]


def fly_batch(
    experiments: Sequence[ExperimentSpec],
    noiseless: bool = False,
    frequency_hz: float = DEFAULT_FREQUENCY_HZ,
    progress: Callable[[int, int], None] | None = None,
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
    progress : callable (done, total), optional
        Called after each wingbeat.
    """
    from mfi_common.rotation import matrix_from_euler
    from mfi_sensors.suite import SensorSuite, SensorSuiteConfig
    from mfi_sim.params import PlantConfig
    from mfi_sim.plant import BatchPlant
    from mfi_sim.trim import hover_rate_offset

    exps = list(experiments)
    if not exps:
        raise ControlConfigError('experiments: empty plan')
    K = exps[0].n_wingbeats
    if any(e.n_wingbeats != K for e in exps):
        raise ControlConfigError(
            'experiments: every experiment of a batch must have the same n_wingbeats'
        )
    N = len(exps)
    R0 = np.stack([matrix_from_euler(*e.euler_rad) for e in exps])
    # Start on the hover orbit with the planned wingbeat-mean rate, as the plant node does.
    w0 = np.array([e.omega_rad_s for e in exps], dtype=float) + hover_rate_offset()
    cmds = np.stack([e.commands(K + 1) for e in exps])  # (N, K + 1, 3)
    suites = []
    for i, e in enumerate(exps):
        base = SensorSuiteConfig(seed=int(e.sensor_seed))
        suite = SensorSuite(base.noiseless() if noiseless else base)
        n = PlantConfig().numerics.steps_per_wingbeat
        suite.measure(np.broadcast_to(R0[i], (n, 3, 3)), np.broadcast_to(w0[i], (n, 3)))  # hold
        suites.append(suite)
    plant = BatchPlant(PlantConfig(), N)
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
            progress(k + 1, K)
    idx = np.arange(K)
    return [
        ExperimentRecord(
            name=f'experiment {e.index}',
            index=idx.copy(),
            y=ys[i],
            flown=cmds[i, :K],
            next_command=cmds[i, K],
            truth=truth[i],
        )
        for i, e in enumerate(exps)
    ]
