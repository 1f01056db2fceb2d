"""A paced loop's round-trip latency (ROS-free): from a wingbeat's publish by whoever owns the loop
(the plant, or a driver standing in for hardware) to the arrival of the command it asked for.

The owner keeps one latency per answered wingbeat, summarises them at the end of the run and logs
one line in the format below; scripts/bench_graph.py reads that line back (LINE_RE). Hardware
needs the round trip well inside one wingbeat (6.7 ms at 150 Hz; issue 12 item 5).
"""

from __future__ import annotations

import re
from collections.abc import Sequence

#: Wingbeats whose publish time is kept for a command still to come: a command later than this
#: (64 wingbeats, 0.43 s at 150 Hz) is only counted late, and a lost one costs no memory.
WINDOW = 64
#: The log line's pattern: p50, p99, max [ms], the count of commands and of late ones.
LINE_RE = re.compile(r'latency: p50 ([\d.]+) ms, p99 ([\d.]+) ms, max ([\d.]+) ms over (\d+) '
                     r'commands; late (\d+)')


class Tracker:
    """The publish times of the last WINDOW wingbeats, and the latency of each command that
    answers one (command k + 1 answers wingbeat k; a repeat finds nothing left to answer)."""

    def __init__(self) -> None:
        self.latencies_s: list[float] = []
        self._sent_s: dict[int, float] = {}

    def sent(self, index: int, now_s: float) -> None:
        """Wingbeat `index` went out at `now_s` [s, any steady clock]."""
        self._sent_s[index] = now_s
        self._sent_s.pop(index - WINDOW, None)  # never answered: bounded

    def answered(self, index: int, now_s: float) -> None:
        """Command `index` arrived at `now_s` [s, the same clock]."""
        sent = self._sent_s.pop(index - 1, None)
        if sent is not None:
            self.latencies_s.append(now_s - sent)

    def forget(self) -> None:
        """A new flight: what is still unanswered is not waited for."""
        self._sent_s.clear()

    def summary(self) -> dict[str, float] | None:
        return summary(self.latencies_s)


def summary(latencies_s: Sequence[float]) -> dict[str, float] | None:
    """p50, p99 (the sample at rank floor(q n), the empirical quantile that never interpolates),
    max [s] and count of `latencies_s`; None if there are none."""
    if not latencies_s:
        return None
    v = sorted(latencies_s)

    def q(f: float) -> float:
        return v[min(len(v) - 1, int(f * len(v)))]

    return {'p50_s': q(0.5), 'p99_s': q(0.99), 'max_s': v[-1], 'count': float(len(v))}


def line(stats: dict[str, float], late: int) -> str:
    """The log line of a summary and the late count (LINE_RE reads it back)."""
    return (f"latency: p50 {stats['p50_s'] * 1e3:.3f} ms, p99 {stats['p99_s'] * 1e3:.3f} ms, "
            f"max {stats['max_s'] * 1e3:.3f} ms over {stats['count']:.0f} commands; late {late}")


def parse(text: str) -> dict[str, float] | None:
    """The last latency line of a log text: {p50_ms, p99_ms, max_ms, count, late}; None if none."""
    found = LINE_RE.findall(text)
    if not found:
        return None
    p50, p99, mx, n, late = found[-1]
    return {'p50_ms': float(p50), 'p99_ms': float(p99), 'max_ms': float(mx), 'count': int(n),
            'late': int(late)}
