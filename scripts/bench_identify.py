#!/usr/bin/env python3
"""Speed of the Eq. 12 fit (issue 6): both fits of 10,000 wingbeats of data; target < 1 s.

python scripts/bench_identify.py [--wingbeats 10000]
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from mfi_common.timing import wingbeat_period_s
from mfi_control.identification import Segment, identify

#: Issue 6 target: the fit of 10,000 wingbeats takes under one second.
TARGET_S = 1.0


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


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--wingbeats', type=int, default=10_000)
    a = p.parse_args(argv)
    s = min(run(a.wingbeats) for _ in range(3))
    print(
        f'fit of {a.wingbeats} wingbeats: {s:.4f} s; ratio to the {TARGET_S:g} s target: '
        f'{s / TARGET_S:.3f}'
    )
    return 0


if __name__ == '__main__':
    sys.exit(main())
