"""Fit a campaign's records and report it: the model file, the Fig. 8 figures and identify.json.

The two ROS-free entry points of scripts/identify.py live here: :func:`fit_bags` (experiment bags
you have) and :func:`campaign_batch` (the plan flown in-process); the graph campaign
(mfi_bringup.campaign_graph) flies the plan through the node graph and ends in the same
:func:`fit_and_write`. Everything is checked and fitted before anything is written: a failed fit
leaves no model, no report folder.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .bag_dataset import load_bags
from .errors import ControlConfigError
from .experiments import (
    VALIDATION_AMPLITUDE,
    ExperimentRecord,
    PlanConfig,
    fly_batch,
    plan_experiments,
    plan_segments,
    validation_plan,
)
from .identification import (
    IdentificationConfig,
    identify,
    plot_validation,
    structure_closeness,
    validate_open_loop,
)
from .model_file import IdentifiedModel, save_model

__all__ = ['FIT_KINDS', 'SHIPPED_MODEL', 'FitRequest', 'campaign_batch', 'fit_and_write',
           'fit_bags', 'progress_bar', 'summary_lines']

#: The model the controller loads by default (the source tree's copy: the workspace is built with
#: --symlink-install, so this module resolves into ros2_ws/src/mfi_control).
SHIPPED_MODEL = Path(__file__).resolve().parents[1] / 'config' / 'identified_model.yaml'
FIT_KINDS = ('structured', 'unconstrained')
_FIGURES = {'sensors': 'validation_fig8.png', 'truth': 'validation_fig8_truth.png'}


@dataclass(frozen=True)
class FitRequest:
    """What the user asked of a fit, whichever path produced the records.

    out : model YAML to write; report_dir : figures and identify.json (default <out>.report);
    fit : which fit becomes the model (:data:`FIT_KINDS`); input_lag : the delayed-input term;
    identification : regression checks; validation_amplitude : inputs of the Fig. 8 experiment;
    command : the command line (provenance); noiseless : zero sensor noise (campaigns).
    """

    out: Path
    report_dir: Path | None = None
    fit: str = 'structured'
    input_lag: bool = True
    identification: IdentificationConfig | None = None
    validation_amplitude: tuple[float, float, float] = VALIDATION_AMPLITUDE
    command: str = ''
    noiseless: bool = False

    def __post_init__(self) -> None:
        if self.fit not in FIT_KINDS:
            raise ControlConfigError(f'fit: expected one of {FIT_KINDS}, found {self.fit!r}')
        object.__setattr__(self, 'out', Path(self.out))
        rd = self.out.with_suffix('.report') if self.report_dir is None else self.report_dir
        object.__setattr__(self, 'report_dir', Path(rd))


def progress_bar(total: int, desc: str, enabled: bool = True):
    """A tqdm bar on stderr (elapsed time and ETA); ``update`` is the progress callback."""
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, disable=not enabled, leave=True, dynamic_ncols=True)


def _display_path(path: str | Path) -> str:
    """A path relative to the working directory when it lies below it (portable provenance)."""
    p = Path(path).resolve()
    return os.path.relpath(p) if p.is_relative_to(Path.cwd()) else str(p)


def fit_and_write(
    records: Sequence[ExperimentRecord],
    plan: PlanConfig,
    validation: ExperimentRecord | None,
    request: FitRequest,
    source: str,
    bags: Sequence[str | Path] = (),
    validation_bag: str | Path | None = None,
    timings: dict | None = None,
) -> dict:
    """Fit the records, validate on the fresh record, then write the model and the report.

    Returns the summary (also written as identify.json): fit statistics, validation per source
    ('sensors', 'truth' when recorded), timings. Raises (an mfi_control error, a ValueError)
    before writing anything when no record gives a segment or the fit is refused.
    """
    t0 = time.perf_counter()
    report = identify(plan_segments(records, plan), plan.period_s, request.identification,
                      request.input_lag)
    timings = {**(timings or {}), 'fit_s': time.perf_counter() - t0}
    chosen = report.structured if request.fit == 'structured' else report.unconstrained
    stats = report.statistics()
    stats['structured']['structure_closeness'] = structure_closeness(
        report.structured.A, report.structured.B, plan.period_s).as_dict()
    stats['structured']['A'] = report.structured.A.tolist()
    stats['structured']['B'] = report.structured.B.tolist()
    stats.update(model_fit=request.fit, n_records=len(records), timings_s=timings)
    results = {}
    if validation is not None:
        for src in ('sensors', 'truth'):
            if src == 'truth' and validation.truth is None:
                continue
            seg = validation.segment(use_truth=src == 'truth')
            results[src] = validate_open_loop(chosen.A, chosen.B, seg)
            entry = results[src].as_dict()
            if request.input_lag:  # the fitted u(k-1) term kept in the prediction
                lag = validate_open_loop(chosen.A, chosen.B_now, seg, B_prev=chosen.B_prev)
                entry['nrmse_with_input_lag_term'] = lag.as_dict()['nrmse']
            stats.setdefault('validation', {})[src] = entry
    prov = {
        'source': source,
        'command': request.command,
        'config': plan.as_dict(),
        'validation_config': validation_plan(plan, request.validation_amplitude).as_dict(),
        'seed': int(plan.seed),
        'noiseless_sensors': bool(request.noiseless),
        'initial_rate_note': 'initial rates are wingbeat means; the plant starts on the hover '
        'orbit (mfi_sim.trim.hover_rate_offset)',
        'bags': [_display_path(b) for b in bags],
        'validation_bag': _display_path(validation_bag) if validation_bag else None,
    }
    model = IdentifiedModel(A=chosen.A, B=chosen.B, wingbeat_period_s=plan.period_s,
                            provenance=prov, fit_statistics=stats)
    request.report_dir.mkdir(parents=True, exist_ok=True)
    for src, res in results.items():
        plot_validation(res, request.report_dir / _FIGURES[src],
                        title=f'{request.fit} LTI model vs simulation ({src})')
    save_model(request.out, model)
    summary = {'model': str(request.out), 'report_dir': str(request.report_dir),
               'source': source, **stats}
    (request.report_dir / 'identify.json').write_text(json.dumps(summary, indent=2, default=str))
    return summary


def fit_bags(
    bags: Sequence[str | Path],
    request: FitRequest,
    plan: PlanConfig | None = None,
    validation_bag: str | Path | None = None,
) -> dict:
    """Fit experiment bags (one experiment each; a bag given twice is refused)."""
    plan = plan or PlanConfig()
    t0 = time.monotonic()
    records = load_bags(list(bags))
    vrec = load_bags([validation_bag])[0] if validation_bag is not None else None
    timings = {'read_bags_s': time.monotonic() - t0}
    return fit_and_write(records, plan, vrec, request, 'bags', bags, validation_bag, timings)


def campaign_batch(request: FitRequest, plan: PlanConfig | None = None,
                   progress: bool = True) -> dict:
    """Fly the plan and its validation experiment in-process (BatchPlant + sensor cores), fit."""
    plan = plan or PlanConfig()
    t0 = time.monotonic()
    vplan = validation_plan(plan, request.validation_amplitude)
    with progress_bar(plan.n_wingbeats, 'batch wingbeats', progress) as bar:
        records = fly_batch(plan_experiments(plan), request.noiseless, plan.frequency_hz,
                            bar.update)
    timings = {'campaign_s': time.monotonic() - t0}
    (vrec,) = fly_batch(plan_experiments(vplan, offset=plan.n_experiments), request.noiseless,
                        plan.frequency_hz)
    return fit_and_write(records, plan, vrec, request, 'batch', timings=timings)


def summary_lines(summary: dict) -> list[str]:
    """What scripts/identify.py prints: the model, closeness, conditioning, validation, time."""
    key = summary['model_fit']
    with np.printoptions(precision=4, suppress=True, linewidth=120):
        lines = [f'model ({key} fit, from {summary["source"]}) written to {summary["model"]}',
                 f'A =\n{np.array(summary[key]["A"])}\nB =\n{np.array(summary[key]["B"])}']
    unc = summary['unconstrained']
    lines += [
        'closeness (unconstrained): ' + json.dumps(unc['structure_closeness']),
        f'condition number: {unc["condition_number"]:.3f} | residual rms: '
        + json.dumps(unc['residual_rms']),
    ]
    for src, v in summary.get('validation', {}).items():
        nrmse = {k: None if x is None else round(x, 4) for k, x in v['nrmse'].items()}
        lines.append(f'validation nRMSE ({src}): {json.dumps(nrmse)}')
    lines.append('timings [s]: ' + json.dumps(summary['timings_s']))
    return lines
