"""Mistakes at scripts/identify.py, fly.py and demo.py: one line on stderr naming the file, key
or value and what is allowed, a non-zero exit, no traceback, nothing written; and printing that
survives a closed pipe. Everything here fails before a graph would start (no ROS runs)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from experiment_bags import write_experiment_bag

pytestmark = pytest.mark.core

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS = ROOT / 'scripts'
BAD_INPUT = 2


def run(script: str, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPTS / script), *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def one_line_error(proc: subprocess.CompletedProcess, *needles: str) -> None:
    assert proc.returncode == BAD_INPUT, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and 'Traceback' not in proc.stderr, proc.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]


def test_identify_fit_refuses_a_bag_given_twice_and_a_bag_without_segments(tmp_path):
    rng = np.random.default_rng(2)
    bag = write_experiment_bag(tmp_path / 'bag', rng.normal(scale=0.01, size=(20, 6)),
                               np.zeros((21, 3)))
    out = tmp_path / 'm.yaml'
    one_line_error(run('identify.py', 'fit', bag, bag, '--out', out, cwd=tmp_path),
                   'identify:', str(bag), 'given twice')
    one_line_error(run('identify.py', 'fit', bag, '--out', out, cwd=tmp_path),
                   'no usable segment', str(bag), '20 wingbeats', 'excitation absent')
    assert not out.exists() and not out.with_suffix('.report').exists()


@pytest.mark.parametrize(('args', 'needles'), [
    (('fit', 'missing_bag', '--out', 'm.yaml'), ('missing_bag',)),
    (('fit', 'b', '--fit', 'best'), ("--fit: invalid choice: 'best'", 'structured')),
    (('campaign', '--batch', '--experiments', '0'), ('n_experiments', '>= 1', '0')),
    (('campaign', '--batch', '--amplitude', '2'), ('amplitude', '[0, 1]')),
    (('campaign', '--batch', '--amplitude', '1,2'), ('--amplitude', "'1,2'")),
])
def test_identify_bad_arguments_are_one_line(tmp_path, args, needles):
    one_line_error(run('identify.py', *args, cwd=tmp_path), *needles)
    assert not any(tmp_path.iterdir())


def test_fly_and_demo_bad_input_is_one_line_and_nothing_flies(tmp_path):
    scenario = yaml.safe_load((ROOT / 'scenarios' / 'yaw_90.yaml').read_text())
    scenario['setpoint'] = {'roll': 0.0, 'yawn': 0.0}
    typo = tmp_path / 'typo.yaml'
    typo.write_text(yaml.safe_dump(scenario))
    out = tmp_path / 'run'
    one_line_error(run('fly.py', typo, '--out', out, cwd=tmp_path),
                   'fly:', 'setpoint.yawn: unknown key', "('roll', 'pitch', 'yaw')")
    one_line_error(run('fly.py', tmp_path / 'none.yaml', cwd=tmp_path), 'none.yaml')
    one_line_error(run('fly.py', ROOT / 'scenarios' / 'yaw_90.yaml', '--model', 'nope.yaml',
                       '--out', out, cwd=tmp_path), '--model nope.yaml: no such file')
    one_line_error(run('fly.py', typo, '--allow-late', '-1', cwd=tmp_path),
                   '--allow-late: -1', '>= 0')
    one_line_error(run('demo.py', '--model', 'nope.yaml', '--out', out, cwd=tmp_path),
                   'demo:', '--model nope.yaml: no such file')
    assert not out.exists()


def test_printing_survives_a_reader_that_has_gone(tmp_path):
    # `fly.py ... | head`: after the pipe closes the program carries on and ends cleanly.
    done = tmp_path / 'done'
    code = ('from mfi_control.cli import say\n'
            'for i in range(20000):\n'
            '    say("line", i)\n'
            f'open({str(done)!r}, "w").write("ok")\n')
    proc = subprocess.Popen([sys.executable, '-c', code], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.readline()
    proc.stdout.close()  # the reader goes away (head has read its lines)
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0 and 'Error' not in err, err
    assert done.read_text() == 'ok'


def test_identify_validate_and_seeds_bad_input_is_one_line(tmp_path):
    one_line_error(run('identify.py', 'validate', '--model', 'nope.yaml', cwd=tmp_path),
                   'nope.yaml')
    one_line_error(run('identify.py', 'seeds', '--seeds', '1,x', cwd=tmp_path), '--seeds')
    one_line_error(run('identify.py', 'validate', '--validation-experiments', '0',
                       cwd=tmp_path), 'validation_experiments', '>= 1')


def test_robustness_bad_input_is_one_line_and_nothing_is_written(tmp_path):
    one_line_error(run('robustness.py', '--plants', '0', '--out', tmp_path / 'o', cwd=tmp_path),
                   '--plants', '>= 1')
    one_line_error(run('robustness.py', '--com-offset-mm', '5', '--out', tmp_path / 'o',
                       cwd=tmp_path), 'com_offset_m')
    scenario = yaml.safe_load((ROOT / 'scenarios' / 'yaw_90.yaml').read_text())
    scenario['nodes']['controller']['parameters']['q_diag'] = [1, 1, 1, 1, 1, 1]
    path = tmp_path / 'custom.yaml'
    path.write_text(yaml.safe_dump(scenario))
    one_line_error(run('robustness.py', path, '--out', tmp_path / 'o', cwd=tmp_path),
                   'custom.yaml', "['q_diag']", 'large_angle')
    assert not (tmp_path / 'o').exists()


def test_reduced_rate_bad_input_is_one_line_and_nothing_is_written(tmp_path):
    out = tmp_path / 'o.json'
    one_line_error(run('reduced_rate.py', '--periods', '1,0', '--json', out, cwd=tmp_path),
                   'command_period_wingbeats', '1..64', '0')
    one_line_error(run('reduced_rate.py', '--estimates', 'median', cwd=tmp_path),
                   '--estimates', "'median'", 'propagated_mean')
    one_line_error(run('reduced_rate.py', '--q-diag', '1,2', cwd=tmp_path), '--q-diag', '6')
    scenario = yaml.safe_load((ROOT / 'scenarios' / 'yaw_90.yaml').read_text())
    scenario['nodes']['controller']['parameters']['command_period_wingbeats'] = 65
    path = tmp_path / 'n65.yaml'
    path.write_text(yaml.safe_dump(scenario))
    one_line_error(run('reduced_rate.py', path, '--json', out, cwd=tmp_path), 'n65.yaml',
                   'command_period_wingbeats', '1..64', '65')
    assert not out.exists()


def _outside_env(**extra: str) -> dict[str, str]:
    """A plain shell's environment: nothing scripts/env.sh sets (venv, workspace, MFI_ROOT)."""
    keep = {k: os.environ[k] for k in ('HOME', 'LANG', 'TMPDIR') if k in os.environ}
    return {'PATH': '/usr/local/bin:/usr/bin:/bin', **keep, **extra}


