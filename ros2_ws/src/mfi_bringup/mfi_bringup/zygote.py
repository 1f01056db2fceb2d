"""A forking spawner for the launcher's node processes (`run.spawn: zygote`, issue 12 item 1).

Started once per run by the launcher (`python -m mfi_bringup.zygote`, with the run's environment,
folder and death signal), it imports what the nodes share (numpy, rclpy, the message modules,
mfi_common's ROS layer) and then, on each request (one JSON line on its request pipe), imports
the module the request names and runs its warm-up (the launcher names them for nodes with a
NodeSpec.warm_up: the plant's kernel and the ocelli spline loaded from numba's cache, numba's own
start paid once for both), and forks a child that runs the node's executable as `ros2 run`
would: the path resolved through the ament index, `sys.argv` = [path, *args], the script run as
`__main__`, its SystemExit status the process's. The shared imports and cache loads are paid
once; a child pays its own module's import (if not preloaded), rclpy.init and construction.

What makes the fork safe (checked in tests/graph/test_spawn.py and docs/performance.md):

- no rclpy context, participant, executor or logging exists in the zygote (rclpy.init is the
  child's); importing rclpy loads the middleware libraries, whose only threads are LTTng-UST's
  two listener threads: the zygote brackets every fork with LTTng-UST's own fork hooks (as
  liblttng-ust-fork.so does), so no lock is held across the fork and the child gets its own;
- OpenBLAS (numpy) shuts its thread pool down before a fork (its pthread_atfork handler) and the
  child starts its own on first use; numba's kernels here are not parallel, so no threading
  layer is ever started;
- the environment is the run's (the zygote is started with it): what is read at import
  (PYTHON*, NUMBA_*, RMW_IMPLEMENTATION) and at rclpy.init (ROS_DOMAIN_ID, discovery range,
  FASTRTPS_DEFAULT_PROFILES_FILE, RCUTILS_*) is the same as an exec'd node's;
- the child starts its own session, gets SIGINT back at its default (Python's KeyboardInterrupt
  handler, as a fresh interpreter has it) and SIGTERM when the zygote dies (the zygote gets it
  when the launcher dies), writes stdout and stderr to the node's log, and closes the zygote's
  pipes.

The zygote reports each child's pid when it forks it and its exit status (Popen's returncode:
negative for a signal) when it reaps it, on its event pipe; the launcher's ZygoteProcess handles
read them (mfi_bringup.spawn). It exits when its request pipe is closed and its children are gone.
An executable that is not a Python script of this interpreter is exec'd by the child as `ros2
run` would. ROS-free until its preloads run.
"""

from __future__ import annotations

import ctypes
import gc
import importlib
import json
import os
import select
import signal
import sys
from typing import Any

#: What every node imports (measured: 0.25 s of CPU for numpy and rclpy, per process).
COMMON_PRELOAD = ('numpy', 'rclpy', 'rclpy.node', 'rclpy.qos', 'rclpy.executors',
                  'rclpy.experimental', 'mfi_msgs.msg', 'mfi_msgs.srv', 'mfi_common.ros.runner',
                  'mfi_common.ros.barrier', 'mfi_common.ros.conversions')
#: Interface modules whose type support every node loads (preload_common).
COMMON_TYPE_SUPPORT = ('mfi_msgs.msg', 'mfi_msgs.srv', 'rosgraph_msgs.msg')
#: Linux prctl option: deliver a signal to this process when its parent dies.
PR_SET_PDEATHSIG = 1
#: sigset_t size of glibc [bytes] (LTTng-UST's fork hooks save the signal mask there).
SIGSET_BYTES = 128


def _mark(label: str) -> None:
    from mfi_common.phases import mark

    mark(label)


