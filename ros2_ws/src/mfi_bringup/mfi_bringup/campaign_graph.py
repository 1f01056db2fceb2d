"""The identification campaign through the node graph: one long-lived graph per job, a bag each.

The experiments of a plan (mfi_control.experiments) are cut into `jobs` contiguous chunks; each
chunk is flown as flights of one graph from scenarios/identify.yaml (plant, ocelli, compass,
halteres, excitation node, recorder, and the flight driver) started once, as its own launcher
process (``python -m mfi_bringup.campaign_graph CONFIG RUN_DIR``), so parallel graphs get
separate ROS domains (the launcher reserves one per run) and signal handling stays per run.

Per flight: the plant starts flight 0 from its initial.* parameters and, after each flight's
closing command, the flight driver (mfi_bringup.flight_driver_node) resets it through
mfi/plant/reset to the next experiment's initial state; the sensors restart their noise streams
from the experiment's seed (`flight_seeds`) and the excitation node flies the experiment's inputs
(`schedule` with `schedule_flights`) when they see the wingbeat index go back. Sim time runs on
across resets, so the job's one bag holds its experiments in order, cut into flights by the
reader (mfi_control.bag_dataset.load_flights; docs/bags.md). The records are checked against the
plan (count and flown inputs of each flight) and fitted (mfi_control.fit_report).
"""

from __future__ import annotations

import copy
import itertools
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import yaml

from mfi_control.bag_dataset import BagDatasetError, load_bags, load_flights
from mfi_control.experiments import ExperimentRecord, ExperimentSpec, PlanConfig, plan_experiments
from mfi_control.fit_report import FitRequest, fit_and_write, held_out, progress_bar

from .launcher import MfiBringupError, load_config
from .launcher import run as launch

__all__ = ['TEMPLATE', 'CampaignError', 'campaign_graph', 'fly_graph', 'fly_graph_records',
           'job_graph', 'load_experiment_bags', 'split_jobs']

#: This module, run as a program for one job's graph (see :func:`_launch_one`).
MODULE = 'mfi_bringup.campaign_graph'
TEMPLATE = Path(__file__).resolve().parents[1] / 'scenarios' / 'identify.yaml'
SENSOR_NODES = ('ocelli', 'compass', 'halteres')
#: The excitation node's parameters a job sets (any others of the template stay).
_EXCITATION_KEYS = ('kind', 'distribution', 'amplitude', 'hold_wingbeats', 'offset', 'seed',
                    'schedule', 'schedule_flights')
#: The flight driver node of a job with more than one experiment.
DRIVER = ('flight_driver', {'package': 'mfi_bringup', 'executable': 'flight_driver_node'})
#: Poll period of the running graphs [s].
POLL_S = 0.1
#: Bound on a stopped launcher's shutdown [s] (it stops its own nodes first).
STOP_TIMEOUT_S = 30.0
#: A job's wall bound: the template's plus this much per wingbeat [s] (30 wingbeats/s, a tenth
#: of the graph's speed here).
WALL_S_PER_WINGBEAT = 1.0 / 30.0


class CampaignError(MfiBringupError):
    """A graph of the campaign failed or recorded something other than its plan."""


def split_jobs(experiments: Sequence[ExperimentSpec], jobs: int) -> list[list[ExperimentSpec]]:
    """`experiments` in at most `jobs` contiguous chunks of near-equal size (plan order)."""
    exps = list(experiments)
    n = max(1, min(int(jobs), len(exps)))
    bounds = np.linspace(0, len(exps), n + 1).round().astype(int)
    return [exps[a:b] for a, b in itertools.pairwise(bounds) if b > a]


def _schedule(spec: ExperimentSpec) -> list[float]:
    """The experiment's planned commands as schedule rows: (wingbeat, u) where u changes."""
    u = spec.commands()
    flat: list[float] = []
    for k in range(u.shape[0]):
        if k == 0 or np.any(u[k] != u[k - 1]):
            flat += [float(k), *map(float, u[k])]
    return flat


