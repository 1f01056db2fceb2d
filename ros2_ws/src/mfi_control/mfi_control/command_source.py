"""Shared shape of the nodes that close the loop (excitation and LQR controller): readings of
wingbeat k in, the KinematicCommand for wingbeat k+1 out, with the same QoS, readiness and
frequency handling."""

from __future__ import annotations

from typing import Any

import numpy as np
from rclpy.node import Node

from mfi_common import topics
from mfi_common.command import KinematicCommand
from mfi_common.param_spec import ParamSpec
from mfi_common.ros import conversions as conv
from mfi_common.ros import qos
from mfi_common.ros.barrier import ReadyReporter
from mfi_common.ros.params import declare_all
from mfi_msgs.msg import KinematicCommand as KinematicCommandMsg

from .node_params import COMMAND_SOURCE_PARAMS
from .sensor_sync import Readings, SensorSync


class CommandSource(Node):
    """Subclasses implement `command(index, y, readings) -> (gamma, alpha_l, alpha_r)`: the
    command for wingbeat `index` from the measurement y and the readings of wingbeat index-1,
    already in the admissible box (the controller law saturates, the excitation draws inside it;
    mfi_common.command validates here, it does not clip). Subclasses set `params`, their
    parameter table (mfi_control.node_params), declared here as `self.p`. A source that sets the
    frequency per wingbeat itself (the position controller) has no `frequency_hz` parameter,
    overrides `_on_measurement` and publishes through `publish_command`."""

    params: tuple[ParamSpec, ...] = COMMAND_SOURCE_PARAMS

    def __init__(self, name: str, **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        self.p = declare_all(self, self.params)
        self.frequency_hz = self.p.get('frequency_hz')
        self.pub = self.create_publisher(KinematicCommandMsg, topics.COMMAND, qos.WINGBEAT_QOS)
        self.sync = SensorSync(self, self._on_measurement)
        self.ready = ReadyReporter(self, [self.pub], self.sync.subscriptions)
        self.sent = 0

    def command(self, index: int, y: np.ndarray,
                readings: Readings) -> tuple[float, float, float]:
        raise NotImplementedError  # pragma: no cover

    def _on_measurement(self, index: int, end_ns: int, y: np.ndarray,
                        readings: Readings) -> None:
        self.publish_command(index + 1, self.command(index + 1, y, readings), self.frequency_hz,
                             end_ns)

    def publish_command(self, index: int, params, frequency_hz: float, start_ns: int) -> None:
        """Validate (mfi_common.command) and publish the command of wingbeat ``index``, which
        starts at ``start_ns`` (the end of the wingbeat whose readings gave it)."""
        cmd = KinematicCommand(*params, frequency_hz=frequency_hz, index=index)
        self.pub.publish(conv.command_msg(cmd.index, cmd.params, cmd.frequency_hz, start_ns))
        self.sent += 1
