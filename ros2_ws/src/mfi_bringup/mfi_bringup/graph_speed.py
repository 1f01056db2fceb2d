"""Closed-loop speed of the node graph against its bare floor (scripts/bench_graph.py).

Four figures, each the plant's steady speed (wingbeats per wall second over the second half of a
lockstep flight, which excludes start-up, discovery and JIT warm-up):

* graph: the full multi-process graph (plant, three sensors, excitation node, recorder) started
  through the launcher from a scenario (default scenarios/open_loop.yaml);
* bare: the bare chain of the same topology doing no work (mfi_bringup.bare_chain);
* composed: the real graph in one process (run.composition: composed), recorder included;
* bare_composed: the bare chain in one process, the floor of composed.

Start-up and stop (:func:`lifecycle`: the maneuver graph's phases, per spawn mode), and paced
latency at real time: :func:`paced_latency` (the full simulated graph, the plant's round trip)
and :func:`driver_latency` (the hardware loop: a driver sending the readings, and the LQR).

And for the identification campaign through the graph (scripts/bench_identify.py --graph):
:func:`campaign_speed` times `fly_graph` for a plan against its floor, the campaign's wingbeats
at the steady speed of the identification graph (one long flight of scenarios/identify.yaml)
plus one start-up (launcher start to the first wingbeat of that flight).
"""

from __future__ import annotations

import json
import re
import statistics
import tempfile
import time
from pathlib import Path

from mfi_common import latency

from .bare_chain import BenchRunError, run_bare, steady_speed
from .launcher import load_config
from .launcher import run as launch

__all__ = ['HOVER', 'MEASURES', 'OPEN_LOOP', 'PHASES', 'campaign_speed', 'driver_latency',
           'identify_graph_speed', 'lifecycle', 'lifecycle_run', 'measure', 'paced_latency',
           'phase_rows', 'run_graph']

MEASURES = ('graph', 'bare', 'composed', 'bare_composed')
OPEN_LOOP = Path(__file__).resolve().parents[1] / 'scenarios' / 'open_loop.yaml'
#: The closed-loop hover under sensor noise: the driver latency's recorded readings.
HOVER = OPEN_LOOP.with_name('hover_noise.yaml')


def run_graph(scenario: Path, num_wingbeats: int, run_dir: Path, composed: bool = False) -> float:
    """Run the real graph through the launcher; return the plant's steady speed [wb/s]."""
    config = load_config(scenario)
    config.setdefault('run', {}).update(
        num_wingbeats=num_wingbeats, mode='lockstep',
        composition='composed' if composed else 'separate')
    result = launch(config, run_dir, log=lambda *a: None)
    if not result.ok:
        raise BenchRunError(f'graph run failed: {result.reason}; see {run_dir}')
    log = run_dir / 'logs' / ('composed.log' if composed else 'plant.log')
    return steady_speed(log.read_text(), run_dir)


def measure(num_wingbeats: int = 3000, repeats: int = 1, out: str | Path | None = None,
            scenario: str | Path = OPEN_LOOP,
            only: tuple[str, ...] = MEASURES) -> dict[str, float]:
    """Measure every figure in `only` `repeats` times (interleaved); return the medians [wb/s],
    the samples (``<figure>_samples``) and the log folder (``out``)."""
    unknown = sorted(set(only) - set(MEASURES))
    if unknown:
        raise ValueError(f'only: {unknown[0]!r}; allowed: {", ".join(MEASURES)}')
    out = Path(out) if out else Path(tempfile.mkdtemp(prefix='bench_graph_'))
    samples: dict[str, list[float]] = {k: [] for k in only}
    for rep in range(repeats):
        for key in only:
            where = out / f'{key}-{rep}'
            if key in ('graph', 'composed'):
                v = run_graph(Path(scenario), num_wingbeats, where, composed=key == 'composed')
            else:
                v = run_bare(num_wingbeats, where, composed=key == 'bare_composed')
            samples[key].append(v)
    result: dict = {k: statistics.median(v) for k, v in samples.items()}
    result.update({f'{k}_samples': v for k, v in samples.items()})
    result['out'] = str(out)
    return result


#: A log line's wall time (rclpy: "[INFO] [1765929600.123456789] [plant]: ...").
_LOG_TIME = re.compile(r'\[(\d+\.\d+)\] \[[^\]]+\]: (.*)$')
#: The plant's line when wingbeat 0 is flown (mfi_sim.plant_node).
FIRST_WINGBEAT = 'flying: command 0 answered the hold'


def log_time(text: str, marker: str) -> float | None:
    """Wall time [s since the epoch] of the first log line containing `marker`."""
    for line in text.splitlines():
        m = _LOG_TIME.search(line)
        if m and marker in m.group(2):
            return float(m.group(1))
    return None