def job_graph(template: dict, specs: Sequence[ExperimentSpec], bag: Path, name: str = 'job',
              noiseless: bool = False) -> dict:
    """The launcher config of one job: the template flying `specs` as consecutive flights."""
    specs = list(specs)
    first = specs[0]
    if any(s.n_wingbeats != first.n_wingbeats for s in specs):
        raise CampaignError('experiments of one graph must have the same n_wingbeats')
    cfg = copy.deepcopy(template)
    run = cfg.setdefault('run', {})
    run['name'] = f'identify_{name}'
    # One wingbeat more than recorded: the readings of the last wingbeat flown may not reach the
    # bag before the flight ends; K full wingbeats need K + 1 flown (and command K + 1 closes).
    n_flown = int(first.n_wingbeats) + 1
    run['num_wingbeats'] = n_flown
    run['seed'] = int(first.sensor_seed)
    run['domain_id'] = 'auto'  # the launcher reserves a free one per run
    run['wall_timeout_s'] = float(run.get('wall_timeout_s', 300.0)) + (
        WALL_S_PER_WINGBEAT * (n_flown + 1) * len(specs))
    cfg.setdefault('initial', {}).update(
        roll=float(first.euler_rad[0]), pitch=float(first.euler_rad[1]),
        yaw=float(first.euler_rad[2]), angular_velocity=[float(v) for v in first.omega_rad_s],
        thorax='steady')
    nodes = cfg['nodes']
    nodes['plant']['parameters'] = {**(nodes['plant'].get('parameters') or {}),
                                    'num_flights': len(specs)}
    ex = nodes['excitation']
    p = {k: v for k, v in (ex.get('parameters') or {}).items() if k not in _EXCITATION_KEYS}
    rows = [_schedule(s) for s in specs]
    p.update(kind='schedule', schedule=[v for r in rows for v in r],
             schedule_flights=[len(r) // 4 for r in rows])
    ex['parameters'] = p
    for sensor in SENSOR_NODES:
        sp = {**(nodes[sensor].get('parameters') or {}),
              'flight_seeds': [int(s.sensor_seed) for s in specs]}
        if noiseless:
            sp['noise.std'] = 0.0
        nodes[sensor]['parameters'] = sp
    if len(specs) > 1:
        name_, node = DRIVER
        nodes[name_] = {**node, 'parameters': {
            'num_wingbeats': n_flown,
            'resets': [float(v) for s in specs[1:] for v in (*s.euler_rad, *s.omega_rad_s)]}}
    nodes['recorder']['parameters'] = {**(nodes['recorder'].get('parameters') or {}),
                                       'output': str(bag)}
    cfg['record'] = False
    return cfg


def _check_bag(bag: Path, specs: Sequence[ExperimentSpec]) -> list[ExperimentRecord]:
    """The bag's flights, one per experiment, each having flown its experiment's planned
    commands (else CampaignError)."""
    try:
        records = load_flights(bag)
    except ValueError as err:
        raise CampaignError(f'{bag}: {err}') from err
    if len(records) != len(specs):
        raise CampaignError(f'{bag}: {len(records)} flights recorded, {len(specs)} planned '
                            f'(experiments {specs[0].index}..{specs[-1].index})')
    for rec, spec in zip(records, specs, strict=True):
        if rec.flown.shape[0] < spec.n_wingbeats or not np.array_equal(
                rec.flown, spec.commands(rec.flown.shape[0])):
            raise CampaignError(f'experiment {spec.index}: {rec.name} does not hold the planned '
                                'inputs (another graph on its ROS domain?)')
    return records


def load_experiment_bags(paths: Sequence[Path],
                         experiments: Sequence[ExperimentSpec]) -> list[ExperimentRecord]:
    """Records of a graph campaign (the flights of its bags, in order), cut to the planned
    length (see job_graph)."""
    return _cut(load_bags(paths), experiments)


def _cut(records: Sequence[ExperimentRecord],
         experiments: Sequence[ExperimentSpec]) -> list[ExperimentRecord]:
    if len(records) != len(experiments):
        raise CampaignError(f'{len(records)} flights in the bags, {len(experiments)} planned')
    return [r.truncated(e.n_wingbeats) for r, e in zip(records, experiments, strict=True)]


def fly_graph(
    experiments: Sequence[ExperimentSpec],
    run_dir: Path,
    jobs: int = 1,
    noiseless: bool = False,
    template: Path = TEMPLATE,
    progress: Callable[[int], None] | None = None,
) -> list[Path]:
    """Fly the experiments through `jobs` graphs at a time, each a contiguous chunk of them as
    flights of one graph (one start-up per job); the bags in plan order (flights in order).

    Raises CampaignError naming the failed job and its log folder.
    """
    return fly_graph_records(experiments, run_dir, jobs, noiseless, template, progress)[0]


def fly_graph_records(
    experiments: Sequence[ExperimentSpec],
    run_dir: Path,
    jobs: int = 1,
    noiseless: bool = False,
    template: Path = TEMPLATE,
    progress: Callable[[int], None] | None = None,
) -> tuple[list[Path], list[ExperimentRecord]]:
    """:func:`fly_graph`, and the records of the bags (read once, as each job ends: the other
    jobs fly meanwhile), cut to the planned length."""
    tmpl = yaml.safe_load(Path(template).read_text())
    run_dir = Path(run_dir).resolve()  # the nodes run in their own folders: absolute bag paths
    run_dir.mkdir(parents=True, exist_ok=True)
    chunks = split_jobs(experiments, jobs)
    running: list[tuple[subprocess.Popen, list[ExperimentSpec], Path]] = []
    bags = []
    records: dict[Path, list[ExperimentRecord]] = {}
    try:
        for chunk in chunks:
            job_dir = run_dir / f'exp_{chunk[0].index:04d}-{chunk[-1].index:04d}'
            job_dir.mkdir(parents=True, exist_ok=True)
            cfg_path = job_dir / 'job.yaml'
            graph = job_graph(tmpl, chunk, job_dir / 'bag', job_dir.name, noiseless)
            cfg_path.write_text(yaml.safe_dump(graph, sort_keys=False))
            with open(job_dir / 'launch.log', 'w') as log:
                proc = subprocess.Popen(
                    [sys.executable, '-m', MODULE, str(cfg_path), str(job_dir / 'graph')],
                    stdout=log, stderr=subprocess.STDOUT)
            running.append((proc, chunk, job_dir / 'bag'))
            bags.append(job_dir / 'bag')
        while running:
            for item in list(running):
                proc, chunk, bag = item
                try:
                    code = proc.wait(timeout=POLL_S)
                except subprocess.TimeoutExpired:
                    continue
                running.remove(item)
                if code != 0:
                    raise CampaignError(
                        f'experiments {chunk[0].index}..{chunk[-1].index}: graph run failed '
                        f'(status {code}); see {bag.parent / "launch.log"} and '
                        f'{bag.parent / "graph" / "logs"}')
                records[bag] = _cut(_check_bag(bag, chunk), chunk)
                if progress is not None:
                    progress(len(chunk))
    finally:
        for proc, _, _ in running:
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)  # the launcher stops its nodes cleanly
                proc.wait(timeout=STOP_TIMEOUT_S)
    return bags, [r for b in bags for r in records[b]]


def campaign_graph(request: FitRequest, plan: PlanConfig | None = None, jobs: int = 1,
                   run_dir: str | Path | None = None, progress: bool = True) -> dict:
    """Fly the plan and its held-out validation experiments (``request.validation_experiments``,
    the batch path's same ones) through the graph, read the bags, fit and report the same
    validation distribution as the batch path."""
    plan = plan or PlanConfig()
    run_dir = Path(run_dir or Path('runs') / f'identify-{time.strftime("%Y%m%d-%H%M%S")}')
    exps = plan_experiments(plan)
    vexp = held_out(plan, request)
    t0 = time.monotonic()
    try:  # the bags are read as each job ends, while the others fly
        with progress_bar(len(exps), 'graph experiments', progress) as bar:
            paths, records = fly_graph_records(exps, run_dir, jobs, request.noiseless,
                                               progress=bar.update)
        timings = {'campaign_graph_s': time.monotonic() - t0}
        with progress_bar(len(vexp), 'graph validation experiments', progress) as bar:
            vpaths, vrecs = fly_graph_records(vexp, run_dir / 'validation', jobs,
                                              request.noiseless, progress=bar.update)
    except BagDatasetError as err:
        raise CampaignError(str(err)) from err
    timings['validation_graph_s'] = time.monotonic() - t0 - timings['campaign_graph_s']
    return fit_and_write(records, plan, vrecs, request, 'bags (graph campaign)', paths, vpaths,
                         timings)


def _launch_one(argv: list[str]) -> int:
    """``CONFIG RUN_DIR``: run one job's graph in this process (exit 0 if it ran cleanly)."""
    config_path, run_dir = argv
    return 0 if launch(load_config(config_path), Path(run_dir)).ok else 1


if __name__ == '__main__':
    sys.exit(_launch_one(sys.argv[1:]))
