"""Closed-loop speed of the node graph against its bare floor (scripts/bench_graph.py).

Four figures, each the plant's steady speed (wingbeats per wall second over the second half of a
lockstep flight, which excludes start-up, discovery and JIT warm-up):

* graph: the full multi-process graph (plant, three sensors, excitation node, recorder) started
  through the launcher from a scenario (default scenarios/open_loop.yaml);
* bare: the bare chain of the same topology doing no work (mfi_bringup.bare_chain);
* composed: the real graph in one process (run.composition: composed), recorder included;
* bare_composed: the bare chain in one process, the floor of composed.
"""

from __future__ import annotations

import statistics
import tempfile
from pathlib import Path

from .bare_chain import run_bare, steady_speed
from .launcher import load_config
from .launcher import run as launch

__all__ = ['MEASURES', 'OPEN_LOOP', 'measure', 'run_graph']

MEASURES = ('graph', 'bare', 'composed', 'bare_composed')
OPEN_LOOP = Path(__file__).resolve().parents[1] / 'scenarios' / 'open_loop.yaml'


def run_graph(scenario: Path, num_wingbeats: int, run_dir: Path, composed: bool = False) -> float:
    """Run the real graph through the launcher; return the plant's steady speed [wb/s]."""
    config = load_config(scenario)
    config.setdefault('run', {}).update(
        num_wingbeats=num_wingbeats, mode='lockstep',
        composition='composed' if composed else 'separate')
    result = launch(config, run_dir, log=lambda *a: None)
    if not result.ok:
        raise RuntimeError(f'graph run failed: {result.reason}; see {run_dir}')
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
