"""Faults injected where processes run, and what the user sees: one line naming the node, the
key, the value and what is allowed, the exit status, no traceback, and nothing left behind (no
process, no Fast DDS shared-memory file of the run's processes, no half-made bag).

The launcher cases run scripts/launch.py as the user does; the hand-started cases run a node with
our `ros2 run`. Configuration mistakes refused before anything starts are tests/core's
(test_launcher_faults.py, test_param_spec.py).
"""

from __future__ import annotations

import contextlib
import copy
import json
import re
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest
import yaml
from graph_runs import ROOT
from ros_isolation import isolated_env
from rosbags.rosbag2 import Reader

from mfi_bringup import fastdds_shm
from mfi_bringup.launcher import load_config
from mfi_common import bags

pytestmark = pytest.mark.graph

LAUNCH = ROOT / 'scripts' / 'launch.py'
ROS2 = ROOT / 'scripts' / 'ros2'
#: Bound on one faulty run or node [s]: a hang guard, not a speed target.
RUN_TIMEOUT_S = 300.0
#: How often the run's processes and their shared-memory locks are sampled [s].
SAMPLE_S = 0.05
#: Bag size budget of the budget case [bytes]: about 90 wingbeats of the open-loop graph.
BUDGET_BYTES = 2_000_000


def _shm_locks(pids: set[int]) -> set[str]:
    """The /dev/shm files whose locks one of `pids` holds now (from /proc/locks)."""
    inodes = {}
    for path in fastdds_shm.SHM_DIR.glob('fastrtps_*'):
        try:
            inodes[path.stat().st_ino] = path.name
        except FileNotFoundError:
            continue
    held = set()
    for line in Path('/proc/locks').read_text().splitlines():
        fields = line.split()
        if len(fields) < 6 or not fields[4].isdigit() or int(fields[4]) not in pids:
            continue
        inode = int(fields[5].rsplit(':', 1)[1])
        if inode in inodes:
            held.add(inodes[inode])
    return held


def _left_behind(held: set[str], before: set[str]) -> set[str]:
    """Of the shared-memory files the run's processes held (lock files, and the segments or
    ports they lock), those the run created that are still there with nobody holding them:
    zombies. A shared port (fastrtps_port7000..) another live process holds now is its, not
    the run's."""
    shm = fastdds_shm.SHM_DIR
    left = set()
    for name in held | {n[:-3] for n in held}:
        if name in before or not (shm / name).exists():
            continue
        locks = [shm / f'{name}{s}' for s in ('_el', '_sl')] if name not in held else [shm / name]
        if not any(lock.exists() and fastdds_shm._held(lock) for lock in locks):
            left.add(name)
    return left


class Watched:
    """A command run to its end while its processes and their shared-memory files are noted."""

    def __init__(self, cmd: list[str], tmp_path: Path, pids_file: Path | None = None,
                 env: dict[str, str] | None = None) -> None:
        self.out, self.err = tmp_path / 'stdout.txt', tmp_path / 'stderr.txt'
        self.pids: set[int] = set()
        self.shm: set[str] = set()
        self.before = {p.name for p in fastdds_shm.SHM_DIR.iterdir()}  # not the run's
        with open(self.out, 'w') as out, open(self.err, 'w') as err:
            proc = subprocess.Popen(cmd, stdout=out, stderr=err, env=env or isolated_env())
            self.proc = proc
            deadline = time.monotonic() + RUN_TIMEOUT_S
            while proc.poll() is None:
                self.sample(pids_file)
                if time.monotonic() > deadline:
                    proc.kill()
                    proc.wait()
                    raise AssertionError(f'{cmd} still running after {RUN_TIMEOUT_S} s')
                with contextlib.suppress(subprocess.TimeoutExpired):
                    proc.wait(timeout=SAMPLE_S)
        self.code = proc.returncode
        self.stdout, self.stderr = self.out.read_text(), self.err.read_text()

    def sample(self, pids_file: Path | None) -> None:
        self.pids.add(self.proc.pid)
        if pids_file is not None and pids_file.is_file():
            self.pids |= set(json.loads(pids_file.read_text()).values())
        self.shm |= _shm_locks(self.pids)

    def assert_nothing_left(self) -> None:
        for pid in self.pids:
            assert not Path(f'/proc/{pid}').exists(), f'process {pid} outlived the run'
        left = _left_behind(self.shm, self.before)
        assert not left, f'shared-memory files of the run left: {sorted(left)}'


def _scenario(tmp_path: Path, name: str, change) -> Path:
    config = copy.deepcopy(load_config(ROOT / 'scenarios' / name))
    config['run']['wall_timeout_s'] = RUN_TIMEOUT_S / 2  # a guard: the cases end long before
    change(config)
    path = tmp_path / 'scenario.yaml'
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path


def _launch(tmp_path: Path, scenario: Path) -> tuple[Watched, Path]:
    run_dir = tmp_path / 'run'
    watched = Watched([sys.executable, str(LAUNCH), str(scenario), '--run-dir', str(run_dir)],
                      tmp_path, pids_file=run_dir / 'pids.json')
    return watched, run_dir


def _segment_overhead(bag: Path) -> tuple[int, int]:
    """(The most a segment file of `bag` holds beyond its message records, the largest message
    record) [bytes], from the files themselves."""
    overhead = largest = 0
    for path in bag.glob('*.mcap'):
        reader = Reader(path)
        reader.open()
        try:
            records = [len(data) + bags.MESSAGE_RECORD_BYTES for _, _, data in reader.messages()]
        finally:
            reader.close()
        overhead = max(overhead, path.stat().st_size - sum(records))
        largest = max(largest, *records)
    return overhead, largest


