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


def load_bag(path: str | Path, require_truth: bool = False) -> ExperimentRecord:
    """Read one experiment bag into an ExperimentRecord (see the module docstring).

    Parameters
    ----------
    path : bag directory (rosbag2, mcap or sqlite3)
    require_truth : bool
        Raise if the bag has no mfi/truth/state.

    Raises
    ------
    BagDatasetError
        Not a bag, or a needed topic missing (named, with the topics the bag has).
    IndexGapError
        A gap in the wingbeat index of a topic, or the sensors and commands covering different
        wingbeats.
    InsufficientDataError
        Fewer than :data:`MIN_WINGBEATS` complete wingbeats.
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
    names = [have[t] for t in REQUIRED_TOPICS]
    with_truth = TRUTH_TOPIC in have
    if with_truth:
        names.append(have[TRUTH_TOPIC])
    try:
        raw = bags.read_messages(path, names)
    except bags.BagError as err:
        raise BagDatasetError(str(err)) from err
    msgs = {t: _by_index(raw[have[t]], t, path) for t in REQUIRED_TOPICS}
    if with_truth:
        msgs[TRUTH_TOPIC] = _by_index(raw[have[TRUTH_TOPIC]], TRUTH_TOPIC, path)
    for topic, by_k in msgs.items():
        _check_contiguous(list(by_k), topic, path)
    n_sensor = {t: len(msgs[t]) for t in SENSOR_TOPICS}
    K = min(n_sensor.values())
    if max(n_sensor.values()) - K > 1:
        raise IndexGapError(
            f'{path}: the sensor topics cover different wingbeats: {n_sensor} (a sensor stopped '
            'early)'
        )
    n_cmd = len(msgs[COMMAND_TOPIC])
    if n_cmd < K:
        # The command of wingbeat k is flown before its readings exist: it must be there.
        raise IndexGapError(
            f'{path}: {COMMAND_TOPIC} has {n_cmd} wingbeats but the sensors {K}: commands of '
            f'wingbeats {list(range(n_cmd, K))[:10]} missing'
        )
    if K < MIN_WINGBEATS:
        raise InsufficientDataError(
            f'{path}: too few samples: {K} complete wingbeat(s) of sensor readings, need at '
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
    if with_truth:
        tr = msgs[TRUTH_TOPIC]
        if len(tr) >= K:
            truth = np.array([np.asarray(tr[k].mean_state, dtype=float) for k in range(K)])
        elif require_truth:
            raise IndexGapError(f'{path}: {TRUTH_TOPIC} has {len(tr)} wingbeats, sensors {K}')
    return ExperimentRecord(
        name=str(path), index=np.arange(K), y=y, flown=flown, next_command=nxt, truth=truth
    )


def load_bags(paths: Sequence[str | Path], require_truth: bool = False) -> list[ExperimentRecord]:
    """:func:`load_bag` of each path (in order); BagDatasetError if a bag comes twice."""
    if not paths:
        raise BagDatasetError('no bags given')
    seen: dict[Path, str] = {}
    for p in paths:
        key = Path(p).resolve()
        if key in seen:
            raise BagDatasetError(f'{p}: bag given twice (also as {seen[key]}); each experiment '
                                  'counts once')
        seen[key] = str(p)
    records = [load_bag(p, require_truth) for p in paths]
    recordings: dict[bytes, str] = {}
    for r in records:
        key = r.y.tobytes() + r.flown.tobytes()
        if key in recordings:
            raise BagDatasetError(f'{r.name}: the same recording as {recordings[key]} (a copy of '
                                  'one bag); each experiment counts once')
        recordings[key] = r.name
    return records
