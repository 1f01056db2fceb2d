"""mfi_common.latency: the quantiles against their definition, and the log line read back."""

from __future__ import annotations

import numpy as np
import pytest

from mfi_common import latency

pytestmark = pytest.mark.core


@pytest.mark.parametrize('n', [1, 2, 99, 100, 101, 1000, 9999])
def test_summary_quantiles_are_samples_that_bound_their_share(n: int) -> None:
    v = np.random.default_rng(n).lognormal(-6.0, 0.5, n)
    s = latency.summary(list(v))
    assert s is not None and s['count'] == n and s['max_s'] == v.max()
    for key, share in (('p50_s', 0.5), ('p99_s', 0.99)):
        q = s[key]
        assert q in v  # an observed latency, never an interpolation
        assert np.mean(v <= q) >= share  # at least that share is not above it
        assert np.mean(v < q) <= share  # and no more than that share is below it


def test_summary_of_nothing_is_none() -> None:
    assert latency.summary([]) is None


def test_line_is_read_back() -> None:
    s = latency.summary([1e-3, 2e-3, 3.5e-3])
    text = f'[INFO] [1.0] [plant]: other\n[INFO] [2.0] [plant]: {latency.line(s, late=4)}\n'
    assert latency.parse(text) == {'p50_ms': 2.0, 'p99_ms': 3.5, 'max_ms': 3.5, 'count': 3,
                                   'late': 4}
    assert latency.parse('no such line') is None


def test_tracker_answers_each_wingbeat_once_within_its_window() -> None:
    t = latency.Tracker()
    for k in range(100):
        t.sent(k, float(k))
    t.answered(100, 99.25)  # command 100 answers wingbeat 99
    t.answered(100, 99.5)  # a repeat: nothing left to answer
    t.answered(10, 20.0)  # wingbeat 9 fell out of the window (64 kept)
    t.answered(60, 59.5)  # wingbeat 59 is still in it
    assert t.latencies_s == [0.25, 0.5]
    t.forget()  # a new flight
    t.answered(99, 100.0)
    assert t.latencies_s == [0.25, 0.5]
    assert t.summary()['count'] == 2