class LttngForkHooks:
    """LTTng-UST's fork protocol (ust_before_fork / ust_after_fork_parent / _child), if the
    library is loaded (the middleware links it): its listener threads hold no lock across the
    fork, and the child starts its own, as liblttng-ust-fork.so does for programs that fork."""

    def __init__(self) -> None:
        self._lib = None
        self._mask = ctypes.create_string_buffer(SIGSET_BYTES)
        for path in _loaded_libraries():
            if 'liblttng-ust' in os.path.basename(path) and 'tracepoint' not in path:
                try:
                    lib = ctypes.CDLL(path)
                    hooks = (lib.ust_before_fork, lib.ust_after_fork_parent,
                             lib.ust_after_fork_child)
                except (OSError, AttributeError):
                    continue
                for hook in hooks:
                    hook.argtypes, hook.restype = [ctypes.c_void_p], None
                self._lib = lib
                break

    @property
    def active(self) -> bool:
        return self._lib is not None

    def before(self) -> None:
        if self._lib is not None:
            self._lib.ust_before_fork(self._mask)

    def after_parent(self) -> None:
        if self._lib is not None:
            self._lib.ust_after_fork_parent(self._mask)

    def after_child(self) -> None:
        if self._lib is not None:
            self._lib.ust_after_fork_child(self._mask)


def _loaded_libraries() -> list[str]:
    try:
        with open('/proc/self/maps') as f:
            return sorted({ln.split()[-1] for ln in f if '.so' in ln})
    except OSError:
        return []


def resolve(package: str, executable: str) -> str:
    """`<prefix>/lib/<package>/<executable>` as `ros2 run` finds it; LookupError with ros2cli's
    wording if there is none."""
    from ament_index_python.packages import PackageNotFoundError, get_package_prefix

    try:
        prefix = get_package_prefix(package)
    except PackageNotFoundError:
        raise LookupError(f"Package '{package}' not found") from None
    path = os.path.join(prefix, 'lib', package, executable)
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        raise LookupError('No executable found')
    return path


def is_own_python_script(path: str) -> bool:
    """Whether `path` is a script this interpreter would run (its #! names sys.executable)."""
    try:
        with open(path, 'rb') as f:
            first = f.readline(4096)
    except OSError:
        return False
    if not first.startswith(b'#!'):
        return False
    interpreter = first[2:].split()[0].decode(errors='replace') if first[2:].split() else ''
    return os.path.realpath(interpreter) == os.path.realpath(sys.executable)


def start_numba() -> None:
    """Import numba's array support with its BLAS check deferred.

    numba.np.arraymath asks at import whether scipy's BLAS is there (`_check_blas`, which
    imports scipy.linalg: 0.26-0.4 s of CPU on the zygote's serial path before the kernels
    load, docs/performance.md), only to pick np.correlate's and np.convolve's implementation
    when one is compiled. scipy is a dependency of the stack, so the answer is yes; the check is
    made to pass without the import, and every real BLAS use (numba.np.linalg calls
    ensure_blas itself when it compiles one) still imports scipy.linalg where it is needed.

    numba also imports coverage at import when it is installed (the test tools bring it), to
    report the lines of compiled functions to a running coverage measurement: ~70 ms. Unless
    coverage is already imported (a measurement of this process), numba is imported with it
    absent, and coverage stays importable afterwards.
    """
    if 'numba.np.arraymath' in sys.modules:
        return
    hide_coverage = 'coverage' not in sys.modules
    if hide_coverage:
        sys.modules['coverage'] = None  # an ImportError for numba.misc.coverage_support
    try:
        from numba.np import linalg as numba_linalg
    finally:
        if hide_coverage:
            del sys.modules['coverage']
    ensure_blas = numba_linalg.ensure_blas
    numba_linalg.ensure_blas = lambda: None
    try:
        import numba.np.arraymath as arraymath
    finally:
        numba_linalg.ensure_blas = ensure_blas
    arraymath.ensure_blas = ensure_blas  # as imported: the real check for any later caller


def preload(module: str, warm_up: str) -> None:
    """Import `module` and run `warm_up` ('module:function') here, once for every child (numba
    started first, start_numba). A failure is left to the child: it imports the module again and
    fails in its own log, as an exec'd node would."""
    try:
        if warm_up:
            start_numba()  # before the module: its import may load numba's array support
        if module:
            importlib.import_module(module)
        if warm_up:
            mod, _, func = warm_up.partition(':')
            getattr(importlib.import_module(mod), func)()
        fill_module_map()  # the modules just imported (numba's ~400 for the plant)
    except Exception:  # the child reports it
        pass


def fill_module_map() -> None:
    """Fill inspect's module-file map as rclpy's logger does at a node's first log line (its
    caller lookup, inspect.getframeinfo, takes a realpath of every loaded module's file not
    mapped yet: ~30 ms for the common preload, ~60 ms more with numba); done here, a child
    inherits it and maps only the modules it imports itself. (The lookup of a file already
    mapped returns before it maps new modules: a code object of a file never mapped makes it.)"""
    import inspect

    inspect.getmodule(compile('', '<zygote: fill the module map>', 'exec'))


