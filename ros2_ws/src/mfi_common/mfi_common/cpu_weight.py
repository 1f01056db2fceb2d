"""Lower a process's CPU weight (ROS-free): for a node that may lag, so that others need not.

A paced graph's round trip (plant -> sensors -> controller -> plant) has to come back well inside
a wingbeat, while the recorder has the rest of the wingbeat to write what it was sent (its queue
keeps everything). On a machine with fewer cores than nodes, a recorder woken by every message of
the round trip takes CPU from it: the launcher therefore lowers the recorder's weight in paced
mode (docs/performance.md, issue 12 item 5).

Two things set a Linux process's share of the CPU, and both are lowered here:
- each thread's nice value (setpriority works per thread on Linux; threads created later inherit
  the calling thread's), which orders the process against others *in its autogroup*;
- with autogroup scheduling on (/proc/sys/kernel/sched_autogroup_enabled, the default on desktop
  and many server kernels), every session is one scheduling group and nice values do not reach
  across groups: the group's own nice (/proc/self/autogroup) sets its weight against the others.
  It is written only when this process leads its session (the launcher starts every node that
  way), for then the group is this process alone; a node started from a shell shares the shell's
  session, whose weight is the user's business.

Only lowering is done, which any process may do to itself without privileges.
"""

from __future__ import annotations

import os
from pathlib import Path

#: Nice values: 0 (unchanged) to 19 (the lowest weight, ~1.5% of a nice-0 task's).
MIN_NICE, MAX_NICE = 0, 19
#: The kernel's autogroup file of this process.
AUTOGROUP = Path('/proc/self/autogroup')
#: This process's threads.
TASKS = Path('/proc/self/task')


def lower_cpu_weight(nice: int) -> list[str]:
    """Raise every thread's nice value, and this session's autogroup's if this process leads it,
    to at least `nice` (MIN_NICE..MAX_NICE); return what was changed, for the log."""
    if not MIN_NICE <= nice <= MAX_NICE:
        raise ValueError(f'nice = {nice} must be in [{MIN_NICE}, {MAX_NICE}]')
    done: list[str] = []
    if nice == MIN_NICE:
        return done
    tids = [int(t.name) for t in TASKS.iterdir()] if TASKS.is_dir() else [0]
    for tid in tids:
        try:
            if os.getpriority(os.PRIO_PROCESS, tid) < nice:
                os.setpriority(os.PRIO_PROCESS, tid, nice)
        except ProcessLookupError:  # a thread that ended meanwhile
            continue
    done.append(f'{len(tids)} threads at nice {nice}')
    if os.getsid(0) == os.getpid() and AUTOGROUP.exists():
        try:
            AUTOGROUP.write_text(str(nice))
            done.append(f'autogroup at nice {nice}')
        except OSError as err:  # a kernel without autogroups, or a locked-down /proc
            done.append(f'autogroup unchanged ({err.strerror})')
    return done
