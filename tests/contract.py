"""The driver contract (docs/bags.md, docs/interfaces.md): what any node standing in for the plant
and sensors (the plant graph, the bag-replay driver, a hardware driver) must honour towards a
controller. ROS-free: messages are duck-typed (rclpy or rosbags objects with the same fields).

Use: collect what a controller received, as (topic, message) pairs in arrival order, and the
commands it sent, then

    check_driver_contract(group_readings(records), commands)

which raises AssertionError listing every violation.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from mfi_common.timing import NS_PER_S, WINGBEAT_FREQUENCY_HZ

#: The sensor topics every wingbeat carries (relative names, as in mfi_common.topics).
SENSOR_TOPICS = ('mfi/sensors/ocelli', 'mfi/sensors/compass', 'mfi/sensors/halteres')
#: Stamp tolerance [ns]: integer-ns stamps of k T round by at most 1 ns each, so consecutive ones
#: differ from T by at most 2 ns.
STAMP_TOLERANCE_NS = 2


def _key(topic: str) -> str:
    return topic.lstrip('/')


def group_readings(records: Iterable[tuple[str, Any]]) -> dict[int, dict[str, list[Any]]]:
    """{wingbeat_index: {sensor topic: [messages]}} from (topic, message) records."""
    out: dict[int, dict[str, list[Any]]] = {}
    for topic, msg in records:
        out.setdefault(int(msg.wingbeat_index), {}).setdefault(_key(topic), []).append(msg)
    return out


def _unique(msgs: Sequence[Any]) -> list[Any]:
    """Messages with exact repeats dropped (order kept)."""
    out: list[Any] = []
    for m in msgs:
        if not any(m == o for o in out):
            out.append(m)
    return out


def stamp_ns(msg: Any) -> int:
    """Header stamp [ns]."""
    return int(msg.header.stamp.sec) * NS_PER_S + int(msg.header.stamp.nanosec)


def nonfinite_fields(msg: Any, prefix: str = '') -> list[str]:
    """Names of float fields (nested, arrays included) that are NaN or infinite."""
    bad: list[str] = []
    if isinstance(msg, float):
        return [] if math.isfinite(msg) else [prefix or 'value']
    if isinstance(msg, (str, bytes, int, bool)) or msg is None:
        return []
    if hasattr(msg, 'get_fields_and_field_types'):  # rclpy message
        names = list(msg.get_fields_and_field_types())
    elif hasattr(msg, '__dataclass_fields__'):  # rosbags message
        names = [n for n in msg.__dataclass_fields__ if not n.startswith('__')]
    else:
        try:
            items = list(msg)
        except TypeError:
            return []
        for i, item in enumerate(items):
            bad += nonfinite_fields(float(item) if hasattr(item, 'dtype') else item,
                                    f'{prefix}[{i}]')
        return bad
    for name in names:
        bad += nonfinite_fields(getattr(msg, name), f'{prefix}.{name}' if prefix else name)
    return bad


def check_driver_contract(
    readings_by_wingbeat: Mapping[int, Mapping[str, Sequence[Any]]],
    commands: Sequence[Any],
    *,
    clock_ns: Sequence[int] | None = None,
    lockstep: bool = True,
    period_s: float | None = None,
) -> None:
    """Raise AssertionError listing every violation of the driver contract.

    Identical repeats of wingbeat -1 (and of command 0) are the start-up hello and allowed.
    Checks: wingbeat indices consecutive from -1; every sensor topic exactly once per wingbeat;
    the three readings of a wingbeat share one stamp, and stamps increase by one wingbeat period
    (1 / frequency of the command applied in that wingbeat, or `period_s`); every float finite;
    with `clock_ns` (the /clock times received), one /clock per wingbeat at its readings' stamp;
    in lockstep, readings of wingbeat k >= 0 only after command k existed (the driver never runs
    ahead of the controller) and the commands are consecutive from 0.
    """
    problems: list[str] = []
    # The start-up hello: a driver repeats wingbeat -1 (readings and /clock 0) until command 0
    # arrives, and the controller answers each repeat with the same command 0. Identical repeats
    # there are part of the contract; anywhere else, or differing, they are violations.
    readings_by_wingbeat = dict(readings_by_wingbeat)
    if -1 in readings_by_wingbeat:
        readings_by_wingbeat[-1] = {t: _unique(v) for t, v in readings_by_wingbeat[-1].items()}
    first = [c for c in commands if int(c.wingbeat_index) == 0]
    commands = [*_unique(first), *(c for c in commands if int(c.wingbeat_index) != 0)]
    commands.sort(key=lambda c: int(c.wingbeat_index))
    if clock_ns is not None:
        clock_ns = [t for i, t in enumerate(clock_ns) if not (t == 0 and 0 in clock_ns[:i])]
    indices = sorted(readings_by_wingbeat)
    if not indices:
        raise AssertionError('driver contract: no readings at all')
    expected = list(range(-1, -1 + len(indices)))
    if indices != expected:
        problems.append(f'wingbeat indices {indices[:5]}..{indices[-3:]} are not consecutive '
                        f'from -1')
    freq = {int(c.wingbeat_index): float(c.frequency_hz) for c in commands}
    stamps: dict[int, int] = {}
    for k in indices:
        per_topic = {_key(t): list(v) for t, v in readings_by_wingbeat[k].items()}
        for topic in SENSOR_TOPICS:
            n = len(per_topic.get(topic, []))
            if n != 1:
                problems.append(f'wingbeat {k}: {n} messages on {topic} (want exactly 1)')
        extra = sorted(set(per_topic) - set(SENSOR_TOPICS))
        if extra:
            problems.append(f'wingbeat {k}: unexpected topics {extra}')
        msgs = [m for t in SENSOR_TOPICS for m in per_topic.get(t, [])]
        wb_stamps = {stamp_ns(m) for m in msgs}
        if len(wb_stamps) > 1:
            problems.append(f'wingbeat {k}: readings carry different stamps {sorted(wb_stamps)}')
        if wb_stamps:
            stamps[k] = max(wb_stamps)
        for topic in SENSOR_TOPICS:
            for m in per_topic.get(topic, []):
                bad = nonfinite_fields(m)
                if bad:
                    problems.append(f'wingbeat {k}: {topic} has non-finite {bad}')
    for k in indices:
        if k - 1 in stamps and k in stamps:
            f = 1.0 / period_s if period_s else freq.get(k, WINGBEAT_FREQUENCY_HZ)
            step = stamps[k] - stamps[k - 1]
            want = NS_PER_S / f
            if abs(step - want) > STAMP_TOLERANCE_NS:
                problems.append(f'wingbeat {k}: stamp step {step} ns, want one period '
                                f'{want:.1f} ns')
    if clock_ns is not None:
        if sorted(clock_ns) != list(clock_ns):
            problems.append('/clock went backwards')
        if sorted(set(clock_ns)) != sorted(stamps.values()):
            problems.append(f'/clock times ({len(clock_ns)}) are not the wingbeat end stamps '
                            f'({len(stamps)})')
        if len(clock_ns) != len(set(clock_ns)):
            problems.append('/clock published more than once per wingbeat')
    if lockstep:
        cmd_indices = [int(c.wingbeat_index) for c in commands]
        if cmd_indices != list(range(len(cmd_indices))):
            problems.append(f'commands {cmd_indices[:5]}.. are not consecutive from 0')
        ahead = [k for k in indices if k >= 0 and k not in freq]
        if ahead:
            problems.append(f'readings of wingbeats {ahead[:5]} came without their command '
                            '(the driver ran ahead of the controller)')
    if problems:
        raise AssertionError('driver contract violated:\n  ' + '\n  '.join(problems))
