"""A scenario (graph YAML) read and checked before anything starts: every mistake one line.

ROS-free. `load_config` reads the file (a missing file, or a YAML syntax error with its line and
column, is a LaunchError), `apply_overrides` applies `--set KEY=VALUE` items, and `check_config`
checks the whole document: every key is known (a typo is refused with the nearest valid key),
every value has its type, range or choices, and every node parameter is one its node declares,
checked against the node's own table (NodeSpec.params, the table the node declares from). Values
are converted where ROS would refuse them (an int where a float is declared). Each error names
the key, the value and what is allowed.

Schema (scenarios/*.yaml):

    run: {name, num_wingbeats: <int >= 1> | unbounded, mode: lockstep|paced, real_time_factor,
          composition: separate|composed, spawn: zygote|exec, domain_id: auto|int, seed,
          wall_timeout_s, liveness_timeout_s}
    initial: {roll, pitch, yaw, angular_velocity: [wx, wy, wz], thorax: steady|rest,  # rad, rad/s
              position: [x, y, z], velocity: [vx, vy, vz]}        # m, m/s (fixed frame world)
    plant: {dof: attitude|6dof, wind: [vx, vy, vz], wind_step: [..], wind_step_time_s,
            gust: [..], gust_start_s, gust_duration_s}            # m/s, s (docs/plant.md)
    setpoint: {roll, pitch, yaw}                                     # rad (controller)
    record: {storage: mcap|sqlite3, host, size_budget_bytes, cpu_nice} | false
    maneuver: {axis: roll|pitch|yaw|null}                            # read by scripts/fly.py
    nodes: {<name>: {package, executable, parameters: {...}, host: <host name, optional>}}
    hosts: {<host name>: {address: <IPv4>, netns: <network namespace, optional>}}  # optional
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from mfi_common.node_spec import NodeSpec
from mfi_common.param_spec import ParameterError, ParamSpec, unknown_text

from .errors import LaunchError

#: The recorder the launcher adds to every recorded run.
RECORDER_NODE = ('mfi_bringup', 'recorder_node')
#: Keys of each section of a scenario.
SECTIONS: Mapping[str, tuple[str, ...]] = {
    'run': ('name', 'num_wingbeats', 'mode', 'real_time_factor', 'composition', 'spawn',
            'domain_id', 'seed', 'wall_timeout_s', 'liveness_timeout_s'),
    'initial': ('roll', 'pitch', 'yaw', 'angular_velocity', 'thorax', 'position', 'velocity'),
    'plant': ('dof', 'wind', 'wind_step', 'wind_step_time_s', 'gust', 'gust_start_s',
              'gust_duration_s'),
    'setpoint': ('roll', 'pitch', 'yaw'),
    'record': ('storage', 'host', 'size_budget_bytes', 'cpu_nice'),
    'maneuver': ('axis',),
    'nodes': (),  # node names are the user's
    'hosts': (),  # host names too
}
NODE_KEYS = ('package', 'executable', 'parameters', 'host')
HOST_KEYS = ('address', 'netns')
#: run.num_wingbeats that flies until stopped (Ctrl-C, or the recorder's size budget).
UNBOUNDED = 'unbounded'
#: Wingbeats when run.num_wingbeats is not given.
DEFAULT_WINGBEATS = 100
#: Wall-clock bound of a bounded run [s] unless run.wall_timeout_s says otherwise; an unbounded
#: run has none unless asked.
DEFAULT_WALL_TIMEOUT_S = 600.0
#: ROS_DOMAIN_IDs ROS 2 allows (0-232; 0-101 keep clear of Linux's ephemeral ports).
MAX_DOMAIN_ID = 232
#: run.spawn unless given (docs/performance.md, start-up: what the zygote buys).
DEFAULT_SPAWN = 'zygote'
#: Run keys the launcher reads itself (the others go to the plant, checked against its table).
RUN_SPECS = {s.name: s for s in (
    ParamSpec('name', 'run', 'Name of the run (default run folder runs/<name>-<time>).'),
    ParamSpec('composition', 'separate', 'One process per node, or all in one.',
              choices=('separate', 'composed')),
    ParamSpec('spawn', DEFAULT_SPAWN, 'How separate node processes start: forked by one zygote '
              'that imported what they share once (hosts in a network namespace are exec\'d), '
              'or each exec\'d through ros2 run.', choices=('zygote', 'exec')),
    ParamSpec('seed', 0, 'Seed of every seeded node (noise, excitation).', low=0,
              high=2**31 - 1),
    ParamSpec('wall_timeout_s', DEFAULT_WALL_TIMEOUT_S, 'Wall-clock bound of the run [s].',
              low=1.0, high=7 * 24 * 3600.0),
)}
#: run.<key> -> the plant parameter it sets.
RUN_TO_PLANT = {'mode': 'mode', 'real_time_factor': 'real_time_factor',
                'liveness_timeout_s': 'liveness_timeout_s'}
#: plant.<key> -> the plant parameter it sets (degrees of freedom and wind).
PLANT_KEYS = {'dof': 'dof', 'wind': 'wind.velocity', 'wind_step': 'wind.step',
              'wind_step_time_s': 'wind.step_time_s', 'gust': 'wind.gust',
              'gust_start_s': 'wind.gust_start_s', 'gust_duration_s': 'wind.gust_duration_s'}
MANEUVER_AXES = ('roll', 'pitch', 'yaw', None)


def _unknown(where: str, key: Any, known: Any) -> LaunchError:
    return LaunchError(f'{where}{key}: unknown key; {unknown_text(str(key), known)}')


def _mapping(value: Any, where: str, what: str = 'a mapping of keys to values') -> dict:
    if not isinstance(value, dict):
        raise LaunchError(f'{where} = {value!r} is not {what}')
    return value


def load_config(path: str | Path) -> dict[str, Any]:
    """The scenario at `path`; LaunchError (one line) for a missing file or invalid YAML."""
    try:
        text = Path(path).read_text()
    except FileNotFoundError:
        raise LaunchError(f'{path}: no such scenario file') from None
    except OSError as err:
        raise LaunchError(f'{path}: cannot read the scenario ({err.strerror})') from None
    try:
        config = yaml.safe_load(text) or {}
    except yaml.MarkedYAMLError as err:
        def at(mark) -> str:
            return f'line {mark.line + 1}, column {mark.column + 1}'

        mark = err.problem_mark or err.context_mark
        where = f', {at(mark)}' if mark else ''
        context = (f' ({err.context} at {at(err.context_mark)})'
                   if err.context and err.context_mark and err.problem else '')
        raise LaunchError(f'{path}{where}: not valid YAML: {err.problem or err.context}'
                          f'{context}') from None
    except yaml.YAMLError as err:
        raise LaunchError(f'{path}: not valid YAML: {err}') from None
    if not isinstance(config, dict) or 'nodes' not in config:
        raise LaunchError(f'{path}: a graph needs a "nodes" mapping')
    return config


def apply_overrides(config: dict[str, Any], overrides: list[str]) -> dict[str, Any]:
    """``a.b=value`` items (value parsed as YAML) into the nested config (as `--set`)."""
    for item in overrides:
        key, sep, value = item.partition('=')
        if not sep or not key:
            raise LaunchError(f'--set {item!r}: expected KEY=VALUE')
        try:
            parsed = yaml.safe_load(value)
        except yaml.YAMLError as err:
            problem = getattr(err, 'problem', None) or str(err).splitlines()[0]
            raise LaunchError(f'--set {item!r}: the value is not valid YAML: {problem}') from None
        node = config
        parts = key.split('.')
        if len(parts) > 4 and parts[0] == 'nodes' and parts[2] == 'parameters':
            # ROS parameter names have dots of their own (trajectory.kind, setpoint.roll)
            parts = [*parts[:3], '.'.join(parts[3:])]
        for i, part in enumerate(parts[:-1]):
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise LaunchError(f"--set {item!r}: {'.'.join(parts[:i + 1])} is "
                                  f'{node!r}, not a mapping')
        node[parts[-1]] = parsed
    return config


# ----------------------------------------------------------------------------- node specs
def node_spec(package: str, executable: str, where: str = 'nodes') -> NodeSpec:
    """The NodeSpec a package declares for `executable` in its ``graph_nodes`` module."""
    try:
        declared = importlib.import_module(f'{package}.graph_nodes').NODES
    except ModuleNotFoundError as exc:
        if exc.name not in (package, f'{package}.graph_nodes'):
            raise
        raise LaunchError(f'{where}.package = {package!r}: no such package declares graph '
                          f'nodes ({package}.graph_nodes not found)') from None
    for spec in declared:
        if spec.executable == executable:
            return spec
    known = [s.executable for s in declared]
    raise LaunchError(f'{where}.executable = {executable!r}: {package} has no such node; '
                      f'{unknown_text(str(executable), known)}')


def node_specs(config: dict[str, Any]) -> dict[str, NodeSpec]:
    """The NodeSpec of every node of the graph, by node name."""
    nodes = _mapping(config.get('nodes'), 'nodes', 'a mapping of node names to nodes')
    if not nodes:
        raise LaunchError('nodes: a graph needs at least one node')
    out = {}
    for name, node in nodes.items():
        where = f'nodes.{name}'
        node = _mapping(node, where, 'a node ({package, executable, parameters, host})')
        for key in node:
            if key not in NODE_KEYS:
                raise _unknown(f'{where}.', key, NODE_KEYS)
        for key in ('package', 'executable'):
            if not isinstance(node.get(key), str):
                raise LaunchError(f'{where}: needs "{key}" (a string)')
        out[name] = node_spec(node['package'], node['executable'], where)
    return out


def time_owner_name(specs: dict[str, NodeSpec]) -> str:
    owners = [n for n, s in specs.items() if s.owns_time]
    if len(owners) != 1:
        raise LaunchError('nodes: a graph needs exactly one node that owns time (the plant or a '
                          f'driver such as bag_replay_node); it has {len(owners)}: {owners}')
    return owners[0]


# ----------------------------------------------------------------------------- checks
def _check(spec: ParamSpec, value: Any, where: str) -> Any:
    try:
        return spec.check(value, where)
    except ParameterError as err:
        raise LaunchError(str(err)) from None


def _declared(spec: NodeSpec, name: str, param: str, where: str) -> ParamSpec:
    table = spec.parameters()
    if param not in table:
        raise LaunchError(f'{where}: {spec.package}/{spec.executable} ({name}) declares no '
                          f"parameter {param!r}; {unknown_text(str(param), table)}")
    return table[param]


def num_wingbeats(run: dict[str, Any], plant: NodeSpec | None) -> int | None:
    """run.num_wingbeats as the plant's parameter: a count, 0 for 'unbounded', None if unset."""
    if 'num_wingbeats' not in run:
        return None
    value = run['num_wingbeats']
    high = plant.parameters()['num_wingbeats'].high if plant else None
    if value == UNBOUNDED:
        return 0
    if isinstance(value, int) and not isinstance(value, bool) and 1 <= value <= (high or value):
        return value
    raise LaunchError(f'run.num_wingbeats = {value!r} is not a wingbeat count; allowed: an '
                      f"integer in [1, {high}], or '{UNBOUNDED}' to fly until stopped")


