"""The one `main()` every node uses, as in the Jazzy demos.

init, build the nodes, spin, then shut the executor down, destroy the nodes and try_shutdown. A
configuration error (ParameterError, or any ValueError raised while building a node) is logged
with its message and exits with status 2 before anything runs. An exception raised later, while
spinning (a ValueError from a callback too), is a crash: its traceback goes to stderr (the node's
log) at once, the teardown runs as after a stop (bags are closed) and the status is 1.

Stopping (SIGINT, SIGTERM): rclpy's own handlers are not installed. They shut the context down
from a helper thread and raise KeyboardInterrupt wherever the main thread happens to be, which may
be inside a callback run by the C++ executor or inside a bag write; in CI a node stopped that way
once survived SIGINT and SIGTERM alike. Here the first signal only asks the spin loop to end
(it checks after every spin_once, so within SPIN_TIMEOUT_S), the teardown then runs on a valid
context in a fixed order, and a second signal interrupts at once. A watchdog bounds the whole
stop: if the process is not gone STOP_WATCHDOG_S after the request, faulthandler writes every
thread's stack to stderr (the node's log) and exits with status 1, so a hang is reported with
where it hung, before the launcher escalates. The request is also taken by a watcher thread woken
through signal.set_wakeup_fd, because Python runs a signal handler only when the main thread
returns to bytecode: a main thread blocked in C or C++ (a callback's C call, a wait inside the
executor) would otherwise never see the signal, and the node would survive it silently. A SIGINT
that was ignored when the process started (a background job without job control, nohup) stays
ignored, as Python itself does, and the node's log says so.

Fast stop (issue 12): spin_once's timeout, the bound on the reaction to a stop request, is 20 ms
(the EventsExecutor takes no guard condition that could wake it at once; an idle node's 50 wake-ups
a second cost nothing measurable); and a node process (main_for, the composed
process) ends with os._exit once its teardown is done (bags closed, nodes destroyed, rclpy shut
down, the atexit handlers run, stdout and stderr flushed): the interpreter's own finalization
(module teardown with numba, numpy and the middleware's bindings loaded) took 0.3-0.6 s per
process, the longest part of a stop, and does nothing a stopped node needs.

Spinning: the EventsExecutor is the fastest on these wheels (about 200 us inter-process round trip)
but its spin() is broken here (busy loop, ignores signals), so it is driven by spin_once with a
timeout.
"""

from __future__ import annotations

import atexit
import contextlib
import faulthandler
import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable
from types import FrameType

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from mfi_common.phases import mark
from mfi_common.ros.params import reject_undeclared, ros_args_error

#: spin_once timeout [s]: bounds the reaction time to a stop request without busy-waiting (a stop
#: of the graph passes through up to three such waits: plant, nodes, recorder).
SPIN_TIMEOUT_S = 0.02
#: How often the spin loop checks that the context is still up [s, monotonic]: a few callbacks'
#: worth at the graph's speed, far below any stop deadline.
CHECK_PERIOD_S = 0.002
#: Exit status for a configuration error (like a command-line usage error).
EXIT_CONFIG_ERROR = 2
#: Exit status of a node that crashed while spinning (as Python's for an uncaught exception).
EXIT_CRASH = 1
#: Bound of a stop [s], from the request to the process's exit: below the launcher's SIGINT grace
#: (mfi_bringup.launcher.STOP_GRACE_S[0] = 10 s), so a hung node dumps its stacks first.
STOP_WATCHDOG_S = 8.0
#: Bound of the executor's own shutdown [s] (it waits for callbacks in flight).
EXECUTOR_SHUTDOWN_S = 2.0


