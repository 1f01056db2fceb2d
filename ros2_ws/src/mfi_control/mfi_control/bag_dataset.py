"""Identification data from a recorded bag (ROS-free: mfi_common.bags over rosbags).

One bag of an open-loop experiment (scripts/identify.py, scenarios/identify.yaml) becomes an
:class:`~mfi_control.experiments.ExperimentRecord`, aligned by wingbeat index per the timing
contract (docs/architecture.md): the readings of wingbeat k (ocelli roll and pitch, compass yaw,
halteres rates: the y(k) the controller sees) yield the command with wingbeat_index k + 1, which
the plant flies in wingbeat k + 1. So u(k) of Eq. 12 is the command of index k + 1.

* y(k): wingbeat k of all three sensor topics (the pre-flight hold, index -1, is left out);
* flown(k): mfi/command with wingbeat_index k; the command of index K (sent after the last
  readings) is kept as ``next_command`` when it was recorded;
* truth(k): mfi/truth/state mean_state, when the bag has it (validation against truth).

Flights: a bag of a campaign flown through one graph (mfi_bringup.campaign_graph) holds several
experiments, one per flight of the plant (a plant reset between two). Sim time never goes back
across a reset, so each topic's messages are in flight order in the bag, and a flight starts
wherever a topic's wingbeat index goes back (its hold, index -1, or wingbeat 0 after the last
wingbeat of the previous flight). :func:`load_flights` cuts every topic there and gives one record
per flight; the topics must agree on the number of flights. Flights of at least two wingbeats are
told apart on every topic. A bag of one run is a bag of one flight.

Repeated messages of one index (the plant's hello retry of the hold, re-sent identical replies)
are collapsed to the first. A list of bags holds each experiment once: a bag given twice (by path
or as a copy with the same recording) is refused. Errors (:class:`BagDatasetError` and the
identification errors, all ValueError) name the bag and the problem: a missing topic, too few
wingbeats, a gap in the wingbeat index of a topic, or readings that do not cover the same
wingbeats.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from mfi_common import topics

from .errors import IndexGapError, InsufficientDataError, MfiControlError
from .experiments import ExperimentRecord

__all__ = [
    'COMMAND_TOPIC',
    'MIN_WINGBEATS',
    'REQUIRED_TOPICS',
    'SENSOR_TOPICS',
    'TRUTH_TOPIC',
    'BagDatasetError',
    'load_bag',
    'load_bags',
    'load_flights',
    'split_flights',
]

OCELLI_TOPIC = topics.OCELLI
COMPASS_TOPIC = topics.COMPASS
HALTERES_TOPIC = topics.HALTERES
COMMAND_TOPIC = topics.COMMAND
TRUTH_TOPIC = topics.TRUTH
SENSOR_TOPICS = (OCELLI_TOPIC, COMPASS_TOPIC, HALTERES_TOPIC)
REQUIRED_TOPICS = (*SENSOR_TOPICS, COMMAND_TOPIC)

# At least one (y(k), u(k), y(k+1)) triple: two wingbeats.
MIN_WINGBEATS = 2


class BagDatasetError(MfiControlError):
    """A bag that cannot be turned into identification data; the message names the bag and why."""


def _bag_topics(path: Path) -> dict[str, str]:
    from mfi_common import bags

    try:
        summary = bags.bag_summary(path)
    except bags.BagError as err:
        raise BagDatasetError(str(err)) from err
    return {t.name.lstrip('/'): t.name for t in summary.topics}


def _by_index(items: list, topic: str, path: Path) -> dict[int, object]:
    """{wingbeat_index: message} of one topic, without the hold (index < 0).

    An identical repeat is collapsed; two different messages for one wingbeat mean two sources
    on the topic (e.g. another graph on the same ROS domain) and raise.
    """
    from mfi_common.bags import flatten

    out: dict[int, object] = {}
    for _, msg in items:
        k = int(msg.wingbeat_index)
        if k < 0:
            continue
        if k in out:
            if flatten(out[k]) != flatten(msg):
                raise BagDatasetError(
                    f'{path}: two different {topic} messages for wingbeat {k}: more than one '
                    'publisher on the topic (another graph on the same ROS domain?)'
                )
            continue
        out[k] = msg
    return out


def _check_contiguous(indices: Sequence[int], topic: str, path: Path) -> None:
    idx = np.asarray(sorted(indices))
    if idx.size and idx[0] != 0:
        raise IndexGapError(
            f'{path}: {topic} starts at wingbeat {int(idx[0])}, expected 0 (the first wingbeat '
            'is missing: a bag recorded from the start of the run is needed)'
        )
    steps = np.diff(idx)
    bad = np.flatnonzero(steps != 1)
    if bad.size:
        i = int(bad[0])
        missing = [int(k) for k in range(int(idx[i]) + 1, int(idx[i + 1]))]
        raise IndexGapError(
            f'{path}: gap in the wingbeat index of {topic} after wingbeat {int(idx[i])}: '
            f'next is {int(idx[i + 1])}, missing {missing[:10]}'
            f'{" ..." if len(missing) > 10 else ""} ({bad.size} gap(s)); the bag is incomplete'
        )


def split_flights(items: Sequence[tuple[int, object]]) -> list[list[tuple[int, object]]]:
    """One topic's (stamp, message) list, in bag order, cut where the wingbeat index goes back
    (a plant reset: the next flight)."""
    flights: list[list[tuple[int, object]]] = []
    last: int | None = None
    for item in items:
        k = int(item[1].wingbeat_index)
        if last is None or k < last:
            flights.append([])
        flights[-1].append(item)
        last = k
    return flights


def load_flights(path: str | Path, require_truth: bool = False) -> list[ExperimentRecord]:
    """Read a bag into one ExperimentRecord per flight (see the module docstring); a bag of one
    flight gives one record named by its path, else 'PATH flight N'.

    Raises
    ------
    BagDatasetError
        Not a bag, a needed topic missing (named, with the topics the bag has), or topics that
        disagree on the number of flights.
    IndexGapError
        A gap in the wingbeat index of a topic, or the sensors and commands covering different
        wingbeats.
    InsufficientDataError
        A flight with fewer than :data:`MIN_WINGBEATS` complete wingbeats.
    """
    from mfi_common import bags

    path = Path(path)
    have = _bag_topics(path)
    wanted = list(REQUIRED_TOPICS) + ([TRUTH_TOPIC] if require_truth else [])
    missing = [t for t in wanted if t not in have]
    if missing:
        raise BagDatasetError(
            f'{path}: bag lacks the topic(s) {missing} needed for identification; it has '
            f'{sorted(have)} (record the sensors, the command'
            f'{" and the truth" if require_truth else ""})'
        )
    used = list(REQUIRED_TOPICS) + ([TRUTH_TOPIC] if TRUTH_TOPIC in have else [])
    try:
        raw = bags.read_messages(path, [have[t] for t in used])
    except bags.BagError as err:
        raise BagDatasetError(str(err)) from err
    flights = {t: split_flights(raw[have[t]]) for t in used}
    counts = {t: len(f) for t, f in flights.items()}
    n = max(1, *counts.values())
    if any(c not in (0, n) for c in counts.values()):
        raise BagDatasetError(f'{path}: the topics disagree on the number of flights (plant '
                              f'resets): {counts}; the bag is incomplete or mixed')
    for t in used:  # a topic with no message: empty in every flight (refused per flight below)
        flights[t] = flights[t] or [[] for _ in range(n)]
    return [_record(path, str(path) if n == 1 else f'{path} flight {i}',
                    {t: flights[t][i] for t in used}, require_truth) for i in range(n)]


def load_bag(path: str | Path, require_truth: bool = False) -> ExperimentRecord:
    """Read a bag of one experiment (one flight) into an ExperimentRecord; BagDatasetError if it
    holds several (read those with :func:`load_flights`). Raises as :func:`load_flights`."""
    records = load_flights(path, require_truth)
    if len(records) != 1:
        raise BagDatasetError(f'{path}: {len(records)} flights in one bag; load_flights reads '
                              'each')
    return records[0]


def _record(path: Path, name: str, raw: dict[str, list], require_truth: bool) -> ExperimentRecord:
    """One flight's messages per topic (bag order) as an ExperimentRecord named `name`."""
    where = Path(name)
    msgs = {t: _by_index(items, t, where) for t, items in raw.items()}
    for topic, by_k in msgs.items():
        _check_contiguous(list(by_k), topic, where)
    n_sensor = {t: len(msgs[t]) for t in SENSOR_TOPICS}
    K = min(n_sensor.values())
    if max(n_sensor.values()) - K > 1:
        raise IndexGapError(
            f'{name}: the sensor topics cover different wingbeats: {n_sensor} (a sensor stopped '
            'early)'
        )
    n_cmd = len(msgs[COMMAND_TOPIC])
    if n_cmd < K:
        # The command of wingbeat k is flown before its readings exist: it must be there.
        raise IndexGapError(
            f'{name}: {COMMAND_TOPIC} has {n_cmd} wingbeats but the sensors {K}: commands of '
            f'wingbeats {list(range(n_cmd, K))[:10]} missing'
        )
    if K < MIN_WINGBEATS:
        raise InsufficientDataError(
            f'{name}: too few samples: {K} complete wingbeat(s) of sensor readings, need at '
            f'least {MIN_WINGBEATS} for one (y(k), u(k), y(k+1)) triple'
        )
    oc, co, ha, cm = (msgs[t] for t in REQUIRED_TOPICS)
    y = np.empty((K, 6))
    flown = np.empty((K, 3))
    for k in range(K):
        o, c, h, u = oc[k], co[k], ha[k], cm[k]
        av = h.angular_velocity
        y[k] = (o.roll, o.pitch, c.yaw, av.x, av.y, av.z)
        flown[k] = (u.gamma, u.alpha_l, u.alpha_r)
    nxt = None
    if K in cm:
        u = cm[K]
        nxt = np.array([u.gamma, u.alpha_l, u.alpha_r], dtype=float)
    truth = None
    if TRUTH_TOPIC in msgs:
        tr = msgs[TRUTH_TOPIC]
        if len(tr) >= K:
            truth = np.array([np.asarray(tr[k].mean_state, dtype=float) for k in range(K)])
        elif require_truth:
            raise IndexGapError(f'{name}: {TRUTH_TOPIC} has {len(tr)} wingbeats, sensors {K}')
    return ExperimentRecord(
        name=name, index=np.arange(K), y=y, flown=flown, next_command=nxt, truth=truth
    )


def load_bags(paths: Sequence[str | Path], require_truth: bool = False) -> list[ExperimentRecord]:
    """:func:`load_flights` of each path (in order, flights in order); BagDatasetError if a bag
    comes twice."""
    if not paths:
        raise BagDatasetError('no bags given')
    seen: dict[Path, str] = {}
    for p in paths:
        key = Path(p).resolve()
        if key in seen:
            raise BagDatasetError(f'{p}: bag given twice (also as {seen[key]}); each experiment '
                                  'counts once')
        seen[key] = str(p)
    records = [r for p in paths for r in load_flights(p, require_truth)]
    recordings: dict[bytes, str] = {}
    for r in records:
        key = r.y.tobytes() + r.flown.tobytes()
        if key in recordings:
            raise BagDatasetError(f'{r.name}: the same recording as {recordings[key]} (a copy of '
                                  'one bag); each experiment counts once')
        recordings[key] = r.name
    return records
