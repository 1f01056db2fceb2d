"""A node of the loop stalls (SIGSTOP, then SIGCONT) in a lockstep run (issue 14).

A stall shorter than the plant's liveness timeout must lose nothing: the run completes and records
the same data, bit for bit, as an unstalled run of the same seed. A longer one ends the run with
the plant's liveness error naming the silent topic and the node that publishes it. The reported
failure showed about one time in three, depending on when in the transport's cycles the stall
fell: each duration is tried several times, with seeded random start times.
"""

from __future__ import annotations

import contextlib
import os
import re
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from graph_runs import fly, recorded, small_graph

pytestmark = pytest.mark.graph

#: Liveness timeout of these runs [s, wall]: short, to keep the test fast.
TIMEOUT_S = 2.0
#: Long enough that every stall starts and ends within the flight: the lighter hot paths of issue
#: 12 fly this graph at up to ~2000 wingbeats/s on an idle machine, and 1000 wingbeats then ended
#: before a late stall began (seen once: no re-ask in the log).
WINGBEATS = 3000
#: The stall starts this long after wingbeat 0 [s]: within the flight (at 2000 wingbeats/s, by
#: wingbeat 1000; it pauses the flight).
START_RANGE_S = (0.05, 0.5)
#: (node, stall as a share of the timeout, tries).
SHORT_STALLS = [('excitation', 0.5, 3), ('excitation', 0.8, 6), ('halteres', 0.8, 2)]
LONG_STALLS = [('excitation', 1.2, 2), ('halteres', 1.2, 1)]
SILENT_TOPIC = {'excitation': 'mfi/command', 'halteres': 'mfi/sensors/halteres'}
#: The other error a stall of the excitation can give: stopped at an unlucky moment (inside its
#: shared-memory port's critical section), it blocks the sensors' writes to it (a second each,
#: then the send is given up and left to the reliable protocol), so the sensors do not answer
#: the plant's repeats either: they are the silent topics the plant sees.
SENSORS_BLOCKED = ('silent topic(s): mfi/sensors/ocelli, mfi/sensors/compass, '
                   'mfi/sensors/halteres (published by /compass, /halteres, /ocelli)')
#: Streams whose publishers keep only the latest messages (qos.CLOCK_QOS, qos.VIEW_QOS): one can
#: be overwritten before it is sent, in any run, so a recording of them may have gaps.
KEEP_LAST = ('/clock', '/mfi/truth/pose', '/mfi/truth/twist')


def _config() -> dict:
    return small_graph(num_wingbeats=WINGBEATS, liveness_timeout_s=TIMEOUT_S)


@pytest.fixture(scope='module')
def unstalled(tmp_path_factory) -> dict:
    result = fly(_config(), tmp_path_factory.mktemp('unstalled') / 'run')
    assert result.ok, result.reason
    return recorded(result.bag)


class Stall:
    """A monitor for the launcher: once the plant has flown wingbeat 0, wait `start_s`, then
    SIGSTOP `node` and SIGCONT it `stall_s` later (from a timer thread, so that the launcher's
    stop sequence, if the plant gives up first, reaches a running process)."""

    def __init__(self, run_dir: Path, node: str, start_s: float, stall_s: float) -> None:
        self.log = run_dir / 'logs' / 'plant.log'
        self.node, self.start_s, self.stall_s = node, start_s, stall_s
        self.flying_at: float | None = None
        self.stopped_at: float | None = None
        self.resumed_at: float | None = None
        self._timer: threading.Timer | None = None

    def __call__(self, procs) -> None:
        now = time.monotonic()
        if self.flying_at is None:
            if self.log.exists() and 'command 0 answered the hold' in self.log.read_text():
                self.flying_at = now
        elif self.stopped_at is None and now - self.flying_at >= self.start_s:
            pid = procs[self.node].pid
            os.kill(pid, signal.SIGSTOP)
            self.stopped_at = time.monotonic()
            self._timer = threading.Timer(self.stall_s, self._resume, (pid,))
            self._timer.start()

    def _resume(self, pid: int) -> None:
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGCONT)
        self.resumed_at = time.monotonic()

    def wait(self) -> None:
        """Wait for the SIGCONT, if the stall started."""
        if self._timer is not None:
            self._timer.join()


def _stalled_run(tmp_path: Path, node: str, fraction: float, attempt: int):
    rng = np.random.default_rng([14, attempt, round(fraction * 10)])
    stall = Stall(tmp_path / 'run', node, float(rng.uniform(*START_RANGE_S)), fraction * TIMEOUT_S)
    try:
        result = fly(_config(), tmp_path / 'run', monitor=stall)
    finally:
        stall.wait()
    assert stall.stopped_at is not None, 'the run ended before the stall started'
    stalled_s = stall.resumed_at - stall.stopped_at
    return result, stalled_s, (tmp_path / 'run' / 'logs' / 'plant.log').read_text()


@pytest.mark.parametrize(('node', 'fraction', 'attempt'), [
    (n, f, a) for n, f, tries in SHORT_STALLS for a in range(tries)])
def test_a_stall_shorter_than_the_timeout_loses_nothing(unstalled, tmp_path, node, fraction,
                                                       attempt) -> None:
    result, stalled_s, log = _stalled_run(tmp_path, node, fraction, attempt)
    assert stalled_s < TIMEOUT_S, f'the stall overran ({stalled_s:.2f} s): a loaded machine'
    assert result.ok, f'{result.reason}; stalled {stalled_s:.2f} s; plant log:\n{log[-2000:]}'
    # The stall fell within the flight: the plant noticed the silence (its watch started; it
    # asks again only once the watch's subscriptions have matched, which on a loaded machine can
    # take longer than the rest of a short stall).
    watches = re.search(r"'watches': (\d+)", log)
    assert watches and int(watches.group(1)) > 0, log[-2000:]
    data = recorded(result.bag)
    for topic in unstalled:
        if topic in KEEP_LAST:  # what is there is the unstalled run's, bit for bit
            assert set(data[topic]) <= set(unstalled[topic]), topic
        else:  # keep-all streams: everything, in order, bit for bit
            assert data[topic] == unstalled[topic], topic


@pytest.mark.parametrize(('node', 'fraction', 'attempt'), [
    (n, f, a) for n, f, tries in LONG_STALLS for a in range(tries)])
def test_a_stall_longer_than_the_timeout_names_the_silent_node(tmp_path, node, fraction,
                                                              attempt) -> None:
    result, stalled_s, log = _stalled_run(tmp_path, node, fraction, attempt)
    assert not result.ok and result.failed == ['plant'], f'{result.reason}; {stalled_s:.2f} s'
    assert result.exit_codes['plant'] == 3
    named = f'silent topic(s): {SILENT_TOPIC[node]} (published by /{node})'
    assert named in log or (node == 'excitation' and SENSORS_BLOCKED in log), log[-2000:]
