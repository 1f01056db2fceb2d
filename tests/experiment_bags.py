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
    store = bags.make_typestore()
    T = store.types
    Header, Time = T['std_msgs/msg/Header'], T['builtin_interfaces/msg/Time']
    Vector3 = T['geometry_msgs/msg/Vector3']

    def header(k: int):
        ns = (k + 1) * PERIOD_NS
        return Header(stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id='base_link')

    writer = bags.BagWriter(path, 'mcap')
    for t in topics:
        writer.add_topic(t, bags.type_for_topic(t))
    K = y.shape[0]
    for k in range(-1, K):
        msgs = {}
        yk = y[k] if k >= 0 else np.zeros(6)
        msgs['/mfi/command'] = T['mfi_msgs/msg/KinematicCommand'](
            header=header(k), wingbeat_index=k + 1, gamma=float(u[k + 1, 0]),
            alpha_l=float(u[k + 1, 1]), alpha_r=float(u[k + 1, 2]),
            frequency_hz=WINGBEAT_FREQUENCY_HZ)
        msgs['/mfi/sensors/halteres'] = T['mfi_msgs/msg/HalteresReading'](
            header=header(k), wingbeat_index=k, raw=np.zeros(3),
            angular_velocity=Vector3(x=yk[3], y=yk[4], z=yk[5]))
        msgs['/mfi/sensors/compass'] = T['mfi_msgs/msg/CompassReading'](
            header=header(k), wingbeat_index=k, strain_signal=0.0, yaw=yk[2])
        msgs['/mfi/sensors/ocelli'] = T['mfi_msgs/msg/OcelliReading'](
            header=header(k), wingbeat_index=k, intensity=np.ones(4), y1=0.0, y2=0.0,
            roll=yk[0], pitch=yk[1])
        for topic, msg in msgs.items():
            if topic not in topics or skip == (topic, k):
                continue
            writer.write(topic, (k + 1) * PERIOD_NS, store.serialize_cdr(msg, msg.__msgtype__))
    writer.close()
    return path