class StopRequest:
    """SIGINT/SIGTERM handling of a node process: the first signal sets `signum` and arms the
    stop watchdog, a second raises KeyboardInterrupt. Python runs the handler in the main thread
    between bytecodes, so setting the flag never cuts a callback or a bag write in half; the
    watcher thread takes the same request when the main thread is stuck outside bytecode."""

    def __init__(self) -> None:
        self.signum: int | None = None
        #: Signals that were ignored at start and are left so.
        self.ignored: list[int] = []
        self._previous: dict[int, object] = {}
        self._handled = 0  # signals seen by the main-thread handler
        self._lock = threading.Lock()
        self._watcher: _SignalWatcher | None = None

    @property
    def requested(self) -> bool:
        return self.signum is not None

    def install(self) -> None:
        for sig in (signal.SIGINT, signal.SIGTERM):
            if signal.getsignal(sig) is signal.SIG_IGN:
                self.ignored.append(sig)
                continue  # ignored at start (background job, nohup): keep it so
            self._previous[sig] = signal.signal(sig, self._on_signal)
        if self._previous:
            self._watcher = _SignalWatcher(self)

    def uninstall(self) -> None:
        """Give the signals back (after the teardown a SIGTERM terminates as usual)."""
        if self._watcher is not None:
            self._watcher.close()
            self._watcher = None
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous.clear()

    def request(self, signum: int) -> None:
        """Take a stop request (from either thread): the first one sets `signum` and arms the
        watchdog, later ones change nothing."""
        with self._lock:
            if self.signum is not None:
                return
            self.signum = signum
        mark(f'stop requested ({signal.Signals(signum).name})')
        arm_stop_watchdog()

    def _on_signal(self, signum: int, _frame: FrameType | None) -> None:
        self._handled += 1
        if self._handled > 1:
            raise KeyboardInterrupt
        self.request(signum)


