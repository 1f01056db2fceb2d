"""Start a graph described in YAML, each node in its own process (or composed in one), and stop it.

ROS-free (subprocess and YAML only): the ROS 2 launch package is not available here, so this plays
its part. What it guarantees:

- every node runs in its own process, forked by the run's zygote (run.spawn: zygote, the default;
  mfi_bringup.zygote: what the nodes share imported once, each child running its executable as
  `ros2 run` would) or through `ros2 run <package> <executable>` (run.spawn: exec, and hosts in a
  network namespace; our stand-in or the real one), on the run's own ROS_DOMAIN_ID (reserved
  unless the YAML names one) with discovery limited to localhost, with `use_sim_time` for every
  node but the plant, which owns time;
- the plant waits for every other node to report ready (start-up barrier; no sleeps);
- each node's output goes to <run_dir>/logs/<node>.log;
- the run ends when the plant has flown its wingbeats (`run.num_wingbeats`; 'unbounded' flies
  until stopped, the recorder's size budget bounding the bag); then every node is stopped
  (SIGINT, then SIGTERM, then SIGKILL after bounded waits), the bag is closed, and the result
  says whether anything failed; a node that dies ends the run early and is named; Ctrl-C stops
  everything.

Before anything starts (no run folder, no domain, no process), the scenario is checked whole
(mfi_bringup.scenario): a mistake is a LaunchError naming the key, the value and what is allowed,
which scripts/launch.py prints as one line (exit 2). A node that fails once started is named with
the error line of its own log; a run that recorded nothing leaves no bag behind.

Schema: see mfi_bringup.scenario (and scenarios/*.yaml).
"""

from __future__ import annotations

import contextlib
import copy
import json
import os
import re
import select
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from mfi_common import topics
from mfi_common.node_spec import NodeSpec

from . import fastdds_shm
from .errors import LaunchError, MfiBringupError
from .scenario import (
    DEFAULT_SPAWN,
    DEFAULT_WINGBEATS,
    PLANT_KEYS,
    RECORDER_NODE,
    apply_overrides,
    check_config,
    load_config,
    node_spec,
    node_specs,
    num_wingbeats,
    time_owner_name,
    wall_timeout_s,
)
from .spawn import Zygote, ZygoteError

__all__ = ['LaunchError', 'LaunchResult', 'MfiBringupError', 'apply_overrides', 'load_config',
           'node_parameters', 'run']

ROOT = Path(__file__).resolve().parents[4] if 'ros2_ws' in Path(__file__).parts else Path.cwd()
#: Bounds of the stop sequence [s]: SIGINT lets nodes close bags and flush logs.
STOP_GRACE_S = (10.0, 5.0)
#: How often the launcher checks its processes [s] (a bounded wait on the plant, not a sleep).
POLL_S = 0.1
#: Fast DDS profile for runs across hosts: UDPv4 only (no shared memory between namespaces).
UDP_ONLY_PROFILE = Path(__file__).with_name('data') / 'fastdds_udp_only.xml'
#: ... and on one host: shared memory whose port watchdog tolerates a stalled node for 10 s (the
#: default, 1 s, drops what was queued for a node stopped that long) and reliable writers that
#: send what was lost again within 100 ms (the default: up to 3 s); see the file.
LOCAL_PROFILE = Path(__file__).with_name('data') / 'fastdds_local.xml'
RECORDER = 'recorder'
#: The zygote's name in the run folder (logs/zygote.log, pids.json) with run.spawn: zygote.
ZYGOTE = 'zygote'
#: Bytes of a node's log searched (from its end) for the line that says why it failed.
ERROR_TAIL_BYTES = 65536


@dataclass
class LaunchResult:
    """What a run produced and how it ended."""

    ok: bool
    run_dir: Path
    bag: Path | None
    exit_codes: dict[str, int | None]
    failed: list[str] = field(default_factory=list)
    reason: str = ''
    wall_s: float = 0.0
    domain_id: int = 0


