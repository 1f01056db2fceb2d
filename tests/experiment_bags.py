"""Synthetic experiment bags for the core tests (rosbags only, no ROS): the topics and the wingbeat
indexing of an identification graph's bag (docs/interfaces.md)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mfi_common import bags
from mfi_common.timing import NS_PER_S, WINGBEAT_FREQUENCY_HZ

PERIOD_NS = round(NS_PER_S / WINGBEAT_FREQUENCY_HZ)
TOPICS = ('/mfi/sensors/ocelli', '/mfi/sensors/compass', '/mfi/sensors/halteres',
          '/mfi/command')


def write_experiment_bag(path: Path, y: np.ndarray, u: np.ndarray, *,
                         skip: tuple[str, int] | None = None,
                         topics: tuple[str, ...] = TOPICS) -> Path:
    """A bag like the graph's: readings of wingbeats -1 .. K-1, commands 0 .. K (last unflown).

    The command topic is written first for each wingbeat and the sensors in reverse order, so
    the reader cannot rely on arrival order."""
    return write_flights_bag(path, [(y, u)], skip=None if skip is None else (0, *skip),
                             topics=topics)


def write_flights_bag(path: Path, flights: list[tuple[np.ndarray, np.ndarray]], *,
                      skip: tuple[int, str, int] | None = None,
                      topics: tuple[str, ...] = TOPICS) -> Path:
    """A bag of several flights of one graph (plant resets between): each flight as
    write_experiment_bag's, sim time going on (each hold one period after the previous flight's
    last wingbeat). `skip`: (flight, topic, wingbeat) left out."""
    store = bags.make_typestore()
    T = store.types
    Header, Time = T['std_msgs/msg/Header'], T['builtin_interfaces/msg/Time']

    def header(ns: int):
        return Header(stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id='base_link')

    writer = bags.BagWriter(path, 'mcap')
    for t in topics:
        writer.add_topic(t, bags.type_for_topic(t))
    start = 0  # sim time of the flight's wingbeat -1 end, in periods
    for flight, (y, u) in enumerate(flights):
        _write_flight(writer, store, header, flight, start, y, u, skip, topics)
        start += y.shape[0] + 1
    writer.close()
    return path


def _write_flight(writer, store, header, flight, start, y, u, skip, topics) -> None:
    T = store.types
    Vector3 = T['geometry_msgs/msg/Vector3']
    K = y.shape[0]
    for k in range(-1, K):
        ns = (start + k + 1) * PERIOD_NS
        msgs = {}
        yk = y[k] if k >= 0 else np.zeros(6)
        msgs['/mfi/command'] = T['mfi_msgs/msg/KinematicCommand'](
            header=header(ns), wingbeat_index=k + 1, gamma=float(u[k + 1, 0]),
            alpha_l=float(u[k + 1, 1]), alpha_r=float(u[k + 1, 2]),
            frequency_hz=WINGBEAT_FREQUENCY_HZ)
        msgs['/mfi/sensors/halteres'] = T['mfi_msgs/msg/HalteresReading'](
            header=header(ns), wingbeat_index=k, raw=np.zeros(3),
            angular_velocity=Vector3(x=yk[3], y=yk[4], z=yk[5]))
        msgs['/mfi/sensors/compass'] = T['mfi_msgs/msg/CompassReading'](
            header=header(ns), wingbeat_index=k, strain_signal=0.0, yaw=yk[2])
        msgs['/mfi/sensors/ocelli'] = T['mfi_msgs/msg/OcelliReading'](
            header=header(ns), wingbeat_index=k, intensity=np.ones(4), y1=0.0, y2=0.0,
            roll=yk[0], pitch=yk[1])
        for topic, msg in msgs.items():
            if topic not in topics or skip == (flight, topic, k):
                continue
            writer.write(topic, ns, store.serialize_cdr(msg, msg.__msgtype__))
