#!/usr/bin/env python3
"""Speed of the Eq. 12 fit (issue 6): both fits of 10,000 wingbeats of data; target < 1 s.

python scripts/bench_identify.py [--wingbeats 10000]
python scripts/bench_identify.py --graph [--shapes 128x20,32x200] [--jobs 2] [--out DIR]

--graph (issue 12 item 3): the graph campaign (mfi_bringup.campaign_graph.fly_graph, one graph
per job flying its experiments as flights) for each shape EXPERIMENTSxWINGBEATS, against its
floor: the planned wingbeats at the steady speed of one long flight of the identification graph
plus one start-up (launcher start to wingbeat 0), both measured in the same run; target: within
1.5x of the floor. Noisy on a shared machine: note the load, repeat.
"""

from __future__ import annotations

import argparse
import sys
import time

import _stack_env  # noqa: F401 (first: runs this script inside scripts/env.sh)
import numpy as np

from mfi_common.timing import wingbeat_period_s
from mfi_control.identification import Segment, identify

#: Issue 6 target: the fit of 10,000 wingbeats takes under one second.
TARGET_S = 1.0
#: Issue 12 item 3: a graph campaign within this factor of its floor.
TARGET_CAMPAIGN_RATIO = 1.5
#: Wingbeats of the long flight that gives the identification graph's steady speed.
SPEED_WINGBEATS = 3000


def run(wingbeats: int = 10_000, segment_wingbeats: int = 20, seed: int = 0) -> float:
    """Seconds for identify() (both fits, input-lag term) on random data of that many wingbeats."""
    rng = np.random.default_rng(seed)
    segs = [
        Segment(
            rng.standard_normal((segment_wingbeats, 6)),
            rng.standard_normal((segment_wingbeats, 3)),
        )
        for _ in range(wingbeats // segment_wingbeats)
    ]
    t0 = time.perf_counter()
    identify(segs, wingbeat_period_s(), None, True)
    return time.perf_counter() - t0


def graph(shapes: str, jobs: int, out: str | None) -> None:
    """Print each campaign shape's wall time, floor and ratio (see the module docstring)."""
    import os
    import tempfile
    from pathlib import Path

    from mfi_bringup.graph_speed import campaign_speed, identify_graph_speed

    root = Path(out or tempfile.mkdtemp(prefix='bench_campaign_'))
    runs = {}
    for shape in shapes.split(','):
        n, k = (int(v) for v in shape.split('x'))
        runs[shape] = (n, k, campaign_speed(n, k, jobs, root / shape))
    # The graph's speed before and after the campaigns; the faster one (and its start-up) makes
    # the floor: the lower floor, so the ratio is not flattered by a slow moment of the machine.
    speeds = [identify_graph_speed(SPEED_WINGBEATS, root / f'speed-{i}') for i in range(2)]
    rate, startup = max(speeds)
    print(f'identification graph: {rate:.0f} wingbeats/s steady ({SPEED_WINGBEATS} wingbeats; '
          f'samples {", ".join(f"{v:.0f}" for v, _ in speeds)}), start-up {startup:.2f} s; '
          f'load average {os.getloadavg()[0]:.2f}; logs in {root}')
    for n, k, r in runs.values():
        floor = r['wingbeats'] / rate + startup
        ratio = r['wall_s'] / floor
        print(f'campaign {n} x {k} wingbeats, --jobs {jobs}: {r["wall_s"]:.1f} s; floor '
              f'{floor:.1f} s ({r["wingbeats"]} wb / {rate:.0f} wb/s + {startup:.2f} s); ratio '
              f'{ratio:.2f} (target <= {TARGET_CAMPAIGN_RATIO}: '
              f'{"met" if ratio <= TARGET_CAMPAIGN_RATIO else "NOT met"})')


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--wingbeats', type=int, default=10_000)
    p.add_argument('--graph', action='store_true', help='the graph campaign against its floor')
    p.add_argument('--shapes', default='128x20,32x200', help='EXPERIMENTSxWINGBEATS, ...')
    p.add_argument('--jobs', type=int, default=2)
    p.add_argument('--out', help='run folder of --graph (default: a temporary one)')
    a = p.parse_args(argv)
    if a.graph:
        graph(a.shapes, a.jobs, a.out)
        return 0
    s = min(run(a.wingbeats) for _ in range(3))
    print(
        f'fit of {a.wingbeats} wingbeats: {s:.4f} s; ratio to the {TARGET_S:g} s target: '
        f'{s / TARGET_S:.3f}'
    )
    return 0


if __name__ == '__main__':
    sys.exit(main())
