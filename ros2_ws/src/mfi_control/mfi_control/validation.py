"""Open-loop validation as a distribution over many held-out experiments (issue 11, item 1).

One 50-wingbeat experiment per model (Fig. 8) cannot tell a good model from a lucky draw: the
normalised error of a single open-loop prediction varies by a factor of ten from one validation
draw to the next for the same (A, B) (docs/identification.md). :func:`validation_distribution`
predicts every record of a validation set open loop from its first state with x(k+1) = A x(k) +
B u(k) and reports, per state, the median, the 90th percentile and the worst nRMSE, against truth
(the simulated wingbeat means, the paper's Fig. 8) and against the sensors (what a controller
sees). :func:`plot_validation_distribution` draws Fig. 8 for the median experiment and the spread.

Records are :class:`mfi_control.experiments.ExperimentRecord` (``segment(use_truth)``); the
module imports nothing from the plant. The graph campaign (mfi_bringup.campaign_graph), the batch
campaign and a fit of bags all report through :func:`mfi_control.fit_report.fit_and_write`, which
calls this module: one validation distribution on every path.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .errors import ControlConfigError, InsufficientDataError
from .excitation import InitialConditionConfig
from .experiments import ExperimentRecord, PlanConfig
from .identification import ANGLE_NRMSE_TARGET, Segment, ValidationResult, validate_open_loop
from .model_file import STATE_NAMES

__all__ = [
    'MEDIAN_TARGET',
    'P90_TARGET',
    'VALIDATION_AMPLITUDE',
    'VALIDATION_DISTRIBUTION',
    'VALIDATION_EXPERIMENTS',
    'VALIDATION_INITIAL',
    'VALIDATION_LEAD_IN_WINGBEATS',
    'VALIDATION_WINGBEATS',
    'SourceDistribution',
    'ValidationDistribution',
    'plot_validation_distribution',
    'validation_distribution',
    'validation_plan',
]

#: Fig. 8: a 50-wingbeat validation experiment.
VALIDATION_WINGBEATS = 50
#: Default validation inputs (issue 11, docs/identification.md): the campaign's torque basis,
#: 'square' blocks (mfi_control.excitation: each held input's sign a square wave over the
#: experiment, its magnitude jittered), so each angle swings once, about its start and by a similar
#: amount (90% of the experiments move each angle by more than 2.5 deg; at most 12 deg). The
#: random-walk design before ('uniform', (0.0045, 0.018, 0.0022)) left one angle barely moving in a
#: tenth of the experiments while the others went to 15-30 deg: that angle's range-normalised error
#: set the 90th percentile (23-30% on 6 of 20 campaigns).
VALIDATION_DISTRIBUTION = 'square'
#: Mean level per (roll, pitch, yaw) torque direction: the same rate gain per hold on every axis
#: (0.22 rad/s: 33 x 3 x 0.00225 roll, 5.2 x 3 x 0.009 pitch, 44 x 3 x 0.0011 yaw), the mean
#: magnitude of the former uniform inputs (half their half-widths); 1.5x this raised the median
#: yaw error 5 -> 8% and the excursions to 16 deg.
VALIDATION_AMPLITUDE = (0.00225, 0.009, 0.0011)
#: Wingbeats flown at trim before the validation inputs start: the first wingbeat's command acts
#: on the rate after it too (delayed input), which an open-loop prediction from the first state
#: cannot know; at trim there is nothing to miss (median roll error 8% -> 3%, issue 11).
VALIDATION_LEAD_IN_WINGBEATS = 1
#: Held-out validation experiments (issue 11: the error as a distribution, >= 20). 100: a 90th
#: percentile over 20 draws is set by the second-worst experiment and scattered by a factor of two
#: between draws of the same model (docs/identification.md); over 100 it is the 11th worst.
VALIDATION_EXPERIMENTS = 100
#: Validation initial state: half-widths 2 deg and 0.05 rad/s (a near-hover start; larger rates
#: drift the 50-wingbeat record out of the linear range by themselves).
VALIDATION_INITIAL = InitialConditionConfig(angle_amplitude_rad=0.035, rate_amplitude_rad_s=0.05)
# Targets of issue 11 for every angle against truth: median below the paper's 10% Fig. 8 level
# and 90th percentile below twice that.
MEDIAN_TARGET = ANGLE_NRMSE_TARGET
P90_TARGET = 2.0 * ANGLE_NRMSE_TARGET
_N_ANGLES = 3
_PERCENTILE = 90.0


@dataclass(frozen=True)
class SourceDistribution:
    """nRMSE of every validation experiment against one reference (truth or sensors).

    Attributes
    ----------
    nrmse : ndarray, shape (n, 6)
        Range-normalised RMS prediction error of experiment i, state j.
    results : list of ValidationResult
        The per-experiment predictions (for the figures).
    segments : list of Segment
        What was predicted (reference signal and inputs).
    """

    nrmse: np.ndarray
    results: list[ValidationResult]
    segments: list[Segment]

    @property
    def median(self) -> np.ndarray:
        """(6,) median over experiments."""
        return np.median(self.nrmse, axis=0)

    @property
    def p90(self) -> np.ndarray:
        """(6,) 90th percentile over experiments (linear interpolation)."""
        return np.percentile(self.nrmse, _PERCENTILE, axis=0)

    @property
    def worst(self) -> np.ndarray:
        """(6,) largest over experiments."""
        return np.max(self.nrmse, axis=0)

    @property
    def median_experiment(self) -> int:
        """Index of the experiment whose worst-angle nRMSE is the median one (Fig. 8's pick)."""
        worst_angle = np.max(self.nrmse[:, :_N_ANGLES], axis=1)
        order = np.argsort(worst_angle)
        return int(order[(len(order) - 1) // 2])

    @property
    def angles_within_target(self) -> bool:
        """Median < :data:`MEDIAN_TARGET` and 90th percentile < :data:`P90_TARGET`, every angle."""
        return bool(
            np.all(self.median[:_N_ANGLES] < MEDIAN_TARGET)
            and np.all(self.p90[:_N_ANGLES] < P90_TARGET)
        )

    def as_dict(self) -> dict:
        """JSON-safe summary (per state: median, p90, worst; an undefined nRMSE, a constant
        state predicted inexactly, is None and the state is named in ``nrmse_undefined``)."""

        def named(v: np.ndarray) -> dict:
            return {n: float(x) if np.isfinite(x) else None
                    for n, x in zip(STATE_NAMES, v, strict=True)}

        return {
            'n_experiments': int(self.nrmse.shape[0]),
            'n_wingbeats': int(self.segments[0].y.shape[0]),
            'nrmse_undefined': [n for n, v in zip(STATE_NAMES, self.worst, strict=True)
                                if not np.isfinite(v)],
            'median': named(self.median),
            'p90': named(self.p90),
            'worst': named(self.worst),
            'median_experiment': self.median_experiment,
            'angles_within_target': self.angles_within_target,
            'targets': {'median': MEDIAN_TARGET, 'p90': P90_TARGET},
        }


@dataclass(frozen=True)
class ValidationDistribution:
    """Validation against truth (None when the records hold none) and against the sensors."""

    truth: SourceDistribution | None
    sensors: SourceDistribution
    names: list[str]

    def as_dict(self) -> dict:
        """JSON-safe summary."""
        out = {'experiments': list(self.names), 'sensors': self.sensors.as_dict()}
        if self.truth is not None:
            out['truth'] = self.truth.as_dict()
        return out


def _source(A: np.ndarray, B: np.ndarray, segments: Sequence[Segment],
            B_prev: np.ndarray | None) -> SourceDistribution:
    results = [validate_open_loop(A, B, s, B_prev=B_prev) for s in segments]
    return SourceDistribution(
        nrmse=np.stack([r.nrmse for r in results]), results=results, segments=list(segments)
    )


def validation_distribution(
    A: np.ndarray, B: np.ndarray, records: Sequence[ExperimentRecord],
    B_prev: np.ndarray | None = None,
) -> ValidationDistribution:
    """Open-loop prediction of every record from its first state (see the module docstring).

    Parameters
    ----------
    A : ndarray, shape (6, 6)
    B : ndarray, shape (6, 3)
    records : sequence of ExperimentRecord
        Held-out experiments (never fitted), each predicted whole (no gate).
    B_prev : ndarray, shape (6, 3), optional
        Coefficient of u(k-1) (the fit's delayed-input term; ``B`` is then B_now).
    """
    recs = list(records)
    if not recs:
        raise InsufficientDataError('validation: no validation records')
    has_truth = [r.truth is not None for r in recs]
    if any(has_truth) and not all(has_truth):
        raise ControlConfigError('validation: some records hold truth and some do not')
    truth = None
    if all(has_truth):
        truth = _source(A, B, [r.segment(use_truth=True) for r in recs], B_prev)
    return ValidationDistribution(truth=truth, names=[r.name for r in recs],
                                  sensors=_source(A, B, [r.segment() for r in recs], B_prev))


def plot_validation_distribution(
    dist: SourceDistribution, path: str | Path, title: str = 'LTI model vs simulation'
) -> Path:
    """Fig. 8 of the median experiment (top two rows) and the nRMSE spread per state (bottom)."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    i = dist.median_experiment
    res = dist.results[i]
    k = np.arange(res.measured.shape[0])
    fig = plt.figure(figsize=(12, 9))
    units = ('deg', 'deg', 'deg', 'deg/s', 'deg/s', 'deg/s')
    for j in range(len(STATE_NAMES)):
        ax = fig.add_subplot(3, 3, j + 1)
        ax.plot(k, np.degrees(res.measured[:, j]), '-', label='simulation')
        ax.plot(k, np.degrees(res.predicted[:, j]), '--', label='LTI model')
        ax.set_title(f'{STATE_NAMES[j]}  (nRMSE {100 * res.nrmse[j]:.1f}%)')
        ax.set_ylabel(units[j])
        ax.grid(True, alpha=0.3)
        if j == 0:
            ax.legend(fontsize=8)
        if j >= _N_ANGLES:
            ax.set_xlabel('wingbeat')
    ax = fig.add_subplot(3, 1, 3)
    ax.boxplot([100 * dist.nrmse[:, j] for j in range(len(STATE_NAMES))], whis=(10, 90))
    ax.set_xticks(range(1, len(STATE_NAMES) + 1), STATE_NAMES)
    ax.axhline(100 * MEDIAN_TARGET, color='g', ls=':', label='median target')
    ax.axhline(100 * P90_TARGET, color='r', ls=':', label='90th percentile target')
    ax.set_ylabel('nRMSE [%] (box: quartiles, whiskers: 10-90%)')
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.suptitle(
        f'{title}: median of {dist.nrmse.shape[0]} held-out experiments (experiment {i}) '
        'and the spread'
    )
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def validation_plan(
    plan: PlanConfig,
    amplitude: Sequence[float] = VALIDATION_AMPLITUDE,
    wingbeats: int = VALIDATION_WINGBEATS,
    initial: InitialConditionConfig = VALIDATION_INITIAL,
    n_experiments: int = VALIDATION_EXPERIMENTS,
    lead_in_wingbeats: int = VALIDATION_LEAD_IN_WINGBEATS,
    distribution: str = VALIDATION_DISTRIBUTION,
) -> PlanConfig:
    """The held-out experiments of Fig. 8 (fly them with ``plan_experiments(.., offset=n)``, so
    their seeds and initial draw are disjoint from the fit's): smaller square-wave inputs
    (:data:`VALIDATION_DISTRIBUTION`) after a lead-in at trim, a near-hover start, no gate (the
    whole record is predicted)."""
    return replace(plan, n_experiments=n_experiments, n_wingbeats=wingbeats, initial=initial,
                   excitation=replace(plan.excitation, amplitude=tuple(amplitude),
                                      distribution=distribution,
                                      lead_in_wingbeats=lead_in_wingbeats),
                   max_angle_rad=np.inf)
