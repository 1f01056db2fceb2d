"""ROS isolation for tests: a ROS_DOMAIN_ID nobody else on this machine uses, and localhost-only
discovery, so parallel test runs (and CI next to a developer) never hear each other.

The id is reserved for the life of the test process with ros-jazzy-domain-coordinator's scheme (a
bound port 32768 + id); each call reserves a new one. And signals: a node process a test stops
with SIGINT starts with SIGINT at its default, whatever the test run inherited.
"""

from __future__ import annotations

import contextlib
import os
import signal

from domain_coordinator import domain_id

_held: list[contextlib.ExitStack] = []


def unique_domain_id() -> int:
    """Reserve and return a free ROS_DOMAIN_ID (1-100) until this process exits."""
    stack = contextlib.ExitStack()
    value = stack.enter_context(domain_id())
    _held.append(stack)
    return int(value)


def isolated_env(domain: int | None = None) -> dict[str, str]:
    """A copy of os.environ for a child process on its own domain, localhost discovery only."""
    domain = unique_domain_id() if domain is None else domain
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.pop('ROS_STATIC_PEERS', None)
    return env


def default_sigint() -> None:
    """preexec_fn of a node process that a test stops with SIGINT. A test run started as a
    background job without job control (`scripts/test ... &` in a script) has SIGINT ignored, its
    children inherit that, and the node runner keeps an inherited-ignored SIGINT ignored (as
    Python does), so the node would not stop: give it SIGINT's default back before exec."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
