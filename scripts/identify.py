#!/usr/bin/env python3
"""System identification of Eq. 12 (issue 6): fly experiments, record bags, fit A and B.

    scripts/identify.py campaign --experiments 128 --wingbeats 20 --jobs 2 --out model.yaml
    scripts/identify.py campaign --batch --experiments 128 --out model.yaml    # in-process path
    scripts/identify.py fit runs/identify-*/exp_*/bag --out model.yaml         # existing bags

`campaign` flies N open-loop experiments THROUGH THE NODE GRAPH (scenarios/identify.yaml: plant,
ocelli, compass, halteres, excitation node, recorder), each from random initial conditions near
hover (the plant node's initial.*) under seeded random inputs, one graph per experiment on its own
ROS domain (the launcher reserves one per run), `--jobs` graphs at a time, a bag each; then a fresh
50-wingbeat validation experiment (Fig. 8), then the fit. `--batch` flies the same plan in-process
(mfi_sim BatchPlant + the sensor cores: same seeds, initial conditions and inputs). A progress bar
with an ETA goes to stderr. Needs `source scripts/env.sh` for the graph path.

Writes the model YAML (A, B, period, provenance, fit statistics) and, in the report folder
(default <out>.report/), validation_fig8.png, validation_fig8_truth.png and identify.json.
Exit status 0, 1 on a failed graph run, 2 on bad input (the error names the problem).
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import shlex
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml

from mfi_control.bag_dataset import load_bags
from mfi_control.campaign import (
    ExperimentRecord,
    ExperimentSpec,
    PlanConfig,
    fly_batch,
    plan_experiments,
    plan_segments,
)
from mfi_control.excitation import ExcitationConfig, InitialConditionConfig
from mfi_control.identification import (
    IdentificationConfig,
    IdentificationReport,
    Segment,
    identify,
    structure_closeness,
)
from mfi_control.model_file import IdentifiedModel, save_model
from mfi_control.uncertainty import fit_uncertainty, interval_agreement
from mfi_control.validation import (
    DEFAULT_VALIDATION_EXPERIMENTS,
    plot_validation_distribution,
    validation_distribution,
)

ROOT = Path(__file__).resolve().parents[1]
TEMPLATE = ROOT / 'scenarios' / 'identify.yaml'
DEFAULT_MODEL = ROOT / 'ros2_ws' / 'src' / 'mfi_control' / 'config' / 'identified_model.yaml'
#: Fig. 8: a 50-wingbeat validation experiment.
VALIDATION_WINGBEATS = 50
#: Default validation inputs (issue 11, docs/identification.md): the campaign's torque basis scaled
#: so each axis gains about the same rate per hold (0.45 rad/s: 33 x 3 x 0.0045 roll,
#: 5.2 x 3 x 0.018 pitch, 44 x 3 x 0.0022 yaw) and 50 open-loop wingbeats stay near hover (90% of
#: the experiments within 19 deg; the former (0.006, 0.06, 0.008) left 10% beyond 32-50 deg, where
#: Euler kinematics and gyroscopic coupling dominate, and barely moved roll).
VALIDATION_AMPLITUDE = (0.0045, 0.018, 0.0022)
#: Wingbeats flown at trim before the validation inputs start: the first wingbeat's command acts
#: on the rate after it too (delayed input), which an open-loop prediction from the first state
#: cannot know; at trim there is nothing to miss (median roll error 8% -> 3%, issue 11).
VALIDATION_LEAD_IN_WINGBEATS = 1
#: Held-out validation experiments (issue 11: the error as a distribution, >= 20).
VALIDATION_EXPERIMENTS = DEFAULT_VALIDATION_EXPERIMENTS
#: Validation initial state: half-widths 2 deg and 0.05 rad/s (a near-hover start; larger rates
#: drift the 50-wingbeat record out of the linear range by themselves).
VALIDATION_INITIAL = InitialConditionConfig(angle_amplitude_rad=0.035, rate_amplitude_rad_s=0.05)
SENSOR_NODES = ('ocelli', 'compass', 'halteres')


# ----------------------------------------------------------------------------- progress
class Progress:
    """`label done/total [####....] elapsed, ETA` on one stderr line."""

    def __init__(self, total: int, label: str, stream=sys.stderr, width: int = 30) -> None:
        self.total, self.label, self.stream, self.width = total, label, stream, width
        self.t0 = time.monotonic()

    def __call__(self, done: int, total: int | None = None) -> None:
        total = total or self.total
        el = time.monotonic() - self.t0
        eta = el / done * (total - done) if done else float('nan')
        fill = int(self.width * done / total)
        self.stream.write(
            f'\r{self.label} {done}/{total} [{"#" * fill}{"." * (self.width - fill)}] '
            f'{el:6.1f} s, ETA {eta:6.1f} s'
        )
        if done >= total:
            self.stream.write('\n')
        self.stream.flush()


# ----------------------------------------------------------------------------- graph path
def experiment_graph(
    template: dict, spec: ExperimentSpec, bag: Path, noiseless: bool = False
) -> dict:
    """The launcher config of one experiment: the template with its initial state, seeds and
    inputs."""
    cfg = copy.deepcopy(template)
    run = cfg.setdefault('run', {})
    run['name'] = f'identify_{spec.index:04d}'
    # One wingbeat more than recorded: when the plant has flown its last wingbeat the run ends, and
    # the readings of that wingbeat may not reach the bag (the graph stops); K full wingbeats need
    # K + 1 flown.
    run['num_wingbeats'] = int(spec.n_wingbeats) + 1
    run['seed'] = int(spec.sensor_seed)
    init = cfg.setdefault('initial', {})
    init.update(
        roll=float(spec.euler_rad[0]),
        pitch=float(spec.euler_rad[1]),
        yaw=float(spec.euler_rad[2]),
        angular_velocity=[float(v) for v in spec.omega_rad_s],
        thorax='steady',
    )
    nodes = cfg['nodes']
    ex = spec.excitation
    p = dict(nodes['excitation'].get('parameters') or {})
    for key in (
        'kind',
        'distribution',
        'amplitude',
        'hold_wingbeats',
        'offset',
        'seed',
        'schedule',
    ):
        p.pop(key, None)
    if ex.basis == 'inputs' and ex.lead_in_wingbeats == 0:
        # the node draws them itself: default_rng([seed, 0, block])
        p.update(
            kind='random',
            distribution=ex.distribution,
            amplitude=[float(a) for a in ex.amplitude],
            hold_wingbeats=int(ex.hold_wingbeats),
            offset=[float(o) for o in ex.offset],
            seed=int(ex.seed),
        )
    else:  # any other basis: the same draws, handed to the node as a schedule
        u = spec.commands()
        flat: list[float] = []
        for k in range(u.shape[0]):
            if k == 0 or np.any(u[k] != u[k - 1]):
                flat += [float(k), *map(float, u[k])]
        p.update(kind='schedule', schedule=flat)
    nodes['excitation']['parameters'] = p
    if noiseless:
        for name in SENSOR_NODES:
            q = dict(nodes[name].get('parameters') or {})
            q['noise.std'] = 0.0
            nodes[name]['parameters'] = q
    rec = dict(nodes['recorder'].get('parameters') or {})
    rec['output'] = str(bag)
    nodes['recorder']['parameters'] = rec
    cfg['record'] = False
    return cfg


def _bag_matches_plan(bag: Path, spec: ExperimentSpec) -> bool:
    """True if the bag reads and its flown commands are the planned ones (integrity check)."""
    try:
        (rec,) = load_bags([bag])
    except ValueError:
        return False
    planned = spec.commands(rec.flown.shape[0])
    return rec.flown.shape[0] >= spec.n_wingbeats and bool(np.array_equal(rec.flown, planned))


def load_experiment_bags(paths: Sequence[Path], experiments: Sequence[ExperimentSpec]):
    """Records of a graph campaign, cut to the planned length (see experiment_graph)."""
    return [r.truncated(e.n_wingbeats) for r, e in zip(load_bags(paths), experiments, strict=True)]


def fly_graph(
    experiments: Sequence[ExperimentSpec],
    run_dir: Path,
    jobs: int = 1,
    noiseless: bool = False,
    template: Path = TEMPLATE,
    progress: Callable[[int, int], None] | None = None,
) -> list[Path]:
    """Fly each experiment through its own graph (`scripts/launch.py`), `jobs` at a time.

    Each graph is a separate launcher process, so parallel graphs get separate ROS domains (the
    launcher reserves one per run) and signal handling stays per run. Returns the bag paths in
    plan order; raises RuntimeError naming the failed experiment and its log folder.
    """
    tmpl = yaml.safe_load(Path(template).read_text())
    run_dir.mkdir(parents=True, exist_ok=True)
    queue = list(experiments)
    running: list[tuple[subprocess.Popen, ExperimentSpec, Path]] = []
    bags: dict[int, Path] = {}
    done = 0
    try:
        while queue or running:
            while queue and len(running) < max(1, jobs):
                spec = queue.pop(0)
                exp_dir = run_dir / f'exp_{spec.index:04d}'
                exp_dir.mkdir(parents=True, exist_ok=True)
                bag = exp_dir / 'bag'
                cfg_path = exp_dir / 'experiment.yaml'
                graph = experiment_graph(tmpl, spec, bag, noiseless)
                graph['run']['domain_id'] = 'auto'  # the launcher reserves a free one per run
                cfg_path.write_text(yaml.safe_dump(graph, sort_keys=False))
                cmd = [
                    sys.executable,
                    str(ROOT / 'scripts' / 'launch.py'),
                    str(cfg_path),
                    '--run-dir',
                    str(exp_dir / 'graph'),
                ]
                log = open(exp_dir / 'launch.log', 'w')  # noqa: SIM115 - closed by the child
                proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=ROOT)
                log.close()
                running.append((proc, spec, bag))
            for item in list(running):
                proc, spec, bag = item
                try:
                    code = proc.wait(timeout=0.1)
                except subprocess.TimeoutExpired:
                    continue
                running.remove(item)
                if code == 0 and not _bag_matches_plan(bag, spec):
                    raise RuntimeError(
                        f'experiment {spec.index}: the bag {bag} does not hold the planned '
                        'inputs (another graph on its ROS domain?)')
                if code != 0:
                    raise RuntimeError(
                        f'experiment {spec.index}: graph run failed (status {code}); see '
                        f'{bag.parent / "launch.log"} and {bag.parent / "graph" / "logs"}'
                    )
                bags[spec.index] = bag
                done += 1
                if progress is not None:
                    progress(done, len(experiments))
    finally:
        for proc, _, _ in running:
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)  # the launcher stops its nodes cleanly
                proc.wait(timeout=30)
    return [bags[s.index] for s in experiments]


# ----------------------------------------------------------------------------- fit and report
def validation_plan(
    plan: PlanConfig,
    amplitude: Sequence[float] = VALIDATION_AMPLITUDE,
    wingbeats: int = VALIDATION_WINGBEATS,
    initial: InitialConditionConfig = VALIDATION_INITIAL,
    n_experiments: int = VALIDATION_EXPERIMENTS,
    lead_in_wingbeats: int = VALIDATION_LEAD_IN_WINGBEATS,
) -> PlanConfig:
    """Fresh held-out experiments for Fig. 8: planned with ``offset = plan.n_experiments``, so
    their seeds and initial-condition draw are disjoint from the fit's."""
    return replace(
        plan,
        n_experiments=n_experiments,
        n_wingbeats=wingbeats,
        excitation=replace(
            plan.excitation, amplitude=tuple(amplitude), lead_in_wingbeats=lead_in_wingbeats
        ),
        initial=initial,
        max_angle_rad=np.inf,
    )