def identify_graph_speed(num_wingbeats: int, run_dir: Path) -> tuple[float, float]:
    """One long flight of the identification graph (scenarios/identify.yaml as a campaign's job
    flies it): its steady speed [wb/s] and its start-up [s], launcher start to wingbeat 0."""
    import yaml

    from .campaign_graph import TEMPLATE

    config = yaml.safe_load(TEMPLATE.read_text())
    config['run'].update(num_wingbeats=num_wingbeats, domain_id='auto')
    config['nodes']['recorder']['parameters']['output'] = str(Path(run_dir).resolve() / 'bag')
    t0 = time.time()
    result = launch(config, run_dir, log=lambda *a: None)
    if not result.ok:
        raise BenchRunError(f'graph run failed: {result.reason}; see {run_dir}')
    text = (Path(run_dir) / 'logs' / 'composed.log').read_text()
    first = log_time(text, FIRST_WINGBEAT)
    if first is None:
        raise BenchRunError(f'no first-wingbeat line in {run_dir}')
    return steady_speed(text, Path(run_dir)), first - t0


def campaign_speed(n_experiments: int, n_wingbeats: int, jobs: int, out: Path) -> dict:
    """Wall time of `fly_graph` for a default plan of that shape [s] and its wingbeats."""
    from mfi_control.experiments import PlanConfig, plan_experiments

    from .campaign_graph import fly_graph

    exps = plan_experiments(PlanConfig(n_experiments=n_experiments, n_wingbeats=n_wingbeats))
    t0 = time.monotonic()
    fly_graph(exps, out, jobs)
    return {'wall_s': time.monotonic() - t0, 'wingbeats': n_experiments * n_wingbeats}


# ------------------------------------------------------------------- start-up and stop (item 1, 2)
#: The maneuver graph of issue 12 items 1-2 (plant, three sensors, controller, recorder).
MANEUVER = Path(__file__).resolve().parents[1] / 'scenarios' / 'yaw_90.yaml'
#: The plant's log line when the pre-flight hold goes out (mfi_sim.plant_node).
HOLD = 'published the pre-flight hold'
#: Per-process phases scripts/bench_graph.py shows (from -> to: mfi_common.phases marks and the
#: launcher's times).
PHASES = (('spawned', 'main'), ('main', 'built'), ('built', 'ready'), ('stop requested', 'exit'),
          ('exit', 'gone'))


def phase_rows(procs: dict[str, dict[str, float]]) -> tuple[list[str], float]:
    """One line per process of a lifecycle result: the PHASES durations [s], then its CPU to
    `main` and to `built` [s]; and the CPU to `built` of all of them [s]."""
    nan, total, rows = float('nan'), 0.0, []
    for name, ph in procs.items():
        ph = dict(ph)
        for key in ('built', 'ready', 'cpu built'):  # the marks are 'built <node name>', ...
            ph.setdefault(key, next((v for k, v in ph.items() if k.startswith(key)), nan))
        if ph['ready'] != ph['ready']:
            ph['ready'] = ph['built']  # the plant and the recorder: their own checks
        cells = [ph.get(b, nan) - ph.get(a, nan) for a, b in PHASES]
        cpu = [ph.get('cpu main', nan), ph['cpu built']]
        total += cpu[1]
        rows.append(f'  {name:10s} ' + ' '.join(f'{c:6.2f}' for c in cells) + ' | '
                    + ' '.join(f'{c:5.2f}' for c in cpu))
    return rows, total


_PHASE = re.compile(r'^\[phase\] (\d+\.\d+) (.*?)(?: \[cpu=(\d+\.\d+)\])?$')


def _phases(log: Path) -> dict[str, float]:
    """{label: wall time} of a node log's phase marks (mfi_common.phases), first of each, and
    {'cpu ' + label: CPU time so far}."""
    out: dict[str, float] = {}
    for line in log.read_text(errors='replace').splitlines():
        m = _PHASE.match(line)
        if m:
            label = m.group(2).split(' (')[0]
            out.setdefault(label, float(m.group(1)))
            if m.group(3):
                out.setdefault(f'cpu {label}', float(m.group(3)))
    return out


def lifecycle_run(run_dir: Path, scenario: Path = MANEUVER, spawn: str | None = None) -> dict:
    """One 1-wingbeat run of `scenario` with phase marks: launcher start to the hold and to
    wingbeat 0, the stop (wingbeat 0, the last, to every process gone and the bag closed) and
    each process's phases [s from the launcher's start], the zygote's too (run.spawn: zygote;
    `spawn` None: the scenario's or the default); BenchRunError if it failed or its bag does not
    read."""
    import os

    from mfi_common import bags

    from .launcher import ZYGOTE, load_config

    config = load_config(scenario)
    config.setdefault('run', {}).update(num_wingbeats=1, domain_id='auto')
    if spawn is not None:
        config['run']['spawn'] = spawn
    env = dict(os.environ, MFI_PHASE_TIMES='1')
    result = launch(config, run_dir, env=env, log=lambda *a: None)
    if not result.ok:
        raise BenchRunError(f'graph run failed: {result.reason}; see {run_dir}')
    summary = bags.bag_summary(result.bag)  # the bag is complete and reads
    timing = json.loads((Path(run_dir) / 'timing.json').read_text())
    t0 = timing['start']
    plant_log = (Path(run_dir) / 'logs' / 'plant.log').read_text()
    hold, first = log_time(plant_log, HOLD), log_time(plant_log, FIRST_WINGBEAT)
    procs = {}
    for name, spawned in timing['spawned'].items():
        ph = {k: v if k.startswith('cpu') else v - t0
              for k, v in _phases(Path(run_dir) / 'logs' / f'{name}.log').items()}
        ph['spawned'] = spawned - t0
        ph['gone'] = timing['gone'].get(name, timing['end']) - t0
        procs[name] = ph
    if ZYGOTE in timing:  # its marks: 'zygote loaded <node>' as it forks each
        ph = {k: v if k.startswith('cpu') else v - t0
              for k, v in _phases(Path(run_dir) / 'logs' / f'{ZYGOTE}.log').items()}
        ph['spawned'] = timing[ZYGOTE] - t0
        ph['main'], ph['cpu main'] = ph['zygote preloaded'], ph['cpu zygote preloaded']
        ph['built'], ph['cpu built'] = (max(v for k, v in ph.items() if k.startswith(
            f'{p}zygote loaded')) for p in ('', 'cpu '))  # its last fork
        procs[ZYGOTE] = ph
    return {'hold_s': hold - t0, 'first_s': first - t0, 'stop_s': timing['end'] - first,
            'launcher_stop_s': timing['stop'] - t0, 'end_s': timing['end'] - t0,
            'messages': sum(t.count for t in summary.topics), 'procs': procs}