def wall_timeout_s(run: dict[str, Any], plant_wingbeats: int | None) -> float | None:
    """The run's wall-clock bound [s]: run.wall_timeout_s if given, else DEFAULT_WALL_TIMEOUT_S
    for a bounded run and none for an unbounded one (`plant_wingbeats` 0: it was asked for)."""
    if 'wall_timeout_s' in run:
        return run['wall_timeout_s']
    return None if plant_wingbeats == 0 else DEFAULT_WALL_TIMEOUT_S


def check_config(config: dict[str, Any]) -> dict[str, NodeSpec]:
    """Check the whole scenario in place (values converted where ROS needs it); return the node
    specs by name. LaunchError, one line, for the first mistake."""
    config = _mapping(config, 'the scenario')
    for key in config:
        if key not in SECTIONS:
            raise _unknown('', key, SECTIONS)
    for section, keys in SECTIONS.items():
        if section in ('nodes', 'hosts', 'record') or config.get(section) is None:
            continue
        for key in _mapping(config[section], section):
            if key not in keys:
                raise _unknown(f'{section}.', key, keys)
    specs = node_specs(config)
    owner = time_owner_name(specs)
    plant = specs[owner] if specs[owner].plant else None
    _check_run(config.get('run') or {}, specs, plant, owner)
    _check_initial(config.get('initial') or {}, plant, owner)
    _check_plant(config.get('plant') or {}, plant, owner)
    _check_setpoint(config.get('setpoint') or {}, specs)
    _check_record(config)
    _check_hosts(config)
    axis = (config.get('maneuver') or {}).get('axis')
    if axis not in MANEUVER_AXES:
        raise LaunchError(f'maneuver.axis = {axis!r} is not an axis; allowed: one of '
                          f'{list(MANEUVER_AXES)}')
    for name, node in config['nodes'].items():
        params = node.get('parameters')
        if params is None:
            continue
        where = f'nodes.{name}.parameters'
        params = _mapping(params, where)
        spec = specs[name]
        for key, value in params.items():
            param = _declared(spec, name, key, f'{where}.{key}')
            if spec.plant and key == 'num_wingbeats' and value == 0:
                raise LaunchError(f'{where}.num_wingbeats = 0 would fly until stopped; give '
                                  f"run.num_wingbeats: {UNBOUNDED} to ask for that")
            params[key] = _check(param, value, f'{where}.{key}')
    return specs