def lag_prediction(fit, segment: Segment) -> np.ndarray:
    """Open-loop prediction with the delayed-input term: x+ = A x + B_now u(k) + B_prev u(k-1)."""
    y, u = segment.y, segment.u
    x = np.empty_like(y)
    x[0] = y[0]
    for k in range(y.shape[0] - 1):
        x[k + 1] = fit.A @ x[k] + fit.B_now @ u[k] + fit.B_prev @ u[max(k - 1, 0)]
    return x


def _nrmse(pred: np.ndarray, meas: np.ndarray) -> dict:
    rng = np.ptp(meas, axis=0)
    e = np.sqrt(np.mean((pred - meas) ** 2, axis=0)) / np.where(rng > 0, rng, np.nan)
    return dict(zip(('roll', 'pitch', 'yaw', 'w_x', 'w_y', 'w_z'), map(float, e), strict=True))


def fit_and_report(
    records: Sequence[ExperimentRecord],
    plan: PlanConfig,
    validation: Sequence[ExperimentRecord] | ExperimentRecord | None,
    fit: str = 'structured',
    input_lag: bool = True,
    report_dir: Path | None = None,
    identification: IdentificationConfig | None = None,
) -> tuple[IdentificationReport, dict, dict]:
    """Fit the records, validate on the held-out records; returns (report, statistics,
    validation).

    The validation is a distribution over the held-out records (mfi_control.validation): per
    state the median, 90th percentile and worst nRMSE against truth and sensors; the figures show
    Fig. 8 for the median experiment and the spread.
    """
    segs = plan_segments(records, plan)
    t0 = time.perf_counter()
    report = identify(segs, plan.period_s, identification, input_lag)
    fit_s = time.perf_counter() - t0
    stats = report.statistics()
    stats['structured']['structure_closeness'] = structure_closeness(
        report.structured.A, report.structured.B, plan.period_s
    ).as_dict()
    stats['structured']['A'] = report.structured.A.tolist()
    stats['structured']['B'] = report.structured.B.tolist()
    stats['model_fit'] = fit
    stats['fit_s'] = fit_s
    if fit == 'structured':  # standard errors and 95% intervals of every entry (issue 11)
        stats['uncertainty'] = fit_uncertainty(
            segs, plan.period_s, input_lag, config=identification).as_dict()
    stats['n_records'] = len(records)
    val: dict = {}
    if isinstance(validation, ExperimentRecord):
        validation = [validation]
    if validation:
        chosen = report.structured if fit == 'structured' else report.unconstrained
        dist = validation_distribution(chosen.A, chosen.B, validation)
        val = dist.as_dict()
        sources = {'sensors': dist.sensors, 'truth': dist.truth}
        for source, sd in sources.items():
            if sd is None:
                continue
            if input_lag:
                lag = [
                    list(_nrmse(lag_prediction(chosen, seg), seg.y).values())
                    for seg in sd.segments
                ]
                val[source]['median_with_input_lag_term'] = dict(
                    zip(STATE_KEYS, map(float, np.median(lag, axis=0)), strict=True)
                )
            if report_dir is not None:
                name = (
                    'validation_fig8.png' if source == 'sensors' else 'validation_fig8_truth.png'
                )
                plot_validation_distribution(
                    sd, report_dir / name, title=f'{fit} LTI model vs simulation ({source})'
                )
        stats['validation'] = val
    return report, stats, val