def _reserve_domain(stack: contextlib.ExitStack, wanted: int | None = None) -> int:
    """Reserve a ROS_DOMAIN_ID for the run (domain_coordinator's port lock), free or `wanted`.

    A domain named in the YAML is reserved too, so a second run on it fails loudly instead of two
    graphs hearing each other.
    """
    from domain_coordinator import domain_id

    if wanted is None:
        return int(stack.enter_context(domain_id()))
    got = int(stack.enter_context(domain_id(selector=lambda: int(wanted))))
    if got != int(wanted):  # pragma: no cover - the selector only ever offers `wanted`
        raise LaunchError(f'run.domain_id: {wanted} is in use by another run on this machine')
    return got


def node_parameters(config: dict[str, Any], bag: Path | None) -> dict[str, dict[str, Any]]:
    """Every node's ROS parameters, with the run-level settings filled in, each checked against
    (and converted to) the type its node declares. LaunchError for any mistake in `config`."""
    specs = check_config(config)
    run = config.get('run') or {}
    owner = time_owner_name(specs)
    params: dict[str, dict[str, Any]] = {}
    seed = run.get('seed', 0)
    for name, node in config['nodes'].items():
        spec = specs[name]
        p = dict(node.get('parameters') or {})
        p.setdefault('use_sim_time', not spec.owns_time)
        if spec.seeded:
            p.setdefault('seed', seed)
        params[name] = p
    if bag is not None:
        if RECORDER in params:
            raise LaunchError(f'nodes.{RECORDER}: the launcher records this run with its own '
                              f'{RECORDER!r}; rename the node, or set record: false')
        record = config.get('record') or {}
        specs[RECORDER] = node_spec(*RECORDER_NODE)
        params[RECORDER] = {'use_sim_time': True, 'output': str(bag),
                            'storage': record.get('storage', 'mcap')}
        for key in ('size_budget_bytes', 'cpu_nice'):
            if key in record:
                params[RECORDER][key] = record[key]
    others = [n for n in params if n != owner]
    p = params[owner]
    p.setdefault('wait_for', others if others else [''])
    answers = list(dict.fromkeys(t for s in specs.values() for t in s.answers))
    if answers and 'watch_topics' in specs[owner].parameters():
        p.setdefault('watch_topics', answers)  # the liveness watch: what this graph answers
    if specs[owner].plant:
        p.setdefault('mode', run.get('mode', 'lockstep'))
        p.setdefault('real_time_factor', run.get('real_time_factor', 1.0))
        wingbeats = num_wingbeats(run, specs[owner])
        p.setdefault('num_wingbeats', DEFAULT_WINGBEATS if wingbeats is None else wingbeats)
        if 'liveness_timeout_s' in run:
            p.setdefault('liveness_timeout_s', run['liveness_timeout_s'])
        for key, value in (config.get('initial') or {}).items():
            p.setdefault(f'initial.{key}', value)
        for key, value in (config.get('plant') or {}).items():
            p.setdefault(PLANT_KEYS[key], value)
    sp = config.get('setpoint') or {}
    for name, spec in specs.items():
        if spec.setpoint:
            for key, value in sp.items():
                params[name].setdefault(f'setpoint.{key}', value)
    expected = expected_subscribers(specs, params)
    for name, p in params.items():
        if 'expected_subscribers' in specs[name].parameters():
            p.setdefault('expected_subscribers', list(expected) or [''])
    for name, p in params.items():  # what the launcher filled in, checked as the node will
        table = specs[name].parameters()
        for key, value in p.items():
            where = f'nodes.{name}.parameters.{key}'
            if key not in table:
                raise LaunchError(f'{where}: {specs[name].executable} declares no parameter '
                                  f'{key!r} (given by the launcher for the run settings)')
            try:
                p[key] = table[key].check(value, where)
            except ValueError as err:
                raise LaunchError(str(err)) from None
    return params


def _recorded_topics(p: dict[str, Any]) -> list[str]:
    names = p.get('topics') or [t for t in topics.TOPIC_TYPES if t != topics.READY]
    return [n.split(':', 1)[0] for n in names]