def _check_run(run: dict[str, Any], specs: dict[str, NodeSpec], plant: NodeSpec | None,
               owner: str) -> None:
    for key, spec in RUN_SPECS.items():
        if key in run:
            run[key] = _check(spec, run[key], f'run.{key}')
    num_wingbeats(run, plant)
    domain = run.get('domain_id', 'auto')
    if domain not in ('auto', None) and not (
            isinstance(domain, int) and not isinstance(domain, bool)
            and 0 <= domain <= MAX_DOMAIN_ID):
        raise LaunchError(f"run.domain_id = {domain!r} is not a ROS domain; allowed: 'auto' or "
                          f'an integer in [0, {MAX_DOMAIN_ID}]')
    for key, param in RUN_TO_PLANT.items():
        if key in run:
            if plant is None:
                raise LaunchError(f'run.{key}: the time owner {owner!r} is no plant; give it '
                                  f'as nodes.{owner}.parameters.{param}')
            run[key] = _check(plant.parameters()[param], run[key], f'run.{key}')
    if 'num_wingbeats' in run and plant is None:
        raise LaunchError(f'run.num_wingbeats: the time owner {owner!r} is no plant (it ends '
                          'with its input)')


def _check_initial(initial: dict[str, Any], plant: NodeSpec | None, owner: str) -> None:
    if initial and plant is None:
        raise LaunchError(f'initial: the time owner {owner!r} is no plant; it takes no initial '
                          'state')
    for key in initial:
        initial[key] = _check(plant.parameters()[f'initial.{key}'], initial[key],
                              f'initial.{key}')


