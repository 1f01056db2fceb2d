"""How a node process stops (mfi_common.ros.runner): SIGINT or SIGTERM ends it with status 0
wherever it is (inside callbacks, still building), on either executor; a stop that hangs (in
Python, or with the main thread blocked in C where Python never runs its signal handler) is ended
by the watchdog with every thread's stack in the log and status 1; a SIGINT ignored at start stays
ignored, except in the launcher's children, which get it back. And how it fails: a ValueError
while building is a configuration error (status 2, one line), one while spinning a crash (status
1, traceback, teardown done)."""

from __future__ import annotations

import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from ros_isolation import default_sigint, isolated_env
from stop_subject import BAD_BUILD_MESSAGE, BAD_CALLBACK_MESSAGE

from mfi_bringup import launcher
from mfi_common.ros.runner import EXIT_CONFIG_ERROR, EXIT_CRASH, STOP_WATCHDOG_S

pytestmark = pytest.mark.graph

SUBJECT = Path(__file__).with_name('stop_subject.py')
#: Bound on start-up and on any one stop [s]: generous (a loaded CI machine), never a speed test.
PROCESS_TIMEOUT_S = 60
#: Signals sent at random moments of a callback-bound spin, per signal and executor: a stop that
#: hangs once in a while must show up here.
STOPS_PER_CASE = 6
#: The executors a node can run on (mfi_common.ros.runner.make_executor, MFI_EXECUTOR).
EXECUTORS = ('events', 'single')
#: The watchdog's line (faulthandler's "Timeout (h:mm:ss)!").
WATCHDOG_LINE = f'Timeout ({int(STOP_WATCHDOG_S) // 60}:00:{int(STOP_WATCHDOG_S):02d})!'


def _start(mode: str, preexec=default_sigint, executor: str = 'events') -> subprocess.Popen:
    env = isolated_env()
    env.pop('MFI_EXECUTOR', None)
    if executor != 'events':
        env['MFI_EXECUTOR'] = executor
    return subprocess.Popen([sys.executable, str(SUBJECT), mode], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=preexec)


def _wait_for(proc: subprocess.Popen, word: str) -> None:
    """Read the subject's stdout lines until `word`, for at most PROCESS_TIMEOUT_S."""
    deadline = time.monotonic() + PROCESS_TIMEOUT_S
    while (left := deadline - time.monotonic()) > 0:
        ready, _, _ = select.select([proc.stdout], [], [], left)
        line = proc.stdout.readline() if ready else ''
        if line.strip() == word:
            return
        if not line and (not ready or proc.poll() is not None):
            break
    proc.kill()
    raise AssertionError(f'{word} never printed; stderr: {proc.communicate()[1]}')


