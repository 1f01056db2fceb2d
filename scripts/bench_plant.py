"""Speed of the plant core: wingbeats per second on one core, and the ratio to real time.

Usage: ``python scripts/bench_plant.py [--batch 1000] [--wingbeats 2000] [--steps 100]
[--accuracy]``
Prints one insect (Plant, full per-sample result) and a batch (BatchPlant): per-sample arrays new
every wingbeat, reused (``out=``, as the identification campaigns step), and means only; then
the 6-DOF batch (``flight.dof = '6dof'``) beside the attitude one. Real time is 150
wingbeats/s. The JIT is warmed up before timing. ``--accuracy`` adds the 6-DOF blade-strip
error against the fine reference (mfi_sim.flight.strip_accuracy).
"""

from __future__ import annotations

import argparse
import os
import time

import _stack_env  # noqa: F401 (first: runs this script inside scripts/env.sh)

# One core: numba kernels here are serial; keep BLAS from spawning threads.
os.environ.setdefault('OMP_NUM_THREADS', '1')
os.environ.setdefault('NUMBA_NUM_THREADS', '1')

import numpy as np

from mfi_common.timing import WINGBEAT_FREQUENCY_HZ
from mfi_sim.params import FlightParams, NumericsParams, PlantConfig
from mfi_sim.plant import BatchPlant, KinematicCommand, Plant

# Real time: the nominal (paper's) wingbeat frequency.
REAL_TIME_WINGBEATS_PER_S = WINGBEAT_FREQUENCY_HZ
#: Batch target of both modes [wingbeats per CPU second, one core] (issue 10, item 1).
BATCH_TARGET_WB_S = 20_000


def _batch(cfg: PlantConfig, n_batch: int, batch_wingbeats: int, rng) -> dict:
    batch = BatchPlant(cfg, n_batch)
    batch.reset(thorax='steady')
    U = rng.uniform(-1, 1, (batch_wingbeats, n_batch, 3))
    out = {}
    # Samples into fresh arrays, samples into reused arrays (out=, as the campaigns do), means.
    for name, record, reuse in (('fresh', True, False), ('reused', True, True),
                                ('means', False, False)):
        wb = batch.step_wingbeat(U[0], WINGBEAT_FREQUENCY_HZ, record=record)
        t0, c0 = time.perf_counter(), time.process_time()
        for k in range(batch_wingbeats):
            wb = batch.step_wingbeat(U[k], WINGBEAT_FREQUENCY_HZ, record=record,
                                     out=wb if reuse else None)
        done = n_batch * batch_wingbeats
        out[f'batch_wb_s_{name}'] = done / (time.perf_counter() - t0)
        out[f'batch_cpu_wb_s_{name}'] = done / (time.process_time() - c0)
    return out


def run(
    n_batch: int = 1000, n_wingbeats: int = 2000, steps: int = 100, batch_wingbeats: int = 20
) -> dict:
    """Time the plant; returns the figures (wingbeats/s, ms per wingbeat, ratios to real time);
    the 6-DOF batch figures under the key '6dof'."""
    cfg = PlantConfig(numerics=NumericsParams(steps_per_wingbeat=steps))
    rng = np.random.default_rng(0)
    plant = Plant(cfg)
    cmds = [KinematicCommand(*rng.uniform(-1, 1, 3)) for _ in range(n_wingbeats)]
    plant.step_wingbeat(cmds[0])  # warm-up (JIT load/compile)
    t0, c0 = time.perf_counter(), time.process_time()
    for c in cmds:
        plant.step_wingbeat(c)
    single = n_wingbeats / (time.perf_counter() - t0)
    single_cpu = n_wingbeats / (time.process_time() - c0)
    out = {'single_wb_s': single, 'single_ms_per_wb': 1e3 / single,
           'single_cpu_wb_s': single_cpu, 'single_cpu_ms_per_wb': 1e3 / single_cpu}
    out.update(_batch(cfg, n_batch, batch_wingbeats, rng))
    cfg6 = PlantConfig(numerics=cfg.numerics, flight=FlightParams(dof='6dof'))
    out['6dof'] = _batch(cfg6, n_batch, batch_wingbeats, rng)
    return out


LABELS = {'fresh': 'samples, new arrays   ', 'reused': 'samples, reused (out=)',
          'means': 'means only            '}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument('--batch', type=int, default=1000, help='insects in the batch')
    ap.add_argument('--wingbeats', type=int, default=2000, help='wingbeats timed for one insect')
    ap.add_argument('--steps', type=int, default=100, help='steps per wingbeat')
    ap.add_argument('--accuracy', action='store_true', help='6-DOF blade-strip accuracy')
    a = ap.parse_args(argv)
    r = run(a.batch, a.wingbeats, a.steps)
    rt = REAL_TIME_WINGBEATS_PER_S
    print(f'steps per wingbeat: {a.steps}; per wall second, and [per CPU second of this '
          'process: the one-core figure, robust to other load on a shared machine]')
    print(
        f'one insect : {r["single_wb_s"]:9.0f} wingbeats/s = '
        f'{r["single_wb_s"] / rt:7.1f} x real time, '
        f'{r["single_ms_per_wb"]:.4f} ms per wingbeat [{r["single_cpu_ms_per_wb"]:.4f} ms CPU] '
        '(target < 0.2 ms)'
    )
    for mode, fig in (('attitude', r), ('6dof', r['6dof'])):
        for name, what in LABELS.items():
            v, v_cpu = fig[f'batch_wb_s_{name}'], fig[f'batch_cpu_wb_s_{name}']
            print(f'{mode:8s} batch N={a.batch} {what}: {v:9.0f} wingbeats/s = {v / rt:7.1f} x '
                  f'real time [{v_cpu:.0f} per CPU second = {v_cpu / rt:.1f} x; '
                  f'{v_cpu / BATCH_TARGET_WB_S:.2f} x the target {BATCH_TARGET_WB_S}]')
    for name in LABELS:
        ratio = r['6dof'][f'batch_cpu_wb_s_{name}'] / r[f'batch_cpu_wb_s_{name}']
        print(f'6dof / attitude, {LABELS[name].strip()}: {ratio:.2f}')
    if a.accuracy:
        from mfi_sim.flight import REFERENCE_STRIPS, strip_accuracy

        for k in (2, 3, 4, 6):
            e = strip_accuracy(k)
            print(f'{k} blade strips against {REFERENCE_STRIPS}: wingbeat-mean error / the body '
                  f'motion\'s part: force max {e["force_mean_max"]:.2%} (median '
                  f'{e["force_mean_median"]:.2%}), torque max {e["torque_mean_max"]:.2%} (median '
                  f'{e["torque_mean_median"]:.2%}); sample RMS error / RMS load: force '
                  f'{e["force_sample_rms_max"]:.2%}, torque {e["torque_sample_rms_max"]:.2%}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
