"""In-process node tests: a private rclpy Context on a domain of our own, an explicit executor,
and bounded waits that spin it (never a sleep)."""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Callable, Iterator

import rclpy
from ros_isolation import unique_domain_id

from mfi_common.ros.runner import make_executor

#: Bound on every wait [s]: in-process discovery takes milliseconds.
WAIT_S = 20.0


@contextlib.contextmanager
def private_context(domain: int | None = None) -> Iterator[rclpy.Context]:
    """An initialised rclpy Context on `domain` (default: a fresh one), shut down afterwards."""
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=unique_domain_id() if domain is None else domain)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)


@contextlib.contextmanager
def private_graph() -> Iterator[tuple[rclpy.Context, object]]:
    """(context, executor) on a fresh domain, torn down afterwards."""
    with private_context() as ctx:
        executor = make_executor(context=ctx)
        try:
            yield ctx, executor
        finally:
            executor.shutdown()


def spin_until(executor, predicate: Callable[[], bool], what: str,
               timeout_s: float = WAIT_S) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f'timed out after {timeout_s} s waiting for {what}')
        executor.spin_once(timeout_sec=0.01)


def matched(*endpoints) -> Callable[[], bool]:
    """Predicate: every publisher has a subscription and every subscription a publisher."""
    def check() -> bool:
        for e in endpoints:
            count = e.get_subscription_count() if hasattr(e, 'get_subscription_count') \
                else e.get_publisher_count()
            if count == 0:
                return False
        return True
    return check