def _finish(proc: subprocess.Popen) -> tuple[int, str, str]:
    """Wait for the subject's exit; (status, rest of stdout, stderr)."""
    try:
        out, err = proc.communicate(timeout=PROCESS_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        proc.kill()  # never leave a hung subject behind
        _out, err = proc.communicate()
        raise AssertionError(f'no exit within {PROCESS_TIMEOUT_S} s; stderr: {err}') from None
    return proc.returncode, out, err


@pytest.mark.parametrize('executor', EXECUTORS)
@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_signal_inside_callbacks_stops_cleanly(sig, executor) -> None:
    """At random moments of a callback-bound spin, one signal: status 0, close() ran, no
    traceback; every time."""
    rng = np.random.default_rng(int(sig))
    for delay in rng.uniform(0.0, 0.3, STOPS_PER_CASE):
        proc = _start('traffic', executor=executor)
        _wait_for(proc, 'SPINNING')
        # A random offset into the spin (not synchronisation: any moment must do).
        with pytest.raises(subprocess.TimeoutExpired):
            proc.wait(timeout=delay)
        proc.send_signal(sig)
        code, out, err = _finish(proc)
        assert code == 0, err
        assert f'{signal.Signals(sig).name}: stopping' in err
        assert 'CLOSED' in out, err
        # No exception raised into a callback (rclpy's handlers did: 'Exception in ... callback').
        assert 'Traceback' not in err and 'Exception' not in err, err


def _signalled(mode: str, word: str, *signals: int, preexec=default_sigint,
               executor: str = 'events') -> tuple[int, str, str]:
    """Start the subject in `mode`, wait for `word`, send `signals`; (status, stdout, stderr)."""
    proc = _start(mode, preexec=preexec, executor=executor)
    _wait_for(proc, word)
    for sig in signals:
        proc.send_signal(sig)
    return _finish(proc)


def test_signal_while_building_stops_cleanly() -> None:
    """A Ctrl-C while the node is still being built: it finishes building, then stops (0)."""
    code, _out, err = _signalled('slow_build', 'BUILDING', signal.SIGINT)
    assert code == 0, err
    assert 'Traceback' not in err and 'context is invalid' not in err, err


def test_hung_stop_is_ended_by_the_watchdog_with_stacks() -> None:
    """close() never returns: after STOP_WATCHDOG_S the process exits 1, its log says where."""
    code, _out, err = _signalled('hang_close', 'SPINNING', signal.SIGINT)
    assert code == 1, err
    assert WATCHDOG_LINE in err, err
    assert 'in close' in err and 'stop_subject.py' in err, err


@pytest.mark.parametrize(('sig', 'executor'), [(signal.SIGINT, 'events'),
                                               (signal.SIGTERM, 'events'),
                                               (signal.SIGINT, 'single')])
def test_stop_while_stuck_in_c_is_ended_by_the_watchdog(sig, executor) -> None:
    """The main thread is blocked for good in a C call when the signal comes, so Python never
    runs its handler: the stop is still taken (the watcher thread), and the watchdog ends the
    process with status 1 and the stack of the blocked callback, instead of a silent hang."""
    code, _out, err = _signalled('stuck_in_c', 'SPINNING', sig, executor=executor)
    assert code == 1, err
    assert WATCHDOG_LINE in err, err
    assert 'in block_in_c_for_good' in err and 'in _tick' in err, err


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def test_sigint_stops_a_node_of_a_background_test_run() -> None:
    """This test run started as a background job (SIGINT ignored, inherited by children): the
    subjects the tests stop with SIGINT still get SIGINT's default (ros_isolation.default_sigint),
    so they stop."""
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        code, _out, err = _signalled('traffic', 'SPINNING', signal.SIGINT)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert code == 0, err
    assert 'SIGINT: stopping' in err, err


def test_ignored_sigint_stays_ignored_and_sigterm_stops() -> None:
    """Started with SIGINT ignored (a background job): SIGINT then SIGTERM, and it is SIGTERM
    that stops it."""
    code, _out, err = _signalled('traffic', 'SPINNING', signal.SIGINT, signal.SIGTERM,
                                 preexec=_ignore_sigint)
    assert code == 0, err
    assert 'SIGTERM: stopping' in err and 'SIGINT: stopping' not in err, err
    assert 'SIGINT ignored since start' in err, err


def test_launcher_children_get_sigint_back() -> None:
    """The launcher's preexec gives an inherited-ignored SIGINT its default back."""

    def background_launcher_child() -> None:
        _ignore_sigint()
        launcher._prepare_child()

    code, _out, err = _signalled('traffic', 'SPINNING', signal.SIGINT,
                                 preexec=background_launcher_child)
    assert code == 0, err
    assert 'SIGINT: stopping' in err and 'ignored' not in err, err


def test_value_error_while_building_is_a_configuration_error() -> None:
    """The constructor raises ValueError (a bad parameter): status 2, one line naming the node
    and the message, no traceback, nothing run."""
    proc = _start('bad_build')
    code, out, err = _finish(proc)
    assert code == EXIT_CONFIG_ERROR, err
    assert err.strip() == f'[stop_subject] configuration error: {BAD_BUILD_MESSAGE}', err
    assert 'SPINNING' not in out


@pytest.mark.parametrize('executor', EXECUTORS)
def test_value_error_in_a_callback_is_a_crash(executor) -> None:
    """A ValueError out of a callback while spinning is no configuration error: status 1, its
    traceback in the log, and the teardown still ran (close(): a recorder closes its bag)."""
    proc = _start('bad_callback', executor=executor)
    code, out, err = _finish(proc)
    assert code == EXIT_CRASH, err
    assert 'Traceback' in err and f'ValueError: {BAD_CALLBACK_MESSAGE}' in err, err
    assert 'in _tick' in err and 'crashed while spinning' in err, err
    assert 'configuration error' not in err, err
    assert 'SPINNING' in out and 'CLOSED' in out, err
