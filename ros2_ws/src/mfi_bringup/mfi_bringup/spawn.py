"""The launcher's side of the zygote spawner (`run.spawn: zygote`, mfi_bringup.zygote).

`Zygote` starts the zygote process (the run's environment, folder, session and death signal, as
a node's), asks it for one child per node over its request pipe, and reads the children's pids
and exit statuses from its event pipe. `ZygoteProcess` is the handle the launcher keeps per child
in place of a subprocess.Popen: pid, args, poll, wait, returncode, send_signal, terminate, kill,
with Popen's meaning (returncode negative for a signal). Signals go through a pidfd held from the
fork on, so a pid reused after the exit is never signalled. ROS-free (the zygote imports rclpy).
"""

from __future__ import annotations

import contextlib
import json
import os
import select
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

#: Bound on the zygote's answer to a request (its preloads included) [s]: a hang guard.
SPAWN_TIMEOUT_S = 120.0
#: Bound on the wait for an exit status once the process is gone [s] (the zygote reaps it at
#: once; this only bounds the wait if the zygote itself died).
REPORT_TIMEOUT_S = 2.0
#: Bound on the zygote's own exit once its children are gone [s].
CLOSE_TIMEOUT_S = 5.0
#: Status given to a child whose status was lost with the zygote (killed): a failure.
LOST_STATUS = 1


class ZygoteError(RuntimeError):
    """The zygote ended (or hung) before it answered a request."""


class Zygote:
    """One zygote process and the children it forked for the launcher."""

    def __init__(self, prefix: list[str], env: dict[str, str], cwd: Path, log,
                 preexec_fn: Callable[[], None] | None = None) -> None:
        # -P: the run folder (its working directory) is not put on sys.path, as for a script.
        req_r, self._req = os.pipe()
        self._evt, evt_w = os.pipe()
        try:
            self.proc = subprocess.Popen(
                [*prefix, sys.executable, '-P', '-m', 'mfi_bringup.zygote', str(req_r),
                 str(evt_w)],
                env=env, stdout=log, stderr=subprocess.STDOUT, cwd=cwd, start_new_session=True,
                preexec_fn=preexec_fn, pass_fds=(req_r, evt_w))
        finally:
            os.close(req_r)
            os.close(evt_w)
        self._buffer = b''
        self._eof = False
        self.codes: dict[int, int] = {}  # pid -> exit status, as reported
        self._pids: dict[str, int] = {}  # node name -> pid, as reported

    @property
    def pid(self) -> int:
        return self.proc.pid

    def spawn(self, name: str, package: str, executable: str, args: list[str], log: Path,
              module: str = '', warm_up: str = '') -> ZygoteProcess:
        """Fork the child of node `name` (its module imported and warm-up run in the zygote
        first) and return its handle; ZygoteError if the zygote does not answer."""
        request = {'name': name, 'package': package, 'executable': executable, 'args': args,
                   'log': str(log), 'module': module, 'warm_up': warm_up}
        try:
            os.write(self._req, (json.dumps(request) + '\n').encode())
        except BrokenPipeError:
            raise ZygoteError('the zygote ended before it was asked for ' + name) from None
        deadline = time.monotonic() + SPAWN_TIMEOUT_S
        while name not in self._pids:
            if self._eof or time.monotonic() > deadline:
                raise ZygoteError(f'the zygote ended before it forked {name}' if self._eof else
                                  f'the zygote did not fork {name} within {SPAWN_TIMEOUT_S:g} s')
            self.pump(deadline - time.monotonic())
        return ZygoteProcess(self, self._pids[name], [package, executable, *args])

    def pump(self, timeout_s: float = 0.0) -> None:
        """Read what the zygote reported (waiting up to `timeout_s` for something)."""
        if self._eof:
            return
        readable, _, _ = select.select([self._evt], [], [], max(0.0, timeout_s))
        if not readable:
            return
        data = os.read(self._evt, 65536)
        if not data:
            self._eof = True
            return
        self._buffer += data
        while b'\n' in self._buffer:
            line, self._buffer = self._buffer.split(b'\n', 1)
            event = json.loads(line)
            if 'code' in event:
                self.codes[event['pid']] = int(event['code'])
            else:
                self._pids[event['name']] = int(event['pid'])

    @property
    def ended(self) -> bool:
        """The zygote closed its event pipe (it is gone: nothing more will be reported)."""
        return self._eof

    def close(self) -> None:
        """No more requests: the zygote exits once its children are gone (bounded, then
        killed)."""
        with contextlib.suppress(OSError):
            os.close(self._req)
        try:
            self.proc.wait(timeout=CLOSE_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        with contextlib.suppress(OSError):
            os.close(self._evt)

    def __enter__(self) -> Zygote:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


class ZygoteProcess:
    """A child of the zygote, with subprocess.Popen's interface as the launcher uses it."""

    def __init__(self, zygote: Zygote, pid: int, args: list[str]) -> None:
        self._zygote = zygote
        self.pid = pid
        self.args = args
        self.returncode: int | None = None
        try:
            self._pidfd: int | None = os.pidfd_open(pid)
        except ProcessLookupError:  # gone (and reaped) already: its status is on the way
            self._pidfd = None

    def _gone(self) -> bool:
        if self._pidfd is None:
            return True
        readable, _, _ = select.select([self._pidfd], [], [], 0)
        return bool(readable)

    def poll(self) -> int | None:
        """The exit status, or None while it runs (as Popen.poll)."""
        if self.returncode is not None:
            return self.returncode
        self._zygote.pump()
        if self.pid not in self._zygote.codes and self._gone():
            # Exited; the zygote reaps it and reports at once (bounded if the zygote died).
            deadline = time.monotonic() + REPORT_TIMEOUT_S
            while (self.pid not in self._zygote.codes and not self._zygote.ended
                   and time.monotonic() < deadline):
                self._zygote.pump(deadline - time.monotonic())
            if self.pid not in self._zygote.codes:
                self._zygote.codes[self.pid] = LOST_STATUS
        if self.pid in self._zygote.codes:
            self.returncode = self._zygote.codes[self.pid]
            if self._pidfd is not None:
                os.close(self._pidfd)
                self._pidfd = None
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        """Wait for the exit (woken by it, through the pidfd); subprocess.TimeoutExpired."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while self.poll() is None:
            left = None if deadline is None else deadline - time.monotonic()
            if left is not None and left <= 0:
                raise subprocess.TimeoutExpired(self.args, timeout)
            if self._pidfd is not None:
                select.select([self._pidfd], [], [], left)
        return self.returncode

    def send_signal(self, sig: int) -> None:
        """Signal the child if it still runs (through its pidfd: never a reused pid)."""
        if self.poll() is None and self._pidfd is not None:
            with contextlib.suppress(ProcessLookupError):
                signal.pidfd_send_signal(self._pidfd, sig)

    def terminate(self) -> None:
        self.send_signal(signal.SIGTERM)

    def kill(self) -> None:
        self.send_signal(signal.SIGKILL)
