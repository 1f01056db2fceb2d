"""Flight driver node: flies several flights through one graph with the plant's reset service.

A campaign (mfi_bringup.campaign_graph) flies its experiments one after the other through one
long-lived graph. The plant flies flight 0 from its initial.* parameters and, with num_flights > 1,
waits after each flight for a reset (mfi_sim.stepping). This node sees each flight's closing
command (wingbeat index `num_wingbeats`, the answer to the last readings: every message of the
flight is out) and calls mfi/plant/reset with the next flight's initial state (`resets`). The
other nodes see the reset in their data (the wingbeat index goes back at the new hold) and start
their next flight there (docs/bags.md, "Flights").

It reports ready once its command subscription has matched and the reset service is available,
so the plant's start-up barrier waits for it. A failed reset is an error: the run ends (status 1).
"""

from __future__ import annotations

from typing import Any

from geometry_msgs.msg import Vector3
from rclpy.node import Node

from mfi_common import topics
from mfi_common.param_spec import ParameterError
from mfi_common.ros import qos
from mfi_common.ros.barrier import ReadyReporter
from mfi_common.ros.params import declare_all
from mfi_common.ros.runner import main_for
from mfi_msgs.msg import KinematicCommand
from mfi_msgs.srv import ResetPlant

from .node_params import FLIGHT_DRIVER_PARAMS, RESET_ROW

#: Exit status when the plant refused a reset.
EXIT_RESET_FAILED = 1


class FlightDriverNode(Node):
    def __init__(self, **kwargs: Any) -> None:
        super().__init__('flight_driver', **kwargs)
        p = declare_all(self, FLIGHT_DRIVER_PARAMS)
        flat = p['resets']
        if len(flat) % RESET_ROW:
            raise ParameterError(f"parameter 'resets' needs rows of {RESET_ROW} numbers "
                                 '(roll, pitch, yaw, w_x, w_y, w_z)')
        self.resets = [flat[i:i + RESET_ROW] for i in range(0, len(flat), RESET_ROW)]
        self.num_wingbeats = p['num_wingbeats']
        self.reset_thorax = p['reset_thorax']
        self.flight = 0  # the flight in progress
        self._closed = False  # its closing command came (repeats of it change nothing)
        self.done_code: int | None = None
        self.client = self.create_client(ResetPlant, topics.RESET)
        self.sub = self.create_subscription(
            KinematicCommand, topics.COMMAND, self._on_command, qos.WINGBEAT_QOS)
        self.ready = ReadyReporter(self, [], [self.sub], [self.client])
        self.get_logger().info(f'flight driver: {len(self.resets)} resets after flights of '
                               f'{self.num_wingbeats} wingbeats')

    def _on_command(self, msg: KinematicCommand) -> None:
        index = int(msg.wingbeat_index)
        if index < self.num_wingbeats:  # the commands of the flight in progress
            self._closed = False
            return
        # The closing command: the first reset the plant. A repeat of it (a repeated answer to
        # a repeated last wingbeat) comes before any command of the next flight (one publisher,
        # in order) and changes nothing.
        if self._closed or self.flight >= len(self.resets):
            return
        self._closed = True
        roll, pitch, yaw, wx, wy, wz = self.resets[self.flight]
        self.flight += 1
        request = ResetPlant.Request(roll=roll, pitch=pitch, yaw=yaw,
                                     angular_velocity=Vector3(x=wx, y=wy, z=wz),
                                     reset_thorax=self.reset_thorax)
        self.client.call_async(request).add_done_callback(self._on_reset)

    def _on_reset(self, future) -> None:
        response = future.result()
        if response is None or not response.success:
            why = 'no response' if response is None else response.message
            self.get_logger().error(f'reset before flight {self.flight} refused: {why}')
            self.done_code = EXIT_RESET_FAILED


def main(args: list[str] | None = None) -> int:
    return main_for(FlightDriverNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
