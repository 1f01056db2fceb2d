"""The recorder's bag writing per wingbeat (issue 12 items 4 and 6): rosbags' Writer against
mfi_common.bag_storage.FastWriter, in one process, without ROS.

mfi_common.bags.BagWriter writes the recorded topics of the open-loop graph (mfi_bringup.
node_params.DEFAULT_TOPICS less the optional ones, payloads of the graph's sizes) for --wingbeats
wingbeats at 150 Hz into segments of the recorder's default period, once with each writer class;
CPU time (process_time: less sensitive to the machine's load than the wall time) per wingbeat,
segment changes included, median of --repeats interleaved rounds.

    python scripts/bench_bag_writer.py [--wingbeats 3000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import _stack_env  # noqa: F401 (first: runs this script inside scripts/env.sh)
from rosbags.rosbag2 import Writer

from mfi_bringup.node_params import DEFAULT_FLUSH_PERIOD_S, DEFAULT_OPTIONAL, DEFAULT_TOPICS
from mfi_common import bags, topics
from mfi_common.bag_storage import FastWriter
from mfi_common.timing import NS_PER_S, WINGBEAT_FREQUENCY_HZ

#: Payload sizes [bytes] of the sampled streams in a bag of the open-loop graph (100 samples a
#: wingbeat; `scripts/bag.py info`), and of the others (readings, truth, command: 12-308 bytes).
SAMPLED_BYTES = {topics.PLANT_WINGBEAT: 15_340, topics.THORAX: 10_469}
OTHER_BYTES = 100
#: Microseconds per second.
US_PER_S = 1e6
#: Defaults: 20 s of flight (40 segments of the default 0.5 s), five rounds for a median.
DEFAULT_WINGBEATS, DEFAULT_REPEATS = 3000, 5


def cpu_per_wingbeat(writer_cls: type[Writer], wingbeats: int, folder: Path) -> float:
    """CPU [us] per wingbeat to write every recorded topic once a wingbeat with `writer_cls`."""
    names = [t for t in DEFAULT_TOPICS if t not in DEFAULT_OPTIONAL]
    payload = {t: bytes(SAMPLED_BYTES.get(t, OTHER_BYTES)) for t in names}
    bag = bags.BagWriter(folder / writer_cls.__name__, 'mcap', writer_cls=writer_cls,
                         split_period_ns=round(DEFAULT_FLUSH_PERIOD_S * NS_PER_S))
    for t in names:
        bag.add_topic(t, bags.type_for_topic(t))
    period_ns = round(NS_PER_S / WINGBEAT_FREQUENCY_HZ)
    start = time.process_time()
    for k in range(wingbeats):
        for t in names:
            bag.write(t, k * period_ns, payload[t])
            _ = bag.size_bytes  # the recorder checks its budget after every message
    spent = time.process_time() - start
    bag.close()
    return spent / wingbeats * US_PER_S


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--wingbeats', type=int, default=DEFAULT_WINGBEATS)
    ap.add_argument('--repeats', type=int, default=DEFAULT_REPEATS)
    a = ap.parse_args(argv)
    samples: dict[type[Writer], list[float]] = {Writer: [], FastWriter: []}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(a.repeats):
            for cls, got in samples.items():
                got.append(cpu_per_wingbeat(cls, a.wingbeats, Path(tmp) / str(i)))
    med = {cls: statistics.median(v) for cls, v in samples.items()}
    for cls, v in samples.items():
        print(f'{cls.__module__}.{cls.__name__:12s} {med[cls]:6.0f} us CPU per wingbeat '
              f'(median of {a.repeats}; {", ".join(f"{x:.0f}" for x in v)})')
    print(f'FastWriter / Writer: {med[FastWriter] / med[Writer]:.2f}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