def preload_common() -> None:
    """Import what every node imports (COMMON_PRELOAD), load the type support of the interface
    packages every node uses (COMMON_TYPE_SUPPORT: a package's first type loads its typesupport
    libraries, ~50 ms, which rclpy otherwise does at each node's first publisher), and
    fill_module_map."""
    from rclpy.type_support import check_for_type_support

    for module in COMMON_PRELOAD:
        importlib.import_module(module)
    for module in COMMON_TYPE_SUPPORT:
        mod = importlib.import_module(module)
        for name in getattr(mod, '__all__', None) or dir(mod):
            value = getattr(mod, name)
            if isinstance(value, type) and hasattr(value, '_TYPE_SUPPORT'):
                check_for_type_support(value)
    fill_module_map()


def fork(hooks: LttngForkHooks) -> int:
    """os.fork inside LTTng-UST's fork hooks, stdio flushed first; 0 in the child. The child's
    numpy global random state is drawn anew, as an exec'd process's would be (the nodes' own
    generators are seeded)."""
    sys.stdout.flush()
    sys.stderr.flush()
    gc.freeze()  # what the zygote built is never collected in a child: no copy-on-write for it
    hooks.before()
    pid = os.fork()
    if pid != 0:
        hooks.after_parent()
        return pid
    hooks.after_child()
    if 'numpy' in sys.modules:
        sys.modules['numpy'].random.seed()
    return 0


def serve(requests: int, events: int) -> dict[str, Any] | None:
    """The zygote's loop; returns in a forked child (its request), or None when done."""
    hooks = LttngForkHooks()
    children: dict[int, int] = {}  # pidfd -> pid
    buffer = b''
    open_requests = True
    out = os.fdopen(events, 'w', buffering=1)
    while open_requests or children:
        fds = ([requests] if open_requests else []) + list(children)
        ready, _, _ = select.select(fds, [], [])
        for fd in ready:
            if fd in children:
                pid = children.pop(fd)
                os.close(fd)
                _, status = os.waitpid(pid, 0)
                out.write(json.dumps({'pid': pid, 'code': os.waitstatus_to_exitcode(status)})
                          + '\n')
                continue
            data = os.read(requests, 65536)
            if not data:
                open_requests = False
                continue
            buffer += data
            while b'\n' in buffer:
                line, buffer = buffer.split(b'\n', 1)
                request = json.loads(line)
                preload(request.get('module', ''), request.get('warm_up', ''))
                _mark(f"zygote loaded {request['name']}")
                pid = fork(hooks)
                if pid == 0:
                    for child_fd in (requests, *children):
                        os.close(child_fd)
                    out.close()
                    return request
                children[os.pidfd_open(pid)] = pid
                out.write(json.dumps({'name': request['name'], 'pid': pid}) + '\n')
    return None


def _become(request: dict[str, Any]) -> None:
    """In the child: the launcher's preexec (session, SIGINT, death signal) and the log file."""
    os.setsid()
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    parent = os.getppid()
    ctypes.CDLL('libc.so.6', use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    if os.getppid() != parent:  # the zygote died before the death signal was set
        os._exit(1)
    fd = os.open(request['log'], os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    os.dup2(fd, 1)
    os.dup2(fd, 2)
    os.close(fd)
    from mfi_common import phases

    phases._started = False  # the child's own 'exec' line: its fork


def run_child(request: dict[str, Any]) -> None:
    """Run the node's executable in this (forked) process, as `ros2 run` would."""
    import runpy

    _become(request)
    try:
        path = resolve(request['package'], request['executable'])
    except LookupError as err:
        print(err, file=sys.stderr)
        raise SystemExit(1) from None
    argv = [path, *request['args']]
    if not is_own_python_script(path):
        os.execv(path, argv)
    sys.argv = argv
    sys.path.insert(0, os.path.dirname(path))  # as the interpreter does for a script
    runpy.run_path(path, run_name='__main__')


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    requests, events = int(args[0]), int(args[1])
    _mark('zygote main')
    preload_common()
    _mark('zygote preloaded')
    request = serve(requests, events)
    if request is None:
        return 0
    run_child(request)  # SystemExit from the node's script ends the child with its status
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
