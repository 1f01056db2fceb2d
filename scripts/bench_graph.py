"""Closed-loop speed of the node graph (issue 5, item 11): wingbeats/s and real-time factor.

Measures, in one run of this script (mfi_bringup.graph_speed, mfi_bringup.bare_chain; `--only`
picks some, `--help` lists the options):

(a) graph: the full multi-process graph (plant, three sensors, excitation node, recorder; lockstep)
    started through mfi_bringup.launcher from the scenario (default scenarios/open_loop.yaml);
(b) bare: a bare message chain of the same topology doing no work (same node names, topics,
    message types and sizes, QoS, executor, sim time, barrier and hello), the floor the
    middleware and rclpy set for this topology; the ratio (a)/(b) says how close the real graph is;
(c) composed: the real graph in one process (run.composition: composed), recorder included;
(d) bare_composed: the bare chain in one process, the floor of (c).

(e) lifecycle (issue 12 items 1-2): the 6-process maneuver graph (scenarios/yaw_90.yaml, one
    wingbeat) with phase marks (mfi_common.phases): launcher start to the pre-flight hold and to
    wingbeat 0, and the stop (the last wingbeat to every process gone and the bag closed; the bag
    read back), medians of --lifecycle runs per --spawn mode (run.spawn), each process's phases;
(f) paced (item 5): the full graph paced at real time for --paced wingbeats: the latency from a
    wingbeat's publish to its command's arrival at the plant (p50, p99, max) and the late count;
(g) driver: the same for the loop hardware has (README, "Swap in hardware"): a driver sending
    /clock and the three readings per wingbeat (bag_replay_node, paced, replaying a lockstep hover
    flight of --paced wingbeats recorded first) and the LQR controller.

Speed is steady state: every plant (real or bare) logs its wingbeats per wall second over the
second half of the flight (real time: the 150 Hz wingbeat). Each figure is printed with its target.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import tempfile
from pathlib import Path

import _stack_env  # noqa: F401 (first: runs this script inside scripts/env.sh)

from mfi_bringup.graph_speed import (
    MEASURES,
    OPEN_LOOP,
    PHASES,
    BenchRunError,
    driver_latency,
    lifecycle,
    measure,
    paced_latency,
    phase_rows,
)
from mfi_common.timing import WINGBEAT_FREQUENCY_HZ

#: Targets of issue 5, item 11: (a) and (c) [wingbeats/s], the allowed ratio of (b) to (a), and
#: of issue 12 item 4: (c) as a share of (d).
TARGET_GRAPH, TARGET_COMPOSED, TARGET_RATIO, TARGET_COMPOSED_SHARE = 750.0, 3750.0, 1.3, 0.5
#: Issue 12 targets [s]: launcher start to the hold, to wingbeat 0; last wingbeat to all gone.
TARGET_HOLD_S, TARGET_FIRST_S, TARGET_STOP_S = 1.5, 2.0, 0.5
#: Issue 12 item 5: paced p99 latency [ms], and no late command.
TARGET_P99_MS = 2.0
EXTRA = ('lifecycle', 'paced', 'driver')


def _line(label: str, v: float, target: float | None = None) -> str:
    rt = WINGBEAT_FREQUENCY_HZ
    t = f' (target >= {target:.0f}: {"met" if v >= target else "NOT met"})' if target else ''
    return f'{label:38s} {v:8.0f} wingbeats/s = {v / rt:6.2f} x real time{t}'


def _met(v: float, target: float) -> str:
    return f'{v:6.2f} s (target <= {target:g}: {"met" if v <= target else "NOT met"})'


def print_lifecycle(repeats: int, out: str | None, spawns: tuple[str, ...]) -> None:
    res = lifecycle(repeats, out, spawns=spawns)
    print(f'lifecycle of the maneuver graph, median of {repeats}, spawn modes interleaved (load '
          f'average {os.getloadavg()[0]:.2f}); logs in {res["out"]}')
    for spawn in spawns:
        r = res[spawn]
        print(f'run.spawn: {spawn}')
        print(f'{"launcher start -> pre-flight hold":38s} {_met(r["hold_s"], TARGET_HOLD_S)}')
        print(f'{"launcher start -> first wingbeat":38s} {_met(r["first_s"], TARGET_FIRST_S)}')
        print(f'{"last wingbeat -> all gone, bag closed":38s} {_met(r["stop_s"], TARGET_STOP_S)}')
        for k in ('hold_s', 'first_s', 'stop_s'):
            print(f'  {k} samples: {", ".join(f"{s[k]:.2f}" for s in r["samples"])}')
        print(f'  bags read back: {[s["messages"] for s in r["samples"]]} messages')
        print('  per process, median [s]: ' + ', '.join(f'{a} -> {b}' for a, b in PHASES)
              + '; CPU [s] to main, to built (zygote: preloaded, last fork)')
        rows, total = phase_rows(r['procs'])
        print('\n'.join(rows) + f'\n  CPU to built, all processes: {total:.2f} s')


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--wingbeats', type=int, default=3000, help='wingbeats per run')
    ap.add_argument('--repeats', type=int, default=1, help='runs per figure (median)')
    ap.add_argument('--scenario', default=str(OPEN_LOOP))
    ap.add_argument('--out', help='folder for run logs (default: a temporary folder)')
    ap.add_argument('--only', default=','.join((*MEASURES, *EXTRA)),
                    help='comma list of ' + ', '.join((*MEASURES, *EXTRA)))
    ap.add_argument('--lifecycle', type=int, default=5, help='lifecycle runs (median)')
    ap.add_argument('--paced', type=int, default=10_000, help='paced wingbeats (real time)')
    ap.add_argument('--spawn', default='zygote,exec', help='lifecycle run.spawn modes')
    a = ap.parse_args(argv)
    asked = a.only.split(',')
    only = tuple(k for k in asked if k and k not in EXTRA)
    if 'lifecycle' in asked:
        print_lifecycle(a.lifecycle, a.out and os.path.join(a.out, 'lifecycle'),
                        tuple(a.spawn.split(',')))
    paced = [(label, fn, kind) for label, fn, kind in (
        ('(f) full simulated graph', paced_latency, 'paced'),
        ('(g) hardware loop: driver + LQR', driver_latency, 'driver')) if kind in asked]
    if paced:
        base = Path(a.out or tempfile.mkdtemp(prefix='bench_paced_'))
        print(f'paced at real time, {a.paced} wingbeats: latency from a wingbeat out to its '
              'command in')
    for label, fn, kind in paced:
        r = fn(a.paced, where := base / kind)
        ok = r['p99_ms'] < TARGET_P99_MS and r['late'] == 0
        print(f'{label:38s} p50 {r["p50_ms"]:.3f} ms, p99 {r["p99_ms"]:.3f} ms, max '
              f'{r["max_ms"]:.3f} ms over {r["count"]} commands, {r["late"]} late (target p99 < '
              f'{TARGET_P99_MS:g} ms and none late: {"met" if ok else "NOT met"}; load average '
              f'{os.getloadavg()[0]:.2f}); logs in {where}')
    if not only:
        return 0
    r = measure(a.wingbeats, a.repeats, a.out, a.scenario, only)
    print(f'steady-state speed over the second half of {a.wingbeats} lockstep wingbeats, '
          f'median of {a.repeats}; logs in {r["out"]}')
    if 'graph' in r:
        print(_line('(a) full graph, separate processes', r['graph'], TARGET_GRAPH))
    if 'bare' in r:
        print(_line('(b) bare chain, same topology', r['bare']))
    if 'graph' in r and 'bare' in r:
        ratio = r['bare'] / r['graph']
        print(f'{"ratio (b)/(a)":38s} {ratio:8.2f}x (target <= {TARGET_RATIO}: '
              f'{"met" if ratio <= TARGET_RATIO else "NOT met"}); (a)/(b) = {1 / ratio:.2f}')
    if 'composed' in r:
        print(_line('(c) full graph, composed process', r['composed'], TARGET_COMPOSED))
    if 'bare_composed' in r:
        print(_line('(d) bare chain, composed (floor of c)', r['bare_composed']))
    if 'composed' in r and 'bare_composed' in r:
        share = r['composed'] / r['bare_composed']
        print(f'{"ratio (c)/(d)":38s} {share:8.0%} (target >= {TARGET_COMPOSED_SHARE:.0%}: '
              f'{"met" if share >= TARGET_COMPOSED_SHARE else "NOT met"})')
    print(f'load average {os.getloadavg()[0]:.2f} at the end')
    for k in only:
        print(f'  {k} samples: {", ".join(f"{v:.0f}" for v in r[k + "_samples"])}')
    return 0


if __name__ == '__main__':
    with contextlib.suppress(KeyboardInterrupt):
        try:
            raise SystemExit(main())
        except BenchRunError as err:  # a graph run failed: one line with where its logs are
            raise SystemExit(f'[bench_graph] {err}') from None
    raise SystemExit(130)
