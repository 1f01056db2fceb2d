"""A node process for the stop tests, run through mfi_common.ros.runner like every node.

    python stop_subject.py MODE

traffic: publishes to itself from a 1 ms timer (the main thread is mostly inside callbacks);
slow_build: its constructor takes 3 s; hang_close: its close() never returns.
Prints SPINNING from the first timer callback and BUILDING when construction starts.
"""

from __future__ import annotations

import sys
import threading

from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from mfi_common.ros.qos import WINGBEAT_QOS
from mfi_common.ros.runner import main_for

#: Period of the self-traffic [s]: fast enough that a signal usually lands in a callback.
TRAFFIC_PERIOD_S = 0.001
#: Duration of the slow constructor [s]: a node that builds for a while (not synchronisation).
SLOW_BUILD_S = 3.0


class Subject(Node):
    def __init__(self, mode: str) -> None:
        if mode == 'slow_build':
            print('BUILDING', flush=True)
            threading.Event().wait(SLOW_BUILD_S)
        super().__init__('stop_subject')
        self.mode = mode
        self.received = 0
        self._pub = self.create_publisher(Float64MultiArray, 'stop_subject/loop', WINGBEAT_QOS)
        self._sub = self.create_subscription(Float64MultiArray, 'stop_subject/loop',
                                             self._on_msg, WINGBEAT_QOS)
        self._timer = self.create_timer(TRAFFIC_PERIOD_S, self._tick)
        self._announced = False

    def _tick(self) -> None:
        if not self._announced:
            print('SPINNING', flush=True)
            self._announced = True
        self._pub.publish(Float64MultiArray(data=[float(self.received)] * 64))

    def _on_msg(self, msg: Float64MultiArray) -> None:
        self.received += 1

    def close(self) -> None:
        if self.mode == 'hang_close':
            threading.Event().wait()  # a teardown that never ends: the watchdog must end it


if __name__ == '__main__':
    mode = sys.argv[1]
    sys.exit(main_for(lambda: Subject(mode), sys.argv[:1]))
