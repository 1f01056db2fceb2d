"""Every mistake in a scenario is refused by scripts/launch.py before anything starts: one line on
stderr naming the key (the file, line and column for YAML), the value and what is allowed, the
nearest valid key for a typo, exit status 2, no traceback, and nothing created (no run folder, no
bag, no process). ROS-free: the launcher's checks run against the nodes' parameter tables."""

from __future__ import annotations

import copy
import subprocess
import sys
from pathlib import Path

import launch as launch_script
import pytest
import yaml
from domain_coordinator import domain_id

from mfi_bringup.launcher import LaunchError, error_line, load_config, node_parameters
from mfi_bringup.launcher import run as launch_run
from mfi_bringup.scenario import DEFAULT_WALL_TIMEOUT_S, wall_timeout_s

pytestmark = pytest.mark.core

ROOT = Path(__file__).resolve().parents[2]
OPEN_LOOP = ROOT / 'scenarios' / 'open_loop.yaml'


def _scenario(tmp_path: Path, change=None, name: str = 'scenario.yaml') -> Path:
    config = copy.deepcopy(load_config(OPEN_LOOP))
    if change is not None:
        change(config)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path


def _refused(capsys, tmp_path: Path, scenario: Path, *words: str, sets=()) -> str:
    """Run launch.py's main; assert the refusal's shape; return its line."""
    run_dir = tmp_path / 'run'
    argv = [str(scenario), '--run-dir', str(run_dir)]
    for item in sets:
        argv += ['--set', item]
    code = launch_script.main(argv)
    out, err = capsys.readouterr()
    assert code == launch_script.EXIT_CONFIG_ERROR, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith('launch.py: '), err
    assert 'Traceback' not in err and not out
    for word in words:
        assert word in lines[0], f'{word!r} not in {lines[0]!r}'
    assert not run_dir.exists()  # nothing created: no run folder, no bag, no logs
    return lines[0]


def _set(section: str, **values):
    def change(config):
        config.setdefault(section, {}).update(values)
    return change


def test_missing_scenario_file(capsys, tmp_path) -> None:
    _refused(capsys, tmp_path, tmp_path / 'nowhere.yaml', 'nowhere.yaml', 'no such scenario')


def test_yaml_syntax_error_names_line_and_column(capsys, tmp_path) -> None:
    path = tmp_path / 'broken.yaml'
    path.write_text('run:\n  name: x\n  num_wingbeats: [20\nnodes: {}\n')
    _refused(capsys, tmp_path, path, 'broken.yaml', 'line 4, column 6', 'not valid YAML',
             "expected ',' or ']'", 'line 3, column 18')


@pytest.mark.parametrize('value', [0, -5, 2.5, 'many', True, 10**9])
def test_num_wingbeats_must_be_a_count_or_unbounded(capsys, tmp_path, value) -> None:
    _refused(capsys, tmp_path, _scenario(tmp_path, _set('run', num_wingbeats=value)),
             'run.num_wingbeats', repr(value), 'an integer in [1, 10000000]', "'unbounded'")


def test_unbounded_is_asked_for_by_name() -> None:
    config = copy.deepcopy(load_config(OPEN_LOOP))
    config['run']['num_wingbeats'] = 'unbounded'
    # 0 is the plant parameter's "until stopped", reachable only by name:
    assert node_parameters(config, None)['plant']['num_wingbeats'] == 0
    config['run']['num_wingbeats'] = 7
    assert node_parameters(config, None)['plant']['num_wingbeats'] == 7


def test_only_an_unbounded_run_goes_without_a_wall_timeout() -> None:
    assert wall_timeout_s({}, 100) == DEFAULT_WALL_TIMEOUT_S
    assert wall_timeout_s({}, 0) is None  # 'unbounded': until Ctrl-C or the size budget
    assert wall_timeout_s({'wall_timeout_s': 30.0}, 0) == 30.0


def test_unbounded_by_the_back_door_is_refused(capsys, tmp_path) -> None:
    def change(config):
        config['nodes']['plant']['parameters'] = {'num_wingbeats': 0}
    _refused(capsys, tmp_path, _scenario(tmp_path, change),
             'nodes.plant.parameters.num_wingbeats', 'run.num_wingbeats: unbounded')


