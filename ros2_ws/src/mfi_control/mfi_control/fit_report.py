"""Fit a campaign's records and report it: the model file, the Fig. 8 figures and identify.json.

The ROS-free entry points of scripts/identify.py live here: :func:`fit_bags` (experiment bags
you have), :func:`campaign_batch` (the plan flown in-process), :func:`seed_sweep` (batch campaigns
over seeds: the validation statistics and the intervals' containment, issue 11) and
:func:`validate_model` (a model file's validation distribution); the graph campaign
(mfi_bringup.campaign_graph) flies the plan through the node graph and ends in the same
:func:`fit_and_write`, so every path reports the same validation distribution
(mfi_control.validation) and parameter intervals (mfi_control.uncertainty). Everything is checked
and fitted before anything is written: a failed fit leaves no model, no report folder.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise
from pathlib import Path

import numpy as np

from .bag_dataset import load_bags
from .errors import ControlConfigError
from .experiments import (
    ExperimentRecord,
    PlanConfig,
    fly_batch,
    plan_experiments,
    plan_segments,
)
from .identification import IdentificationConfig, identify, structure_closeness
from .model_file import STATE_NAMES, IdentifiedModel, load_model, save_model
from .uncertainty import fit_uncertainty, interval_agreement
from .validation import (
    MEDIAN_TARGET,
    P90_TARGET,
    VALIDATION_AMPLITUDE,
    VALIDATION_DISTRIBUTION,
    VALIDATION_EXPERIMENTS,
    plot_validation_distribution,
    validation_distribution,
    validation_plan,
)

__all__ = ['FIT_KINDS', 'SHIPPED_MODEL', 'FitRequest', 'campaign_batch', 'fit_and_write',
           'fit_bags', 'held_out', 'progress_bar', 'seed_sweep', 'seeds_lines', 'summary_lines',
           'validate_model', 'validation_lines']

#: The model the controller loads by default (the source tree's copy: the workspace is built with
#: --symlink-install, so this module resolves into ros2_ws/src/mfi_control).
SHIPPED_MODEL = Path(__file__).resolve().parents[1] / 'config' / 'identified_model.yaml'
FIT_KINDS = ('structured', 'unconstrained')
_FIGURES = {'sensors': 'validation_fig8.png', 'truth': 'validation_fig8_truth.png'}
# The parameter intervals the seeds mode checks: (label, suffix of the model file's se key).
_INTERVAL_KINDS = (('cluster', 'se_cluster'), ('ols', 'se'), ('bootstrap', 'se_bootstrap'))


@dataclass(frozen=True)
class FitRequest:
    """What the user asked of a fit, whichever path produced the records.

    out : model YAML to write; report_dir : figures and identify.json (default <out>.report);
    fit : which fit becomes the model (:data:`FIT_KINDS`); input_lag : the delayed-input term;
    identification : regression checks; validation_amplitude, validation_distribution : inputs of
    the Fig. 8 experiments (mfi_control.excitation.DISTRIBUTIONS);
    validation_experiments : how many held-out experiments a campaign flies (>= 1);
    command : the command line (provenance); noiseless : zero sensor noise (campaigns).
    """

    out: Path
    report_dir: Path | None = None
    fit: str = 'structured'
    input_lag: bool = True
    identification: IdentificationConfig | None = None
    validation_amplitude: tuple[float, float, float] = VALIDATION_AMPLITUDE
    validation_distribution: str = VALIDATION_DISTRIBUTION
    validation_experiments: int = VALIDATION_EXPERIMENTS
    command: str = ''
    noiseless: bool = False

    def __post_init__(self) -> None:
        if self.fit not in FIT_KINDS:
            raise ControlConfigError(f'fit: expected one of {FIT_KINDS}, found {self.fit!r}')
        n = self.validation_experiments
        if isinstance(n, bool) or int(n) != n or n < 1:
            raise ControlConfigError(
                f'validation_experiments: expected an integer >= 1, found {n!r}')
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
    validation: Sequence[ExperimentRecord],
    request: FitRequest,
    source: str,
    bags: Sequence[str | Path] = (),
    validation_bags: Sequence[str | Path] = (),
    timings: dict | None = None,
) -> dict:
    """Fit the records, validate on the held-out records, then write the model and the report.

    Returns the summary (also written as identify.json): fit statistics, the parameter
    uncertainty (structured fit, :func:`mfi_control.uncertainty.fit_uncertainty`), the validation
    distribution per source ('sensors', 'truth' when recorded: median, p90, worst per state),
    timings. Raises (an mfi_control error, a ValueError) before writing anything when no record
    gives a segment or the fit is refused.
    """
    t0 = time.perf_counter()
    segments = plan_segments(records, plan)
    report = identify(segments, plan.period_s, request.identification, request.input_lag)
    timings = {**(timings or {}), 'fit_s': time.perf_counter() - t0}
    chosen = report.structured if request.fit == 'structured' else report.unconstrained
    stats = report.statistics()
    stats['structured']['structure_closeness'] = structure_closeness(
        report.structured.A, report.structured.B, plan.period_s).as_dict()
    stats['structured']['A'] = report.structured.A.tolist()
    stats['structured']['B'] = report.structured.B.tolist()
    stats.update(model_fit=request.fit, n_records=len(records), timings_s=timings)
    if request.fit == 'structured':  # standard errors and 95% intervals of A and B (issue 11)
        t1 = time.perf_counter()
        stats['uncertainty'] = fit_uncertainty(segments, plan.period_s, request.input_lag,
                                               config=request.identification).as_dict()
        timings['uncertainty_s'] = time.perf_counter() - t1
    dist = None
    if validation:
        dist = validation_distribution(chosen.A, chosen.B, validation)
        stats['validation'] = dist.as_dict()
        if request.input_lag:  # the fitted u(k-1) term kept in the prediction
            lag = validation_distribution(chosen.A, chosen.B_now, validation,
                                          B_prev=chosen.B_prev).as_dict()
            for src in ('sensors', 'truth'):
                if src in lag:
                    stats['validation'][src]['median_with_input_lag_term'] = lag[src]['median']
    prov = {
        'source': source,
        'command': request.command,
        'config': plan.as_dict(),
        'validation_config': validation_plan(
            plan, request.validation_amplitude, distribution=request.validation_distribution,
            n_experiments=len(validation) or request.validation_experiments).as_dict(),
        'seed': int(plan.seed),
        'noiseless_sensors': bool(request.noiseless),
        'initial_rate_note': 'initial rates are wingbeat means; the plant starts on the hover '
        'orbit (mfi_sim.trim.hover_rate_offset)',
        'bags': [_display_path(b) for b in bags],
        'validation_bags': [_display_path(b) for b in validation_bags],
    }
    model = IdentifiedModel(A=chosen.A, B=chosen.B, wingbeat_period_s=plan.period_s,
                            provenance=prov, fit_statistics=stats)
    request.report_dir.mkdir(parents=True, exist_ok=True)
    for src, sd in (() if dist is None else (('sensors', dist.sensors), ('truth', dist.truth))):
        if sd is not None:
            plot_validation_distribution(sd, request.report_dir / _FIGURES[src],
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
    validation_bags: Sequence[str | Path] = (),
) -> dict:
    """Fit experiment bags (one experiment each; a bag given twice is refused), validated on the
    held-out ``validation_bags`` (none: no validation)."""
    plan = plan or PlanConfig()
    t0 = time.monotonic()
    records = load_bags(list(bags))
    vrecs = load_bags(list(validation_bags)) if validation_bags else []
    timings = {'read_bags_s': time.monotonic() - t0}
    return fit_and_write(records, plan, vrecs, request, 'bags', bags, validation_bags, timings)


def held_out(plan: PlanConfig, request: FitRequest) -> list:
    """The held-out validation experiments of a campaign with ``plan`` (after the fit's)."""
    vplan = validation_plan(plan, request.validation_amplitude,
                            distribution=request.validation_distribution,
                            n_experiments=request.validation_experiments)
    return plan_experiments(vplan, offset=plan.n_experiments)


def campaign_batch(request: FitRequest, plan: PlanConfig | None = None,
                   progress: bool = True) -> dict:
    """Fly the plan and its held-out experiments in-process (BatchPlant + sensor cores), fit."""
    plan = plan or PlanConfig()
    t0 = time.monotonic()
    with progress_bar(plan.n_wingbeats, 'batch wingbeats', progress) as bar:
        records = fly_batch(plan_experiments(plan), request.noiseless, plan.frequency_hz,
                            bar.update, plan.dof)
    timings = {'campaign_s': time.monotonic() - t0}
    vrecs = fly_batch(held_out(plan, request), request.noiseless, plan.frequency_hz,
                      dof=plan.dof)
    return fit_and_write(records, plan, vrecs, request, 'batch', timings=timings)


def validate_model(model_path: str | Path, request: FitRequest,
                   plan: PlanConfig | None = None) -> dict:
    """The validation distribution of a model file on the batch path: the held-out experiments a
    campaign with ``plan`` would validate on (request: amplitude, count, noise)."""
    plan = plan or PlanConfig()
    model = load_model(model_path)
    recs = fly_batch(held_out(plan, request), request.noiseless, plan.frequency_hz,
                      dof=plan.dof)
    return validation_distribution(model.A, model.B, recs).as_dict()


def seed_sweep(seeds: Sequence[int], out_dir: str | Path, request: FitRequest,
               plan: PlanConfig | None = None, progress: bool = True) -> dict:
    """A batch campaign per seed (plan seed and excitation seed): the validation statistics per
    seed; per statistic and state the median and range over the seeds; the seeds meeting the
    targets; and, over the independent campaigns, how often one campaign's estimate lies in
    another's 95% interval (:func:`mfi_control.uncertainty.interval_agreement`). Writes
    ``out_dir/seeds.json`` and one model file per seed."""
    from dataclasses import replace

    plan = plan or PlanConfig()
    out_dir = Path(out_dir)
    per_seed: dict[int, dict] = {}
    se_keys = [f'{m}_{se}' for m in ('A', 'B') for _, se in _INTERVAL_KINDS]
    est: dict[str, list] = {k: [] for k in ('A', 'B', *se_keys)}
    with progress_bar(len(seeds), 'seed campaigns', progress) as bar:
        for seed in seeds:
            p = replace(plan, seed=int(seed), excitation=replace(plan.excitation, seed=int(seed)))
            r = replace(request, out=out_dir / f'model_seed{seed}.yaml', report_dir=None)
            s = campaign_batch(r, p, progress=False)
            per_seed[int(seed)] = {src: {k: s['validation'][src][k] for k in
                                         ('median', 'p90', 'worst')}
                                   for src in ('truth', 'sensors') if src in s['validation']}
            if 'uncertainty' in s:
                est['A'].append(s['structured']['A'])
                est['B'].append(s['structured']['B'])
                for k in se_keys:
                    est[k].append(s['uncertainty'][k])
            bar.update(1)
    summary: dict = {'seeds': [int(x) for x in seeds], 'per_seed': per_seed, 'over_seeds': {},
                     'command': request.command}
    for src in ('truth', 'sensors'):
        for stat in ('median', 'p90', 'worst'):
            rows = [[np.inf if v[src][stat][k] is None else v[src][stat][k] for k in STATE_NAMES]
                    for v in per_seed.values() if src in v]
            if not rows:
                continue
            table = np.array(rows)
            summary['over_seeds'][f'{src}.{stat}'] = {
                k: {'median': float(np.median(table[:, j])), 'min': float(table[:, j].min()),
                    'max': float(table[:, j].max())} for j, k in enumerate(STATE_NAMES)}
    summary['seeds_meeting_targets'] = [
        x for x, v in per_seed.items() if 'truth' in v and all(
            v['truth']['median'][k] is not None and v['truth']['median'][k] < MEDIAN_TARGET
            and v['truth']['p90'][k] is not None and v['truth']['p90'][k] < P90_TARGET
            for k in STATE_NAMES[:3])]
    # Experiment i of a campaign with seed s uses seeds s + i (inputs, sensors), its held-out
    # experiments s + n .. s + n + n_val - 1: campaigns are independent only when these ranges
    # are disjoint (seeds 101 and 102 share 127 of 128 experiments).
    span = plan.n_experiments + request.validation_experiments
    ordered = sorted(int(s) for s in seeds)
    summary['seed_span'] = span
    summary['campaigns_share_seeds'] = any(b - a < span for a, b in pairwise(ordered))
    if len(est['A']) >= 2:  # do the 95% intervals hold the other campaigns' estimates?
        fitted = {m: np.all(np.array(est[f'{m}_se']) > 0, axis=0) for m in ('A', 'B')}
        summary['interval_agreement'] = {
            f'{m}.{kind}': interval_agreement(est[m], est[f'{m}_{se}'], mask=fitted[m])
            for m in ('A', 'B') for kind, se in _INTERVAL_KINDS}
        for key, v in summary['interval_agreement'].items():
            # The spread of the campaigns' estimates over the standard error they quote (RMS
            # over the campaigns), per fitted entry: 1 for calibrated standard errors.
            m, kind = key.split('.')
            se = dict(_INTERVAL_KINDS)[kind]
            sd = np.std(np.array(est[m]), axis=0, ddof=1)[fitted[m]]
            rms = np.sqrt(np.mean(np.array(est[f'{m}_{se}']) ** 2, axis=0))[fitted[m]]
            v['spread_over_se'] = {'median': float(np.median(sd / rms)),
                                   'min': float(np.min(sd / rms)), 'max': float(np.max(sd / rms))}
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / 'seeds.json').write_text(json.dumps(summary, indent=2))
    return summary