def expected_subscribers(specs: dict[str, NodeSpec],
                         params: dict[str, dict[str, Any]]) -> list[str]:
    """'topic=count' for every data topic: how many subscriptions the graph will have on it.

    Each node's publishers wait for that many matches before reporting ready (barrier.py): the
    launcher knows the whole graph (from each package's NodeSpecs), while a node's own view of it
    can lag, across hosts most.
    """
    counts: dict[str, int] = {}
    for name, spec in specs.items():
        names = _recorded_topics(params.get(name, {})) if spec.records else spec.subscribes
        for topic in names:
            key = topic.strip('/')
            counts[key] = counts.get(key, 0) + 1
    return [f'{t}={n}' for t, n in sorted(counts.items()) if t not in ('clock', 'mfi/ready')]


class _NoAliasDumper(yaml.SafeDumper):
    """rcl's parameter-file parser rejects YAML anchors and aliases: write every value out."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


def _write_params(path: Path, params: dict[str, dict[str, Any]]) -> None:
    doc = {f'/{name}': {'ros__parameters': p} for name, p in params.items()}
    path.write_text(yaml.dump(doc, Dumper=_NoAliasDumper, sort_keys=True))


def _ros2() -> str:
    here = Path(__file__).resolve()
    for parent in here.parents:
        candidate = parent / 'scripts' / 'ros2'
        if candidate.is_file():
            return str(candidate)
    return 'ros2'


@dataclass(frozen=True)
class Process:
    """One process of a run: its command line and the host (network namespace) it runs on; for
    a node that the zygote can fork (run.spawn: zygote), its NodeSpec and arguments."""

    cmd: list[str]
    host: str | None = None
    spec: NodeSpec | None = None
    args: tuple[str, ...] = ()


def _hosts(config: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The scenario's hosts (checked by mfi_bringup.scenario)."""
    return config.get('hosts') or {}


def _commands(config: dict[str, Any], params_file: Path, bag: Path | None) -> dict[str, Process]:
    """The processes of a run: one per node, or one composed process."""
    nodes = dict(config['nodes'])
    hosts = _hosts(config)
    if bag is not None:
        rec = config.get('record') or {}
        nodes[RECORDER] = {'package': RECORDER_NODE[0], 'executable': RECORDER_NODE[1],
                           'host': rec.get('host')}
    for name, spec in nodes.items():
        host = spec.get('host')
        if hosts and host not in hosts:
            raise LaunchError(f'nodes.{name}.host: {host!r} is not one of {sorted(hosts)}')
        if not hosts and host is not None:
            raise LaunchError(f'nodes.{name}.host: {host!r} given but no "hosts" defined')
    composition = (config.get('run') or {}).get('composition', 'separate')
    ros_args = ['--ros-args', '--params-file', str(params_file)]
    if composition == 'composed':
        if hosts:
            raise LaunchError('run.composition: composed runs in one process on one host')
        specs = [f"{name}={node_spec(n['package'], n['executable'], f'nodes.{name}').factory}"
                 for name, n in nodes.items()]
        return {'composed': Process([sys.executable, '-m', 'mfi_bringup.compose', *specs,
                                     *ros_args])}
    if composition != 'separate':
        raise LaunchError(f'run.composition: {composition!r} is not separate or composed')
    ros2 = _ros2()
    out = {}
    for name, n in nodes.items():
        args = (*ros_args, '-r', f'__node:={name}')
        out[name] = Process([ros2, 'run', n['package'], n['executable'], *args], n.get('host'),
                            node_spec(n['package'], n['executable'], f'nodes.{name}'), args)
    return out