@pytest.mark.parametrize('change,words', [
    (_set('initial', rol=0.3), ['initial.rol', 'unknown key', "did you mean 'roll'?"]),
    (_set('run', num_wingbaets=5), ['run.num_wingbaets', "did you mean 'num_wingbeats'?"]),
    (lambda c: c.update(setpiont={'yaw': 0.0}), ['setpiont', "did you mean 'setpoint'?"]),
    (lambda c: c.update(record={'storag': 'mcap'}), ['record.storag', "'storage'"]),
    (lambda c: c['nodes']['ocelli'].update(paramters={}),
     ['nodes.ocelli.paramters', "did you mean 'parameters'?"]),
    (lambda c: c['nodes']['ocelli'].update(parameters={'elevaton_rad': 0.5}),
     ['nodes.ocelli.parameters.elevaton_rad', 'ocelli_node', "did you mean 'elevation_rad'?"]),
    (lambda c: c['nodes']['ocelli'].update(executable='ocelli_nod'),
     ['nodes.ocelli.executable', "'ocelli_nod'", "did you mean 'ocelli_node'?"]),
    (lambda c: c['nodes']['ocelli'].update(package='mfi_sensor'),
     ['nodes.ocelli.package', "'mfi_sensor'"]),
])
def test_unknown_keys_are_refused_with_the_nearest(capsys, tmp_path, change, words) -> None:
    _refused(capsys, tmp_path, _scenario(tmp_path, change), *words)


@pytest.mark.parametrize('change,words', [
    (lambda c: c['nodes']['ocelli'].update(parameters={'elevation_rad': 'high'}),
     ['nodes.ocelli.parameters.elevation_rad', "'high'", 'is a string', 'allowed: a float']),
    (lambda c: c['nodes']['excitation']['parameters'].update(hold_wingbeats=0),
     ['nodes.excitation.parameters.hold_wingbeats', '= 0', 'an integer in [1, 100000]']),
    (lambda c: c['nodes']['excitation']['parameters'].update(distribution='normal'),
     ["'normal'", "one of ['uniform', 'gaussian', 'prbs', 'square']"]),
    (lambda c: c['nodes']['excitation']['parameters'].update(amplitude=[0.1, 0.1]),
     ['amplitude', 'has 2 entries', 'a list of 3 floats']),
    (_set('run', mode='fast'), ['run.mode', "'fast'", "one of ['lockstep', 'paced']"]),
    (_set('run', real_time_factor=0), ['run.real_time_factor', 'a float in [0.001, 1000]']),
    (_set('run', seed=-1), ['run.seed', '-1', '[0, 2147483647]']),
    (_set('run', composition='shared'), ['run.composition', "one of ['separate', 'composed']"]),
    (_set('run', spawn='clone'), ['run.spawn', "'clone'", "one of ['zygote', 'exec']"]),
    (_set('run', domain_id=999), ['run.domain_id', '999', "'auto'", '[0, 232]']),
    (_set('initial', pitch=2.0), ['initial.pitch', '2.0', '[-1.5708, 1.5708]']),
    (_set('initial', thorax='flapping'), ['initial.thorax', "one of ['steady', 'rest']"]),
    (_set('initial', angular_velocity=[0.0, 0.0]), ['initial.angular_velocity', '3 floats']),
    (lambda c: c.update(record={'size_budget_bytes': 'lots'}),
     ['record.size_budget_bytes', "'lots'", 'an integer']),
    (lambda c: c.update(record={'storage': 'zip'}), ['record.storage', "one of ['mcap'"]),
    (lambda c: c.update(record={'cpu_nice': 25}), ['record.cpu_nice', '25', '[0, 19]']),
])
def test_wrong_values_name_key_value_and_allowed(capsys, tmp_path, change, words) -> None:
    _refused(capsys, tmp_path, _scenario(tmp_path, change), *words)


def test_set_overrides_are_checked_too(capsys, tmp_path) -> None:
    scenario = _scenario(tmp_path)
    _refused(capsys, tmp_path, scenario, 'run.num_wingbaets', sets=['run.num_wingbaets=5'])
    _refused(capsys, tmp_path, scenario, "--set 'run.num_wingbeats'", 'KEY=VALUE',
             sets=['run.num_wingbeats'])
    _refused(capsys, tmp_path, scenario, 'not valid YAML', sets=['run.seed=[1'])
    _refused(capsys, tmp_path, scenario, 'run.name', 'not a mapping', sets=['run.name.x=1'])