STATE_KEYS = ('roll', 'pitch', 'yaw', 'w_x', 'w_y', 'w_z')


def run(
    mode: str,
    out: str | Path,
    plan: PlanConfig | None = None,
    bags: Sequence[str | Path] = (),
    batch: bool = False,
    jobs: int = 1,
    run_dir: str | Path | None = None,
    report_dir: str | Path | None = None,
    noiseless: bool = False,
    fit: str = 'structured',
    input_lag: bool = True,
    validation_amplitude: Sequence[float] = VALIDATION_AMPLITUDE,
    validation_bag: str | Path | Sequence[str | Path] | None = None,
    command: str = '',
    validation_experiments: int = VALIDATION_EXPERIMENTS,
    progress: bool = True,
    identification: IdentificationConfig | None = None,
) -> dict:
    """`campaign` (graph or batch) or `fit` (bags): writes the model, returns a JSON summary."""
    plan = plan or PlanConfig()
    out = Path(out)
    report_dir = Path(report_dir) if report_dir else out.with_suffix('.report')
    report_dir.mkdir(parents=True, exist_ok=True)
    vplan = validation_plan(plan, validation_amplitude, n_experiments=validation_experiments)
    t0 = time.monotonic()
    timings: dict = {}
    bag_list: list[str] = []
    vrec: list[ExperimentRecord] = []
    if isinstance(validation_bag, str | Path):
        validation_bag = [validation_bag]
    if mode == 'campaign':
        exps = plan_experiments(plan)
        vexp = plan_experiments(vplan, offset=plan.n_experiments)
        if batch:
            bar = Progress(plan.n_wingbeats, 'batch wingbeats') if progress else None
            records = fly_batch(exps, noiseless, plan.frequency_hz, bar)
            timings['campaign_s'] = time.monotonic() - t0
            vrec = fly_batch(vexp, noiseless, plan.frequency_hz)
            source = 'batch'
        else:
            run_dir = Path(run_dir or ROOT / 'runs' / f'identify-{time.strftime("%Y%m%d-%H%M%S")}')
            bar = Progress(len(exps), 'graph experiments') if progress else None
            paths = fly_graph(exps, run_dir, jobs, noiseless, progress=bar)
            timings['campaign_graph_s'] = time.monotonic() - t0
            vpaths = fly_graph(vexp, run_dir / 'validation', jobs, noiseless)
            t1 = time.monotonic()
            records = load_experiment_bags(paths, exps)
            vrec = load_experiment_bags(vpaths, vexp)
            timings['read_bags_s'] = time.monotonic() - t1
            bag_list = [str(p) for p in paths]
            source = 'bags (graph campaign)'
    elif mode == 'fit':
        records = load_bags(list(bags))
        bag_list = [str(b) for b in bags]
        if validation_bag:
            vrec = load_bags(list(validation_bag))
        source = 'bags'
    else:
        raise ValueError(f"mode: expected 'campaign' or 'fit', found {mode!r}")
    report, stats, _ = fit_and_report(
        records, plan, vrec, fit, input_lag, report_dir, identification
    )
    timings['total_s'] = time.monotonic() - t0
    stats['timings_s'] = timings
    chosen = report.structured if fit == 'structured' else report.unconstrained
    prov = {
        'source': source,
        'command': command,
        'config': plan.as_dict(),
        'validation_config': vplan.as_dict(),
        'seed': int(plan.seed),
        'noiseless_sensors': bool(noiseless),
        'initial_rate_note': 'initial rates are wingbeat means; the plant starts on the hover '
        'orbit (mfi_sim.trim.hover_rate_offset)',
        'bags': [os.path.relpath(b, ROOT) if Path(b).is_absolute() else b for b in bag_list],
        'validation_bags': [str(b) for b in validation_bag] if validation_bag else None,
    }
    model = IdentifiedModel(
        A=chosen.A,
        B=chosen.B,
        wingbeat_period_s=plan.period_s,
        provenance=prov,
        fit_statistics=stats,
    )
    save_model(out, model)
    summary = {'model': str(out), 'report_dir': str(report_dir), 'source': source, **stats}
    (report_dir / 'identify.json').write_text(json.dumps(summary, indent=2, default=str))
    return summary