def _host_env(config: dict[str, Any], env: dict[str, str]) -> dict[str, str]:
    """On one host: discovery on localhost and LOCAL_PROFILE (unless the caller names a Fast DDS
    profile). Across hosts: discovery over the hosts' network (unicast to every host address) and
    the UDP transport only, so nothing crosses through shared memory."""
    hosts = _hosts(config)
    if not hosts:
        env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        env.setdefault('FASTRTPS_DEFAULT_PROFILES_FILE', str(LOCAL_PROFILE))
        return env
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'SUBNET'
    env['ROS_STATIC_PEERS'] = ';'.join(str(h['address']) for h in hosts.values())
    env['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(UDP_ONLY_PROFILE)
    return env


def _netns(proc: Process, config: dict[str, Any]) -> str | None:
    if proc.host is None:
        return None
    netns = (_hosts(config)[proc.host] or {}).get('netns')
    return str(netns) if netns else None


def _wrap_host(proc: Process, config: dict[str, Any]) -> list[str]:
    netns = _netns(proc, config)
    return ['ip', 'netns', 'exec', netns, *proc.cmd] if netns else proc.cmd


def _forked(planned: dict[str, Process], config: dict[str, Any]) -> list[str]:
    """The processes the zygote forks (run.spawn: zygote): every node process on this machine's
    own network (one in a network namespace is exec'd there, as the composed process is), those
    without a warm-up first, and the node that owns time last. The zygote is the start-up's
    critical path: it imports a node's own module only for a warm-up (numba's, shared by the
    plant and the ocelli); the others import theirs after the fork, building and starting their
    discovery on the other core while the zygote loads the kernels. The time owner (the plant)
    holds the run until every other node is ready, so they are built first: the ocelli while
    the zygote loads the plant's kernel, not after (docs/performance.md)."""
    if (config.get('run') or {}).get('spawn', DEFAULT_SPAWN) != 'zygote':
        return []
    names = [n for n, p in planned.items() if p.spec is not None and _netns(p, config) is None]
    if ZYGOTE in names:
        raise LaunchError(f'nodes.{ZYGOTE}: the name of the launcher\'s zygote (run.spawn: '
                          'zygote); rename the node, or set run.spawn: exec')
    owner = time_owner_name(node_specs(config))
    return sorted(names, key=lambda n: (n == owner, bool(planned[n].spec.warm_up)))


def _time_owner(config: dict[str, Any], procs: dict[str, subprocess.Popen]) -> str | None:
    """The process whose end ends the run: the plant (or a driver that owns time)."""
    if 'composed' in procs:
        return 'composed'
    owner = time_owner_name(node_specs(config))
    return owner if owner in procs else None


#: Linux prctl option: deliver a signal to this process when its parent dies.
PR_SET_PDEATHSIG = 1


def _prepare_child() -> None:  # pragma: no cover - runs in the child before exec
    """preexec_fn: a node gets SIGTERM if the launcher dies (even by SIGKILL), so no graph is
    left running on a released domain to talk into the next run's. SIGINT, the launcher's stop
    signal, is given back its default: a launcher started as a background job (no job control)
    has it ignored, and its nodes would inherit that (mfi_common.ros.runner keeps an ignored SIGINT
    ignored)."""
    import ctypes

    signal.signal(signal.SIGINT, signal.SIG_DFL)
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL('libc.so.6', use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


def _stop(procs: dict[str, subprocess.Popen], gone: dict[str, float] | None = None) -> None:
    """Stop every process: SIGINT, then SIGTERM, then SIGKILL, each after a bounded wait.

    The recorder is stopped last, once the others are gone: what they still flush on their way
    out reaches the bag, and the recorder drains its queues before closing it. `gone` gets each
    process's exit as the launcher saw it [s since the epoch].
    """
    gone = {} if gone is None else gone
    rec = procs.get(RECORDER)
    _stop_group({n: p for n, p in procs.items() if p is not rec}, gone)
    if rec is not None:
        _stop_group({RECORDER: rec}, gone)


def _wait_first(procs: list[subprocess.Popen], timeout_s: float) -> None:
    """Block until one of `procs` has exited, or `timeout_s` (a bounded wait, not a sleep).

    On the processes' pidfds (Linux >= 5.3): woken at the exit itself, where Popen.wait's own
    polling (sleeps of up to 50 ms) adds that much to every stage of a stop. Reaping is left to
    Popen (poll/wait)."""
    fds: list[int] = []
    try:
        for p in procs:
            if p.poll() is not None:
                return
            fds.append(os.pidfd_open(p.pid))
        select.select(fds, [], [], max(0.0, timeout_s))
    except (OSError, AttributeError):  # no pidfds here (or one just went): Popen's own wait
        with contextlib.suppress(subprocess.TimeoutExpired):
            procs[0].wait(timeout=timeout_s)
    finally:
        for fd in fds:
            os.close(fd)


def _stop_group(procs: dict[str, subprocess.Popen], gone: dict[str, float]) -> None:
    for sig, grace in (
        (signal.SIGINT, STOP_GRACE_S[0]),
        (signal.SIGTERM, STOP_GRACE_S[1]),
        (signal.SIGKILL, STOP_GRACE_S[1]),
    ):
        alive = [p for p in procs.values() if p.poll() is None]
        if not alive:
            return
        order = alive
        for p in order:
            with contextlib.suppress(ProcessLookupError):
                p.send_signal(sig)
        deadline = time.monotonic() + grace
        waiting = dict(procs)
        while waiting and time.monotonic() < deadline:
            _wait_first(list(waiting.values()), deadline - time.monotonic())
            for name, p in list(waiting.items()):
                if p.poll() is not None:
                    gone.setdefault(name, time.time())
                    del waiting[name]


def _stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def error_line(log_file: Path) -> str:
    """The line of a node's log that says why it failed: its configuration error, else its last
    ERROR/FATAL log line, else the last line of a Python traceback, else its last line."""
    try:
        with open(log_file, 'rb') as f:
            f.seek(max(0, f.seek(0, os.SEEK_END) - ERROR_TAIL_BYTES))
            lines = [ln.strip() for ln in f.read().decode(errors='replace').splitlines()]
    except OSError:
        return ''
    lines = [ln for ln in lines if ln]
    hung = watchdog_line(lines)
    if hung:
        return hung
    logged = _logged_error(lines)
    if logged:
        return logged
    if any(ln.startswith('Traceback') for ln in lines):
        return next((ln for ln in reversed(lines) if not ln.startswith(('File ', '^', '~'))),
                    '')
    return lines[-1] if lines else ''


def _logged_error(lines: list[str]) -> str:
    """The message of the last configuration error, else FATAL, else ERROR line; or ''."""
    for marker in ('configuration error: ', '[FATAL] ', '[ERROR] '):
        found = [ln for ln in lines if marker in ln]
        if found:
            line = found[-1]
            return line.split(']: ', 1)[-1] if marker.startswith('[') else \
                line.split(marker, 1)[1]
    return ''


#: faulthandler's header of a timed dump (mfi_common.ros.runner's stop watchdog, armed when a
#: process begins to stop): the timeout as h:mm:ss[.ffffff].
_WATCHDOG_HEADER = re.compile(r'^Timeout \((\d+):(\d\d):(\d\d(?:\.\d+)?)\)!$')
#: One frame of a faulthandler dump.
_DUMP_FRAME = re.compile(r'^File "(?P<file>[^"]+)", line (?P<line>\d+) in (?P<func>\S+)$')
#: Outermost frames of a main thread's stack (a script, or `python -m`).
_MAIN_ENTRY = ('<module>', '_run_module_as_main')


def watchdog_line(lines: list[str]) -> str:
    """For a log with the stop watchdog's dump (its last one): one line saying how long the
    process had, where its main thread was (the innermost frame of the stack that starts at the
    module) and the error logged before the dump, if any (as error_line finds one); '' for any
    other log. The stacks of every thread stay in the log."""
    starts = [i for i, ln in enumerate(lines) if _WATCHDOG_HEADER.match(ln)]
    if not starts:
        return ''
    h, m, sec = _WATCHDOG_HEADER.match(lines[starts[-1]]).groups()
    timeout_s = int(h) * 3600 + int(m) * 60 + float(sec)
    where = ''
    stacks: list[list[re.Match[str]]] = [[]]
    for ln in lines[starts[-1] + 1:]:
        frame = _DUMP_FRAME.match(ln)
        if frame:
            stacks[-1].append(frame)
        elif stacks[-1]:
            stacks.append([])  # a thread's header line: its stack follows
    for stack in stacks:
        if stack and stack[-1]['func'] in _MAIN_ENTRY:
            top = stack[0]
            where = (f'; its main thread was in {top["func"]} ({Path(top["file"]).name}:'
                     f'{top["line"]})')
    logged = _logged_error(lines[:starts[-1]])
    before = f'; before it: {logged}' if logged else ''
    return (f'hung: still running {timeout_s:g} s after it began to stop, ended by its stop '
            f"watchdog{where}; every thread's stack is in its log{before}")


def _why(run_dir: Path, name: str, what: str) -> str:
    line = error_line(run_dir / 'logs' / f'{name}.log')
    return f'{what}: {line}' if line else what


def _drop_empty_bag(bag: Path | None) -> bool:
    """Remove `bag` if it holds no recorded segment (a run that failed before recording)."""
    if bag is None or not bag.is_dir():
        return False
    if any(p.suffix in ('.mcap', '.db3') for p in bag.iterdir() if p.is_file()):
        return False
    shutil.rmtree(bag, ignore_errors=True)
    return True


def run(config: dict[str, Any], run_dir: str | Path, *, env: dict[str, str] | None = None,
        log=print, monitor: Callable[[dict[str, subprocess.Popen]], None] | None = None,
        only_host: str | None = None, warn: Callable[[str], None] = _stderr) -> LaunchResult:
    """Run the graph `config` into `run_dir` and return how it ended.

    The whole configuration is checked first: a LaunchError (one line naming the key, the value
    and what is allowed) is raised before anything is created or started. `log` gets progress
    lines, `warn` the line that says why a run failed (stderr by default). `monitor(procs)` is
    called on every poll (tests inject faults with it). `only_host` starts only the nodes of
    that host (one launcher per machine, see docs/distributed.md); without the plant, such a
    launcher runs until its processes end or it is interrupted.
    """
    config = copy.deepcopy(config)
    run_dir = Path(run_dir).resolve()  # the nodes run in their own folder: absolute paths only
    runcfg = config.get('run') or {}
    record = config.get('record', {'storage': 'mcap'})
    bag = run_dir / 'bag' if record not in (False, None) else None
    params = node_parameters(config, bag)  # the whole check: LaunchError before anything
    if bag is not None and bag.exists():
        raise LaunchError(f'{bag} exists already: choose a new run directory')
    params_file = run_dir / 'params.yaml'
    planned = _commands(config, params_file, bag)
    if only_host is not None:
        planned = {n: p for n, p in planned.items() if p.host == only_host}
        if not planned:
            raise LaunchError(f'--host {only_host}: no node runs on that host')
    forked = _forked(planned, config)
    timeout_s = wall_timeout_s(runcfg, params[time_owner_name(node_specs(config))].get(
        'num_wingbeats'))

    with contextlib.ExitStack() as stack:
        domain = runcfg.get('domain_id', 'auto')
        try:
            domain = _reserve_domain(stack, None if domain in ('auto', None) else int(domain))
        except RuntimeError:  # domain_coordinator: every attempt to bind the port failed
            raise LaunchError(f'run.domain_id = {domain}: that domain is in use by another run '
                              "on this machine; allowed: a free one, or 'auto'") from None
        (run_dir / 'logs').mkdir(parents=True, exist_ok=True)
        _write_params(params_file, params)
        (run_dir / 'graph.yaml').write_text(yaml.safe_dump(config, sort_keys=False))
        zombies = fastdds_shm.clean_zombies()  # dead processes' ports can hang new participants
        if zombies:
            log(f'[launch] removed {zombies} shared-memory file set(s) of dead processes')
        child_env = _host_env(config, dict(os.environ if env is None else env))
        child_env['ROS_DOMAIN_ID'] = str(domain)
        child_env['PYTHONUNBUFFERED'] = '1'
        procs: dict[str, Any] = {}  # subprocess.Popen, or spawn.ZygoteProcess
        zygote: Zygote | None = None
        logs = []
        t0 = time.monotonic()
        # Wall times [s since the epoch] of the run's phases, for the start-up and stop
        # breakdowns (mfi_bringup.graph_speed): run_dir/timing.json.
        timing: dict[str, Any] = {'start': time.time(), 'spawned': {}, 'gone': {}}
        interrupted = False

        def on_signal(signum, frame):  # Ctrl-C or SIGTERM to the launcher: stop the run
            nonlocal interrupted
            interrupted = True

        old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
        failed: list[str] = []
        reason = ''
        try:
            if forked:  # first: it imports while the exec'd processes start
                f = open(run_dir / 'logs' / f'{ZYGOTE}.log', 'w')  # noqa: SIM115 - closed below
                logs.append(f)
                zygote = Zygote([], child_env, run_dir, f, _prepare_child)
                timing[ZYGOTE] = time.time()
            for name in [n for n in planned if n not in forked] + forked:
                proc = planned[name]
                if name in forked:
                    spec = proc.spec
                    try:
                        procs[name] = zygote.spawn(
                            name, spec.package, spec.executable, list(proc.args),
                            run_dir / 'logs' / f'{name}.log',
                            spec.factory.split(':')[0] if spec.warm_up else '', spec.warm_up)
                    except ZygoteError as err:
                        failed.append(ZYGOTE)
                        reason = _why(run_dir, ZYGOTE, str(err))
                        break
                else:
                    f = open(run_dir / 'logs' / f'{name}.log', 'w')  # noqa: SIM115 - closed below
                    logs.append(f)
                    procs[name] = subprocess.Popen(
                        _wrap_host(proc, config),
                        env=child_env,
                        stdout=f,
                        stderr=subprocess.STDOUT,
                        cwd=run_dir,
                        start_new_session=True,
                        preexec_fn=_prepare_child,
                    )
                timing['spawned'][name] = time.time()
            procs = {n: procs[n] for n in planned if n in procs}  # the scenario's order
            log(
                f'[launch] {runcfg.get("name", "run")}: {len(procs)} process(es) on '
                f'ROS_DOMAIN_ID={domain}'
                f'{f" ({len(forked)} forked by the zygote)" if forked else ""}; '
                f'logs in {run_dir / "logs"}'
            )
            pids = {n: p.pid for n, p in procs.items()}
            if zygote is not None:
                pids[ZYGOTE] = zygote.pid
            (run_dir / 'pids.json').write_text(json.dumps(pids))
            owner = _time_owner(config, procs)
            while not failed:
                if monitor is not None:
                    monitor(procs)
                if interrupted:
                    reason = 'interrupted'
                    failed.append('launcher')
                    break
                if owner is None:  # a launcher without the plant: run until all end
                    with contextlib.suppress(subprocess.TimeoutExpired):
                        next(iter(procs.values())).wait(timeout=POLL_S)
                    if all(p.poll() is not None for p in procs.values()):
                        break
                    continue
                _wait_first(list(procs.values()), POLL_S)  # any exit wakes it
                code = procs[owner].poll()
                if code is not None:
                    if code != 0:
                        failed.append(owner)
                        reason = _why(run_dir, owner, f'{owner} exited with status {code}')
                    break
                dead = [n for n, p in procs.items() if n != owner and p.poll() is not None]
                if dead:
                    failed.extend(dead)
                    reason = '; '.join(_why(run_dir, n, f'{n} died (status {procs[n].returncode})')
                                       for n in dead)
                    break
                if timeout_s is not None and time.monotonic() - t0 > timeout_s:
                    failed.append(owner)
                    reason = f'wall timeout of {timeout_s:g} s (run.wall_timeout_s)'
                    break
        finally:
            timing['stop'] = time.time()
            _stop(procs, timing['gone'])
            timing['end'] = time.time()
            if zygote is not None:
                zygote.close()  # its children are gone: it exits
                timing['gone'][ZYGOTE] = time.time()
            for f in logs:
                f.close()
            for s, h in old.items():
                signal.signal(s, h)
            fastdds_shm.clean_zombies()  # what a node killed on the way out left in /dev/shm
            with contextlib.suppress(OSError):
                (run_dir / 'timing.json').write_text(json.dumps(timing))
        codes = {n: p.returncode for n, p in procs.items()}
        # After a normal end every node stopped on SIGINT must exit 0 (bag closed, no traceback).
        if not failed:
            failed = [n for n, c in codes.items() if c not in (0, None)]
            if failed:
                reason = '; '.join(_why(run_dir, n, f'{n} exited with status {codes[n]} on stop')
                                   for n in failed)
        if failed and _drop_empty_bag(bag):
            bag = None  # nothing was recorded: no half-made bag is left
        result = LaunchResult(
            ok=not failed,
            run_dir=run_dir,
            bag=bag,
            exit_codes=codes,
            failed=failed,
            reason=reason,
            wall_s=time.monotonic() - t0,
            domain_id=domain,
        )
    if result.ok:
        log(f'[launch] done in {result.wall_s:.1f} s; bag: {bag}')
    else:
        warn(f'[launch] FAILED: {reason} (logs: {run_dir / "logs"})')
    return result