def test_int_where_a_float_is_declared_reaches_the_node_as_float(tmp_path) -> None:
    """As ROS users type `-p real_time_factor:=2`: converted, so rcl's typed declare accepts it."""
    config = copy.deepcopy(load_config(OPEN_LOOP))
    config['run'].update(mode='paced', real_time_factor=2)
    config['nodes']['ocelli']['parameters'] = {'acceptance_half_angle_rad': 1}
    params = node_parameters(config, tmp_path / 'bag')
    assert type(params['plant']['real_time_factor']) is float
    assert params['plant']['real_time_factor'] == 2.0
    assert type(params['ocelli']['acceptance_half_angle_rad']) is float
    assert params['recorder']['output'] == str(tmp_path / 'bag')


def test_the_launchers_own_recorder_name_is_taken(tmp_path) -> None:
    config = copy.deepcopy(load_config(OPEN_LOOP))
    config['nodes']['recorder'] = {'package': 'mfi_bringup', 'executable': 'recorder_node'}
    with pytest.raises(LaunchError, match='record: false'):
        node_parameters(config, tmp_path / 'bag')


def test_domain_in_use_is_refused_before_anything(tmp_path) -> None:
    config = copy.deepcopy(load_config(OPEN_LOOP))
    with domain_id() as held:
        config['run']['domain_id'] = int(held)
        with pytest.raises(LaunchError) as err:
            launch_run(config, tmp_path / 'run', log=lambda *a: None)
    text = str(err.value)
    assert f'run.domain_id = {int(held)}' in text and 'in use' in text and "'auto'" in text
    assert '\n' not in text
    assert not (tmp_path / 'run').exists()


def test_the_command_line_prints_one_line_and_exits_2(tmp_path) -> None:
    """The real command, as the user types it: no traceback whatever the mistake."""
    scenario = _scenario(tmp_path, _set('initial', rol=0.3))
    proc = subprocess.run([sys.executable, str(ROOT / 'scripts' / 'launch.py'), str(scenario),
                           '--run-dir', str(tmp_path / 'run')], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.strip() == "launch.py: initial.rol: unknown key; did you mean 'roll'?"
    assert not proc.stdout and not (tmp_path / 'run').exists()


HUNG_SUBJECT = '''\
import faulthandler, sys, threading, time
threading.Thread(target=time.sleep, args=(60,), daemon=True).start()  # another thread's stack
def blocked_here():
    time.sleep(60)  # BLOCKED
faulthandler.dump_traceback_later(1, exit=True)
blocked_here()
'''


def test_a_stop_watchdog_dump_is_reported_as_a_hang_with_its_main_thread(tmp_path) -> None:
    """The reason line for a node ended by its stop watchdog (mfi_common.ros.runner) names the
    timeout and the innermost frame of the main thread, read from a real faulthandler dump."""
    subject = tmp_path / 'subject.py'
    subject.write_text(HUNG_SUBJECT)
    log = tmp_path / 'hung.log'
    with open(log, 'w') as out:
        code = subprocess.run([sys.executable, str(subject)], stderr=out, timeout=60).returncode
    assert code == 1
    line = HUNG_SUBJECT.splitlines().index('    time.sleep(60)  # BLOCKED') + 1
    assert error_line(log) == (
        'hung: still running 1 s after it began to stop, ended by its stop watchdog; its main '
        f"thread was in blocked_here (subject.py:{line}); every thread's stack is in its log")
    with open(log, 'r+') as f:  # an error logged before the stop is kept in the line
        dump = f.read()
        f.seek(0)
        f.write('[ERROR] [1.0] [n]: the cause\n' + dump)
    assert error_line(log).endswith("stack is in its log; before it: the cause")
    plain = tmp_path / 'plain.log'
    plain.write_text('[INFO] [1.0] [n]: flying\n[ERROR] [2.0] [n]: broken thing\n')
    assert error_line(plain) == 'broken thing'
