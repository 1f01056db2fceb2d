"""The identification campaign through the node graph: one graph per experiment, a bag each.

Each experiment of a plan (mfi_control.experiments) becomes a launcher config from
scenarios/identify.yaml (plant, ocelli, compass, halteres, excitation node, recorder) with its
initial state, sensor seed and inputs, and is flown as its own launcher process
(``python -m mfi_bringup.campaign_graph CONFIG RUN_DIR``), so parallel graphs get separate ROS
domains (the launcher reserves one per run) and signal handling stays per run. The bags are then
read, checked against the plan and fitted (mfi_control.fit_report).
"""

from __future__ import annotations

import copy
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import yaml

from mfi_control.bag_dataset import BagDatasetError, load_bags
from mfi_control.experiments import ExperimentRecord, ExperimentSpec, PlanConfig, plan_experiments
from mfi_control.fit_report import FitRequest, fit_and_write, held_out, progress_bar

from .launcher import MfiBringupError, load_config
from .launcher import run as launch

__all__ = ['TEMPLATE', 'CampaignError', 'campaign_graph', 'experiment_graph', 'fly_graph',
           'load_experiment_bags']

#: This module, run as a program for one experiment graph (see :func:`_launch_one`).
MODULE = 'mfi_bringup.campaign_graph'
TEMPLATE = Path(__file__).resolve().parents[1] / 'scenarios' / 'identify.yaml'
SENSOR_NODES = ('ocelli', 'compass', 'halteres')
#: The excitation node's parameters an experiment sets (any others of the template stay).
_EXCITATION_KEYS = ('kind', 'distribution', 'amplitude', 'hold_wingbeats', 'offset', 'seed',
                    'schedule')
#: Poll period of the running graphs [s].
POLL_S = 0.1
#: Bound on a stopped launcher's shutdown [s] (it stops its own nodes first).
STOP_TIMEOUT_S = 30.0


class CampaignError(MfiBringupError):
    """A graph of the campaign failed or recorded something other than its plan."""


def experiment_graph(template: dict, spec: ExperimentSpec, bag: Path,
                     noiseless: bool = False) -> dict:
    """The launcher config of one experiment: the template with its initial state, seeds and
    inputs."""
    cfg = copy.deepcopy(template)
    run = cfg.setdefault('run', {})
    run['name'] = f'identify_{spec.index:04d}'
    # One wingbeat more than recorded: when the plant has flown its last wingbeat the run ends, and
    # the readings of that wingbeat may not reach the bag; K full wingbeats need K + 1 flown.
    run['num_wingbeats'] = int(spec.n_wingbeats) + 1
    run['seed'] = int(spec.sensor_seed)
    run['domain_id'] = 'auto'  # the launcher reserves a free one per run
    cfg.setdefault('initial', {}).update(
        roll=float(spec.euler_rad[0]), pitch=float(spec.euler_rad[1]),
        yaw=float(spec.euler_rad[2]), angular_velocity=[float(v) for v in spec.omega_rad_s],
        thorax='steady')
    nodes = cfg['nodes']
    ex = spec.excitation
    p = {k: v for k, v in (nodes['excitation'].get('parameters') or {}).items()
         if k not in _EXCITATION_KEYS}
    if ex.basis == 'inputs' and ex.lead_in_wingbeats == 0:
        # the node draws them itself: default_rng([seed, 0, block])
        p.update(kind='random', distribution=ex.distribution,
                 amplitude=[float(a) for a in ex.amplitude], hold_wingbeats=int(ex.hold_wingbeats),
                 offset=[float(o) for o in ex.offset], seed=int(ex.seed))
    else:  # any other basis or a lead-in: the same draws, as a schedule of changes
        u = spec.commands()
        flat: list[float] = []
        for k in range(u.shape[0]):
            if k == 0 or np.any(u[k] != u[k - 1]):
                flat += [float(k), *map(float, u[k])]
        p.update(kind='schedule', schedule=flat)
    nodes['excitation']['parameters'] = p
    if noiseless:
        for name in SENSOR_NODES:
            nodes[name]['parameters'] = {**(nodes[name].get('parameters') or {}), 'noise.std': 0.0}
    nodes['recorder']['parameters'] = {**(nodes['recorder'].get('parameters') or {}),
                                       'output': str(bag)}
    cfg['record'] = False
    return cfg


