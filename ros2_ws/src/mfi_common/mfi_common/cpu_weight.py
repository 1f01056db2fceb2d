"""Lower a process's CPU weight (ROS-free): for a node that may lag, so that others need not.

A paced graph's round trip (plant -> sensors -> controller -> plant) has to come back well inside
a wingbeat, while the recorder has the rest of the wingbeat to write what it was sent (its queue
keeps everything). On a machine with fewer cores than nodes, a recorder woken by every message of
the round trip takes CPU from it: its `cpu_nice` parameter lowers its weight (opt-in: under other
load the recorder then falls behind; docs/bags.md, docs/performance.md, issue 12 item 5).

Two things set a Linux process's share of the CPU, and both are lowered here:
- each thread's nice value (setpriority works per thread on Linux; threads created later inherit
  the calling thread's), which orders the process against others *in its autogroup*;
- with autogroup scheduling on (/proc/sys/kernel/sched_autogroup_enabled, the default on desktop
  and many server kernels), every session is one scheduling group and nice values do not reach
  across groups: the group's own nice (/proc/self/autogroup) sets its weight against the others.
  It is written only when this process leads its session (the launcher starts every node
  in a session of its own, forked or exec'd), for then the group is this process alone; a node
  started from a shell shares the shell's session, whose weight is the user's business.

Only lowering is done, which any process may do to itself without privileges (an autogroup's at
most once per 100 ms system-wide: see lower_cpu_weight).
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


def lower_cpu_weight(nice: int) -> tuple[list[str], bool]:
    """Raise every thread's nice value, and this session's autogroup's if this process leads it,
    to at least `nice` (MIN_NICE..MAX_NICE). Returns what was changed (for the log) and whether
    the autogroup is still to be done: the kernel lets an unprivileged process change an
    autogroup's nice only once per 100 ms system-wide (EAGAIN otherwise: another graph starting
    at the same moment), so the caller tries lower_autogroup_weight again later."""
    if not MIN_NICE <= nice <= MAX_NICE:
        raise ValueError(f'nice = {nice} must be in [{MIN_NICE}, {MAX_NICE}]')
    done: list[str] = []
    if nice == MIN_NICE:
        return done, False
    tids = [int(t.name) for t in TASKS.iterdir()] if TASKS.is_dir() else [0]
    for tid in tids:
        try:
            if os.getpriority(os.PRIO_PROCESS, tid) < nice:
                os.setpriority(os.PRIO_PROCESS, tid, nice)
        except ProcessLookupError:  # a thread that ended meanwhile
            continue
    done.append(f'{len(tids)} threads at nice {nice}')
    if os.getsid(0) != os.getpid() or not AUTOGROUP.exists():
        return done, False
    group = lower_autogroup_weight(nice)
    if group is not None:
        done.append(group)
    return done, group is None


def lower_autogroup_weight(nice: int) -> str | None:
    """Set this process's autogroup's nice value: what was done, for the log, or None if the
    kernel asks to try again (EAGAIN, see lower_cpu_weight)."""
    try:
        AUTOGROUP.write_text(str(nice))
    except BlockingIOError:
        return None
    except OSError as err:  # a kernel without autogroups, a locked-down /proc
        return f'autogroup unchanged ({err.strerror})'
    return f'autogroup at nice {nice}'
