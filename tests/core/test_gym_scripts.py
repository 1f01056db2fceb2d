"""scripts/gym_example.py and scripts/bench_gym.py: the loop runs and prints its episodes, a bad
option is one line naming the key and its closest match (exit 2, no traceback), and the bench's
importable run() reports every figure it prints (no timing is asserted: speed targets live in
the script)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.core

SCRIPTS = Path(__file__).resolve().parents[2] / 'scripts'


def _run(script: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPTS / script), *args], capture_output=True,
                          text=True, timeout=300)


def test_example_prints_one_line_per_episode_and_policy() -> None:
    proc = _run('gym_example.py', '--episodes', '1', '--seed', '4')
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert [ln.split()[0] for ln in lines[1:]] == ['random', 'lqr']
    assert 'over 300 wingbeats, success True' in lines[2]


def test_example_bad_option_is_one_line() -> None:
    proc = _run('gym_example.py', '--baselines', '2', '--options', '{"tilt_limt_rad": 1.0}')
    assert proc.returncode == 2 and 'Traceback' not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "did you mean 'tilt_limit_rad'" in lines[0]


def test_bench_run_reports_its_figures() -> None:
    sys.path.insert(0, str(SCRIPTS))
    try:
        import bench_gym
    finally:
        sys.path.remove(str(SCRIPTS))
    r = bench_gym.run(n_envs=4, n_steps=3, repeats=1)
    assert set(r) == {'env_cpu_steps_s', 'env_wall_steps_s', 'plant_cpu_steps_s',
                      'plant_wall_steps_s', 'episodes_ended_per_step', 'env_over_plant',
                      'ratio_to_target'}
    assert r['ratio_to_target'] == pytest.approx(r['env_cpu_steps_s'] / bench_gym.TARGET_STEPS_S)
