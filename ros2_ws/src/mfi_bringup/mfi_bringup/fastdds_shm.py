"""Fast DDS shared-memory files left by dead processes ("zombies"), and their removal.

Fast DDS's shared-memory transport keeps each participant's segments and listening ports as files
in /dev/shm, each with a lock file (``_el`` or ``_sl``) that its owner holds (flock) while it
lives. A process killed by SIGKILL leaves them behind, and a port's named semaphore
(``sem.<port>_mutex``) can be left taken: a later participant that gets the same port number (the
same domain and participant index) then waits on it for good, and neither SIGINT nor SIGTERM ends
it. Graph tests kill nodes on purpose and users' runs crash, so the launcher (and the graph
tests) remove zombies first, as Fast DDS's own ``fastdds shm clean`` does, but only files older
than ``min_age_s``, so that a participant being created by a run in parallel is never touched.

A port file with no lock file at all has no listener (the lock files are the listeners'): Fast DDS
leaves one behind when a writer created the port for a listener that was gone or stopped, or when
the port was declared dead. It is removed too, for a later listener of that port number would
reuse it with its creator's settings, the shared-memory watchdog's timeout among them (issue 14).
"""

from __future__ import annotations

import contextlib
import fcntl
import re
import time
from pathlib import Path

#: Where Fast DDS keeps its shared-memory files on Linux.
SHM_DIR = Path('/dev/shm')
#: Lock files of segments and of ports (the patterns of ``fastdds shm clean``).
SEGMENT_LOCK_RE = re.compile(r'^fastrtps_[0-9a-z]{16}(_el|_sl)$')
PORT_LOCK_RE = re.compile(r'^fastrtps_port\d{1,5}(_el|_sl)$')
PORT_RE = re.compile(r'^fastrtps_port\d{1,5}$')
#: Younger lock files are left alone [s]: a participant takes its lock right after creating the
#: file, and a run starting next to ours must not lose its files in between.
ZOMBIE_MIN_AGE_S = 10.0


def _held(lock: Path) -> bool:
    """True if a live process holds `lock` (an exclusive flock cannot be had)."""
    try:
        with open(lock, 'ab') as f:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        return True
    return False


def clean_zombies(shm_dir: Path = SHM_DIR, min_age_s: float = ZOMBIE_MIN_AGE_S,
                  now_s: float | None = None) -> int:
    """Remove the segments and ports whose owners are all dead; return how many were removed.

    A segment or port counts as dead when none of its lock files (``_el``, ``_sl``) is held and
    each is older than `min_age_s`; a port without lock files when it is older than `min_age_s`.
    """
    if not shm_dir.is_dir():
        return 0
    now_s = time.time() if now_s is None else now_s
    locks: dict[str, list[Path]] = {}
    ports: list[Path] = []
    for path in shm_dir.iterdir():
        if PORT_LOCK_RE.match(path.name) or SEGMENT_LOCK_RE.match(path.name):
            locks.setdefault(path.name[:-3], []).append(path)
        elif PORT_RE.match(path.name):
            ports.append(path)
    removed = 0
    for port in ports:  # no listener: nobody to lose a message; a trap for the next one
        if port.name in locks:
            continue
        try:
            if now_s - port.stat().st_mtime < min_age_s:
                continue
        except FileNotFoundError:
            continue
        for f in (port, shm_dir / f'sem.{port.name}_mutex'):
            with contextlib.suppress(FileNotFoundError):
                f.unlink()
        removed += 1
    for base, files in sorted(locks.items()):
        try:
            if any(now_s - f.stat().st_mtime < min_age_s or _held(f) for f in files):
                continue
        except FileNotFoundError:  # removed meanwhile (its owner closed, or another cleaner)
            continue
        files = [*files, shm_dir / base]
        if base.startswith('fastrtps_port'):
            files.append(shm_dir / f'sem.{base}_mutex')
        for f in files:
            with contextlib.suppress(FileNotFoundError):
                f.unlink()
        removed += 1
    return removed
