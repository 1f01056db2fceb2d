"""mfi_common.cpu_weight: every thread's nice value raised, the autogroup's only for a session
leader, read back from /proc as the kernel reports them."""

from __future__ import annotations

import errno
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from mfi_common import cpu_weight

pytestmark = pytest.mark.core

#: A child that starts a thread, lowers its weight, then waits for its parent to read /proc.
CHILD = textwrap.dedent("""
    import sys, threading
    from mfi_common.cpu_weight import lower_cpu_weight
    stop = threading.Event()
    threading.Thread(target=stop.wait, daemon=True).start()
    done, retry = lower_cpu_weight(int(sys.argv[1]))
    print(';'.join(done) + (';retry' if retry else ''), flush=True)
    sys.stdin.readline()
""")


def _nice_of_threads(pid: int) -> list[int]:
    # /proc/<pid>/task/<tid>/stat: field 19 is the nice value (after the parenthesised name).
    return [int(p.read_text().rsplit(')', 1)[1].split()[16])
            for p in Path(f'/proc/{pid}/task').glob('*/stat')]


def _run(nice: int, new_session: bool) -> tuple[str, list[int], str]:
    child = subprocess.Popen([sys.executable, '-c', CHILD, str(nice)], stdin=subprocess.PIPE,
                             stdout=subprocess.PIPE, text=True, start_new_session=new_session)
    try:
        said = child.stdout.readline().strip()
        threads = _nice_of_threads(child.pid)
        group = Path(f'/proc/{child.pid}/autogroup')
        autogroup = group.read_text() if group.exists() else ''
    finally:
        child.communicate('\n', timeout=30)
    return said, threads, autogroup


def test_a_session_leader_lowers_its_threads_and_its_autogroup() -> None:
    said, threads, autogroup = _run(7, new_session=True)
    assert len(threads) >= 2 and set(threads) == {7}, threads
    if autogroup and 'retry' not in said:  # autogroups, and the kernel's rate limit not hit
        assert autogroup.split()[-1] == '7' and 'autogroup at nice 7' in said, (autogroup, said)


def test_a_process_in_a_shared_session_leaves_the_autogroup_alone() -> None:
    said, threads, autogroup = _run(5, new_session=False)
    assert set(threads) == {5}
    assert 'autogroup' not in said
    if autogroup:
        own = Path('/proc/self/autogroup').read_text()
        assert autogroup == own  # the session's group, as the test process sees it


def test_the_kernels_rate_limit_asks_for_another_try_other_refusals_do_not(
        monkeypatch, tmp_path) -> None:
    group = tmp_path / 'autogroup'
    group.write_text('/autogroup-1 nice 0\n')
    monkeypatch.setattr(cpu_weight, 'AUTOGROUP', group)
    monkeypatch.setattr(cpu_weight.os, 'getsid', lambda pid: cpu_weight.os.getpid())
    monkeypatch.setattr(cpu_weight.os, 'setpriority', lambda *a: None)  # this test process
    for err, retry, said in ((errno.EAGAIN, True, None), (errno.EACCES, False, 'unchanged')):
        def refuse(text, err=err):
            raise OSError(err, cpu_weight.os.strerror(err))
        monkeypatch.setattr(type(group), 'write_text', lambda self, text, f=refuse: f(text))
        done, again = cpu_weight.lower_cpu_weight(3)
        assert again is retry
        assert (said is None) == (len(done) == 1) and all(said in d for d in done[1:])


def test_zero_changes_nothing_and_the_range_is_checked() -> None:
    assert cpu_weight.lower_cpu_weight(0) == ([], False)
    for bad in (-1, 20):
        with pytest.raises(ValueError, match=r'nice = .* must be in \[0, 19\]'):
            cpu_weight.lower_cpu_weight(bad)