def _check_plant(section: dict[str, Any], plant: NodeSpec | None, owner: str) -> None:
    if section and plant is None:
        raise LaunchError(f'plant: the time owner {owner!r} is no plant; it takes no dof or wind')
    for key in section:
        section[key] = _check(plant.parameters()[PLANT_KEYS[key]], section[key], f'plant.{key}')
    if section.get('dof', 'attitude') == 'attitude':
        moving = [k for k in PLANT_KEYS if k not in ('dof',) and k in section]
        if moving:
            raise LaunchError(f'plant.{moving[0]}: wind acts only in free flight; set plant.dof: '
                              '6dof')


def _check_setpoint(setpoint: dict[str, Any], specs: dict[str, NodeSpec]) -> None:
    takers = [s for s in specs.values() if s.setpoint]
    for key in setpoint:
        spec = (takers[0].parameters()[f'setpoint.{key}'] if takers
                else ParamSpec(key, 0.0, 'setpoint', low=-math.pi, high=math.pi))
        setpoint[key] = _check(spec, setpoint[key], f'setpoint.{key}')


def _check_record(config: dict[str, Any]) -> None:
    record = config.get('record', {})
    if record in (False, None):
        return
    record = _mapping(record, 'record',
                      'false or a mapping {storage, host, size_budget_bytes, cpu_nice}')
    recorder = node_spec(*RECORDER_NODE).parameters()
    for key in record:
        if key not in SECTIONS['record']:
            raise _unknown('record.', key, SECTIONS['record'])
        if key == 'host':
            if not isinstance(record[key], str):
                raise LaunchError(f'record.host = {record[key]!r} is not a host name')
            continue
        record[key] = _check(recorder[key], record[key], f'record.{key}')
    if record.get('cpu_nice') and (config.get('run') or {}).get('composition') == 'composed':
        raise LaunchError(f"record.cpu_nice = {record['cpu_nice']}: with run.composition: "
                          'composed the recorder shares its process with every node; 0 there')


def _check_hosts(config: dict[str, Any]) -> None:
    hosts = config.get('hosts') or {}
    for name, host in _mapping(hosts, 'hosts', 'a mapping of host names to hosts').items():
        host = _mapping(host, f'hosts.{name}', 'a host ({address, netns})')
        for key in host:
            if key not in HOST_KEYS:
                raise _unknown(f'hosts.{name}.', key, HOST_KEYS)
        if not isinstance(host.get('address'), str):
            raise LaunchError(f'hosts.{name}: needs an "address" (and optionally "netns")')