class _SignalWatcher:
    """A daemon thread that reads the signal numbers Python's C-level handler writes to the
    wakeup fd (at once, whatever the main thread is doing) and passes a stop request on. The
    read blocks without the GIL, so it costs nothing while no signal comes."""

    #: Byte that tells the thread to end (no signal has number 0).
    _EXIT = 0

    def __init__(self, stop: StopRequest) -> None:
        self._stop = stop
        self._read_fd, self._write_fd = os.pipe()
        os.set_blocking(self._write_fd, False)  # set_wakeup_fd requires it
        self._previous_fd = signal.set_wakeup_fd(self._write_fd, warn_on_full_buffer=False)
        self._thread = threading.Thread(target=self._run, name='mfi-stop-watcher', daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while data := os.read(self._read_fd, 64):
            for signum in data:
                if signum == self._EXIT:
                    return
                if signum in (signal.SIGINT, signal.SIGTERM):
                    self._stop.request(signum)

    def close(self) -> None:
        signal.set_wakeup_fd(self._previous_fd)
        os.write(self._write_fd, bytes([self._EXIT]))
        self._thread.join()
        os.close(self._read_fd)
        os.close(self._write_fd)


def arm_stop_watchdog(timeout_s: float = STOP_WATCHDOG_S) -> None:
    """From now on the process has `timeout_s` to exit; else stacks to stderr and status 1."""
    faulthandler.dump_traceback_later(timeout_s, exit=True)


def make_executor(context=None):
    """The executor used by nodes and by composed processes (one place to change it).

    MFI_EXECUTOR=single selects the SingleThreadedExecutor (for comparison).
    """
    if os.environ.get('MFI_EXECUTOR') == 'single':
        from rclpy.executors import SingleThreadedExecutor
        return SingleThreadedExecutor(context=context)
    try:
        from rclpy.experimental import EventsExecutor
        return EventsExecutor(context=context)
    except ImportError:  # pragma: no cover - older rclpy
        from rclpy.executors import SingleThreadedExecutor
        return SingleThreadedExecutor(context=context)


def spin_nodes(nodes: list[Node], executor=None, stop: StopRequest | None = None) -> int:
    """Spin `nodes` until shutdown, a stop request, or one sets `done_code`; return the status.

    An exception out of the spin (a callback's, a ValueError too) is a crash: its traceback goes
    to stderr at once (before a teardown that might hang) and the status is EXIT_CRASH. The
    executor is shut down before returning (it must let go of the nodes' entities before they
    are destroyed).
    """
    executor = executor or make_executor()
    if stop is not None and nodes:
        for sig in stop.ignored:
            nodes[0].get_logger().info(
                f'{signal.Signals(sig).name} ignored since start (inherited): it does not stop '
                'this node')
    try:
        for node in nodes:
            executor.add_node(node)
        mark('spin')
        context, spin_once = executor.context, executor.spin_once
        next_check = 0.0
        while not (stop and stop.requested):
            # rclpy.ok (a lock and the context's handle) at most every CHECK_PERIOD_S: once per
            # callback it was a few % of a composed graph's CPU (~23 callbacks a wingbeat).
            now = time.monotonic()
            if now >= next_check:
                if not rclpy.ok(context=context):
                    break
                next_check = now + CHECK_PERIOD_S
            spin_once(timeout_sec=SPIN_TIMEOUT_S)
            for node in nodes:
                code = getattr(node, 'done_code', None)
                if code is not None:
                    mark(f'done {node.get_name()}')
                    return int(code)
        mark('spin ended')
        return 0
    except ExternalShutdownException:
        raise  # the context was shut down: a stop, not a crash
    except Exception:
        names = ', '.join(node.get_name() for node in nodes)
        print(f'[{names}] crashed while spinning:\n{traceback.format_exc()}', end='',
              file=sys.stderr, flush=True)
        return EXIT_CRASH
    finally:
        executor.shutdown(timeout_sec=EXECUTOR_SHUTDOWN_S)
        mark('executor shut down')


def run_nodes(factories: list[Callable[[], Node]], args: list[str] | None = None,
              label: str = 'node', exit_process: bool = False) -> int:
    """init, build the nodes, spin them on one executor, tear down; return the exit status.

    A ValueError while building (a bad parameter) is reported with `label` and exits with
    EXIT_CONFIG_ERROR before anything runs; one raised while spinning is a crash (spin_nodes,
    EXIT_CRASH). Nodes with a `close()` have it called, in build order, before any is destroyed
    (the recorder, built last, drains its queues and closes its bag there), on a valid context.
    `exit_process`: end the process with the status after the teardown (see the module
    docstring, "Fast stop"), except after a configuration error; only for a process's entry
    point.
    """
    # A malformed -p/-r, or a parameter a node does not declare: a configuration error too.
    malformed = ros_args_error(sys.argv if args is None else args)
    if malformed:
        print(f'[{label}] configuration error: {malformed}', file=sys.stderr)
        return EXIT_CONFIG_ERROR
    mark('main')  # every import done
    atexit.register(mark, 'atexit')
    stop = StopRequest()
    stop.install()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    mark('rclpy init')
    nodes: list[Node] = []
    code = 0
    try:
        for factory in factories:
            nodes.append(factory())
            reject_undeclared(nodes[-1])
            mark(f'built {nodes[-1].get_name()}')
        code = spin_nodes(nodes, stop=stop)
    except (KeyboardInterrupt, ExternalShutdownException):
        code = next((n.done_code for n in nodes if getattr(n, 'done_code', None)), 0) or 0
    except ValueError as err:
        # Configuration errors: name the parameter and its range, run nothing.
        print(f'[{label}] configuration error: {err}', file=sys.stderr)
        code = EXIT_CONFIG_ERROR
    finally:
        arm_stop_watchdog()
        if stop.requested and nodes:
            nodes[0].get_logger().info(f'{signal.Signals(stop.signum).name}: stopping')
        # close() in build order, so that what a node still publishes at its close (the paced
        # plant's last outputs) reaches a recorder built after it, which drains at its own.
        for node in nodes:
            close = getattr(node, 'close', None)
            if close is not None:
                close()
                mark(f'closed {node.get_name()}')
        for node in reversed(nodes):
            node.destroy_node()
        mark('nodes destroyed')
        rclpy.try_shutdown()
        mark('rclpy shut down')
        stop.uninstall()  # first: its watcher thread could arm the watchdog again
        faulthandler.cancel_dump_traceback_later()
    # Only when every node was built and destroyed: a half-built node (a configuration error, an
    # interrupt while building), held by the exception's traceback, was never destroyed, and
    # only the interpreter's finalization lets its participant (and its shared memory) go.
    if exit_process and len(nodes) == len(factories) and code != EXIT_CONFIG_ERROR:
        exit_now(code)
    return code


def exit_now(code: int) -> None:
    """End the process with `code` now: the atexit handlers run and stdout and stderr are
    flushed, the interpreter's finalization is skipped (see the module docstring)."""
    mark('exit')
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(code)


def main_for(node_factory: Callable[[], Node], args: list[str] | None = None) -> int:
    """Run one node in this process; return the exit status."""
    return run_nodes([node_factory], args, getattr(node_factory, '__name__', 'node'),
                     exit_process=True)