def validation_lines(val: dict) -> list[str]:
    """The validation distribution, one line per source and statistic."""
    lines = []
    for src in ('truth', 'sensors'):
        if src not in val:
            continue
        v = val[src]
        for stat in ('median', 'p90', 'worst'):
            nrmse = {k: None if x is None else round(x, 4) for k, x in v[stat].items()}
            lines.append(f'validation {stat} nRMSE ({src}, {v["n_experiments"]} experiments): '
                         + json.dumps(nrmse))
    return lines


def seeds_lines(summary: dict) -> list[str]:
    """What the `seeds` mode prints: each statistic over the seeds, the intervals' containment,
    the seeds meeting the targets."""
    n = len(summary['seeds'])
    lines = [f'over {n} seeds, {key} nRMSE (median [min, max]): ' + json.dumps(
        {k: f'{100 * x["median"]:.1f}% [{100 * x["min"]:.1f}, {100 * x["max"]:.1f}]'
         for k, x in v.items()}) for key, v in summary['over_seeds'].items()]
    if summary['campaigns_share_seeds']:
        lines.append(f'NOTE: seeds closer than {summary["seed_span"]} share experiments: the '
                     'campaigns are not independent (use seeds that far apart for the check of '
                     'the intervals)')
    for key, v in summary.get('interval_agreement', {}).items():
        label = ' (primary)' if key.endswith('.cluster') else ''
        lines.append(f'{key}{label}: other campaigns inside the 95% interval '
                     f'{100 * v["inside_other_interval"]:.1f}% (expected '
                     f'{100 * v["expected_inside_other_interval"]:.1f}%), pooled '
                     f'{100 * v["pooled_within_95"]:.1f}% (expected 95%), '
                     f'{v["n_entries"]} entries x {v["n_campaigns"]} campaigns; spread of the '
                     f'estimates / se median {v["spread_over_se"]["median"]:.2f} '
                     f'[{v["spread_over_se"]["min"]:.2f}, {v["spread_over_se"]["max"]:.2f}] '
                     '(expected 1)')
    lines.append('seeds meeting median < 10% and p90 < 20% (truth, every angle): '
                 f'{len(summary["seeds_meeting_targets"])}/{n}')
    return lines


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
    lines += validation_lines(summary.get('validation', {}))
    if 'uncertainty' in summary:
        unc = summary['uncertainty']
        with np.printoptions(precision=4, suppress=True, linewidth=120):
            for m in ('A', 'B'):  # the primary interval (cluster-robust), then the bootstrap
                lines.append(f'{m} rate rows, standard error (cluster-robust by experiment, '
                             f'primary; 95% interval = estimate -+ 1.96 se):\n'
                             f'{np.array(unc[f"{m}_se_cluster"])[3:]}')
            lines.append(f'B rate rows, bootstrap standard error:\n'
                         f'{np.array(unc["B_se_bootstrap"])[3:]}')
    lines.append('timings [s]: ' + json.dumps(summary['timings_s']))
    return lines
