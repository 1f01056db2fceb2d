"""Identification of the position controller's models (batch path and bags), ROS-free.

1. The attitude model at the free-flight hover trim (mfi_sim.trim.load_hover_trim: frequency
   f_h and alpha_l = alpha_r trimming the pitch torque): the attitude campaign of
   mfi_control.experiments flown in 6-DOF at f_h, the excitation about the trim, the fit on the
   inputs' deviation from it (Eq. 12 about the operating point).
2. The translational model (mfi_control.position_model): position-controlled flights holding a
   point with a seeded dither on the frequency (the lift input) and the tilt setpoints, flown
   with the attitude model of step 1 and a prior translational model (the nominal map by
   default); least squares of the wingbeat-mean acceleration on the regressors; validated on
   held-out flights (other seeds): R^2 and RMS error of the predicted acceleration per axis.
   From bags (:func:`load_translation_bag`) the same fit runs on recorded flights.

:func:`write_hover_model` puts both into one model file (config/hover_model.yaml is shipped).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .errors import ControlConfigError
from .experiments import ExperimentRecord, PlanConfig, fly_batch, plan_experiments
from .lqr import ControllerConfig, LqrController
from .model_file import IdentifiedModel, load_model, save_model
from .position import INNER_Q_DIAG, Dither, OuterLoopConfig, PositionController, PositionFilter
from .position_loop import PositionFlight, fly_position, six_dof_config
from .position_model import (
    OUTPUT_NAMES,
    TranslationalModel,
    TranslationRecord,
    fit_translational,
    nominal_model,
    regression,
)
from .trajectory import Trajectory

__all__ = ['DEFAULT_DITHER', 'SHIPPED_HOVER_MODEL', 'TranslationPlan', 'attitude_at_hover',
           'hover_trim', 'identify_translational', 'load_translation_bag', 'translation_flights',
           'validate_translational', 'write_hover_model']

#: The position controller's shipped model (the source tree's copy, as fit_report.SHIPPED_MODEL:
#: the workspace is built with --symlink-install).
SHIPPED_HOVER_MODEL = Path(__file__).resolve().parents[1] / 'config' / 'hover_model.yaml'
#: Dither of the translational campaign: +-3 Hz of frequency (+-0.48 m/s^2 of lift, 5x the
#: closed loop's own frequency activity) and +-3 deg of tilt (+-0.5 m/s^2), held 10 wingbeats
#: (longer than the attitude loop's response, ~8 wingbeats to 63%, so the tilt is reached).
DEFAULT_DITHER = Dither(frequency_hz=3.0, tilt_rad=float(np.radians(3.0)), hold_wingbeats=10)


def hover_trim() -> tuple[float, np.ndarray]:
    """(frequency [Hz], inputs (gamma, alpha_l, alpha_r)) of the shipped free-flight hover."""
    from mfi_sim.trim import load_hover_trim

    c = load_hover_trim()
    return float(c.frequency_hz), np.array([c.gamma, c.alpha_l, c.alpha_r], dtype=float)


def _about(records: Sequence[ExperimentRecord], trim: np.ndarray) -> list[ExperimentRecord]:
    return [replace(r, flown=r.flown - trim,
                    next_command=None if r.next_command is None else r.next_command - trim)
            for r in records]


def attitude_at_hover(request, plan: PlanConfig | None = None, dof: str = 'attitude') -> dict:
    """Step 1 (module docstring): fly, fit and write the attitude model at the hover trim
    (``request``: mfi_control.fit_report.FitRequest; ``plan``'s frequency, dof and excitation
    offset are set here). ``dof``: 'attitude' (default: the CoM held, the paper's experiment at
    the hover frequency) or '6dof' (free flight: the translation the 6-state model cannot
    represent leaks into A21/A22; docs/control.md measures both). Returns the fit summary."""
    from .fit_report import fit_and_write, held_out

    f_h, trim = hover_trim()
    plan = plan or PlanConfig()
    plan = replace(plan, frequency_hz=f_h, dof=dof,
                   excitation=replace(plan.excitation, offset=tuple(trim)))
    records = _about(fly_batch(plan_experiments(plan), request.noiseless, f_h, dof=dof), trim)
    vrecs = _about(fly_batch(held_out(plan, request), request.noiseless, f_h, dof=dof), trim)
    return fit_and_write(records, plan, vrecs, request, 'batch')


@dataclass(frozen=True)
class TranslationPlan:
    """Flights of the translational campaign: ``n_flights`` point holds of ``n_wingbeats``
    each, flight i with dither seed ``seed + i`` and sensor / mocap seed ``seed + i``."""

    n_flights: int = 8
    n_wingbeats: int = 600
    dither: Dither = DEFAULT_DITHER
    seed: int = 0
    use_truth_attitude: bool = True

    def __post_init__(self) -> None:
        if self.n_flights < 1 or self.n_wingbeats < 2:
            raise ControlConfigError(f'n_flights >= 1 and n_wingbeats >= 2 needed, found '
                                     f'{self.n_flights}, {self.n_wingbeats}')


def translation_flights(attitude_model: IdentifiedModel, plan: TranslationPlan,
                        prior: TranslationalModel | None = None, offset: int = 0,
                        progress=None) -> PositionFlight:
    """Fly the plan's dithered point holds on the batch position loop (seeds from
    ``plan.seed + offset``)."""
    from mfi_sensors.mocap import MocapConfig
    from mfi_sensors.suite import SensorSuiteConfig

    f_h, trim = hover_trim()
    prior = prior or nominal_model(trim_inputs=trim)
    seeds = [plan.seed + offset + i for i in range(plan.n_flights)]
    f_att = 1.0 / attitude_model.wingbeat_period_s
    ctrls = []
    for s in seeds:
        att, _ = LqrController.from_model(attitude_model, INNER_Q_DIAG,
                                          config=ControllerConfig(frequency_hz=f_att))
        ctrls.append(PositionController(prior, attitude_model, att, Trajectory(),
                                        OuterLoopConfig(dither=replace(plan.dither, seed=s))))
    return fly_position(ctrls, [PositionFilter() for _ in seeds], plan.n_wingbeats,
                        [SensorSuiteConfig(seed=s) for s in seeds],
                        [(MocapConfig(), s) for s in seeds], [six_dof_config()] * len(seeds),
                        np.zeros(3), hold_frequency_hz=f_h, progress=progress)


def validate_translational(model: TranslationalModel, records: Sequence[TranslationRecord]
                           ) -> dict:
    """Held-out check: per axis R^2 and RMS error [m/s^2] of the predicted acceleration."""
    phi, a = regression(records)
    resid = a - model.predict(phi)
    var = np.var(a, axis=0)
    return {
        'n_samples': int(phi.shape[0]),
        'rms_error_m_s2': dict(zip(OUTPUT_NAMES, np.sqrt(np.mean(resid ** 2, 0)).tolist(),
                                   strict=True)),
        'r_squared': dict(zip(OUTPUT_NAMES, (1 - np.var(resid, 0) / np.where(var > 0, var, 1))
                              .tolist(), strict=True)),
    }


def identify_translational(attitude_model_path: str | Path, plan: TranslationPlan,
                           report_dir: str | Path | None = None,
                           records: Sequence[TranslationRecord] | None = None,
                           validation: Sequence[TranslationRecord] | None = None,
                           command: str = '') -> TranslationalModel:
    """Step 2: fly (or take ``records``/``validation``, e.g. from bags), fit, validate; the
    model carries the fit and validation statistics; the report (JSON, figure) goes to
    ``report_dir``."""
    attitude = load_model(attitude_model_path)
    _, trim = hover_trim()
    source = 'bags' if records is not None else 'batch'
    if records is None:
        records = translation_flights(attitude, plan).records(plan.use_truth_attitude)
        validation = translation_flights(attitude, replace(plan, n_flights=max(
            1, plan.n_flights // 4)), offset=plan.n_flights).records(plan.use_truth_attitude)
    prov = {'source': source, 'plan': {'n_flights': plan.n_flights,
                                       'n_wingbeats': plan.n_wingbeats,
                                       'dither': plan.dither.__dict__, 'seed': plan.seed,
                                       'attitude': 'truth' if plan.use_truth_attitude
                                       else 'sensors'},
            'attitude_model': str(attitude_model_path), 'command': command,
            'records': [r.name for r in records][:20]}
    model = fit_translational(records, provenance=prov, trim_inputs=trim)
    stats = dict(model.fit_statistics)
    if validation:
        stats['validation'] = validate_translational(model, validation)
    model = replace(model, fit_statistics=stats)
    if report_dir is not None:
        report_dir = Path(report_dir)
        report_dir.mkdir(parents=True, exist_ok=True)
        (report_dir / 'translational.json').write_text(json.dumps(
            {'coefficients': model.coefficients.tolist(), 'hover_frequency_hz':
             model.hover_frequency_hz, **stats}, indent=2, default=str))
        _plot(model, validation or records, report_dir / 'translational_fit.png')
    return model


def _plot(model: TranslationalModel, records: Sequence[TranslationRecord], png: Path) -> None:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    phi, a = regression(records[:1])
    pred = model.predict(phi)
    fig, ax = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for i, name in enumerate(OUTPUT_NAMES):
        ax[i].plot(a[:, i], 'k', lw=0.8, label='measured (truth velocity differences)')
        ax[i].plot(pred[:, i], 'r', lw=0.8, label='model')
        ax[i].set_ylabel(f'{name} [m/s^2]')
        ax[i].grid(alpha=0.3)
    ax[0].legend(fontsize=8)
    ax[-1].set_xlabel('wingbeat')
    fig.suptitle(f'translational model on {records[0].name} (held out)')
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def write_hover_model(path: str | Path, attitude_model_path: str | Path,
                      translational: TranslationalModel) -> Path:
    """The model file of the position controller: the attitude model with ``translational``."""
    model = replace(load_model(attitude_model_path), translational=translational)
    return save_model(path, model)


def load_translation_bag(path: str | Path, use_truth_attitude: bool = False
                         ) -> TranslationRecord:
    """A recorded position-controller flight as translational data: frequency from mfi/command,
    attitude from the sensors (or the truth), velocities from mfi/truth/state."""
    from .bag_dataset import BagDatasetError
    from .position_report import load_position_record

    try:
        rec = load_position_record(path)
    except (ValueError, KeyError) as err:
        text = str(err)
        raise BagDatasetError(text if str(path) in text else f'{path}: {text}') from err
    att = rec.euler_rad if use_truth_attitude else rec.y[:, :3]
    ok = np.isfinite(rec.frequency_hz)
    if not ok.all():
        raise BagDatasetError(f'{path}: commands missing for {int((~ok).sum())} wingbeat(s)')
    return TranslationRecord(str(path), rec.frequency_hz, att, rec.velocity_m_s,
                             rec.mean_velocity_m_s, rec.command)
