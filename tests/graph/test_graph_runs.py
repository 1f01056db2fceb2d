"""The node graph through the launcher: determinism across processes, composition, liveness,
a node's death, Ctrl-C, paced mode."""

from __future__ import annotations

import json
import os
import select
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from graph_runs import ROOT, TEST_WINGBEATS, fly, recorded, small_graph
from ros_isolation import isolated_env

from mfi_common import bags, latency

pytestmark = pytest.mark.graph


def _check_complete(data: dict) -> None:
    """One message per wingbeat on every per-wingbeat stream (sensors from the hold, -1)."""
    counts = {t: len(v) for t, v in data.items()}
    assert len(data['/mfi/plant/wingbeat']) == TEST_WINGBEATS + 1, counts  # with the hold
    for topic in ('/mfi/sensors/ocelli', '/mfi/sensors/compass', '/mfi/sensors/halteres'):
        assert len(data[topic]) == TEST_WINGBEATS + 1, counts
    # Commands 0 .. K: the readings of the last wingbeat still yield command K, never flown.
    assert len(data['/mfi/command']) == TEST_WINGBEATS + 1, counts
    assert len(data['/mfi/truth/state']) == TEST_WINGBEATS, counts


def test_reference_run_is_complete(reference) -> None:
    _check_complete(reference)


def test_same_seed_gives_bit_identical_data(reference, tmp_path) -> None:
    result = fly(small_graph(), tmp_path / 'run')
    assert result.ok, result.reason
    again = recorded(result.bag)
    for topic in reference:
        assert again[topic] == reference[topic], topic


def test_run_dir_relative_to_the_callers_folder(reference, tmp_path, monkeypatch) -> None:
    """A run folder given relative to where the user is (as ./scripts/demo does) holds the same
    complete bag there: the nodes run in the run folder, so every path they get is absolute."""
    monkeypatch.chdir(tmp_path)
    result = fly(small_graph(), Path('runs') / 'relative')
    assert result.ok, result.reason
    assert result.bag == tmp_path / 'runs' / 'relative' / 'bag'
    again = recorded(result.bag)
    for topic in reference:
        assert again[topic] == reference[topic], topic


def test_other_seed_gives_other_data(reference, tmp_path) -> None:
    result = fly(small_graph(seed=8), tmp_path / 'run')
    assert result.ok, result.reason
    assert recorded(result.bag)['/mfi/command'] != reference['/mfi/command']


def test_composed_process_records_the_same(reference, tmp_path) -> None:
    result = fly(small_graph(composition='composed'), tmp_path / 'run')
    assert result.ok, result.reason
    assert list(result.exit_codes) == ['composed']
    composed = recorded(result.bag)
    for topic in reference:
        assert composed[topic] == reference[topic], topic


def _plant_started(run_dir: Path) -> bool:
    log = run_dir / 'logs' / 'plant.log'
    return log.exists() and 'pre-flight hold' in log.read_text()


def test_silent_sensor_ends_run_naming_topic(tmp_path) -> None:
    """A sensor that stops answering (SIGSTOP: alive but silent) makes the plant end the run after
    its liveness timeout with an error naming the silent topic; the launcher reports it."""
    run_dir = tmp_path / 'run'
    config = small_graph(num_wingbeats=100_000, liveness_timeout_s=1.0)
    stopped = []

    def stop_halteres(procs) -> None:
        if not stopped and _plant_started(run_dir):
            os.kill(procs['halteres'].pid, signal.SIGSTOP)
            stopped.append(procs['halteres'].pid)

    try:
        result = fly(config, run_dir, monitor=stop_halteres)
    finally:
        for pid in stopped:  # let the stop sequence's SIGINT reach it
            with __import__('contextlib').suppress(ProcessLookupError):
                os.kill(pid, signal.SIGCONT)
    assert stopped
    assert not result.ok and result.failed == ['plant']
    assert result.exit_codes['plant'] == 3
    log = (run_dir / 'logs' / 'plant.log').read_text()
    assert 'silent topic(s): mfi/sensors/halteres' in log
    # The bag is closed and readable, with every wingbeat flown before the silence.
    summary = bags.bag_summary(result.bag)
    assert summary.message_count > 0


def test_dead_node_stops_run_and_is_named(tmp_path) -> None:
    run_dir = tmp_path / 'run'
    killed = []

    def kill_compass(procs) -> None:
        if not killed and _plant_started(run_dir):
            os.kill(procs['compass'].pid, signal.SIGKILL)
            killed.append(True)

    result = fly(small_graph(num_wingbeats=100_000), run_dir, monitor=kill_compass)
    assert killed and not result.ok
    assert 'compass' in result.failed and 'compass died' in result.reason
    assert all(code is not None for code in result.exit_codes.values())  # nothing left running


def test_ctrl_c_stops_everything_and_keeps_the_bag(tmp_path) -> None:
    run_dir = tmp_path / 'run'
    (tmp_path / 'graph.yaml').write_text(json.dumps(small_graph(num_wingbeats=100_000)))
    launcher = subprocess.Popen(
        [sys.executable, str(ROOT / 'scripts' / 'launch.py'), str(tmp_path / 'graph.yaml'),
         '--run-dir', str(run_dir)], env=isolated_env(), stdout=subprocess.PIPE, text=True)
    try:
        launcher.stdout.readline()  # '[launch] ... process(es) ...': the nodes are starting
        deadline_lines = 0
        while not _plant_started(run_dir):  # bounded by the plant's own start-up timeout
            assert launcher.poll() is None
            deadline_lines += 1
            with __import__('contextlib').suppress(subprocess.TimeoutExpired):
                launcher.wait(timeout=0.2)
        launcher.send_signal(signal.SIGINT)
        assert launcher.wait(timeout=60) == 130
    finally:
        if launcher.poll() is None:
            launcher.kill()
    pids = json.loads((run_dir / 'pids.json').read_text())
    for name, pid in pids.items():
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)  # every node process is gone
        assert name
    summary = bags.bag_summary(run_dir / 'bag')
    assert summary.message_count > 0