def lifecycle(repeats: int = 5, out: str | Path | None = None, scenario: Path = MANEUVER,
              spawns: tuple[str | None, ...] = (None,)) -> dict:
    """`repeats` lifecycle runs per run.spawn mode of `spawns` (interleaved run by run): per
    mode, the medians of the figures and of each process's phases."""
    out = Path(out) if out else Path(tempfile.mkdtemp(prefix='bench_lifecycle_'))
    runs: dict = {m: [] for m in spawns}
    for i in range(repeats):
        for m in spawns:
            runs[m].append(lifecycle_run(out / f'{m or "run"}-{i}', scenario, m))
    result: dict = {'out': str(out)}
    for m, rs in runs.items():
        med = {k: statistics.median(r[k] for r in rs) for k in ('hold_s', 'first_s', 'stop_s')}
        procs: dict[str, dict[str, float]] = {}
        for name in rs[0]['procs']:
            keys = set.intersection(*(set(r['procs'][name]) for r in rs))
            procs[name] = {k: statistics.median(r['procs'][name][k] for r in rs) for k in keys}
        result[m] = {**med, 'samples': rs, 'procs': procs}
    return result


# ----------------------------------------------------------------------- paced latency (item 5)
def paced_latency(num_wingbeats: int, run_dir: Path, scenario: Path = OPEN_LOOP) -> dict:
    """The full graph in paced mode at real time: the plant's command latency figures [ms] (from
    a wingbeat's publish to its command's arrival) and the late count."""
    config = load_config(scenario)
    config.setdefault('run', {}).update(num_wingbeats=num_wingbeats, mode='paced',
                                        real_time_factor=1.0, domain_id='auto')
    result = launch(config, run_dir, log=lambda *a: None)
    if not result.ok:
        raise BenchRunError(f'graph run failed: {result.reason}; see {run_dir}')
    return _latency(Path(run_dir) / 'logs' / 'plant.log', run_dir)


def _latency(log: Path, run_dir: Path) -> dict:
    found = latency.parse(log.read_text())
    if found is None:
        raise BenchRunError(f'no latency line in {log.name}; see {run_dir}')
    return found


def driver_latency(num_wingbeats: int, run_dir: Path, scenario: Path = HOVER) -> dict:
    """The hardware-shaped loop in paced mode at real time: a driver standing in for the insect
    (mfi_bringup.bag_replay_node: /clock and the three readings per wingbeat, as hardware would
    send them) and the LQR controller, nothing else. The readings are those of a lockstep flight
    of `scenario` (plant, sensors, controller) recorded first. Returns the driver's latency
    figures [ms] (from a wingbeat's readings out to its command in) and the late count."""
    run_dir = Path(run_dir)
    config = load_config(scenario)
    config.setdefault('run', {}).update(num_wingbeats=num_wingbeats, mode='lockstep',
                                        domain_id='auto')
    recorded = launch(config, run_dir / 'recorded', log=lambda *a: None)
    if not recorded.ok:
        raise BenchRunError(f'graph run failed: {recorded.reason}; see {run_dir / "recorded"}')
    replay = {
        'run': {'name': 'driver_paced', 'domain_id': 'auto'},
        'record': False,
        'setpoint': config.get('setpoint') or {},
        'nodes': {
            'driver': {'package': 'mfi_bringup', 'executable': 'bag_replay_node',
                       'parameters': {'bag': str(recorded.bag), 'mode': 'paced',
                                      'real_time_factor': 1.0, 'compare_commands': False}},
            'controller': config['nodes']['controller'],
        },
    }
    result = launch(replay, run_dir / 'replay', log=lambda *a: None)
    if not result.ok:
        raise BenchRunError(f'driver run failed: {result.reason}; see {run_dir / "replay"}')
    return _latency(run_dir / 'replay' / 'logs' / 'driver.log', run_dir / 'replay')