def _one_failure_line(watched: Watched) -> str:
    assert 'Traceback' not in watched.stderr + watched.stdout
    lines = watched.stderr.strip().splitlines()
    assert len(lines) == 1, watched.stderr
    return lines[0]


@pytest.mark.parametrize('spawn', ['zygote', 'exec'])
def test_node_failing_at_start_is_named_with_its_own_error_line(tmp_path, spawn) -> None:
    """A model file that does not exist: the controller stops at start (exit 2); the launcher
    prints the controller's error line itself, exits 1, and leaves no bag, whether the
    controller was forked by the zygote or exec'd (run.spawn)."""
    missing = tmp_path / 'no_such_model.yaml'

    def change(config):
        config['run']['num_wingbeats'] = 20
        config['run']['spawn'] = spawn
        config['nodes']['controller']['parameters']['model_file'] = str(missing)

    watched, run_dir = _launch(tmp_path, _scenario(tmp_path, 'yaw_90.yaml', change))
    assert watched.code == 1
    line = _one_failure_line(watched)
    assert line.startswith('[launch] FAILED: controller died (status 2): '), line
    assert f'{missing}: cannot read model file' in line, line
    assert str(run_dir / 'logs') in line
    assert not (run_dir / 'bag').exists()  # nothing was recorded: no half-made bag
    assert (run_dir / 'logs' / 'controller.log').is_file()
    assert watched.shm  # the check below saw the run's participants
    watched.assert_nothing_left()


def test_size_budget_ends_an_unbounded_run_with_a_readable_bag(tmp_path) -> None:
    """run.num_wingbeats: unbounded flies until stopped; the recorder's budget stops it: bag
    closed and readable, one line naming the recorder and the budget, exit 1."""

    def change(config):
        config['run']['num_wingbeats'] = 'unbounded'
        config['record'] = {'storage': 'mcap', 'size_budget_bytes': BUDGET_BYTES}

    watched, run_dir = _launch(tmp_path, _scenario(tmp_path, 'open_loop.yaml', change))
    assert watched.code == 1
    line = _one_failure_line(watched)
    assert line.startswith('[launch] FAILED: recorder died (status 5): '), line
    assert f'size_budget_bytes = {BUDGET_BYTES}' in line and 'closed (readable' in line, line
    bag = run_dir / 'bag'
    with warnings.catch_warnings():
        warnings.simplefilter('error')  # opens as it is: no repair
        summary = bags.bag_summary(bag)
    recorded = int(re.search(r'readable, (\d+) messages', line).group(1))
    assert summary.message_count == recorded > 0
    size = sum(p.stat().st_size for p in bag.iterdir())
    # The recorder counts each open segment as its messages plus the most any closed segment
    # held beyond its messages (definitions, index, summary): the bag ends within two such
    # overheads (two segments are open) and one message of its budget.
    overhead, largest = _segment_overhead(bag)
    assert abs(size - BUDGET_BYTES) <= 2 * overhead + largest, (size, overhead, largest)
    assert watched.shm
    watched.assert_nothing_left()


def _by_hand(tmp_path: Path, *ros_args: str) -> Watched:
    return Watched([str(ROS2), 'run', 'mfi_sensors', 'ocelli_node', '--ros-args', *ros_args],
                   tmp_path)


@pytest.mark.parametrize('args,words', [
    (['-p', 'elevaton_rad:=0.5'],
     ["parameter 'elevaton_rad' is not a parameter of node 'ocelli'",
      "did you mean 'elevation_rad'?"]),
    (['-p', 'elevation_rad'], ["'-p elevation_rad'", 'expected -p NAME:=VALUE']),
    (['-p', 'elevation_rad:=high'],
     ["parameter 'elevation_rad' = 'high' is a string", 'allowed: a float']),
])
def test_node_started_by_hand_refuses_in_one_line(tmp_path, args, words) -> None:
    watched = _by_hand(tmp_path, *args)
    assert watched.code == 2, watched.stderr
    text = watched.stdout + watched.stderr
    assert 'Traceback' not in text
    errors = [ln for ln in text.splitlines() if 'configuration error' in ln]
    assert len(errors) == 1, text
    for word in words:
        assert word in errors[0], errors[0]
    watched.assert_nothing_left()


def test_node_started_by_hand_takes_an_int_for_a_float(tmp_path) -> None:
    """`-p acceptance_half_angle_rad:=1`, as ROS users type it: the node starts (it logs its
    constants), runs, and stops cleanly on Ctrl-C."""
    err = tmp_path / 'stderr.txt'
    with open(err, 'w') as handle:
        proc = subprocess.Popen([str(ROS2), 'run', 'mfi_sensors', 'ocelli_node', '--ros-args',
                                 '-p', 'acceptance_half_angle_rad:=1'],
                                stdout=handle, stderr=subprocess.STDOUT, env=isolated_env())
    shm: set[str] = set()
    before = {p.name for p in fastdds_shm.SHM_DIR.iterdir()}
    try:
        deadline = time.monotonic() + RUN_TIMEOUT_S
        while 'Proposition 1 constants' not in err.read_text():
            shm |= _shm_locks({proc.pid})
            assert proc.poll() is None, err.read_text()
            assert time.monotonic() < deadline, 'the node never started'
            with contextlib.suppress(subprocess.TimeoutExpired):
                proc.wait(timeout=SAMPLE_S)
        shm |= _shm_locks({proc.pid})
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=RUN_TIMEOUT_S) == 0, err.read_text()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    text = err.read_text()
    assert 'configuration error' not in text and 'Traceback' not in text
    assert not Path(f'/proc/{proc.pid}').exists()
    assert shm and not _left_behind(shm, before), sorted(shm)