def _wait_gone(pid: int, timeout_s: float) -> bool:
    """Wait for a process that is not our child to exit (pidfd: woken by its exit, no polling)."""
    try:
        fd = os.pidfd_open(pid)
    except ProcessLookupError:
        return True
    try:
        readable, _, _ = select.select([fd], [], [], timeout_s)
        return bool(readable)
    finally:
        os.close(fd)


def test_killed_launcher_takes_its_nodes_along(tmp_path) -> None:
    """SIGKILL to the launcher: every node gets SIGTERM from the kernel (parent-death signal), so
    no orphan graph keeps talking on a domain the next run may reserve."""
    run_dir = tmp_path / 'run'
    (tmp_path / 'graph.yaml').write_text(json.dumps(small_graph(num_wingbeats=100_000)))
    launcher = subprocess.Popen(
        [sys.executable, str(ROOT / 'scripts' / 'launch.py'), str(tmp_path / 'graph.yaml'),
         '--run-dir', str(run_dir)], env=isolated_env(), stdout=subprocess.DEVNULL)
    try:
        while not _plant_started(run_dir):
            assert launcher.poll() is None
            with __import__('contextlib').suppress(subprocess.TimeoutExpired):
                launcher.wait(timeout=0.2)
        pids = json.loads((run_dir / 'pids.json').read_text())
        launcher.kill()
        launcher.wait(timeout=10)
        for name, pid in pids.items():
            assert _wait_gone(pid, timeout_s=30.0), f'{name} (pid {pid}) outlived the launcher'
    finally:
        if launcher.poll() is None:
            launcher.kill()


def test_paced_mode_holds_the_latest_command(tmp_path) -> None:
    """Paced: wingbeats at a real-time factor, never waiting for a command; every wingbeat is
    still flown and recorded once, in order."""
    result = fly(small_graph(mode='paced', real_time_factor=2.0), tmp_path / 'run')
    assert result.ok, result.reason
    data = recorded(result.bag)
    # The plant holds back all but the sensors' input until the command is in (the round trip
    # first): every wingbeat's outputs still go out once each, in order, the hold's /clock too.
    flown = ('/mfi/truth/state', '/mfi/truth/pose', '/mfi/truth/twist', '/mfi/plant/thorax')
    for topic, count in ([(t, TEST_WINGBEATS) for t in flown]
                         + [(t, TEST_WINGBEATS + 1) for t in ('/clock', '/mfi/plant/wingbeat')]):
        stamps = [t for t, _ in data[topic]]
        assert len(stamps) == count, topic
        assert stamps == sorted(stamps) and len(set(stamps)) == len(stamps), topic
    # The plant reports the round trip of every command that answered a flown wingbeat.
    lat = latency.parse((tmp_path / 'run' / 'logs' / 'plant.log').read_text())
    assert lat is not None and 0 < lat['p50_ms'] <= lat['p99_ms'] <= lat['max_ms']
    assert TEST_WINGBEATS - 1 - lat['late'] <= lat['count'] <= TEST_WINGBEATS


@pytest.mark.parametrize('composition', ['separate', 'composed'])
def test_a_stopped_paced_run_records_every_flown_wingbeat_whole(tmp_path, composition) -> None:
    """Paced, the plant holds a wingbeat's outputs but the sensors' input back until its command
    is in; Ctrl-C in the middle of the flight still puts them in the bag for every wingbeat
    flown (the plant publishes them at its close, before the recorder, last, drains)."""
    run_dir = tmp_path / 'run'
    config = small_graph(num_wingbeats=100_000, mode='paced', real_time_factor=1.0,
                         composition=composition)
    (tmp_path / 'graph.yaml').write_text(json.dumps(config))
    log = run_dir / 'logs' / ('plant.log' if composition == 'separate' else 'composed.log')
    launcher = subprocess.Popen(
        [sys.executable, str(ROOT / 'scripts' / 'launch.py'), str(tmp_path / 'graph.yaml'),
         '--run-dir', str(run_dir)], env=isolated_env(), stdout=subprocess.DEVNULL)
    try:
        while not (log.exists() and 'the loop is closed' in log.read_text()):
            assert launcher.poll() is None
            with __import__('contextlib').suppress(subprocess.TimeoutExpired):
                launcher.wait(timeout=0.2)
        with __import__('contextlib').suppress(subprocess.TimeoutExpired):
            launcher.wait(timeout=1.0)  # about 150 wingbeats in flight
        launcher.send_signal(signal.SIGINT)
        assert launcher.wait(timeout=60) == 130
    finally:
        if launcher.poll() is None:
            launcher.kill()
    data = recorded(run_dir / 'bag')
    flown = len(data['/mfi/plant/wingbeat']) - 1  # the hold is wingbeat -1
    assert flown > 10
    for topic in ('/mfi/truth/state', '/mfi/plant/thorax'):
        assert len(data[topic]) == flown, topic
    assert len(data['/clock']) == flown + 1
