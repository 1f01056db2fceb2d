"""A node process for the stop tests, run through mfi_common.ros.runner like every node.

    python stop_subject.py MODE

traffic: publishes to itself from a 1 ms timer (the main thread is mostly inside callbacks);
slow_build: its constructor takes 3 s; hang_close: its close() never returns;
stuck_in_c: its first timer callback blocks for good in a C call that no signal interrupts (a
condition-variable wait, as in a C++ executor or middleware), so Python never gets to run its
signal handler; bad_build: its constructor raises ValueError; bad_callback: a timer callback
raises ValueError while spinning.
Prints SPINNING from the first timer callback, BUILDING when construction starts, and CLOSED
from close().
"""

from __future__ import annotations

import ctypes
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
#: Size reserved for a pthread_mutex_t / pthread_cond_t [bytes]: above glibc's 40 / 48 on
#: x86-64 and aarch64; zero bytes are the static initialiser of both.
PTHREAD_OBJECT_BYTES = 128
#: Messages of the ValueErrors the bad modes raise (the tests look for them).
BAD_BUILD_MESSAGE = 'gain_k = -1 is outside [0, 10]'
BAD_CALLBACK_MESSAGE = 'a reading no callback expected'


def block_in_c_for_good() -> None:
    """Wait on a condition variable nobody signals, inside libc. ctypes releases the GIL; glibc
    resumes the wait after a signal handler instead of returning, so the call never ends."""
    libc = ctypes.CDLL(None)
    mutex = ctypes.create_string_buffer(PTHREAD_OBJECT_BYTES)
    cond = ctypes.create_string_buffer(PTHREAD_OBJECT_BYTES)
    libc.pthread_mutex_lock(mutex)
    while True:  # a spurious wake-up must not end it either
        libc.pthread_cond_wait(cond, mutex)


class Subject(Node):
    def __init__(self, mode: str) -> None:
        if mode == 'slow_build':
            print('BUILDING', flush=True)
            threading.Event().wait(SLOW_BUILD_S)
        if mode == 'bad_build':
            raise ValueError(BAD_BUILD_MESSAGE)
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
            if self.mode == 'stuck_in_c':
                block_in_c_for_good()
        elif self.mode == 'bad_callback' and self.received > 0:
            raise ValueError(BAD_CALLBACK_MESSAGE)
        self._pub.publish(Float64MultiArray(data=[float(self.received)] * 64))

    def _on_msg(self, msg: Float64MultiArray) -> None:
        self.received += 1

    def close(self) -> None:
        print('CLOSED', flush=True)
        if self.mode == 'hang_close':
            threading.Event().wait()  # a teardown that never ends: the watchdog must end it


def stop_subject() -> Subject:
    """The factory (its name labels the runner's messages)."""
    return Subject(sys.argv[1])


if __name__ == '__main__':
    sys.exit(main_for(stop_subject, sys.argv[:1]))
