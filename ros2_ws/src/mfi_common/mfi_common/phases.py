"""Phase timestamps of a process's start and stop, for measuring where the time goes (issue 12).

With MFI_PHASE_TIMES=1 in the environment (the launcher passes its environment on to every node),
`mark(label)` writes one line ``[phase] <wall time [s since the epoch]> <label> [cpu=<s>]`` to
stderr (a node's log), with the process's CPU time so far (user + system: less sensitive to the
machine's load than the wall time); otherwise it does nothing, so the marks cost nothing in
normal runs. mfi_bringup.graph_speed reads them back into the start-up and stop breakdowns of
docs/performance.md. ROS-free.
"""

from __future__ import annotations

import os
import sys
import time

#: The environment variable that turns the marks on.
PHASE_ENV = 'MFI_PHASE_TIMES'
#: The marker of a phase line.
PREFIX = '[phase]'
_started = False


def enabled() -> bool:
    return bool(os.environ.get(PHASE_ENV))


def process_start_s() -> float | None:
    """This process's start (its exec) [s since the epoch] from /proc (10 ms resolution; the
    uptime, not the boot time's whole seconds), or None."""
    try:
        with open('/proc/self/stat') as f:
            ticks = int(f.read().rsplit(')', 1)[1].split()[19])  # field 22: starttime
        with open('/proc/uptime') as f:
            uptime_s = float(f.read().split()[0])
    except (OSError, ValueError, IndexError):
        return None
    return time.time() - uptime_s + ticks / os.sysconf('SC_CLK_TCK')


def mark(label: str) -> None:
    """Write the phase line of `label` (with the process start before the first one)."""
    global _started
    if not enabled():
        return
    if not _started:
        _started = True
        start = process_start_s()
        if start is not None:
            print(f'{PREFIX} {start:.3f} exec', file=sys.stderr, flush=True)
    cpu = sum(os.times()[:2])
    print(f'{PREFIX} {time.time():.6f} {label} [cpu={cpu:.3f}]', file=sys.stderr, flush=True)