def seed_sweep(
    seeds: Sequence[int], out_dir: str | Path, plan: PlanConfig | None = None, **kwargs
) -> dict:
    """Batch campaign for each seed (plan seed and excitation seed): the validation statistics
    per seed and, per statistic and state, the median and range over the seeds."""
    plan = plan or PlanConfig()
    out_dir = Path(out_dir)
    per_seed = {}
    estimates: dict[str, list] = {'A': [], 'B': [], 'A_se': [], 'B_se': [], 'A_se_bootstrap': [],
                                  'B_se_bootstrap': []}
    for seed in seeds:
        p = replace(plan, seed=int(seed), excitation=replace(plan.excitation, seed=int(seed)))
        s = run('campaign', out_dir / f'model_seed{seed}.yaml', p, batch=True, progress=False,
                **kwargs)
        per_seed[int(seed)] = {
            src: {k: s['validation'][src][k] for k in ('median', 'p90', 'worst')}
            for src in ('truth', 'sensors')}
        per_seed[int(seed)]['B22'] = np.asarray(s[s['model_fit']]['B'])[3:].tolist()
        if 'uncertainty' in s:
            estimates['A'].append(np.asarray(s['structured']['A']))
            estimates['B'].append(np.asarray(s['structured']['B']))
            for k in ('A_se', 'B_se', 'A_se_bootstrap', 'B_se_bootstrap'):
                estimates[k].append(np.asarray(s['uncertainty'][k]))
        print(f'seed {seed}: truth median', json.dumps(
            {k: round(v, 4) for k, v in per_seed[int(seed)]['truth']['median'].items()}),
            '| p90', json.dumps(
            {k: round(v, 4) for k, v in per_seed[int(seed)]['truth']['p90'].items()}),
            file=sys.stderr)
    summary: dict = {'seeds': [int(x) for x in seeds], 'per_seed': per_seed, 'over_seeds': {}}
    for src in ('truth', 'sensors'):
        for stat in ('median', 'p90', 'worst'):
            table = np.array([[per_seed[x][src][stat][k] for k in STATE_KEYS] for x in per_seed])
            summary['over_seeds'][f'{src}.{stat}'] = {
                k: {'median': float(np.median(table[:, j])), 'min': float(table[:, j].min()),
                    'max': float(table[:, j].max())} for j, k in enumerate(STATE_KEYS)}
    ok = [x for x in per_seed if all(
        per_seed[x]['truth']['median'][k] < 0.10 and per_seed[x]['truth']['p90'][k] < 0.20
        for k in STATE_KEYS[:3])]
    summary['seeds_meeting_targets'] = ok
    if len(estimates['A']) >= 2:  # do the 95% intervals hold the other campaigns' estimates?
        summary['interval_agreement'] = {
            f'{m}.{kind}': interval_agreement(estimates[m], estimates[f'{m}_{se}'])
            for m in ('A', 'B') for kind, se in (('ols', 'se'), ('bootstrap', 'se_bootstrap'))}
    (out_dir / 'seeds.json').write_text(json.dumps(summary, indent=2))
    return summary