def _check_bag(bag: Path, spec: ExperimentSpec) -> None:
    """The bag reads and its flown commands are the planned ones (else CampaignError)."""
    try:
        (rec,) = load_bags([bag])
    except ValueError as err:
        raise CampaignError(f'experiment {spec.index}: {err}') from err
    if rec.flown.shape[0] < spec.n_wingbeats or not np.array_equal(
            rec.flown, spec.commands(rec.flown.shape[0])):
        raise CampaignError(f'experiment {spec.index}: the bag {bag} does not hold the planned '
                            'inputs (another graph on its ROS domain?)')


def load_experiment_bags(paths: Sequence[Path],
                         experiments: Sequence[ExperimentSpec]) -> list[ExperimentRecord]:
    """Records of a graph campaign, cut to the planned length (see experiment_graph)."""
    return [r.truncated(e.n_wingbeats) for r, e in zip(load_bags(paths), experiments, strict=True)]


def fly_graph(
    experiments: Sequence[ExperimentSpec],
    run_dir: Path,
    jobs: int = 1,
    noiseless: bool = False,
    template: Path = TEMPLATE,
    progress: Callable[[int], None] | None = None,
) -> list[Path]:
    """Fly each experiment through its own graph, ``jobs`` at a time; the bags in plan order.

    Raises CampaignError naming the failed experiment and its log folder.
    """
    tmpl = yaml.safe_load(Path(template).read_text())
    run_dir = Path(run_dir).resolve()  # the nodes run in their own folders: absolute bag paths
    run_dir.mkdir(parents=True, exist_ok=True)
    queue = list(experiments)
    running: list[tuple[subprocess.Popen, ExperimentSpec, Path]] = []
    try:
        while queue or running:
            while queue and len(running) < max(1, jobs):
                spec = queue.pop(0)
                exp_dir = run_dir / f'exp_{spec.index:04d}'
                exp_dir.mkdir(parents=True, exist_ok=True)
                cfg_path = exp_dir / 'experiment.yaml'
                graph = experiment_graph(tmpl, spec, exp_dir / 'bag', noiseless)
                cfg_path.write_text(yaml.safe_dump(graph, sort_keys=False))
                with open(exp_dir / 'launch.log', 'w') as log:
                    proc = subprocess.Popen(
                        [sys.executable, '-m', MODULE, str(cfg_path), str(exp_dir / 'graph')],
                        stdout=log, stderr=subprocess.STDOUT)
                running.append((proc, spec, exp_dir / 'bag'))
            for item in list(running):
                proc, spec, bag = item
                try:
                    code = proc.wait(timeout=POLL_S)
                except subprocess.TimeoutExpired:
                    continue
                running.remove(item)
                if code != 0:
                    raise CampaignError(
                        f'experiment {spec.index}: graph run failed (status {code}); see '
                        f'{bag.parent / "launch.log"} and {bag.parent / "graph" / "logs"}')
                _check_bag(bag, spec)
                if progress is not None:
                    progress(1)
    finally:
        for proc, _, _ in running:
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)  # the launcher stops its nodes cleanly
                proc.wait(timeout=STOP_TIMEOUT_S)
    return [run_dir / f'exp_{s.index:04d}' / 'bag' for s in experiments]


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
    with progress_bar(len(exps), 'graph experiments', progress) as bar:
        paths = fly_graph(exps, run_dir, jobs, request.noiseless, progress=bar.update)
    timings = {'campaign_graph_s': time.monotonic() - t0}
    with progress_bar(len(vexp), 'graph validation experiments', progress) as bar:
        vpaths = fly_graph(vexp, run_dir / 'validation', jobs, request.noiseless,
                           progress=bar.update)
    timings['validation_graph_s'] = time.monotonic() - t0 - timings['campaign_graph_s']
    t1 = time.monotonic()
    try:
        records = load_experiment_bags(paths, exps)
        vrecs = load_experiment_bags(vpaths, vexp)
    except BagDatasetError as err:
        raise CampaignError(str(err)) from err
    timings['read_bags_s'] = time.monotonic() - t1
    return fit_and_write(records, plan, vrecs, request, 'bags (graph campaign)', paths, vpaths,
                         timings)


def _launch_one(argv: list[str]) -> int:
    """``CONFIG RUN_DIR``: run one experiment graph in this process (exit 0 if it ran cleanly)."""
    config_path, run_dir = argv
    return 0 if launch(load_config(config_path), Path(run_dir)).ok else 1


if __name__ == '__main__':
    sys.exit(_launch_one(sys.argv[1:]))
