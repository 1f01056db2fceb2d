"""How a node process stops (mfi_common.ros.runner): SIGINT or SIGTERM ends it with status 0
wherever it is (inside callbacks, still building); a stop that hangs is ended by the watchdog with
every thread's stack in the log and status 1; a SIGINT ignored at start stays ignored, except in
the launcher's children, which get it back."""

from __future__ import annotations

import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from ros_isolation import isolated_env

from mfi_bringup import launcher
from mfi_common.ros.runner import STOP_WATCHDOG_S

pytestmark = pytest.mark.graph

SUBJECT = Path(__file__).with_name('stop_subject.py')
#: Bound on start-up and on any one stop [s]: generous (a loaded CI machine), never a speed test.
PROCESS_TIMEOUT_S = 60


def _start(mode: str, preexec=None) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, str(SUBJECT), mode], env=isolated_env(),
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


def _finish(proc: subprocess.Popen) -> tuple[int, str]:
    try:
        _out, err = proc.communicate(timeout=PROCESS_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        proc.kill()  # never leave a hung subject behind
        _out, err = proc.communicate()
        raise AssertionError(f'no exit within {PROCESS_TIMEOUT_S} s; stderr: {err}') from None
    return proc.returncode, err


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_signal_inside_callbacks_stops_cleanly(sig) -> None:
    """At random moments of a callback-bound spin, one signal: status 0, no traceback."""
    rng = np.random.default_rng(int(sig))
    for delay in rng.uniform(0.0, 0.3, 3):
        proc = _start('traffic')
        _wait_for(proc, 'SPINNING')
        # A random offset into the spin (not synchronisation: any moment must do).
        with pytest.raises(subprocess.TimeoutExpired):
            proc.wait(timeout=delay)
        proc.send_signal(sig)
        code, err = _finish(proc)
        assert code == 0, err
        assert f'{signal.Signals(sig).name}: stopping' in err
        # No exception raised into a callback (rclpy's handlers did: 'Exception in ... callback').
        assert 'Traceback' not in err and 'Exception' not in err, err


def _signalled(mode: str, word: str, *signals: int, preexec=None) -> tuple[int, str]:
    """Start the subject in `mode`, wait for `word`, send `signals`; (exit status, stderr)."""
    proc = _start(mode, preexec=preexec)
    _wait_for(proc, word)
    for sig in signals:
        proc.send_signal(sig)
    return _finish(proc)


def test_signal_while_building_stops_cleanly() -> None:
    """A Ctrl-C while the node is still being built: it finishes building, then stops (0)."""
    code, err = _signalled('slow_build', 'BUILDING', signal.SIGINT)
    assert code == 0, err
    assert 'Traceback' not in err and 'context is invalid' not in err, err


def test_hung_stop_is_ended_by_the_watchdog_with_stacks() -> None:
    """close() never returns: after STOP_WATCHDOG_S the process exits 1, its log says where."""
    code, err = _signalled('hang_close', 'SPINNING', signal.SIGINT)
    assert code == 1, err
    assert f'Timeout ({int(STOP_WATCHDOG_S) // 60}:00:{int(STOP_WATCHDOG_S):02d})!' in err, err
    assert 'in close' in err and 'stop_subject.py' in err, err


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def test_ignored_sigint_stays_ignored_and_sigterm_stops() -> None:
    """Started with SIGINT ignored (a background job): SIGINT then SIGTERM, and it is SIGTERM
    that stops it."""
    code, err = _signalled('traffic', 'SPINNING', signal.SIGINT, signal.SIGTERM,
                           preexec=_ignore_sigint)
    assert code == 0, err
    assert 'SIGTERM: stopping' in err and 'SIGINT: stopping' not in err, err


def test_launcher_children_get_sigint_back() -> None:
    """The launcher's preexec gives an inherited-ignored SIGINT its default back."""

    def background_launcher_child() -> None:
        _ignore_sigint()
        launcher._prepare_child()

    code, err = _signalled('traffic', 'SPINNING', signal.SIGINT,
                           preexec=background_launcher_child)
    assert code == 0, err
    assert 'SIGINT: stopping' in err, err