def validate_model(model_path: str | Path, plan: PlanConfig | None = None,
                   validation_amplitude: Sequence[float] = VALIDATION_AMPLITUDE,
                   validation_experiments: int = VALIDATION_EXPERIMENTS) -> dict:
    """The validation distribution of a model file on the batch path: the held-out experiments
    of ``plan`` (what a campaign with that plan would validate on)."""
    from mfi_control.model_file import load_model

    plan = plan or PlanConfig()
    model = load_model(model_path)
    vplan = validation_plan(plan, validation_amplitude, n_experiments=validation_experiments)
    recs = fly_batch(plan_experiments(vplan, offset=plan.n_experiments), False, plan.frequency_hz)
    return validation_distribution(model.A, model.B, recs).as_dict()


def _floats3(text: str) -> tuple[float, float, float]:
    vals = [float(v) for v in text.split(',')]
    if len(vals) == 1:
        vals *= 3
    if len(vals) != 3:
        raise argparse.ArgumentTypeError(f'expected 1 or 3 comma-separated numbers, got {text!r}')
    return (vals[0], vals[1], vals[2])


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest='mode', required=True)
    d = PlanConfig()
    for name in ('campaign', 'fit', 'seeds', 'validate'):
        s = sub.add_parser(name)
        s.add_argument('--out', default=str(DEFAULT_MODEL), help='model YAML to write')
        s.add_argument(
            '--report-dir', default=None, help='figures and JSON (default <out>.report)'
        )
        s.add_argument(
            '--fit',
            default='structured',
            choices=['structured', 'unconstrained'],
            help='which fit becomes the model',
        )
        s.add_argument('--no-input-lag', action='store_true', help='plain one-step regression')
        s.add_argument(
            '--max-angle-deg',
            type=float,
            default=float(np.degrees(d.max_angle_rad)),
            help='near-hover gate',
        )
        s.add_argument('--wingbeats', type=int, default=d.n_wingbeats)
        s.add_argument('--seed', type=int, default=d.seed)
        s.add_argument('--experiments', type=int, default=d.n_experiments)
        s.add_argument(
            '--distribution',
            default=d.excitation.distribution,
            choices=['uniform', 'gaussian', 'prbs'],
        )
        s.add_argument('--basis', default=d.excitation.basis, choices=['inputs', 'torque'])
        s.add_argument(
            '--amplitude',
            type=_floats3,
            default=d.excitation.amplitude,
            help='a or a0,a1,a2 (per input, or per roll,pitch,yaw in the torque basis)',
        )
        s.add_argument('--hold', type=int, default=d.excitation.hold_wingbeats)
        s.add_argument(
            '--angle-deg',
            type=float,
            default=float(np.degrees(d.initial.angle_amplitude_rad)),
            help='initial angle half-width',
        )
        s.add_argument(
            '--rate',
            type=float,
            default=d.initial.rate_amplitude_rad_s,
            help='initial mean-rate half-width [rad/s]',
        )
        s.add_argument('--validation-amplitude', type=_floats3, default=VALIDATION_AMPLITUDE)
        s.add_argument(
            '--validation-experiments',
            type=int,
            default=VALIDATION_EXPERIMENTS,
            help='held-out validation experiments (campaign; seeds after the fit\'s)',
        )
        if name == 'validate':
            s.add_argument('--model', default=str(DEFAULT_MODEL), help='model YAML to validate')
        if name == 'seeds':
            s.add_argument('--seeds', type=lambda t: [int(x) for x in t.split(',')],
                           required=True, help='comma-separated campaign seeds (batch path)')
        elif name == 'campaign':
            s.add_argument('--batch', action='store_true', help='in-process batch path, no ROS')
            s.add_argument('--jobs', type=int, default=1, help='graphs flown in parallel')
            s.add_argument(
                '--run-dir', default=None, help='bags go here (default runs/identify-*)'
            )
            s.add_argument('--noiseless', action='store_true', help='zero sensor noise')
        else:
            s.add_argument('bags', nargs='+', help='experiment bags')
            s.add_argument(
                '--validation-bag', action='append', default=None,
                help='held-out experiment bag (repeat for a validation distribution)')
    a = p.parse_args(argv)
    try:
        plan = PlanConfig(
            n_experiments=a.experiments,
            n_wingbeats=a.wingbeats,
            excitation=ExcitationConfig(
                distribution=a.distribution,
                amplitude=a.amplitude,
                hold_wingbeats=a.hold,
                seed=a.seed,
                basis=a.basis,
            ),
            initial=InitialConditionConfig(
                angle_amplitude_rad=float(np.radians(a.angle_deg)), rate_amplitude_rad_s=a.rate
            ),
            seed=a.seed,
            max_angle_rad=float(np.radians(a.max_angle_deg)),
        )
        if a.mode == 'validate':
            val = validate_model(a.model, plan, a.validation_amplitude, a.validation_experiments)
            for src in ('truth', 'sensors'):
                for stat in ('median', 'p90', 'worst'):
                    print(f'validation {stat} nRMSE ({src}, {val[src]["n_experiments"]} '
                          'experiments):',
                          json.dumps({k: round(x, 4) for k, x in val[src][stat].items()}))
            return 0
        if a.mode == 'seeds':
            out_dir = Path(a.report_dir or 'runs/identify-seeds')
            summary = seed_sweep(
                a.seeds, out_dir, plan, fit=a.fit, input_lag=not a.no_input_lag,
                validation_amplitude=a.validation_amplitude,
                validation_experiments=a.validation_experiments,
                command='scripts/identify.py ' + shlex.join(argv))
            for key, v in summary['over_seeds'].items():
                print(f'over {len(a.seeds)} seeds, {key} nRMSE (median [min, max]):', json.dumps(
                    {k: f'{100 * x["median"]:.1f}% [{100 * x["min"]:.1f}, {100 * x["max"]:.1f}]'
                     for k, x in v.items()}))
            for key, v in summary.get('interval_agreement', {}).items():
                print(f'{key}: other campaigns inside the 95% interval',
                      f'{100 * v["inside_other_interval"]:.1f}% (expected',
                      f'{100 * v["expected_inside_other_interval"]:.1f}%), pooled',
                      f'{100 * v["pooled_within_95"]:.1f}% (expected 95%)')
            print('seeds meeting median < 10% and p90 < 20% (truth, every angle):',
                  f'{len(summary["seeds_meeting_targets"])}/{len(a.seeds)}')
            return 0
        s = run(
            a.mode,
            a.out,
            plan,
            bags=getattr(a, 'bags', ()),
            batch=getattr(a, 'batch', False),
            jobs=getattr(a, 'jobs', 1),
            run_dir=getattr(a, 'run_dir', None),
            report_dir=a.report_dir,
            noiseless=getattr(a, 'noiseless', False),
            fit=a.fit,
            input_lag=not a.no_input_lag,
            validation_amplitude=a.validation_amplitude,
            validation_bag=getattr(a, 'validation_bag', None),
            validation_experiments=a.validation_experiments,
            command='scripts/identify.py ' + shlex.join(argv),
        )
    except RuntimeError as err:
        print(f'identify: {err}', file=sys.stderr)
        return 1
    except ValueError as err:
        print(f'identify: {type(err).__name__}: {err}', file=sys.stderr)
        return 2
    np.set_printoptions(precision=4, suppress=True, linewidth=120)
    key = s['model_fit']
    print(f'model ({key} fit, from {s["source"]}) written to {s["model"]}')
    print('A =\n', np.array(s[key]['A']), '\nB =\n', np.array(s[key]['B']))
    print('closeness (unconstrained):', json.dumps(s['unconstrained']['structure_closeness']))
    print(
        'condition number:',
        round(s['unconstrained']['condition_number'], 3),
        '| residual rms:',
        json.dumps(s['unconstrained']['residual_rms']),
    )
    val = s.get('validation', {})
    for src in ('truth', 'sensors'):
        if src not in val:
            continue
        v = val[src]
        for stat in ('median', 'p90', 'worst'):
            print(
                f'validation {stat} nRMSE ({src}, {v["n_experiments"]} experiments):',
                json.dumps({k: round(x, 4) for k, x in v[stat].items()}),
            )
    if 'uncertainty' in s:
        u = s['uncertainty']
        print('B22 bootstrap standard error:\n', np.array(u['B_se_bootstrap'])[3:])
    print('timings [s]:', json.dumps(s['timings_s']))
    return 0


if __name__ == '__main__':
    sys.exit(main())