def test_a_script_run_from_a_plain_shell_runs_inside_the_environment(tmp_path):
    """Without `source scripts/env.sh` the script re-enters it (scripts/_stack_env.py): its own
    one-line error, not an import traceback (the workspace is not on the plain path)."""
    proc = subprocess.run([sys.executable, str(SCRIPTS / 'identify.py'), 'campaign', '--batch',
                           '--experiments', '0'], cwd=tmp_path, capture_output=True, text=True,
                          timeout=300, env=_outside_env())
    one_line_error(proc, 'n_experiments', '>= 1', '0')
    assert not any(tmp_path.iterdir())


def test_a_script_without_a_bootstrap_says_so_in_one_line(tmp_path):
    proc = subprocess.run([sys.executable, str(SCRIPTS / 'fly.py'), 'x.yaml'], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300,
                          env=_outside_env(MFI_VENV=str(tmp_path / 'no_venv')))
    assert proc.returncode == 1
    assert proc.stderr.strip() == 'scripts/env.sh: run scripts/bootstrap first'


@pytest.mark.parametrize('script', sorted(p.name for p in SCRIPTS.glob('*.py')
                                          if p.name != '_stack_env.py'))
def test_every_script_enters_the_environment_before_its_first_non_stdlib_import(script):
    import ast

    tree = ast.parse((SCRIPTS / script).read_text())
    names = [(a.name if isinstance(node, ast.Import) else node.module or '')
             for node in tree.body if isinstance(node, ast.Import | ast.ImportFrom)
             for a in (node.names if isinstance(node, ast.Import) else node.names[:1])]
    outside = [n for n in names if n != '__future__'
               and n.split('.')[0] not in sys.stdlib_module_names]
    assert outside and outside[0] == '_stack_env', outside[:3]
